"""Code generated from the sympy derivations: ``python derivations/build.py`` writes each
module from its source in ``derivations/`` and ``tests/test_generated_sync.py`` checks it, as
text and numerically.  Never edited by hand (only this ``__init__`` is not generated).

- ``beam_segment``: the uniform Euler–Bernoulli segment: scaled basis, end matrices, stiffness
- ``simply_supported``: the simply supported beam's circular frequencies and modal mass
- ``vehicles``: vehicle mass, damping and stiffness matrices (QC, RB1, RB2, articulated rakes)
"""
