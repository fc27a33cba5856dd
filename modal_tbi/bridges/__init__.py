"""Bridge models and their catalogue.

Every bridge gives its `ModeSet` by the EN 1991-2 mode rule (or a count / cut-off).

- ``beams``: simply supported and spring-supported (portal-frame equivalent) single spans
- ``continuous``: continuous multi-span beams on rigid or elastic supports (`ContinuousBeam`)
- ``series``: decks one after another, independent or spring-coupled at the joints (`SpanSeries`)
- ``table``: modes tabulated along the track line, e.g. exported from an FE program (`ModalTable`)
- ``statics``: static influence lines of bending moment, shear and deflection of a single span
- ``catalogue``: the catalogue bridges (one TOML file each in ``data/bridges``), the TOML format
"""

from .beams import SimplySupportedBeam, SpringSupportedBeam, Support
from .catalogue import (
    BRIDGE_DIR,
    bridge_from_dict,
    bridge_from_toml,
    catalogue_bridges,
    list_bridges,
    load_bridge,
)
from .continuous import ContinuousBeam
from .series import SpanSeries
from .table import ModalTable

Bridge = SimplySupportedBeam | SpringSupportedBeam | ContinuousBeam | SpanSeries | ModalTable

__all__ = [
    "BRIDGE_DIR",
    "Bridge",
    "ContinuousBeam",
    "ModalTable",
    "SimplySupportedBeam",
    "SpanSeries",
    "SpringSupportedBeam",
    "Support",
    "bridge_from_dict",
    "bridge_from_toml",
    "catalogue_bridges",
    "list_bridges",
    "load_bridge",
]
