"""Trains: axles, vehicles and their data, built by rules from sourced data files.

A train is a sequence of axles.  Axle ``j`` sits a distance ``a_j`` [m] behind the train's first
axle (``a_0 = 0``, ascending) and carries a static load ``P_j`` [N].  Axles are grouped into
`Vehicle` objects (power cars, carriages, bogies of articulated rakes) that can carry the
`VehicleData` a train–bridge interaction model needs.  Several trains analysed as an envelope
(e.g. HSLM-A1 ... A10) form a `TrainSet`.  SI units inside: m, N, kg, s.

- ``model``: axles, vehicles, vehicle data, trains and train sets
- ``formations``: the formation rules: HSLM-A, HSLM-B, ICE 2, Eurostar, coach and regular trains
- ``freight``: freight wagons and locomotives, trains of N wagons, EN 1991-2 fatigue trains
- ``io``: train data files: the catalogue TOML readers, user TOML/CSV (read and write)
- ``catalogue``: the catalogue: names -> trains, discovered from the data files
"""

from .catalogue import CATALOGUE_NAMES, list_trains, load_train
from .formations import eurostar, hslm_a, hslm_a_set, ice2, regular_train, yang_wu_vehicle
from .freight import freight_train
from .io import train_from_csv, train_from_toml, write_train_csv, write_train_toml
from .model import (
    DATA_DIR,
    HSLM_SOURCE,
    REGULAR_PATTERN,
    Train,
    TrainSet,
    Vehicle,
    VehicleData,
    characteristic_length,
)

__all__ = [
    "CATALOGUE_NAMES",
    "DATA_DIR",
    "HSLM_SOURCE",
    "REGULAR_PATTERN",
    "Train",
    "TrainSet",
    "Vehicle",
    "VehicleData",
    "characteristic_length",
    "eurostar",
    "freight_train",
    "hslm_a",
    "hslm_a_set",
    "ice2",
    "list_trains",
    "load_train",
    "regular_train",
    "train_from_csv",
    "train_from_toml",
    "write_train_csv",
    "write_train_toml",
    "yang_wu_vehicle",
]
