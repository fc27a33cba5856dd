"""A linear wheel–rail contact spring under every wheel (bilateral; issue 14).

The default interaction models keep every wheel on the rail (the wheel displacement *is* the
rail's, deck plus profile).  With a contact spring k_H the wheel becomes a DOF z_j of its unit
and the contact force is ``F_j = P_j + k_H (z_j - w_j)`` (w_j the rail under the wheel, P_j
the static load: the spring's static compression).  Nothing else changes, so this is a
transformation of the vehicle system: the wheel's mass, damping and stiffness to its unit
move into the unit with the wheel DOF (its stiffness plus k_H), the unit's coupling to the
wheel becomes a coupling inside the unit, and the wheel-level terms the solvers see are
``m = c = 0, k = k_H`` with the coupling ``-k_H`` to the wheel DOF.  The solvers (fixed-step
and ivp) are unchanged; the contact frequency ``sqrt(k_H / m_wheel) / 2 pi`` enters their time
step through the units' rigid-track frequencies.  Wheels without mass (vehicles run as moving
forces) keep their constant force.  The spring is bilateral: it can pull (the contact ratio
reports where that would be a loss of contact).

The rail path is the solvers' line: on the deck-only line (the default) the rail has a slope
kink at the abutment of a deflected deck (and a jump at a moving end without the approach
model), which rings the wheel at the contact frequency: for a whole train the deck
acceleration then grows with k_H (issue 14 states the pitfall; displacements and contact
forces of a single axle converge to the constrained model).  ``rail_bending=True`` runs the
wheels on the rails bending over the deck ends (`modal_tbi.modes.rail`): the path is C2 and
the deck acceleration converges to the constrained model's on the same path
(tests/verification/test_rail_path.py: ICE 2 at resonance on the ERRI 10 m beam within 0.5 %
from 1.5e9 N/m on).  The profile r(x) is taken as the wheel's path itself: no geometric
filtering by the wheel radius (a wheel of radius R follows a profile while its curvature stays
below 1/R; the shipped spectra's band, wavelengths of 1 m and more, stays far below it), so
curvature jumps of a sharp profile shape still ring the wheel.

Hertz linearisation (`hertz_stiffness`): ``delta = G P^(2/3)`` per wheel with
``G = 4.57e-8 R^-0.149`` m/N^(2/3) for a conical wheel tread of radius R (the formula in Zhai,
*Vehicle–Track Coupled Dynamics*, Springer 2020, ch. 2, taken as given there), linearised at
the static wheel load: ``k = 1.5 P^(1/3) / G``; two wheels per axle in the 2-D models.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..._validate import positive
from ...errors import InvalidModelError
from .vehicles import VehicleSystem

__all__ = ["hertz_stiffness", "with_contact_spring"]


def hertz_stiffness(axle_load: float, wheel_radius: float = 0.46) -> float:
    """Linearised Hertz stiffness of one axle's two wheel–rail contacts at the static axle
    load [N/m] (see the module docstring; 0.46 m is a common new-wheel radius, an input)."""
    P = positive("axle_load", axle_load, "N") / 2.0  # per wheel
    R = positive("wheel_radius", wheel_radius, "m")
    G = 4.57e-8 * R**-0.149
    return 2.0 * 1.5 * P ** (1.0 / 3.0) / G


def _check_wheel_mass(vs: VehicleSystem, j: int | np.integer) -> None:
    """A contact spring needs a wheel mass to carry (a massless wheel DOF is singular)."""
    if not vs.m[j] > 0:
        raise InvalidModelError(
            f"contact_stiffness: axle {j} of the {vs.model} model has no wheel mass (e.g. SIM "
            "without its wheelset mass, a QC with unsprung_mass_kg = 0): give the wheel masses "
            "or leave the wheels on the rail (no contact_stiffness)"
        )


def _unit_blocks(vs: VehicleSystem, u: int, wheels, k_h: float):
    """The unit `u` grown by the DOFs of its `wheels`: (M, C, K) and the wheels' DOF indices."""
    n = vs.b if vs.unit_sizes is None else int(vs.unit_sizes[u])
    nw = len(wheels)
    M, C, K = (np.zeros((n + nw, n + nw)) for _ in range(3))
    M[:n, :n], C[:n, :n], K[:n, :n] = vs.M_u[u, :n, :n], vs.C_u[u, :n, :n], vs.K_u[u, :n, :n]
    kv = np.reshape(vs.kvec, (vs.P.size, vs.b))
    cv = np.reshape(vs.cvec, (vs.P.size, vs.b))
    for i, j in enumerate(wheels):
        d = n + i
        _check_wheel_mass(vs, j)
        M[d, d], C[d, d], K[d, d] = vs.m[j], vs.c[j], vs.k[j] + k_h
        K[:n, d] = K[d, :n] = kv[j, :n]
        C[:n, d] = C[d, :n] = cv[j, :n]
    return (M, C, K), [n + i for i in range(nw)]


