"""Vehicle models of a whole train for train–bridge interaction (TBI).

Every model is linear and written about static equilibrium (displacements downward, with the
loads).  Its DOFs are split into *unit* DOFs ``y`` (bodies, bogies, sprung masses; each unit is
one vehicle or one axle, with ``b`` DOFs) and *wheel* displacements ``u_j`` (one per axle),
which the coupling constrains to the deck (or to rigid ground off the span).  With the
matrices of ``derivations/vehicles.py`` partitioned accordingly::

    unit u:   M_u y'' + C_u y' + K_u y + sum_{j in u} (cvec_j u_j' + kvec_j u_j) = 0
    contact:  F_j = P_j - (m_j u_j'' + c_j u_j' + k_j u_j + cvec_j . y_u' + kvec_j . y_u)

``F_j`` is the wheel–deck force (compression positive) and ``P_j`` the static axle load of the
train (so that vanishing vehicle masses give the moving-force model exactly).

Models (data from `trains.VehicleData`, per-axle primary and per-bogie secondary values):

- ``MM``  moving mass: wheelset mass ``m_w`` on the deck, no suspension.
- ``QC``  quarter car per axle: sprung mass on k, c above an unsprung mass.  From explicit
  ``sprung_mass``/``suspension_*``/``unsprung_mass`` data, else ``m_s = m_c/4 + m_b/2`` on the
  primary suspension with ``m_u = m_w``.
- ``SIM`` ERRI D214 simplified interaction model per axle: half a bogie ``m_b/2`` on the primary
  suspension; the car body's share acts as a constant force (in ``P_j``); wheelset mass
  included unless ``sim_wheel_mass=False`` (ERRI neglected it).
- ``RB1`` rigid car body (bounce, pitch) on one suspension layer at the axles.  From explicit
  ``suspension_*`` data with ``car_body_mass`` (the mass carried), else bogies lumped into the
  body (``m_c + 2 m_b``, ``J_c + 2 J_b + 2 m_b a^2``) on the primary and half the secondary
  suspension in series per axle (an approximation, stated in the result).
- ``RB2`` car body on two bogies on four wheelsets (10 DOF per car, 6 unit DOFs + 4 wheels);
  articulated rakes (``VehicleData.articulated``: bodies sharing Jacobs bogies or single-axle
  running gears) as one unit of hinged bodies over all their gears (joints, gears, wheels;
  `_rake_rb2`).

A vehicle whose data say ``as_moving_forces`` (no mechanical data, e.g. a locomotive) gets no
unit and no wheel mass: its axles load the deck with their static loads in every model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..._generated import vehicles as _gen
from ...errors import InvalidModelError, SolverError
from ...trains import Train, Vehicle, VehicleData

FloatArray = NDArray[np.float64]

#: vehicle data of the two-layer (car body, bogies, wheelsets) description
TWO_LAYER_FIELDS = (
    "car_body_mass",
    "car_body_pitch_inertia",
    "bogie_mass",
    "bogie_pitch_inertia",
    "wheelset_mass",
    "primary_stiffness",
    "primary_damping",
    "secondary_stiffness",
    "secondary_damping",
)


@dataclass(frozen=True, eq=False)
class VehicleSystem:
    """The vehicle side of a coupled TBI problem (see the module docstring).

    Attributes
    ----------
    model : str
    axle_positions, P : (n_w,)  [m], [N]
    m, c, k : (n_w,)  wheel mass [kg], damping [N s/m], stiffness [N/m] to its unit
    unit_of : (n_w,) int  unit of each wheel (-1: none)
    kvec, cvec : (n_w, b)  coupling of each wheel into its unit's DOFs [N/m], [N s/m]
    M_u, C_u, K_u : (n_units, b, b)
    body_dof : int or None  unit DOF whose acceleration is the car-body acceleration output
    notes : str  approximations made in building the model
    """

    model: str
    axle_positions: FloatArray
    P: FloatArray
    m: FloatArray
    c: FloatArray
    k: FloatArray
    unit_of: NDArray[np.int_]
    kvec: FloatArray
    cvec: FloatArray
    M_u: FloatArray
    C_u: FloatArray
    K_u: FloatArray
    body_dof: int | None
    notes: str = ""
    unit_sizes: NDArray[np.int_] | None = None
    # a wheel-rail contact spring (`contact.with_contact_spring`): its stiffness [N/m] and
    # each wheel's DOF in the flattened unit DOFs (unit * b + dof; -1: no spring)
    contact_stiffness: float | None = None
    contact_dof: NDArray[np.int_] | None = None

    @property
    def n_units(self) -> int:
        return int(self.M_u.shape[0])

    @property
    def b(self) -> int:
        return int(self.M_u.shape[1]) if self.M_u.ndim == 3 else 0

    def unit_extents(self) -> tuple[FloatArray, FloatArray]:
        """Positions in the train [m] of each unit's first and last wheel, (n_units,) each
        (inf / -inf for a unit without wheels)."""
        first = np.full(self.n_units, np.inf)
        last = np.full(self.n_units, -np.inf)
        has = self.unit_of >= 0
        np.minimum.at(first, self.unit_of[has], self.axle_positions[has])
        np.maximum.at(last, self.unit_of[has], self.axle_positions[has])
        return first, last

    def frequencies_on_rigid_track(self) -> FloatArray:
        """Natural frequencies [Hz] of every unit with its wheels held fixed (rigid track):
        (n_units, b), ascending; NaN beyond a unit's own DOFs (units padded to a common size,
        e.g. conventional cars next to an articulated rake)."""
        out = np.full((self.n_units, self.b), np.nan)
        for u in range(self.n_units):
            n = self.b if self.unit_sizes is None else int(self.unit_sizes[u])
            w2 = np.linalg.eigvals(np.linalg.solve(self.M_u[u, :n, :n], self.K_u[u, :n, :n]))
            out[u, :n] = np.sqrt(np.abs(np.sort(w2.real))) / (2 * np.pi)
        return out


def _need(data: VehicleData | None, fields: tuple[str, ...], model: str, veh: Vehicle, train: str):
    missing = [f for f in fields if data is None or getattr(data, f) is None]
    if missing:
        raise InvalidModelError(
            f"model={model!r} needs vehicle data that train {train!r} does not have "
            f"({veh.name}: {', '.join(missing)}): use MF, or give a train TOML with "
            "[[vehicle]] tables (see README)"
        )
    return [getattr(data, f) for f in fields]


def _series(x: float, y: float) -> float:
    return 0.0 if x == 0 or y == 0 else 1.0 / (1.0 / x + 1.0 / y)


@dataclass
class _Assembly:
    """Collects wheels and units vehicle by vehicle; `system` freezes them."""

    train: Train
    model: str
    sim_wheel_mass: bool = True
    m: FloatArray = field(init=False)
    c: FloatArray = field(init=False)
    k: FloatArray = field(init=False)
    unit_of: NDArray[np.int_] = field(init=False)
    units: list[tuple[FloatArray, FloatArray, FloatArray]] = field(default_factory=list)
    rake_members: set[int] = field(default_factory=set)  # id() of vehicles in articulated rakes
    couplings: list[tuple[int, FloatArray, FloatArray]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        n_w = self.train.axle_positions.size
        self.m, self.c, self.k = np.zeros(n_w), np.zeros(n_w), np.zeros(n_w)
        self.unit_of = np.full(n_w, -1)

    def need(self, data: VehicleData | None, fields: tuple[str, ...], veh: Vehicle) -> list:
        return _need(data, fields, self.model, veh, self.train.name)

    def refuse_rake(self, veh: Vehicle, what: str) -> None:
        """A per-car model cannot place the bodies of an articulated rake: one-line error."""
        if id(veh) in self.rake_members:
            raise InvalidModelError(
                f"model={self.model!r}: vehicle {veh.name!r} of train {self.train.name!r} is a "
                f"bogie of an articulated rake (car bodies on shared bogies): {what}; use RB2 "
                "(hinged rakes), SIM, MM or MF"
            )

    def add_unit(self, idx, Mf: FloatArray, Cf: FloatArray, Kf: FloatArray, nb: int) -> None:
        """One unit of `nb` DOFs carried by the wheels `idx` (the trailing DOFs of the full
        matrices, in order).  The coupled solver relies on diagonal wheel blocks and no
        inertia coupling between unit and wheels; a derivation breaking that is an error."""
        for Mat in (Mf, Cf, Kf):
            w = Mat[nb:, nb:]
            if not np.allclose(w, np.diag(np.diag(w))):  # pragma: no cover - derivation bug
                raise SolverError(f"model={self.model!r}: wheel blocks must be diagonal")
        if not np.allclose(Mf[:nb, nb:], 0.0):  # pragma: no cover - derivation bug
            raise SolverError(f"model={self.model!r}: unit and wheels must not share inertia")
        u = len(self.units)
        self.units.append((Mf[:nb, :nb], Cf[:nb, :nb], Kf[:nb, :nb]))
        for i, j in enumerate(idx):
            iw = nb + i
            self.unit_of[j] = u
            self.m[j], self.c[j], self.k[j] = Mf[iw, iw], Cf[iw, iw], Kf[iw, iw]
            self.couplings.append((int(j), Kf[:nb, iw], Cf[:nb, iw]))

    def add_axle_units(self, idx, ms: float, mu: float, kk: float, cc: float) -> None:
        """A sprung mass `ms` on (kk, cc) above an unsprung mass `mu`, at every axle of `idx`."""
        Mq, Cq, Kq = _gen.qc_mass(ms, mu), _gen.qc_damping(cc), _gen.qc_stiffness(kk)
        for j in idx:
            self.add_unit([j], Mq, Cq, Kq, 1)

    def system(self, body_dof: int | None) -> VehicleSystem:
        n_w = self.m.size
        sizes = np.array([M.shape[0] for M, _, _ in self.units], dtype=int)
        b = int(sizes.max()) if self.units else 0
        M_u, C_u, K_u = (np.zeros((len(self.units), b, b)) for _ in range(3))
        for u, (M, C, K) in enumerate(self.units):
            n = M.shape[0]
            M_u[u], C_u[u], K_u[u] = np.eye(b), 0.0, 0.0  # padding: free 1 kg DOFs at rest
            M_u[u, :n, :n], C_u[u, :n, :n], K_u[u, :n, :n] = M, C, K
        kvec, cvec = np.zeros((n_w, b)), np.zeros((n_w, b))
        for j, kv, cv in self.couplings:
            kvec[j, : kv.size], cvec[j, : cv.size] = kv, cv
        return VehicleSystem(
            model=self.model,
            axle_positions=np.asarray(self.train.axle_positions, dtype=float),
            P=self.train.axle_loads.astype(float).copy(),
            m=self.m,
            c=self.c,
            k=self.k,
            unit_of=self.unit_of,
            kvec=kvec,
            cvec=cvec,
            M_u=M_u,
            C_u=C_u,
            K_u=K_u,
            body_dof=body_dof if self.units else None,
            notes="; ".join(dict.fromkeys(self.notes)),
            unit_sizes=None if np.all(sizes == b) else sizes,
        )


VehicleBuilder = Callable[[_Assembly, Vehicle, NDArray[np.int_]], None]


def _vehicle_mm(asm: _Assembly, veh: Vehicle, idx: NDArray[np.int_]) -> None:
    """MM: the wheelset mass rides on the deck."""
    (mw,) = asm.need(veh.data, ("wheelset_mass",), veh)
    asm.m[idx] = mw


def _vehicle_qc(asm: _Assembly, veh: Vehicle, idx: NDArray[np.int_]) -> None:
    """QC: explicit single-layer data, or m_c/4 + m_b/2 on the primary suspension."""
    d = veh.data
    if d is not None and d.sprung_mass is not None:
        ms, kk = asm.need(d, ("sprung_mass", "suspension_stiffness"), veh)
        cc, mu = d.suspension_damping or 0.0, d.unsprung_mass or 0.0
    else:
        asm.refuse_rake(veh, "QC from two-layer data (m_c/4 + m_b/2) is derived for 4-axle cars")
        fields_ = ("car_body_mass", "bogie_mass", "wheelset_mass", "primary_stiffness")
        mc, mb, mw, kk, cc = asm.need(d, fields_ + ("primary_damping",), veh)
        ms, mu = mc / 4 + mb / 2, mw
    asm.add_axle_units(idx, ms, mu, kk, cc)


def _vehicle_sim(asm: _Assembly, veh: Vehicle, idx: NDArray[np.int_]) -> None:
    """SIM (ERRI D214): half a bogie on the primary suspension; the car body is a constant force."""
    fields_ = ("bogie_mass", "wheelset_mass", "primary_stiffness", "primary_damping")
    mb, mw, kk, cc = asm.need(veh.data, fields_, veh)
    asm.add_axle_units(idx, mb / 2, mw if asm.sim_wheel_mass else 0.0, kk, cc)


def _car_offsets(asm: _Assembly, idx: NDArray[np.int_]) -> tuple[FloatArray, FloatArray]:
    """Axle positions of a car and their offsets ahead of the car centre [m]."""
    pos = asm.train.axle_positions[idx]
    return pos, 0.5 * (pos[0] + pos[-1]) - pos


def _rb1_from_two_layer(asm: _Assembly, veh: Vehicle, pos: FloatArray):
    """RB1 data from two-layer data: bogies lumped into the body, primary and half the
    secondary suspension in series per axle (an approximation, recorded in the notes)."""
    mc0, Jc0, mb, Jb, mw, kp, cp, ks, cs = asm.need(veh.data, TWO_LAYER_FIELDS, veh)
    half = 0.5 * (0.5 * (pos[-1] + pos[-2]) - 0.5 * (pos[0] + pos[1])) if pos.size == 4 else 0.0
    asm.notes.append(
        "RB1 from two-layer data: bogies lumped into the car body, primary and half the "
        "secondary suspension in series per axle (approximation)"
    )
    mc, Jc = mc0 + 2 * mb, Jc0 + 2 * Jb + 2 * mb * half**2
    return mc, Jc, mw, _series(kp, ks / 2), _series(cp, cs / 2)


def _vehicle_rb1(asm: _Assembly, veh: Vehicle, idx: NDArray[np.int_]) -> None:
    """RB1: rigid car body (bounce, pitch) on one suspension layer at its 2 or 4 axles."""
    asm.refuse_rake(veh, "RB1 is derived for a body on its own axles")
    if veh.n_axles not in (2, 4):
        raise InvalidModelError(
            f"model='RB1': vehicle {veh.name!r} of train {asm.train.name!r} has "
            f"{veh.n_axles} axles: RB1 is derived for 2- and 4-axle vehicles"
        )
    pos, e = _car_offsets(asm, idx)
    d = veh.data
    if d is not None and d.suspension_stiffness is not None:
        fields_ = ("car_body_mass", "car_body_pitch_inertia", "wheelset_mass")
        mc, Jc, mw, kk = asm.need(d, fields_ + ("suspension_stiffness",), veh)
        cc = d.suspension_damping or 0.0
    else:
        mc, Jc, mw, kk, cc = _rb1_from_two_layer(asm, veh, pos)
    n = veh.n_axles
    mass, damping, stiffness = _RB1_MATRICES[n]
    asm.add_unit(idx, mass(mc, Jc, mw), damping(cc, *e), stiffness(kk, *e), 2)


_RB1_MATRICES: dict[int, tuple[Callable[..., FloatArray], ...]] = {
    2: (_gen.rb1_2_mass, _gen.rb1_2_damping, _gen.rb1_2_stiffness),
    4: (_gen.rb1_4_mass, _gen.rb1_4_damping, _gen.rb1_4_stiffness),
}


def _vehicle_rb2(asm: _Assembly, veh: Vehicle, idx: NDArray[np.int_]) -> None:
    """RB2: car body on two bogies on four wheelsets (6 unit DOFs + 4 wheels)."""
    if veh.n_axles != 4:
        raise InvalidModelError(
            f"model='RB2': vehicle {veh.name!r} of train {asm.train.name!r} has "
            f"{veh.n_axles} axles: RB2 needs conventional 4-axle cars on two bogies"
        )
    mc, Jc, mb, Jb, mw, kp, cp, ks, cs = asm.need(veh.data, TWO_LAYER_FIELDS, veh)
    pos, _ = _car_offsets(asm, idx)
    b1, b2 = 0.5 * (pos[0] + pos[1]), 0.5 * (pos[2] + pos[3])
    a, dd = 0.5 * (b2 - b1), 0.5 * (pos[1] - pos[0])
    centre = 0.5 * (pos[0] + pos[-1])
    if abs(0.5 * (pos[3] - pos[2]) - dd) > 1e-6 or abs(centre - 0.5 * (b1 + b2)) > 1e-6:
        raise InvalidModelError(
            f"model='RB2': vehicle {veh.name!r}: both bogies must have the same axle "
            "base and be symmetric about the car centre"
        )
    Mf = _gen.rb2_mass(mc, Jc, mb, Jb, mw)
    asm.add_unit(idx, Mf, _gen.rb2_damping(cp, cs, a, dd), _gen.rb2_stiffness(kp, ks, a, dd), 6)


#: the two-layer data of one bogie (a rake's bodies come from the vehicles' body fields)
_BOGIE_FIELDS = TWO_LAYER_FIELDS[2:]


def _rake_rb2(asm: _Assembly, rake: list[Vehicle], idx: list[NDArray[np.int_]]) -> None:
    """RB2 of an articulated rake: bodies hinged above shared running gears (one unit).

    DOFs: the n_b articulation joints (above every bogie centre), then every running gear's
    own DOFs ((z_b, th_b) of a two-axle bogie, z_b of a single-axle gear), then its wheels.
    Body i spans joints i and i + 1 (centre midway); every gear hangs from its joint on the
    secondary suspension (elements of derivations/vehicles.py).
    """
    n_b = len(rake)
    for veh in rake:
        if veh.n_axles not in (1, 2):
            raise InvalidModelError(
                f"model='RB2': vehicle {veh.name!r} of train {asm.train.name!r} is in an "
                f"articulated rake but has {veh.n_axles} axles: rake vehicles are 2-axle "
                "bogies or single-axle running gears"
            )
    n_gear = sum(veh.n_axles for veh in rake)  # DOFs of the gears = their wheels
    nd = n_b + n_gear
    n = nd + n_gear
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    pivots = [float(asm.train.axle_positions[i].mean()) for i in idx]
    g = n_b  # next gear DOF
    w = nd  # next wheel DOF
    for j, veh in enumerate(rake):
        if veh.n_axles == 2:
            mb, Jb, mw, kp, cp, ks, cs = asm.need(veh.data, _BOGIE_FIELDS, veh)
            pos = asm.train.axle_positions[idx[j]]
            dd = 0.5 * float(pos[1] - pos[0])
            dofs = [j, g, g + 1, w, w + 1]
            mats = (
                _gen.art_bogie_mass(mb, Jb, mw),
                _gen.art_bogie_damping(cp, cs, dd),
                _gen.art_bogie_stiffness(kp, ks, dd),
            )
        else:
            fields_ = tuple(f for f in _BOGIE_FIELDS if f != "bogie_pitch_inertia")
            mb, mw, kp, cp, ks, cs = asm.need(veh.data, fields_, veh)
            dofs = [j, g, w]
            mats = (
                _gen.art_axle_mass(mb, mw),
                _gen.art_axle_damping(cp, cs),
                _gen.art_axle_stiffness(kp, ks),
            )
        ix = np.ix_(dofs, dofs)
        for full, element in zip((M, C, K), mats, strict=True):
            full[ix] += element
        g, w = g + veh.n_axles, w + veh.n_axles
        if j < n_b - 1:
            mc, Jc = asm.need(veh.data, ("car_body_mass", "car_body_pitch_inertia"), veh)
            e = 0.5 * (pivots[j + 1] - pivots[j])
            M[np.ix_([j, j + 1], [j, j + 1])] += _gen.art_body_mass(mc, Jc, e, e)
    asm.notes.append(
        "articulated RB2: bodies hinged above the shared running gears; car-body acceleration "
        "reported at the rake's first articulation joint"
    )
    asm.add_unit(np.concatenate(idx), M, C, K, nd)


def _rakes(train: Train) -> list[list[int]]:
    """Vehicle indices grouped into articulated rakes (a run of articulated vehicles and the
    vehicle after it) and single vehicles."""
    groups: list[list[int]] = []
    current: list[int] = []
    for i, veh in enumerate(train.vehicles):
        current.append(i)
        if not (veh.data is not None and veh.data.articulated):
            groups.append(current)
            current = []
    if current:
        raise InvalidModelError(
            f"train {train.name!r}: its last vehicle {train.vehicles[-1].name!r} is articulated "
            "but no bogie follows to carry the rear of its car body: end the rake with a "
            "non-articulated two-axle bogie"
        )
    return groups


#: per-vehicle builders of the interaction models (the load-model registry points here)
VEHICLE_BUILDERS: dict[str, VehicleBuilder] = {
    "MM": _vehicle_mm,
    "QC": _vehicle_qc,
    "SIM": _vehicle_sim,
    "RB1": _vehicle_rb1,
    "RB2": _vehicle_rb2,
}


def assemble(
    train: Train, model: str, builder: VehicleBuilder, body_dof: int | None, sim_wheel_mass: bool
) -> VehicleSystem:
    """Run `builder` over the vehicles of `train`, front to rear, and freeze the system.

    Raises
    ------
    InvalidModelError
        If a vehicle lacks the data the model needs (the message lists them), or (RB1, RB2)
        a vehicle has a number of axles the model is not derived for.
    """
    asm = _Assembly(train, model, sim_wheel_mass)
    starts = np.concatenate([[0], np.cumsum([v.n_axles for v in train.vehicles])])
    forces = []
    rakes = _rakes(train)
    asm.rake_members = {id(train.vehicles[i]) for g in rakes if len(g) > 1 for i in g}
    for group in rakes if builder is _vehicle_rb2 else [[i] for i in range(len(starts) - 1)]:
        idx = [np.arange(starts[i], starts[i + 1]) for i in group]
        rake = [train.vehicles[i] for i in group]
        if len(group) > 1:
            _rake_rb2(asm, rake, idx)
        elif rake[0].data is not None and rake[0].data.as_moving_forces:
            forces.append(rake[0].name)  # no unit, no wheel mass: the wheel force is P_j
        else:
            builder(asm, rake[0], idx[0])
    if forces:
        names = ", ".join(dict.fromkeys(forces))
        asm.notes.append(f"{names}: no vehicle data, axles act as moving forces")
    return asm.system(body_dof)


def rb2_car_frequencies(data: VehicleData, axle_positions: FloatArray) -> FloatArray:
    """Eigenfrequencies [Hz] of one RB2 car on rigid track (wheels fixed), ascending."""
    tr = Train("car", (Vehicle("car", axle_positions - axle_positions[0], np.full(4, 1e5), data),))
    return assemble(tr, "RB2", _vehicle_rb2, 0, True).frequencies_on_rigid_track()[0]
