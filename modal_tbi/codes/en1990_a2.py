"""EN 1990 Annex A2 rules for railway bridges (serviceability limits).

References
----------
EN 1990:2002/A1:2005, Annex A2, A2.4.4.2.1 (deck acceleration).
"""

from __future__ import annotations

#: Peak vertical deck acceleration limits, EN 1990 A2.4.4.2.1(4)P [m/s^2]:
#: ballasted track 3.5, direct-fastened track 5.0 (frequencies up to max(30 Hz, 1.5 f1, f3)).
ACC_LIMIT_BALLASTED = 3.5
ACC_LIMIT_DIRECT_FASTENED = 5.0