def with_contact_spring(vs: VehicleSystem, k_contact: float) -> VehicleSystem:
    """`vs` with a linear contact spring `k_contact` [N/m] (per axle) under every wheel that
    has mass or a unit (see the module docstring)."""
    k_h = positive("contact_stiffness", k_contact, "N/m")
    n_w = vs.P.size
    units, first, wheel_dof, new_unit = [], [], {}, np.full(n_w, -1)
    j: int | np.integer  # numpy indices, then the dict's int keys
    for u in range(vs.n_units):
        wheels = np.flatnonzero(vs.unit_of == u)
        blocks, dofs = _unit_blocks(vs, u, wheels, k_h)
        units.append(blocks)
        first.append(vs.axle_positions[wheels].min() if wheels.size else math.inf)
        for j, d in zip(wheels, dofs, strict=True):
            wheel_dof[int(j)] = (len(units) - 1, d)
    for j in np.flatnonzero(vs.unit_of < 0):
        if vs.m[j] == 0 and vs.c[j] == 0 and vs.k[j] == 0:
            continue  # a moving force: no wheel to spring
        _check_wheel_mass(vs, j)
        units.append((np.array([[vs.m[j]]]), np.array([[vs.c[j]]]), np.array([[vs.k[j] + k_h]])))
        first.append(vs.axle_positions[j])
        wheel_dof[int(j)] = (len(units) - 1, 0)
    order = np.argsort(np.asarray(first), kind="stable")  # units front to rear
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    sizes = np.array([units[i][0].shape[0] for i in order], dtype=int)
    b = int(sizes.max()) if sizes.size else 0
    M_u, C_u, K_u = (np.zeros((sizes.size, b, b)) for _ in range(3))
    for new, old in enumerate(order):
        n = sizes[new]
        M_u[new] = np.eye(b)  # padding: free 1 kg DOFs at rest, as `vehicles` pads
        M_u[new, :n, :n], C_u[new, :n, :n], K_u[new, :n, :n] = units[old]
    m, c, k = vs.m.copy(), vs.c.copy(), vs.k.copy()
    kvec, cvec = np.zeros((n_w, b)), np.zeros((n_w, b))
    contact_dof = np.full(n_w, -1)
    for j, (u_old, d) in wheel_dof.items():
        new_unit[j] = rank[u_old]
        m[j], c[j], k[j] = 0.0, 0.0, k_h
        kvec[j, d] = -k_h
        contact_dof[j] = new_unit[j] * b + d
    note = f"linear wheel-rail contact spring {k_h:.4g} N/m per axle (bilateral)"
    return replace(
        vs,
        m=m,
        c=c,
        k=k,
        unit_of=new_unit,
        kvec=kvec,
        cvec=cvec,
        M_u=M_u,
        C_u=C_u,
        K_u=K_u,
        body_dof=vs.body_dof if vs.n_units else None,
        notes="; ".join(x for x in (vs.notes, note) if x),
        unit_sizes=None if np.all(sizes == b) else sizes,
        contact_stiffness=k_h,
        contact_dof=contact_dof,
    )
