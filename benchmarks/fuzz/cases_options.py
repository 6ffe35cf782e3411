"""Cases of every input slot and numeric option: the generic damage to every slot of
every verb, every numeric option at zero, negative, non-finite, huge and tiny values,
and seeded random mutations of every input kind."""

from __future__ import annotations

from benchmarks.fuzz.cases_common import _slot_context, _slot_value, _Suite, _with_out
from benchmarks.fuzz.mutations import mutations
from benchmarks.fuzz.rules import ANY, REFUSE, d
from benchmarks.fuzz.templates import SLOTS, damaged_files


def generic_cases(s: _Suite) -> None:
    """Every verb's every input slot: missing, empty, truncated, PNG, another kind's file,
    random bytes, a folder, a newline in the name."""
    png = s.fx.read("png")
    first_slot: set[str] = set()
    for verb, slot, kind in SLOTS:
        context = _slot_context(s.fx, verb, slot, kind)
        primary = verb not in first_slot
        first_slot.add(verb)
        for name, path, files, dirs, expect in damaged_files(kind, s.k[kind], png):
            quick = (primary and name in ("missing", "truncated", "png")) or (
                not primary and name == "other-kind" and kind != "video"
            )
            argv = s.argv(verb, **{**context, slot: _slot_value(slot, path)})
            s.add(verb, f"{slot} ({kind}) {name}", argv, expect, files=files, dirs=dirs,
                  quick=quick)  # fmt: skip


FPS_BAD = ("0", "-1", "nan", "inf", "-inf", "1e9", "1e-300", "1e300")
POSITIVE_BAD = ("0", "-1", "nan", "inf", "-inf", "1e300")
WEIGHT_BAD = ("-1", "nan", "inf", "1e300")
HUGE_COUNT = "1000000000"
SEEDS = ("-1", str(2**32 + 5))
SIZES_BAD = ("0", "-1", "100000", "1e9", "nan")

