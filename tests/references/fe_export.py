"""Export the FE modes of a catalogue bridge as a modal table (the catalogue's ``ava-fe``).

The shipped example of an FE-imported bridge (``modal_tbi/data/bridges/ava-fe.toml`` and
``ava-fe.csv``) is written by this script from the Hermite cubic FE model of
`tests.references.fe` (independent of the package): the Ava portal frame of the catalogue
(``ava.toml``: span 6.5 m, EI 2.856e9 N m^2, mu 17 126 kg/m, end springs 1.604e9 N/m and
9.59e8 N m/rad, 368 267 kg spread over 0.1 m at each end) on a mesh of 0.1 m elements on the
deck (65 elements; the two 0.1 m mass zones meshed with elements shortened to keep beta h),
its lowest `N_MODES` modes with the nodal translations, rotations and the generalised mass of
each eigenvector as exported.  Regenerate with ``python tests/references/fe_export.py``;
``tests/verification/test_modal_table.py`` checks the shipped files match.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from references.fe import End, fe_modes
else:
    from .fe import End, fe_modes

SPAN, EI, MU = 6.5, 2.856e9, 17126.0
END = End(k_v=1.604e9, k_phi=9.59e8, mass=368267.0, mass_length=0.1)
N_ELEMENTS = 65
N_MODES = 6
DAMPING_PERCENT = 2.45
OUT = Path(__file__).resolve().parents[2] / "modal_tbi" / "data" / "bridges"


def ava_fe_modes():
    """The exported FE modes (`tests.references.fe.FEModes`), each eigenvector signed so that
    its first translation of appreciable size (> 1e-3 of the largest) is positive: the
    eigensolver's sign is arbitrary."""
    fe = fe_modes(SPAN, EI, MU, END, END, N_ELEMENTS, N_MODES)
    rows = np.arange(N_MODES)
    big = np.abs(fe.w) > 1e-3 * np.max(np.abs(fe.w), axis=1, keepdims=True)
    sign = np.sign(fe.w[rows, np.argmax(big, axis=1)])[:, None]
    return replace(fe, w=fe.w * sign, theta=fe.theta * sign)


def csv_text() -> str:
    fe = ava_fe_modes()
    head = (
        ["x"] + [f"phi_{i + 1}" for i in range(N_MODES)] + [f"dphi_{i + 1}" for i in range(N_MODES)]
    )
    rows = np.column_stack([fe.x, fe.w.T, fe.theta.T])
    lines = [
        "# Ava portal frame (catalogue 'ava'): modes of a Hermite cubic FE beam model, written by",
        "# tests/references/fe_export.py. x [m]; phi_n nodal translations of eigenvector n (its",
        "# generalised mass in ava-fe.toml); dphi_n nodal rotations [1/m].",
        ",".join(head),
    ]
    lines += [",".join(f"{v:.12e}" for v in r) for r in rows]
    return "\n".join(lines) + "\n"


def toml_text() -> str:
    fe = ava_fe_modes()
    ml = END.mass / END.mass_length
    f = ", ".join(f"{v:.12e}" for v in fe.f)
    m = ", ".join(f"{v:.12e}" for v in fe.generalized_mass)
    return f"""# Ava portal frame as tabulated FE modes: the example of an FE-imported bridge
name = "ava-fe"
type = "modal-table"
source = "Synthetic: modes of the catalogue bridge 'ava' (Arvidsson 2014 equivalent beam) from an independent Hermite cubic FE model, {N_ELEMENTS} elements of 0.1 m on the deck (tests/references/fe_export.py)"
modes_file = "ava-fe.csv"
length_unit = "m"
frequencies_hz = [{f}]
modal_mass_kg = [{m}]           # generalised mass of each exported eigenvector
damping_percent = {DAMPING_PERCENT}
supports_m = [0.0, {SPAN}]
breakpoints_m = [{END.mass_length}, {SPAN - END.mass_length:.10g}]  # ends of the spread foundation masses
EI_Nm2 = {EI:g}
mass_kg_per_m = [{MU + ml:.10g}, {MU:.10g}, {MU + ml:.10g}]  # deck + foundation mass spread over 0.1 m
"""


def main() -> None:
    (OUT / "ava-fe.csv").write_text(csv_text())
    (OUT / "ava-fe.toml").write_text(toml_text())


if __name__ == "__main__":
    main()
