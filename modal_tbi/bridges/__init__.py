"""Bridge models and their catalogue.

- `beams`: simply supported and spring-supported (portal-frame equivalent) Euler–Bernoulli
  beams, each giving its `ModeSet` by the EN 1991-2 mode rule (or a count / cut-off);
- `catalogue`: the catalogue bridges (one TOML file each in ``data/bridges``) and the bridge
  TOML format.

Continuous beams, series of spans and FE-imported modes join here as further bridge types.
"""

from .beams import Bridge, SimplySupportedBeam, SpringSupportedBeam, Support
from .catalogue import (
    BRIDGE_DIR,
    bridge_from_dict,
    bridge_from_toml,
    catalogue_bridges,
    list_bridges,
    load_bridge,
)

__all__ = [
    "BRIDGE_DIR",
    "Bridge",
    "SimplySupportedBeam",
    "SpringSupportedBeam",
    "Support",
    "bridge_from_dict",
    "bridge_from_toml",
    "catalogue_bridges",
    "list_bridges",
    "load_bridge",
]
