"""The command-line fuzz suite: every ``hitogata`` verb, fed bad input, keeps the promise.

The command line's promise (``hitogata.cli``, docs/formats.md): any error a user can cause
ends with exactly one line ``hitogata VERB: error: ...`` on stderr and exit code 2, never a
traceback or a Python warning; outputs appear whole or not at all and no temporary file
stays behind; an existing output is kept unless ``--force``; SIGINT exits 130 and SIGTERM
143, leaving nothing behind. Valid input (the controls) must succeed with every promised
output.

Every case runs ``hitogata`` as a subprocess in a scratch folder of its own, with a
timeout; the table has one row per verb: the cases, the clean ones and the count of each
failure class. Run from the repository root::

    python -m benchmarks.fuzz                  # the whole suite
    python -m benchmarks.fuzz --quick          # the subset tests/hitogata/test_fuzz.py runs
    python -m benchmarks.fuzz --verb render --json /tmp/fuzz_render.json
    python -m benchmarks.fuzz --name "Frame Time"  # the cases whose name holds this
    python -m benchmarks.fuzz --list           # the cases, not run

``tests/hitogata/test_fuzz.py`` runs the quick subset in-process;
``tests/hitogata/test_parser_properties.py`` uses the mutators on every file reader.

The modules, each importing only those before it:

- :mod:`~benchmarks.fuzz.paths`: the bundled inputs (test data, calibrations, clips);
- :mod:`~benchmarks.fuzz.rules`: cases, steps, failure classes, judging;
- :mod:`~benchmarks.fuzz.runner`: running a case as subprocesses, signals, the zygote;
- :mod:`~benchmarks.fuzz.fixtures`: the shared, valid inputs;
- :mod:`~benchmarks.fuzz.mutations`: seeded random damage to files;
- :mod:`~benchmarks.fuzz.templates`: command templates, input kinds, generic damage;
- :mod:`~benchmarks.fuzz.cases_common`: what the case generators share;
- :mod:`~benchmarks.fuzz.cases_options`: every input slot, numeric option and mutation;
- :mod:`~benchmarks.fuzz.cases_motion`: crafted motions, BVH and ASF/AMC files;
- :mod:`~benchmarks.fuzz.cases_files`: crafted pose files, cameras, calibrations, ICA
  and landmark files;
- :mod:`~benchmarks.fuzz.cases_outputs`: outputs, --force, odd names, signals, controls;
- :mod:`~benchmarks.fuzz.suite`: every case (:func:`all_cases`) and the quick subset;
- ``__main__``: the command line (``python -m benchmarks.fuzz``).
"""

from benchmarks.fuzz.fixtures import YAML_CALIBRATION, Fixtures, build_fixtures
from benchmarks.fuzz.mutations import mutate_bytes, mutate_json, mutate_npz, mutate_text
from benchmarks.fuzz.paths import CAM01_VIDEO, MEDIAPIPE_REF, MOTIONS, POSE2SIM_TOML
from benchmarks.fuzz.rules import SCRATCH, Case, Step, classify, snapshot
from benchmarks.fuzz.runner import prepare, run_case
from benchmarks.fuzz.suite import all_cases, quick_cases

__all__ = [
    "CAM01_VIDEO",
    "MEDIAPIPE_REF",
    "MOTIONS",
    "POSE2SIM_TOML",
    "SCRATCH",
    "YAML_CALIBRATION",
    "Case",
    "Fixtures",
    "Step",
    "all_cases",
    "build_fixtures",
    "classify",
    "mutate_bytes",
    "mutate_json",
    "mutate_npz",
    "mutate_text",
    "prepare",
    "quick_cases",
    "run_case",
    "snapshot",
]
