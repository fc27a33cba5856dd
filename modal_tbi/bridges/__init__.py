"""Bridge models and their catalogue.

- `beams`: simply supported and spring-supported (portal-frame equivalent) Euler–Bernoulli
  beams, each giving its `ModeSet` by the EN 1991-2 mode rule (or a count / cut-off);
- `continuous`: continuous multi-span beams on rigid or elastic supports (`ContinuousBeam`);
- `series`: independent decks one after another (`SpanSeries`);
- `catalogue`: the catalogue bridges (one TOML file each in ``data/bridges``) and the bridge
  TOML format.

- `table`: modes tabulated along the track line, e.g. exported from an FE program
  (`ModalTable`).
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
