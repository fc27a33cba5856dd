"""Studies built on the analyses: many runs, one question.

- ``runner``: the task runner (processes, serial, any executor, dask), resumable checkpoint
- ``damping_fit``: the additional damping dzeta for which MF reproduces an interaction model
- ``damping_curve``: the dzeta curve regenerated over bridge families, and its refined fits
- ``span_sweep``: ERRI-style peaks per span and vehicle model
- ``factorial``: two-level factorial screening of train–bridge systems (`screen`, `run_design`)
- ``design_file``: a screening design: its `Factor` and the design TOML reader (`load_design`)
- ``monte_carlo``: Monte Carlo over random track profiles, against EN 1991-2 Annex C
- ``check``: the EN 1991-2 / EN 1990 A2 dynamic design check of a railway bridge (`check`)
"""
