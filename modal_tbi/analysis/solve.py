"""The one dispatch from a vehicle model to its solver: peaks per speed as a `PeakResult`.

Moving forces use the exact closed form (`solvers.moving_forces` + `solvers.peaks`); the
interaction models build their vehicle system from the load-model registry and run the coupled
problem, on the fixed-step path (batched over speeds, chunked over processes by the solver's
own rule) or, for one speed, the `solve_ivp` reference.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from .. import _limits
from ..excitation.track import Irregularity
from ..solvers.interaction import CoupledProblem, fixed_step_sweep
from ..solvers.interaction.contact import with_contact_spring
from ..solvers.moving_forces import mf_resources, solve_modal
from ..solvers.peak_result import PeakResult
from ..solvers.peaks import PeakSearch, contributing_modes, peaks
from ..solvers.vehicle_models import VehicleModel
from ..trains import Train
from .setup import Setup

FloatArray = NDArray[np.float64]


#: the moving-force solution of one train is computed for as many speeds at once as keep its
#: arrays (`mf_resources`) below this size [bytes]: a long viaduct (many segments, tens of
#: modes) then runs in chunks of speeds instead of being refused; one span never needs two
MF_CHUNK_BYTES = 512 * 2**20


def mf_speed_chunks(s: Setup, train: Train, n_speeds: int) -> list[slice]:
    """Slices of the speeds solved together (`MF_CHUNK_BYTES`)."""
    per_speed, _ = mf_resources(s.solver_modes, train.axle_positions.size, 1, s.phi_obs.shape[0])
    step = max(1, min(n_speeds, int(MF_CHUNK_BYTES // max(per_speed, 1.0))))
    return [slice(i, min(n_speeds, i + step)) for i in range(0, n_speeds, step)]


def _contributing_modes(s: Setup):
    """The modes that move some output point (the others add nothing to the MF response
    there, e.g. modes with a node at every midspan), with their damping and shapes at the
    points; all of them when every mode counts or a mode set cannot select."""
    phi, ms = s.phi_obs, s.solver_modes
    keep = contributing_modes(phi)
    if keep.all() or not keep.any() or not hasattr(ms, "select"):
        return ms, s.zeta, phi
    return ms.select(keep), np.asarray(s.zeta)[keep], phi[:, keep]


def coupled_problem(
    s: Setup,
    train: Train,
    lm: VehicleModel,
    convective: bool,
    sim_wheel_mass: bool,
    irregularity: Irregularity | None = None,
    contact_stiffness: float | None = None,
    unilateral: bool = False,
) -> CoupledProblem:
    """The bridge modes of `s` coupled to the vehicle system of `lm` for `train` (on the track
    profile `irregularity`, in deck coordinates; with a linear wheel–rail spring of
    `contact_stiffness` [N/m per axle] under every wheel, `interaction.contact`)."""
    vs = lm.build(train, sim_wheel_mass=sim_wheel_mass)
    if contact_stiffness is not None:
        vs = with_contact_spring(vs, contact_stiffness)
    return CoupledProblem(
        s.solver_modes,
        vs,
        s.zeta,
        convective=convective,
        irregularity=irregularity,
        deck_start=s.lead,
        unilateral=unilateral,
    )


def on_deck(pk: PeakResult, v: FloatArray, lead: float) -> PeakResult:
    """A result of the solvers' line (`Setup.solver_modes`) in deck terms: times from the
    first axle reaching the deck, positions from the deck's start (`lead` [m] ahead of it)."""
    if lead == 0.0:
        return pk
    shift = (lead / np.asarray(v, dtype=float))[:, None]
    history = pk.history
    if history is not None:
        history = {**history, "t": np.asarray(history["t"]) - shift[0, 0]}
        if "t_exit" in history:
            history["t_exit"] = float(history["t_exit"]) - float(shift[0, 0])
    separations = pk.separations
    if separations is not None:
        dt = float(shift[0, 0])
        separations = tuple(
            {
                **x,
                "t_start": x["t_start"] - dt,
                "t_end": None if x["t_end"] is None else x["t_end"] - dt,
                "x_start_m": x["x_start_m"] - lead,
            }
            for x in separations
        )
    return replace(
        pk,
        acceleration_time=pk.acceleration_time - shift,
        displacement_time=pk.displacement_time - shift,
        min_contact_x=None if pk.min_contact_x is None else pk.min_contact_x - lead,
        separations=separations,
        history=history,
    )


def sweep_peaks(
    s: Setup,
    train: Train,
    lm: VehicleModel,
    v: FloatArray,
    *,
    samples_per_period: float,
    convective: bool,
    sim_wheel_mass: bool,
    steps_per_period: float,
    n_workers: int,
    limits: _limits.Limits | None = None,
    v_ref: float | None = None,
    irregularity: Irregularity | None = None,
    contact_stiffness: float | None = None,
) -> PeakResult:
    """Peaks of `train` at the speeds `v` [m/s] under vehicle model `lm` (interaction models:
    the step in train position set by `v_ref`, default the lowest speed; see
    `fixed_step_sweep`; on the track profile `irregularity`, which moving forces ignore: a
    profile needs a vehicle)."""
    if not lm.interaction:
        modes, zeta, phi_obs = _contributing_modes(s)
        parts = []
        for sl in mf_speed_chunks(s, train, v.size):
            sol = solve_modal(modes, train.axle_positions, train.axle_loads, v[sl], zeta)
            parts.append(
                peaks(
                    sol,
                    phi_obs,
                    samples_per_period=samples_per_period,
                    envelope=False if s.envelope is None else s.envelope,
                )
            )
        search = {
            p: PeakSearch(
                value=np.concatenate([q[p].value for q in parts]),
                time=np.concatenate([q[p].time for q in parts]),
            )
            for p in parts[0]
        }
        return on_deck(PeakResult.from_search(search), v, s.lead)
    pb = coupled_problem(s, train, lm, convective, sim_wheel_mass, irregularity, contact_stiffness)
    pk = fixed_step_sweep(pb, v, s.phi_obs, steps_per_period, n_workers, limits=limits, v_ref=v_ref)
    return on_deck(pk, v, s.lead)
