"""``hitogata ica fit|plot|edit|isolate``: independent components of motions."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from bodymodel.errors import InputError
from hitogata import options as opt
from hitogata.cli_util import ArgumentParser, Subparsers, add_command, refuse_overwrite

MOTION_SUFFIXES = (".npz", ".csv")


def register(sub: Subparsers) -> None:
    p = add_command(sub, "ica", "independent components of motions: fit, plot, edit, isolate",
                    "hitogata ica fit walk.npz --out walk_ica.npz")  # fmt: skip
    verbs = p.add_subparsers(dest="ica_command", metavar="VERB", parser_class=ArgumentParser)
    verbs.required = True

    f = add_command(verbs, "fit", "fit the components of one motion or several stacked "
                    "(30 hinge angles; PCA whitening, FastICA)",
                    "hitogata ica fit walk.npz --out walk_ica.npz --variance 0.9 --seed 0", run_fit)  # fmt: skip
    f.add_argument("motions", nargs="+", help="motion files (.npz, .csv, .bvh, .amc)")
    f.add_argument("--out", required=True, help="output ICA .npz")
    g = f.add_mutually_exclusive_group()
    g.add_argument("--variance", type=opt.VARIANCE_SHARE, default=0.9,
                   help="cumulative variance share that sets the component count (default 0.9)")  # fmt: skip
    g.add_argument("--components", type=opt.COUNT, help="the component count m itself")
    f.add_argument("--fun", choices=("tanh", "cube", "exp"), default="tanh",
                   help="g of the fixed-point update (default tanh)")  # fmt: skip
    f.add_argument("--seed", type=opt.SEED_VALUE, default=0, help="FastICA random state (default 0)")
    f.add_argument("--algorithm", choices=("parallel", "deflation"), default="parallel",
                   help="symmetric (parallel, default) or one-by-one (deflation) FastICA")  # fmt: skip
    f.add_argument(
        "--root-height", action="store_true", help="add the pelvis height (m) as a signal"
    )
    f.add_argument("--root-tilt", action="store_true",
                   help="add the pelvis pitch and roll (rad, heading excluded) as signals")  # fmt: skip
    f.add_argument("--fps", type=opt.FPS,
                   help="resample the motions to this rate first (Hz; CMU AMC is 120 Hz)")  # fmt: skip
    f.add_argument("--force", action="store_true", help="overwrite an existing file")

    pl = add_command(verbs, "plot", "the patent's Fig. 3: joint curves above, component curves "
                     "below, variance explained",
                     "hitogata ica plot walk_ica.npz walk.npz --out fig3.png", run_plot)  # fmt: skip
    pl.add_argument("ica", help="ICA .npz from `hitogata ica fit`")
    pl.add_argument("motion", nargs="?", help="motion to show (default: the motions fitted)")
    pl.add_argument("--out", required=True, help="output image (.png, .pdf, .svg)")
    pl.add_argument(
        "--joints", type=opt.COUNT, default=8, help="how many of the most varying hinges to draw"
    )
    pl.add_argument("--force", action="store_true", help="overwrite an existing file")

    e = add_command(verbs, "edit", "change component curves (gain, offset, windowed gain) and "
                    "reconstruct the motion",
                    "hitogata ica edit walk.npz --ica walk_ica.npz --gain 2=1.5 "
                    "--gain 1=2@30:90:10 --offset 3=0.5 --out edited.npz", run_edit)  # fmt: skip
    e.add_argument("motion", help="motion file")
    e.add_argument("--ica", required=True, help="ICA .npz")
    e.add_argument("--gain", action="append", default=[], metavar="C=G[@START:STOP[:RAMP]]",
                   help="multiply component C by G, optionally over frames START..STOP-1 with "
                   "RAMP frames of smooth ramp on each side (repeatable)")  # fmt: skip
    e.add_argument("--offset", action="append", default=[], metavar="C=V",
                   help="add V (standard deviations) to component C (repeatable)")  # fmt: skip
    e.add_argument("--replace", action="append", default=[], metavar="C=FILE",
                   help="replace component C's curve by the numbers in FILE (.npy or text, one per frame)")  # fmt: skip
    e.add_argument("--no-residual", action="store_true",
                   help="drop what the components do not hold (default: keep it)")  # fmt: skip
    e.add_argument("--out", required=True, help="output motion (.npz, .csv)")
    e.add_argument("--force", action="store_true", help="overwrite an existing file")

    i = add_command(verbs, "isolate", "the basic motion of one component, the others at their "
                    "mean (Fig. 4)",
                    "hitogata ica isolate walk.npz --ica walk_ica.npz --component 1 --out c1.npz", run_isolate)  # fmt: skip
    i.add_argument("motion", help="motion file")
    i.add_argument("--ica", required=True, help="ICA .npz")
    i.add_argument("--component", type=opt.COUNT, required=True, help="1-based component number")
    i.add_argument("--out", required=True, help="output motion (.npz, .csv)")
    i.add_argument("--force", action="store_true", help="overwrite an existing file")


def _out(path: str, force: bool, suffixes: tuple[str, ...]) -> Path:
    from bodymodel.fileio import check_output_path

    p = check_output_path(path, suffixes)
    refuse_overwrite(p, force)
    return p


def _print_variance(ica: object, motions: list | None = None) -> None:
    """The variance table; with several motions also each component's share between them."""
    from ica.groups import group_variance
    from ica.model import MotionICA

    assert isinstance(ica, MotionICA)
    between = None
    if motions is not None and len(motions) > 1:
        between = group_variance(ica, motions).between_share
    cum = 0.0
    print("component  variance  cumulative" + ("  between motions" if between is not None else ""))
    for k, v in enumerate(ica.variance_explained, start=1):
        cum += float(v)
        extra = f"  {100 * between[k - 1]:14.1f}%" if between is not None else ""
        print(f"{k:9d}  {100 * v:7.2f}%  {100 * cum:9.2f}%{extra}")
    if between is not None:
        print("(between motions: the share of a component's variance that lies between the "
              "motions' means, individual style, rather than within each motion)")  # fmt: skip


