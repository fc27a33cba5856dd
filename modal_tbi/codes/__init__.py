"""Code rules.  Every rule names its clause in its docstring and is tested against hand
calculations; no model or solver is imported here (only `units`, `errors` and the shared
`_numeric` grid).

- ``en1991_2``: EN 1991-2: mode rule, damping, frequency limits, speeds, Phi2/Phi3, phi'', HSLM-B
- ``en1990_a2``: EN 1990 Annex A2: deck-acceleration and deflection limits, passenger comfort
- ``erri_d214``: ERRI D214 (1999) conventions of the additional-damping studies (the speed band)
"""

from . import en1990_a2, en1991_2, erri_d214

__all__ = ["en1990_a2", "en1991_2", "erri_d214"]
