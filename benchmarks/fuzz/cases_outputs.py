"""Cases of outputs, signals, the controls and the rest: outputs that cannot be written,
--force (write, refuse, overwrite), several outputs at once, odd names, SIGINT and
SIGTERM at seeded moments, valid inputs that must succeed, and what fits no kind."""

from __future__ import annotations

import json
import random
import signal

from benchmarks.fuzz.cases_common import _json_bytes, _npz_arrays, _npz_with, _Suite, _with_out
from benchmarks.fuzz.fixtures import FIXTURE_FILES
from benchmarks.fuzz.paths import (
    BUNDLED_BVH,
    CAM01_VIDEO,
    MOTIONS,
    POSE2SIM_TOML,
    REPO,
    SPORTS2D_TOML,
)
from benchmarks.fuzz.rules import ANY, OK, REFUSE, Case, SignalPlan, Step, d
from benchmarks.fuzz.templates import SYNTH_OUTPUTS


def misc_cases(s: _Suite) -> None:
    """What fits no kind: mismatched pairs, too-short motions, the demo, argparse."""
    fx = s.fx
    s.add("evaluate", "a truth shorter than the estimate", s.argv("evaluate", truth=str(fx.two)), quick=True)
    s.add("evaluate", "a truth of another motion, longer", s.argv("evaluate", truth=str(fx.walk)), ANY)
    s.add("evaluate", "a plain motion as the estimate", s.argv("evaluate", estimate=str(fx.short)), ANY)
    s.add("evaluate", "the estimate as its own truth", s.argv("evaluate", truth=str(fx.est)), ANY)
    s.add("torques", "a motion of 2 frames", s.argv("torques", motion=str(fx.two)), quick=True)
    s.add("torques", "a motion of 1 frame", s.argv("torques", motion=d("one.npz")),
          files=(("one.npz", _npz_with(fx.read("walk"), qpos=_npz_arrays(fx.read("walk"))["qpos"][:1])),))  # fmt: skip
    s.add("estimate", "a video of another size than the camera", s.argv("estimate", video=str(fx.clip)), quick=True)
    s.add("estimate", "a camera of another size than the video", s.argv("estimate", camera=str(fx.cam)))
    s.add("render", "--overlay without --camera", s.argv("render", overlay=str(fx.syn_video)), quick=True)
    s.add("render", "--overlay of another size than the camera",
          s.argv("render", camera=str(fx.syn_camera), overlay=str(fx.clip)))  # fmt: skip
    s.add("synth", "procedural:nothing", s.argv("synth", motion="procedural:nothing"), quick=True)
    s.add("synth", "procedural: (no name)", s.argv("synth", motion="procedural:"))
    s.add("synth", "--out an existing file", s.argv("synth"), files=(("s", b"mine"),), quick=True)
    s.add("interpolate", "a storyboard beyond a short --fps", s.argv("interpolate", ("--fps", "0.1")), ANY)
    s.add("import", "--map of no built-in name", s.argv("import", ("--map", "nosuchmap")), quick=True)
    s.add("import", "--map of another rig", s.argv("import", ("--map", "mixamo")))
    bad_map = json.loads(fx.read("name_map"))
    del bad_map["segments"]["shank_r"]
    s.add("import", "--map missing a segment", s.argv("import", map=d("map.json")),
          files=(("map.json", _json_bytes(bad_map)),))  # fmt: skip
    s.add("import", "--map naming joints not in the file", s.argv("import", map=str(REPO / "examples" / "name_map_example.json")))
    s.add("demo", "--out an existing file", s.argv("demo"), files=(("demo", b"mine"),), quick=True)
    s.add("view", "--frames-to-file in a missing folder", s.argv("view", ("--frames-to-file", d("no/f.json"))))
    for argv, name in (((), "no verb"), (("nosuchverb",), "an unknown verb"), (("--bogus",), "an unknown option"),
                       (("render",), "render without arguments"), (("ica",), "ica without a sub-verb"),
                       (("ica", "nosuch"), "an unknown ica sub-verb")):  # fmt: skip
        s.add("(cli)", name, argv, quick=name in ("no verb", "an unknown verb", "ica without a sub-verb"))
    for verb, tpl in s.t.items():
        s.add(verb, "an unknown option", tpl.argv(("--bogus",)), quick=True)
    s.add("render", "--view (a synth option)", s.argv("render", ("--view", "side")))
    s.add("synth", "--view of no name", s.argv("synth", ("--view", "top")))
    s.add("estimate", "--method of no name", s.argv("estimate", ("--method", "magic")))


