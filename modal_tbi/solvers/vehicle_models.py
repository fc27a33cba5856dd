"""The one registry of vehicle models: moving forces and the interaction models.

Each `VehicleModel` declares what it needs from a train (vehicle data fields), what it outputs
(besides the deck response) and how its vehicle system is built; the analyses dispatch on it in
one place (`modal_tbi.analysis`).  A new vehicle model is one entry here (and its builder).

==========  ====================================================  =============================
model       vehicle data needed                                   outputs besides the deck
==========  ====================================================  =============================
MF          none (axle loads)                                     none
MM          wheelset mass                                         contact forces
QC          sprung/unsprung mass + suspension, or two-layer data  contact forces, body accel.
SIM         bogie and wheelset masses, primary suspension         contact forces
RB1         single-layer data with body mass/inertia, or          contact forces, body accel.
            two-layer data (approximation)
RB2         all two-layer data (4-axle cars)                      contact forces, body accel.
==========  ====================================================  =============================
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InvalidModelError
from ..trains import Train
from .interaction.vehicles import TWO_LAYER_FIELDS, VEHICLE_BUILDERS, VehicleSystem, assemble

__all__ = [
    "VEHICLE_MODELS",
    "MODELS",
    "TBI_MODELS",
    "VehicleModel",
    "build_vehicle_system",
    "get_vehicle_model",
]

#: output names a vehicle model may declare (besides the deck displacement and acceleration)
CONTACT_FORCES = "contact_forces"
BODY_ACCELERATION = "car_body_acceleration"

_SINGLE_LAYER = ("sprung_mass", "unsprung_mass", "suspension_stiffness", "suspension_damping")
_PRIMARY = ("bogie_mass", "wheelset_mass", "primary_stiffness", "primary_damping")


@dataclass(frozen=True)
class VehicleModel:
    """One vehicle model.

    Attributes
    ----------
    name : str
        Its name (``"MF"``, ``"SIM"``, ...).
    description : str
        One line for listings and messages.
    interaction : bool
        False for moving forces (exact closed form), True for the coupled models.
    needs : tuple of tuple of str
        Alternative sets of `VehicleData` fields, any one of which is enough.
    outputs : tuple of str
        Outputs besides the deck response: `CONTACT_FORCES`, `BODY_ACCELERATION`.
    """

    name: str
    description: str
    interaction: bool
    needs: tuple[tuple[str, ...], ...] = ()
    outputs: tuple[str, ...] = ()

    @property
    def body_dof(self) -> int | None:
        """Unit DOF reported as car-body acceleration (the first), or None."""
        return 0 if BODY_ACCELERATION in self.outputs else None

    def build(self, train: Train, *, sim_wheel_mass: bool = True) -> VehicleSystem:
        """The vehicle side of the coupled problem for `train`."""
        if not self.interaction:
            raise InvalidModelError(
                f"model={self.name!r} is not an interaction model: it has no vehicle system"
            )
        builder = VEHICLE_BUILDERS[self.name]
        return assemble(train, self.name, builder, self.body_dof, sim_wheel_mass)


_TBI = (CONTACT_FORCES,)
_TBI_BODY = (CONTACT_FORCES, BODY_ACCELERATION)

VEHICLE_MODELS: dict[str, VehicleModel] = {
    m.name: m
    for m in (
        VehicleModel("MF", "moving forces (exact closed-form modal solution)", False),
        VehicleModel(
            "MM", "moving masses (wheelsets on the deck)", True, (("wheelset_mass",),), _TBI
        ),
        VehicleModel(
            "QC",
            "quarter car per axle (sprung mass on a suspension above the wheelset)",
            True,
            (_SINGLE_LAYER[:1] + _SINGLE_LAYER[2:3], TWO_LAYER_FIELDS[:1] + _PRIMARY),
            _TBI_BODY,
        ),
        VehicleModel(
            "SIM",
            "ERRI D214 simplified interaction model (half bogie on the primary suspension)",
            True,
            (_PRIMARY,),
            _TBI,
        ),
        VehicleModel(
            "RB1",
            "rigid car body (bounce, pitch) on one suspension layer",
            True,
            (
                ("car_body_mass", "car_body_pitch_inertia", "wheelset_mass") + _SINGLE_LAYER[2:3],
                TWO_LAYER_FIELDS,
            ),
            _TBI_BODY,
        ),
        VehicleModel(
            "RB2",
            "rigid car body on two bogies on four wheelsets (two suspension layers)",
            True,
            (TWO_LAYER_FIELDS,),
            _TBI_BODY,
        ),
    )
}

MODELS: tuple[str, ...] = tuple(VEHICLE_MODELS)
TBI_MODELS: tuple[str, ...] = tuple(m for m, lm in VEHICLE_MODELS.items() if lm.interaction)


def get_vehicle_model(model: str) -> VehicleModel:
    """The registry entry of `model` (case-insensitive), or a one-line error listing them."""
    key = str(model).strip().upper()
    if key in VEHICLE_MODELS:
        return VEHICLE_MODELS[key]
    raise InvalidModelError(f"model={model!r} is unknown: use one of {', '.join(MODELS)}")


def build_vehicle_system(train: Train, model: str, *, sim_wheel_mass: bool = True) -> VehicleSystem:
    """Assemble the vehicle side of the coupled problem for interaction model `model`.

    Raises
    ------
    InvalidModelError
        If `model` is not an interaction model, or a vehicle lacks the data it needs (the
        message lists them), or (RB1, RB2) a vehicle has the wrong number of axles.
    """
    lm = get_vehicle_model(model)
    if not lm.interaction:
        raise InvalidModelError(f"model={model!r} is not an interaction model: use {TBI_MODELS}")
    return lm.build(train, sim_wheel_mass=sim_wheel_mass)
