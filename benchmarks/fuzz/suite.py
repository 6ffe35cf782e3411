"""The whole suite: every case in a fixed order (:func:`all_cases`) and the quick subset
(:func:`quick_cases`)."""

from __future__ import annotations

from benchmarks.fuzz.cases_common import _Suite
from benchmarks.fuzz.cases_files import (
    crafted_calibration_cases,
    crafted_camera_cases,
    crafted_ica_cases,
    crafted_keyframe_cases,
    crafted_landmark_cases,
    crafted_story_cases,
)
from benchmarks.fuzz.cases_motion import (
    crafted_acclaim_cases,
    crafted_bvh_cases,
    crafted_motion_cases,
)
from benchmarks.fuzz.cases_options import generic_cases, mutation_cases, numeric_cases
from benchmarks.fuzz.cases_outputs import (
    control_cases,
    force_cases,
    misc_cases,
    multi_output_cases,
    odd_name_cases,
    output_path_cases,
    signal_cases,
)
from benchmarks.fuzz.fixtures import Fixtures
from benchmarks.fuzz.rules import Case


def all_cases(fx: Fixtures, mutations_per_kind: int | None = None,
              random_signal_delays: int = 3) -> list[Case]:  # fmt: skip
    """Every case of the full suite, in a fixed order (names unique per verb)."""
    s = _Suite(fx)
    for make in (control_cases, generic_cases, numeric_cases, crafted_motion_cases,
                 crafted_bvh_cases, crafted_acclaim_cases, crafted_keyframe_cases,
                 crafted_story_cases, crafted_camera_cases, crafted_calibration_cases,
                 crafted_ica_cases, crafted_landmark_cases, misc_cases, output_path_cases,
                 force_cases, multi_output_cases, odd_name_cases):  # fmt: skip
        make(s)
    mutation_cases(s, mutations_per_kind)
    signal_cases(s, random_signal_delays)
    ids = [c.case_id for c in s.cases]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"duplicate case names: {dup[:5]}")
    return s.cases


def quick_cases(fx: Fixtures) -> list[Case]:
    """The quick subset: a few representative cases per class and verb."""
    return [c for c in all_cases(fx, mutations_per_kind=2, random_signal_delays=0) if c.quick]