def control_cases(s: _Suite) -> None:
    """Valid inputs that must succeed: every bundled clip, every verb's template, every
    export format, every calibration."""
    fx = s.fx
    for name in BUNDLED_BVH:
        s.add("info", f"bundled {name}", s.argv("info", motion=str(MOTIONS / name)), OK, quick=name == "deepmimic_walk.bvh")
        s.add("import", f"bundled {name}", s.argv("import", input=str(MOTIONS / name)), OK,
              quick=name == "mocapbank_sample.bvh")  # fmt: skip
    s.add("info", "bundled cmu_playground.amc", s.argv("info", motion=str(MOTIONS / "cmu_playground.amc")), OK)
    s.add("import", "bundled cmu_playground.amc at 30 fps",
          s.argv("import", ("--fps", "30"), input=str(MOTIONS / "cmu_playground.amc")), OK)  # fmt: skip
    for name in ("walk", "walk_csv", "walk_json", "walk_bvh", "amc"):
        s.add("info", f"fixture {FIXTURE_FILES[name]}", s.argv("info", motion=str(getattr(fx, name))), OK)
    for verb, tpl in s.t.items():
        if verb in ("demo", "view"):
            continue
        s.add(verb, "the valid command line", tpl.argv(), OK, fresh=True,
              quick=verb in ("body", "export", "render", "torques", "info", "camera", "interpolate"))
    for ext in (".bvh", ".csv", ".npz", ".json", ".xml"):
        s.add("export", f"to {ext}", _with_out(s.argv("export"), d(f"out{ext}")), OK, outputs=(f"out{ext}",))
    s.add("camera", "sports2d (one camera, no --name)", s.argv("camera", calib=str(SPORTS2D_TOML), name=None), OK)
    s.add("camera", "OpenCV YAML", s.argv("camera", calib=str(fx.yaml), name=None), OK)
    s.add("camera", "--scale 0.5 --video of that size",
          s.argv("camera", ("--scale", "0.5"), video=str(CAM01_VIDEO)), OK)  # fmt: skip
    s.add("render", "to a GIF", _with_out(s.argv("render"), d("r.gif")), OK, outputs=("r.gif",))
    s.add("render", "to a folder of frames", _with_out(s.argv("render"), d("frames/")), OK,
          outputs=("frames/", "frames/frame_*.png"), quick=True)  # fmt: skip
    s.add("render", "through a camera file", s.argv("render", camera=str(fx.syn_camera)), OK)
    s.add("render", "over an overlay", s.argv("render", camera=str(fx.syn_camera), overlay=str(fx.syn_video)), OK)
    s.add("interpolate", "through the ICA", s.argv("interpolate", ica=str(fx.ica), mode="subspace"), OK)
    s.add("import", "an AMC with its ASF", s.argv("import", input=str(fx.amc), asf=str(fx.asf)), OK)
    s.add("import", "--map file", s.argv("import", map=str(fx.name_map)), OK)
    s.add("estimate", "with --report", s.argv("estimate", report=d("rep.json")), OK, outputs=("est.npz", "rep.json"))
    s.add("keyframes", "--camera-out (guessed camera)",
          s.argv("keyframes", ("--camera-out", d("guess.json")), camera=None), OK,
          outputs=("keys.json", "guess.json"))  # fmt: skip


OUT_OPTION_VERBS = ("body", "camera", "estimate", "export", "ica fit", "ica plot", "ica edit",
                    "ica isolate", "import", "interpolate", "keyframes", "landmarks", "plot",
                    "render", "synth", "torques")  # fmt: skip
BAD_EXTENSIONS = {"export": "out.txt", "import": "m.txt", "plot": "plot.jpg", "render": "r.avi",
                  "torques": "tau.json", "ica plot": "fig.txt", "interpolate": "interp.txt",
                  "landmarks": "lm.csv", "ica fit": "ica.csv", "body": "body.txt",
                  "camera": "cam.toml"}  # fmt: skip


