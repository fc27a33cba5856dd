"""The quarter car and the rigid deck of the irregularity and contact-spring checks.

Body 8 t on 400 kN/m with 40 kN s/m (body frequency 1.13 Hz, 35 % of critical on rigid
track), wheel 1.5 t; a 40 m deck 1e7 times stiffer and 1e4 times heavier than a real one
(first frequency 31 Hz, static deflection under the car 1e-9 m against a 1 mm profile), on
which the wheel follows the profile alone to 1e-6.
"""

from __future__ import annotations

import modal_tbi as mt
from modal_tbi.units import G

M_S, M_U, K_S, C_S = 8000.0, 1500.0, 4.0e5, 4.0e4


def quarter_car(tmp_path):
    """The quarter car as a one-axle train file (static load (m_s + m_u) g)."""
    p = tmp_path / "qc.toml"
    p.write_text(
        'name = "qc"\nsource = "test vehicle"\naxle_positions_m = [0.0]\n'
        f"axle_loads_kN = [{(M_S + M_U) * G / 1000.0!r}]\n"
        '[[vehicle]]\nname = "qc"\nn_axles = 1\n'
        f"sprung_mass_kg = {M_S}\nunsprung_mass_kg = {M_U}\n"
        f"suspension_stiffness_kN_per_m = {K_S / 1000}\n"
        f"suspension_damping_kNs_per_m = {C_S / 1000}\n"
    )
    return mt.trains.train_from_toml(p)


def rigid_deck():
    return mt.SimplySupportedBeam(span=40.0, EI=1e17, mass_per_length=1e8, damping_ratio=0.02)
