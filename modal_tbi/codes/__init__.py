"""Code rules: EN 1991-2 (`en1991_2`), EN 1990 Annex A2 (`en1990_a2`) and the ERRI D214
conventions (`erri_d214`).

Every rule names its clause in its docstring and is tested against hand calculations.  The
lowest layer beside `units` and `errors`: no model or solver is imported here.
"""

from . import en1990_a2, en1991_2, erri_d214

__all__ = ["en1990_a2", "en1991_2", "erri_d214"]