def output_path_cases(s: _Suite) -> None:
    """Outputs that cannot be written: a missing folder, a name over 255 bytes, a folder
    where a file goes, an unknown extension."""
    for verb in OUT_OPTION_VERBS:
        argv = s.argv(verb)
        out = argv[argv.index("--out") + 1]
        name = out.rsplit("/", 1)[1]
        s.add(verb, "--out in a missing folder", _with_out(argv, d(f"no/such/{name}")),
              quick=verb in ("export", "render", "synth", "body"))  # fmt: skip
        _, dot, ext = name.partition(".")
        long = d("x" * 300 + dot + ext)
        s.add(verb, "--out a name of 300 bytes", _with_out(argv, long), quick=verb == "export")
        if verb == "render":  # documented: an existing folder takes PNG frames
            s.add(verb, "--out an existing folder, --force (PNG frames)", (*argv, "--force"), ANY,
                  dirs=(name,), outputs=(f"{name}/frame_*.png",))  # fmt: skip
        elif verb != "synth":
            s.add(verb, "--out an existing folder, --force", (*argv, "--force"), dirs=(name,),
                  quick=verb == "torques")  # fmt: skip
        if verb in BAD_EXTENSIONS:
            s.add(verb, f"--out {BAD_EXTENSIONS[verb]}", _with_out(argv, d(BAD_EXTENSIONS[verb])),
                  quick=verb in ("render", "plot"))  # fmt: skip
    s.add("estimate", "--report in a missing folder", s.argv("estimate", report=d("no/rep.json")), quick=True)
    s.add("keyframes", "--camera-out in a missing folder",
          s.argv("keyframes", ("--camera-out", d("no/guess.json")), camera=None))  # fmt: skip
    s.add("estimate", "--report the same file as --out", s.argv("estimate", report=d("est.npz")))


def force_cases(s: _Suite) -> None:
    """Every writing verb: a first run writes, a second without --force refuses and keeps
    the file byte for byte, a third with --force writes again."""
    extra = {"render frames": ("render", d("frames/"), ("frames/", "frames/frame_*.png")),
             "render gif": ("render", d("r.gif"), ("r.gif",))}  # fmt: skip
    runs: list[tuple[str, str, tuple[str, ...], tuple[str, ...]]] = []
    for verb in OUT_OPTION_VERBS:
        runs.append((verb, verb, s.argv(verb), s.t[verb].outputs))
    for label, (verb, out, outputs) in extra.items():
        runs.append((label, verb, _with_out(s.argv(verb), out), outputs))
    runs.append(("estimate with --report", "estimate", s.argv("estimate", report=d("rep.json")),
                 ("est.npz", "rep.json")))  # fmt: skip
    runs.append(("keyframes with --camera-out", "keyframes",
                 s.argv("keyframes", ("--camera-out", d("guess.json")), camera=None),
                 ("keys.json", "guess.json")))  # fmt: skip
    quick = {"body", "export", "render frames", "synth", "estimate with --report", "torques", "import"}
    for label, verb, argv, outputs in runs:
        steps = (Step(argv, OK, outputs), Step(argv, REFUSE), Step((*argv, "--force"), OK, outputs))
        s.cases.append(Case(verb, f"--force: {label}: write, refuse, overwrite", steps,
                            quick=label in quick, timeout_s=90.0))  # fmt: skip


def multi_output_cases(s: _Suite) -> None:
    """A verb with several outputs refuses before writing any when one of them exists."""
    mine = b"mine, not to be replaced"
    for name in ("video.mp4", "camera.json", "keyframes.json", "truth.npz"):
        s.add("synth", f"s/{name} exists", s.argv("synth"), files=((f"s/{name}", mine),),
              quick=name in ("truth.npz", "keyframes.json"))  # fmt: skip
    s.add("estimate", "--report exists", s.argv("estimate", report=d("rep.json")),
          files=(("rep.json", mine),), quick=True)  # fmt: skip
    s.add("estimate", "--out exists, --report does not", s.argv("estimate", report=d("rep.json")),
          files=(("est.npz", mine),))  # fmt: skip
    s.add("keyframes", "--camera-out exists",
          s.argv("keyframes", ("--camera-out", d("guess.json")), camera=None),
          files=(("guess.json", mine),), quick=True)  # fmt: skip
    frames = _with_out(s.argv("render"), d("frames/"))
    s.add("render", "a frame exists in the output folder", frames,
          files=(("frames/frame_00004.png", mine),), quick=True)  # fmt: skip
    s.add("render", "an unrelated file in the output folder", frames, ANY,
          files=(("frames/notes.txt", mine),), outputs=("frames/frame_*.png",))  # fmt: skip


