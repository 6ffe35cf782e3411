"""hitogata's benchmarks: run from the repository root as ``python -m benchmarks.NAME``.

Product benchmarks (their figures are in docs/benchmarks.md):

- :mod:`benchmarks.synthetic_video`: motion from synthetic video, the 96-row grid of
  clips, variants and unseen motions (``results/synthetic_video.json``);
- :mod:`benchmarks.real_video`: motion from one real camera of the Pose2Sim recording,
  measured against the other calibrated views (``results/real_video.json``);
- :mod:`benchmarks.render`: rendering speed (RGB, depth, masks; the video pipeline);
- :mod:`benchmarks.inverse_dynamics`: inverse dynamics speed (``mj_inverse`` against the
  branch Newton-Euler);
- :mod:`benchmarks.ica_interpolation`: storyboard interpolation error of every ICA mode.

:mod:`benchmarks.cases` holds what they share: the benchmark motions and the synthetic
cases (a motion rendered as ``hitogata synth`` renders it, read back).

:mod:`benchmarks.research` holds one-off measurements the docs still quote, run as
``python -m benchmarks.research.NAME``: ``start_at_truth``, ``spline_floor``,
``objective_at_truth``, ``objective_profile``, ``landmark_term``,
``real_path_synthetic``.

``results/`` holds the JSON files the docs quote.
"""