NUMERIC: tuple[tuple[str, str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("body", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("body", "--mass", (*POSITIVE_BAD, "1e-300"), ()),
    ("camera", "--scale", (*POSITIVE_BAD, "1e-9", "1e9"), ()),
    ("estimate", "--alpha", WEIGHT_BAD, ("0",)),
    ("estimate", "--beta", WEIGHT_BAD, ("0",)),
    ("estimate", "--cover", WEIGHT_BAD, ("0",)),
    ("estimate", "--robust", WEIGHT_BAD, ("0",)),
    ("estimate", "--prior", WEIGHT_BAD, ("0",)),
    ("estimate", "--landmark-weight", WEIGHT_BAD, ()),
    ("estimate", "--direction-weight", WEIGHT_BAD, ()),
    ("estimate", "--iterations", ("-1", "nan"), ("0", HUGE_COUNT)),
    ("estimate", "--passes", ("0", "-1"), (HUGE_COUNT,)),
    ("estimate", "--scale", (*POSITIVE_BAD, "1e-9", "1e9"), ()),
    ("estimate", "--seed", (), SEEDS),
    ("estimate", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("ica fit", "--variance", ("0", "-1", "1.5", "nan", "inf"), ("1",)),
    ("ica fit", "--components", ("0", "-1", "31", HUGE_COUNT), ()),
    ("ica fit", "--seed", (), SEEDS),
    ("ica fit", "--fps", FPS_BAD, ()),
    ("ica plot", "--joints", ("0", "-1"), (HUGE_COUNT,)),
    ("ica edit", "--gain", ("1=nan", "1=inf", "1=1e300", "99=2", "0=2", "x=2", "1=2@10:5",
                            "1=2@0:10:-1", "1=2@nan:5", "1=", "=2"), ("1=2@0:1000000000",)),
    ("ica edit", "--offset", ("1=nan", "1=inf", "1=1e300", "9=1", "1=x"), ()),
    ("ica isolate", "--component", ("0", "-1", "4", HUGE_COUNT, "nan"), ()),
    ("import", "--fps", FPS_BAD, ()),
    ("import", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("import", "--mass", (*POSITIVE_BAD, "1e-300"), ()),
    ("interpolate", "--fps", FPS_BAD, ()),
    ("keyframes", "--every", ("0", "-1", "nan"), (HUGE_COUNT,)),
    ("keyframes", "--auto", ("0", "1", "-1", HUGE_COUNT), ()),
    ("keyframes", "--height", (*POSITIVE_BAD, "1e-300"), ()),
    ("landmarks", "--person", ("-1", "99", "foo", "1e30", str(10**30)), ()),
    ("render", "--width", SIZES_BAD, ()),
    ("render", "--height", SIZES_BAD, ()),
    ("render", "--fps", FPS_BAD, ()),
    ("render", "--fovy", ("0", "180", "200", "-5", "nan", "inf"), ()),
    ("render", "--azimuth", ("nan", "inf", "-inf"), ("1e300", "-720")),
    ("render", "--elevation", ("nan", "inf"), ("91", "-91")),
    ("render", "--distance", POSITIVE_BAD, ()),
    ("synth", "--every", ("0", "-1"), (HUGE_COUNT,)),
    ("synth", "--noise-deg", ("inf", "nan", "-1", "1e300"), ()),
    ("synth", "--width", SIZES_BAD, ()),
    ("synth", "--height", SIZES_BAD, ()),
    ("synth", "--azimuth", ("nan", "inf"), ()),
    ("synth", "--elevation", ("91", "-91", "nan", "inf"), ()),
    ("synth", "--fps", FPS_BAD, ()),
    ("synth", "--speed", (*POSITIVE_BAD, "1e-300"), ()),
    ("synth", "--frames", ("0", "-1"), (HUGE_COUNT,)),
    ("synth", "--seed", (), SEEDS),
    ("view", "--speed", POSITIVE_BAD, ()),
    ("view", "--exit-after", ("-1", "nan"), ()),
)  # fmt: skip
"""(verb, option, values to refuse, values that may run but must end cleanly)."""

NUMERIC_CONTEXT: dict[str, tuple[str, ...]] = {
    "estimate": ("--method", "patent", "--iterations", "1", "--no-self-check"),
    "synth": ("--noise-deg", "3"),
}
"""Options that make a verb use the option fuzzed (the estimate refines, synth adds noise)."""


def _numeric_slots(s: _Suite, verb: str, option: str) -> dict[str, str]:
    if verb == "import" and option == "--source-fps":
        return {"input": str(s.fx.amc), "asf": str(s.fx.asf)}
    return {}


def numeric_cases(s: _Suite) -> None:
    """Every numeric option at 0, negative, NaN, infinite, huge and tiny values."""
    table = (*NUMERIC, ("import", "--source-fps", FPS_BAD, ()))
    quick_done: dict[str, int] = {}
    for verb, option, bad, maybe in table:
        context = NUMERIC_CONTEXT.get(verb, ())
        slots = _numeric_slots(s, verb, option)
        for value in bad:
            quick = quick_done.get(verb, 0) < 2 and value in ("nan", "0", "-1", "1=nan")
            if quick:
                quick_done[verb] = quick_done.get(verb, 0) + 1
            s.add(verb, f"{option} {value}", s.argv(verb, (*context, f"{option}={value}"), **slots),
                  REFUSE, quick=quick)  # fmt: skip
        for value in maybe:
            s.add(verb, f"{option} {value} (may run)",
                  s.argv(verb, (*context, f"{option}={value}"), **slots), ANY)  # fmt: skip
    lookat = (("nan", "0", "0"), ("inf", "0", "0"), ("1e300", "0", "0"))
    for xyz in lookat:
        s.add("render", f"--lookat {' '.join(xyz)}", s.argv("render", ("--lookat", *xyz)))
    overlay = {"camera": str(s.fx.syn_camera), "overlay": str(s.fx.syn_video)}
    for value in ("-0.5", "1.5", "nan", "inf"):
        s.add("render", f"--alpha {value} over an overlay",
              s.argv("render", (f"--alpha={value}",), **overlay), quick=value == "nan")  # fmt: skip
    frames = ("0,29,10", "-1,5", "0,100000000", "", "0", "0,0", "0,1e3", f"0,{10**30}", "0,x")
    for value in frames:
        s.add("keyframes", f"--frames {value!r}", s.argv("keyframes", (f"--frames={value}",)),
              quick=value == "0,29,10")  # fmt: skip
    s.add("keyframes", "--frames '0,,29' (may run)", s.argv("keyframes", ("--frames=0,,29",)), ANY)
    guess = ("--camera-out", d("guess.json"))
    for value in (*POSITIVE_BAD, "1e-300"):
        s.add("keyframes", f"--focal {value}", s.argv("keyframes", (*guess, f"--focal={value}"),
                                                      camera=None))  # fmt: skip
    s.add("keyframes", "--height floor without a calibrated camera",
          s.argv("keyframes", (*guess, "--height", "floor"), camera=None), quick=True)
    s.add("keyframes", "--height floor (calibrated camera)", s.argv("keyframes", ("--height", "floor")), ANY)


MUTATION_PLAN: tuple[tuple[str, int, tuple[str, ...]], ...] = (
    ("motion", 50, ("info", "export", "torques", "render")),
    ("motion_csv", 50, ("info", "export")),
    ("motion_json", 50, ("info", "export")),
    ("bvh", 50, ("import",)),
    ("amc", 50, ("import",)),
    ("asf", 50, ("import",)),
    ("poses", 50, ("estimate",)),
    ("story", 50, ("interpolate",)),
    ("camera", 50, ("render", "render", "render", "render", "synth")),
    ("toml", 50, ("camera",)),
    ("yaml", 50, ("camera",)),
    ("ica", 50, ("ica isolate", "interpolate", "ica isolate", "ica edit")),
    ("landmarks", 50, ("keyframes",)),
    ("map", 50, ("import",)),
    ("video", 50, ("landmarks",)),
    ("curve", 50, ("ica edit",)),
)
"""(kind, mutations in the full suite, the verbs they go to in turn)."""

SLOW_WHEN_VALID = ("landmarks", "video")
"""Kinds whose mutations, when still valid, run a long fit (left out of the quick subset)."""

MUTATION_SLOT = {"motion": "motion", "motion_csv": "motion", "motion_json": "motion",
                 "bvh": "input", "amc": "input", "asf": "asf", "poses": "keyframes",
                 "story": "story", "camera": "camera", "toml": "calib", "yaml": "calib",
                 "ica": "ica", "landmarks": "landmarks", "map": "map", "video": "video",
                 "curve": "replace"}  # fmt: skip


def _mutation_slots(s: _Suite, kind: str, verb: str, path: str) -> dict[str, str | None]:
    slots: dict[str, str | None] = {MUTATION_SLOT[kind]: _slot_value(MUTATION_SLOT[kind], path)}
    slots.update(_slot_context(s.fx, verb, MUTATION_SLOT[kind], kind))
    if kind == "yaml":
        slots["name"] = None
    if verb == "interpolate" and kind == "ica":
        slots["mode"] = "subspace"
    return slots


def mutation_cases(s: _Suite, per_kind: int | None = None) -> None:
    """Seeded random mutations of every input kind (``per_kind`` each instead of the
    plan's counts when given); each must be refused in one line or run cleanly."""
    for kind, count, verbs in MUTATION_PLAN:
        k = s.k[kind]
        n = count if per_kind is None else min(count, per_kind)
        for i, content in mutations(kind, k.valid, k.style, n):
            verb = verbs[i % len(verbs)]
            name = f"m{i:02d}{k.ext}"
            argv = s.argv(verb, **_mutation_slots(s, kind, verb, d(name)))
            if verb == "export":
                argv = _with_out(argv, d("out.json"))
            outputs = ("out.json",) if verb == "export" else None
            s.add(verb, f"mutated {kind} #{i}", argv, ANY, files=((name, content),),
                  outputs=outputs, quick=i < 2 and kind not in SLOW_WHEN_VALID, timeout_s=90.0)  # fmt: skip
