"""Track excitation: vertical track profiles r(x) and their application at the wheels.

Above `bridges` and `trains`, below `solvers`.  The interaction solvers apply a profile at
every wheel (``w_j = deck + r(x_j)``): `simulate` and `sweep` take it as ``irregularity=``
(moving forces refuse one), `studies.monte_carlo` draws random ones.

- ``profiles``: profiles with r, r', r'': sinusoid, dip, step, sampled, German and FRA spectra
- ``track``: `Irregularity`: a profile with its lead-in fade and fast tabulated evaluation
- ``io``: profile files (TOML, CSV), the shipped example profiles, spectra by name
"""