def run_fit(args: argparse.Namespace) -> int:
    from bodymodel.formats.motion_files import load_motion
    from ica.model import MotionICA
    from ica.signals import SignalSpec

    out = _out(args.out, args.force, (".npz",))
    if args.fps is not None and not (args.fps > 0 and args.fps < float("inf")):
        raise InputError(f"--fps must be a positive number, got {args.fps}")
    motions = [load_motion(m) for m in args.motions]
    if args.fps is not None:
        motions = [m.resample(args.fps) for m in motions]
    ica = MotionICA.fit(
        motions, variance=args.variance, n_components=args.components, fun=args.fun,
        seed=args.seed, algorithm=args.algorithm,
        spec=SignalSpec(root_height=args.root_height, root_orientation=args.root_tilt),
    )  # fmt: skip
    ica.save(out)
    frames = sum(m.n_frames for m in motions)
    how = (
        f"--components {args.components}"
        if args.components
        else f"{100 * args.variance:g}% of the variance"
    )
    _print_variance(ica, motions)
    print(f"wrote {out}: {ica.n_components} components ({how}; "
          f"{100 * ica.variance_explained.sum():.1f}% explained) of {ica.n_signals} signals, "
          f"{len(motions)} motion(s), {frames} frames, fun {ica.fun}, seed {ica.seed}"
          + ("" if ica.converged else "; FastICA did not converge"))  # fmt: skip
    return 0


def run_plot(args: argparse.Namespace) -> int:
    from bodymodel.formats.motion_files import load_motion
    from hitogata.ica_plots import fig3
    from ica.model import MotionICA

    out = _out(args.out, args.force, (".png", ".pdf", ".svg"))
    ica = MotionICA.load(args.ica)
    motion = load_motion(args.motion) if args.motion else None
    if args.joints < 1:
        raise InputError(f"--joints must be at least 1, got {args.joints}")
    fig3(ica, motion, out, n_joints=args.joints)
    print(f"wrote {out}")
    return 0


_GAIN = re.compile(r"^\s*(\d+)\s*=\s*([^@]+?)\s*(?:@\s*(\d*)\s*:\s*(\d*)\s*(?::\s*(\d+))?)?\s*$")
_PAIR = re.compile(r"^\s*(\d+)\s*=\s*(.+?)\s*$")


def _float(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{what}: {text!r} is not a number") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise InputError(f"{what}: {text!r} is not a finite number")
    return v


def parse_edits(gains: list[str], offsets: list[str], replaces: list[str]) -> list:
    """Edits from the command-line forms ``C=G[@START:STOP[:RAMP]]``, ``C=V``, ``C=FILE``."""
    import numpy as np

    from ica.editing import Gain, Offset, Replace

    edits: list = []
    for text in gains:
        m = _GAIN.match(text)
        if not m:
            raise InputError(f"--gain {text!r}: expected C=G or C=G@START:STOP[:RAMP]")
        c, g, a, b, r = m.groups()
        edits.append(Gain(int(c), _float(g, f"--gain {text}"),
                          int(a) if a else None, int(b) if b else None, int(r) if r else 0))  # fmt: skip
    for text in offsets:
        m = _PAIR.match(text)
        if not m:
            raise InputError(f"--offset {text!r}: expected C=V")
        edits.append(Offset(int(m.group(1)), _float(m.group(2), f"--offset {text}")))
    for text in replaces:
        m = _PAIR.match(text)
        if not m:
            raise InputError(f"--replace {text!r}: expected C=FILE")
        from bodymodel.fileio import require_file

        p = require_file(m.group(2))
        try:
            curve = np.load(p) if p.suffix == ".npy" else np.loadtxt(p, ndmin=1)
        except Exception as exc:  # any reader failure: a damaged or foreign file
            raise InputError(f"{p}: cannot read a curve ({exc})") from None
        if np.asarray(curve).dtype.kind not in "biuf":
            raise InputError(f"{p}: a curve must hold numbers")
        edits.append(Replace(int(m.group(1)), np.asarray(curve, dtype=float).ravel()))
    return edits


def run_edit(args: argparse.Namespace) -> int:
    from bodymodel.formats.motion_files import load_motion, save_motion
    from ica.editing import edit_motion
    from ica.model import MotionICA

    out = _out(args.out, args.force, MOTION_SUFFIXES)
    ica = MotionICA.load(args.ica)
    motion = load_motion(args.motion)
    edits = parse_edits(args.gain, args.offset, args.replace)
    if not edits:
        raise InputError("no edit given: use --gain, --offset or --replace")
    for e in edits:
        ica.component_index(e.component)
    edited = edit_motion(ica, motion, edits, keep_residual=not args.no_residual)
    save_motion(out, edited)
    print(f"wrote {out}: {edited.n_frames} frames, {len(edits)} edit(s)")
    return 0


def run_isolate(args: argparse.Namespace) -> int:
    from bodymodel.formats.motion_files import load_motion, save_motion
    from ica.editing import isolate
    from ica.model import MotionICA

    out = _out(args.out, args.force, MOTION_SUFFIXES)
    ica = MotionICA.load(args.ica)
    motion = load_motion(args.motion)
    iso = isolate(ica, motion, args.component)
    save_motion(out, iso)
    share = 100 * float(ica.variance_explained[ica.component_index(args.component)])
    print(
        f"wrote {out}: component {args.component} of {ica.n_components} ({share:.1f}% of the variance)"
    )
    return 0