def odd_name_cases(s: _Suite) -> None:
    """Unicode, spaces and a leading dash in input and output names: all valid."""
    fx = s.fx
    uni = "wälk 走る ✓"
    s.add("info", "a unicode name with spaces", s.argv("info", motion=d(f"{uni}.npz")), OK,
          files=((f"{uni}.npz", fx.read("walk")),), quick=True)  # fmt: skip
    s.add("import", "a unicode BVH name and output name",
          _with_out(s.argv("import", input=d(f"{uni}.bvh")), d(f"{uni}.npz")), OK,
          files=((f"{uni}.bvh", (MOTIONS / "deepmimic_walk.bvh").read_bytes()),),
          outputs=(f"{uni}.npz",), quick=True)  # fmt: skip
    s.add("export", "a name starting with a dash", _with_out(s.argv("export"), d("-out.csv")), OK,
          outputs=("-out.csv",))  # fmt: skip
    s.add("render", "a unicode output name", _with_out(s.argv("render"), d("vidéo 1.mp4")), OK,
          outputs=("vidéo 1.mp4",))  # fmt: skip
    s.add("synth", "a unicode output folder", _with_out(s.argv("synth"), d("sÿnth dir")), OK,
          outputs=tuple(o.replace("s/", "sÿnth dir/") for o in SYNTH_OUTPUTS))  # fmt: skip
    s.add("camera", "a unicode calibration name", s.argv("camera", calib=d("калибровка.toml")), OK,
          files=(("калибровка.toml", POSE2SIM_TOML.read_bytes()),))  # fmt: skip
    s.add("info", "a missing file with a newline in its name", s.argv("info", motion=d("a\nb.npz")), quick=True)


SIGNAL_JOBS: tuple[tuple[str, str, float], ...] = (
    ("render", "mp4", 8.0),
    ("render", "frames", 8.0),
    ("render", "gif", 8.0),
    ("synth", "folder", 6.0),
    ("estimate", "with --report", 8.0),
)
"""(verb, what, the last second a random signal may come)."""


def _signal_job(s: _Suite, verb: str, what: str) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """(argv, outputs, folders made first) of a job long enough to be signalled."""
    fx = s.fx
    size = ("--width", "160", "--height", "120")
    if verb == "render":
        out = {"mp4": ("r.mp4",), "frames": ("frames/", "frames/frame_*.png"), "gif": ("r.gif",)}[what]
        argv = _with_out(s.argv("render", size, motion=str(fx.long)), d(out[0]))
        return argv, out, ()
    if verb == "synth":
        return s.argv("synth", size, motion=str(fx.walk)), SYNTH_OUTPUTS, ("s",)
    argv = s.argv("estimate", ("--method", "patent", "--iterations", "2", "--no-self-check"),
                  report=d("rep.json"))  # fmt: skip
    return argv, ("est.npz", "rep.json"), ()


def signal_cases(s: _Suite, random_delays: int = 3) -> None:
    """SIGINT and SIGTERM at seeded random moments, at the first file written, and twice
    in a row, for render (MP4, frames, GIF), synth and estimate."""
    quick = {("render", "mp4", signal.SIGINT), ("render", "mp4", signal.SIGTERM),
             ("synth", "folder", signal.SIGTERM)}  # fmt: skip
    for verb, what, last_s in SIGNAL_JOBS:
        argv, outputs, dirs = _signal_job(s, verb, what)
        for signum in (signal.SIGINT, signal.SIGTERM):
            sig = signal.Signals(signum).name
            rng = random.Random(f"signal:{verb}:{what}:{sig}")
            plans = [SignalPlan(signum, None)]
            plans += [SignalPlan(signum, round(rng.uniform(0.2, last_s), 2)) for _ in range(random_delays)]
            plans.append(SignalPlan(signum, None, second_after_s=round(rng.uniform(0.01, 0.2), 3)))
            for plan in plans:
                when = "at the first file" if plan.delay_s is None else f"after {plan.delay_s} s"
                twice = f", again {plan.second_after_s} s later" if plan.second_after_s else ""
                s.cases.append(Case(verb, f"{sig} {what} {when}{twice}",
                                    (Step(argv, ANY, outputs),), dirs=dirs, signal=plan,
                                    quick=(verb, what, signum) in quick and plan.delay_s is None
                                    and plan.second_after_s is None, timeout_s=60.0,
                                    fresh=True))  # fmt: skip
