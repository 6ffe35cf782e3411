"""One-off measurements the docs still quote, each answering one question.

Run from the repository root as ``python -m benchmarks.research.NAME``; each script's
``--help`` gives its question, method and commands.

- :mod:`~benchmarks.research.start_at_truth`: does a refinement started at the truth stay
  there? (``results/start_at_truth.json``, ``results/start_at_truth_refined.json``)
- :mod:`~benchmarks.research.spline_floor`: how close can the representation come to the
  truth, keyframes fixed?
- :mod:`~benchmarks.research.objective_at_truth`: is the optimiser trapped, or is the
  objective wrong, link by link?
- :mod:`~benchmarks.research.objective_profile`: how sharply does the image say where a
  link is?
- :mod:`~benchmarks.research.landmark_term`: what does the landmark term gain as the
  landmarks get worse? (``results/landmark_term_directions.json``)
- :mod:`~benchmarks.research.real_path_synthetic`: does the real-video path work where
  the truth is known? (``results/real_path_synthetic.json``)
"""
