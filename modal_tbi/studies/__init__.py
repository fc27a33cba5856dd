"""Studies built on the analyses: many runs, one question.

- `runner`: task runner (local processes, serial, any executor, dask) with a resumable
  JSON-lines checkpoint;
- `damping_fit`: the additional damping dzeta for which MF reproduces an interaction model;
- `damping_curve`: the dzeta curve regenerated over bridge families, and its refined fits;
- `span_sweep`: ERRI-style peaks per span and load model;
- `factorial`: two-level factorial screening of train–bridge systems.
"""
