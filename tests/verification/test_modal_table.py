"""Modes imported from an FE program (issue 12, third part): `ModalTable`, type "modal-table".

References:
- the shipped example ``ava-fe`` is the Hermite cubic FE model of the catalogue portal frame
  ``ava`` (`tests.references.fe`, independent of the package; 65 elements of 0.1 m on the deck,
  the mass zones on shortened elements; `tests/references/fe_export.py`).  The FE frequencies
  differ from the closed form by (beta h)^4 / 1440 (< 2e-6 for the three EN modes), so the
  imported analysis must reproduce the closed-form MF and SIM/RB2 sweeps of ``ava`` to well
  within the issue's 0.5 %: 1e-4 (a frequency error of 2e-6 moves a resonant peak by about
  2e-6 / zeta = 8e-5; measured 1e-7; the station residuals of the representation are below
  2e-6);
- without the FE rotations and without EI and mass (one wave parameter fitted), the MF sweep
  within 1e-4 (the fit residual, 1e-5 here, bounds the shape error; measured 4e-6; the end
  segments' curvature is then approximate);
- a table sampled from the closed-form modes of the three-span catalogue deck at 0.5 m stations
  (no rotations, no EI or mass): the fitted wave parameter equals sqrt(EI/mu) (1e-4) and the
  MF sweep agrees within 1e-4 (measured 1.5e-6);
- every documented error: unsorted stations, NaN, the same mode twice (MAC), shapes that are
  not mass-orthogonal or not normalised as declared, a missing unit, a table the segment
  representation cannot follow.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import DataFileError, InvalidModelError
from modal_tbi.units import KMH
from tests.references import fe_export

V = np.arange(120.0, 301.0, 10.0) * KMH


def test_shipped_example_is_the_fe_export():
    """The catalogue files are what the FE script writes (numbers to 1e-9: LAPACK may differ
    in the last digits between machines)."""
    from modal_tbi.bridges.catalogue import BRIDGE_DIR

    shipped = (BRIDGE_DIR / "ava-fe.csv").read_text().splitlines()
    fresh = fe_export.csv_text().splitlines()
    assert shipped[:4] == fresh[:4]
    a = np.array([[float(v) for v in ln.split(",")] for ln in shipped[4:]])
    b = np.array([[float(v) for v in ln.split(",")] for ln in fresh[4:]])
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
    assert (BRIDGE_DIR / "ava-fe.toml").read_text().splitlines()[
        6
    ] == fe_export.toml_text().splitlines()[6]


@pytest.mark.filterwarnings("ignore::modal_tbi.errors.AccuracyWarning")  # the same step on both
def test_imported_fe_modes_reproduce_the_closed_form_portal_frame():
    fe, ref = mt.load_bridge("ava-fe"), mt.load_bridge("ava")
    assert np.max(fe.fit_report.residual) < 1e-5
    a, b = fe.modes(), ref.modes()
    assert a.n_modes == b.n_modes == 3
    np.testing.assert_allclose(a.f, b.f, rtol=2e-6)
    np.testing.assert_allclose(a.modal_mass, b.modal_mass, rtol=1e-5)
    x = np.linspace(0.0, 6.5, 131)
    sign = np.sign(np.sum(a.phi(x) * b.phi(x), axis=1))[:, None]
    np.testing.assert_allclose(sign * a.phi(x), b.phi(x), atol=1e-5)
    np.testing.assert_allclose(
        sign * a.d2phi(x), b.d2phi(x), atol=1e-4 * np.max(np.abs(b.d2phi(x)))
    )
    for models in (("MF",), ("SIM", "RB2")):
        ra = mt.sweep(fe, "ICE2", V, models=models)
        rb = mt.sweep(ref, "ICE2", V, models=models)
        for m in models:
            np.testing.assert_allclose(
                ra.results[m].acceleration, rb.results[m].acceleration, rtol=1e-4
            )
            np.testing.assert_allclose(
                ra.results[m].displacement, rb.results[m].displacement, rtol=1e-4
            )


def _ava_table(**changes):
    fe = fe_export.ava_fe_modes()
    kw = dict(
        x=fe.x,
        phi=fe.w,
        frequencies=fe.f,
        modal_mass=fe.generalized_mass,
        damping_ratio=0.0245,
        supports=(0.0, 6.5),
        breakpoints=(0.1, 6.4),
        dphi=fe.theta,
        EI=2.856e9,
        mass_per_length=[17126.0 + 368267.0 / 0.1, 17126.0, 17126.0 + 368267.0 / 0.1],
        name="ava-table",
    )
    kw.update(changes)
    return mt.ModalTable(**kw)


def test_without_rotations_or_section_data_within_half_a_percent():
    bare = _ava_table(dphi=None, EI=None, mass_per_length=None)
    assert bare.fit_report.wave_speed_fitted
    # the deck's sqrt(EI/mu) = 408.4 m^2/s is found from the shapes alone
    assert bare.fit_report.wave_speed[1] == pytest.approx(math.sqrt(2.856e9 / 17126.0), rel=1e-3)
    ra = mt.sweep(bare, "HSLM-A", V).results["MF"]
    rb = mt.sweep("ava", "HSLM-A", V).results["MF"]
    np.testing.assert_allclose(ra.acceleration, rb.acceleration, rtol=1e-4)
    np.testing.assert_allclose(ra.displacement, rb.displacement, rtol=1e-4)


def test_continuous_deck_sampled_without_section_data():
    """Three spans, inner supports inside the table: phi and phi' continuous there."""
    ref = mt.load_bridge("sbd-three-span")
    ms = ref.modes()
    x = np.linspace(0.0, ref.span, int(round(ref.span / 0.5)) + 1)
    table = mt.ModalTable(
        x=x,
        phi=3.0 * ms.phi(x),
        frequencies=ms.f,
        modal_mass=9.0 * ms.modal_mass,  # the modal mass of the tabulated (scaled) shapes
        damping_ratio=ref.damping_ratio,
        supports=tuple(ref.support_positions),
        name="sbd-table",
    )
    c = table.fit_report.wave_speed
    np.testing.assert_allclose(c, math.sqrt(ref.EI / ref.mass_per_length), rtol=1e-4)
    np.testing.assert_allclose(table.modes().modal_mass, ms.modal_mass, rtol=1e-6)
    pts = [8.7, 27.55, 47.35]
    ra = mt.sweep(table, "ICE2", V, points=pts).results["MF"]
    rb = mt.sweep(ref, "ICE2", V, points=pts).results["MF"]
    np.testing.assert_allclose(ra.acceleration, rb.acceleration, rtol=1e-4)


def test_toml_round_trip_csv_and_npz(tmp_path):
    fe = fe_export.ava_fe_modes()
    from modal_tbi.bridges.catalogue import BRIDGE_DIR

    header = (BRIDGE_DIR / "ava-fe.toml").read_text()
    np.savez(tmp_path / "t.npz", x=fe.x, phi=fe.w, dphi=fe.theta)
    (tmp_path / "t.toml").write_text(header.replace('"ava-fe.csv"', '"t.npz"'))
    a = mt.load_bridge(tmp_path / "t.toml").modes()
    b = mt.load_bridge("ava-fe").modes()
    np.testing.assert_allclose(a.f, b.f, rtol=1e-10)
    np.testing.assert_allclose(a.modal_mass, b.modal_mass, rtol=1e-8)
    # x in mm (the slopes then per mm): the same bridge
    mm = (BRIDGE_DIR / "ava-fe.csv").read_text().splitlines()
    table = np.array([[float(v) for v in r.split(",")] for r in mm[4:]])
    table[:, 0] *= 1e3
    table[:, 7:] *= 1e-3
    rows = [",".join(f"{v:.12e}" for v in r) for r in table]
    (tmp_path / "mm.csv").write_text("\n".join(mm[3:4] + rows) + "\n")
    text = header.replace('"ava-fe.csv"', '"mm.csv"').replace(
        'length_unit = "m"', 'length_unit = "mm"'
    )
    text = text.replace("supports_m = [0.0, 6.5]", "supports_m = [0.0, 6500.0]")
    text = text.replace("breakpoints_m = [0.1, 6.4]", "breakpoints_m = [100.0, 6400.0]")
    (tmp_path / "mm.toml").write_text(text)
    c = mt.load_bridge(tmp_path / "mm.toml").modes()
    np.testing.assert_allclose(c.f, b.f, rtol=1e-10)
    np.testing.assert_allclose(c.modal_mass, b.modal_mass, rtol=1e-8)
    np.testing.assert_allclose(c.phi([3.0]), b.phi([3.0]), rtol=1e-8)


def test_damping_per_mode_and_with_damping():
    t = _ava_table(damping_per_mode=[0.02, 0.03, 0.04, 0.05, 0.05, 0.05])
    np.testing.assert_allclose(t.modes().damping_ratio, [0.02, 0.03, 0.04])
    u = t.with_damping(0.01)
    np.testing.assert_allclose(u.modes().damping_ratio, 0.01)
    assert u.damping_ratio == 0.01


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda kw: kw.update(x=kw["x"][::-1].copy()), "ascending"),
        (lambda kw: kw["phi"].__setitem__((1, 7), np.nan), "NaN at index (1, 7)"),
        (lambda kw: kw["phi"].__setitem__(1, kw["phi"][0] * 1.01), "MAC"),
        (lambda kw: kw.update(frequencies=kw["frequencies"][:2]), "frequencies"),
        (lambda kw: kw.update(modal_mass=None), "mass_normalised"),
        (lambda kw: kw.update(modal_mass=kw["modal_mass"] / 4), "not normalised"),
        (lambda kw: kw.update(supports=(0.0, 7.0)), "supports"),
        (lambda kw: kw.update(damping_per_mode=[0.02, 0.03]), "one per mode (6)"),
    ],
)
def test_bad_tables_are_refused_with_the_value(change, message):
    fe = fe_export.ava_fe_modes()
    kw = dict(
        x=fe.x.copy(),
        phi=fe.w.copy(),
        frequencies=fe.f.copy(),
        modal_mass=fe.generalized_mass.copy(),
    )
    change(kw)
    with pytest.raises(InvalidModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        _ava_table(**kw)


def test_non_orthogonal_shapes_are_refused():
    fe = fe_export.ava_fe_modes()
    phi = fe.w.copy()
    phi[2] = phi[2] + 0.3 * phi[0]  # a mix of two modes: not an eigenvector
    # the fit alone already misses it by 0.75 % (mode 3's wavenumber does not follow mode 1);
    # with a looser fit tolerance the orthogonality check names the pair
    with pytest.raises(InvalidModelError, match="modes 1 and 3 .*not mass-orthogonal"):
        _ava_table(phi=phi, dphi=None, fit_tolerance=0.05)
    # the same table is accepted when the check is switched off (a 3-D model's track line)
    _ava_table(phi=phi, dphi=None, check_orthogonality=False, fit_tolerance=0.05)


def test_a_table_the_representation_cannot_follow_is_refused():
    """Shape columns of one mode shuffled: the residual names the mode and the station."""
    fe = fe_export.ava_fe_modes()
    phi = fe.w.copy()
    phi[1] = np.random.default_rng(1).permutation(phi[1])
    with pytest.raises(InvalidModelError, match=r"mode 2 .* off by .* at x ="):
        _ava_table(phi=phi, dphi=None, check_orthogonality=False)


def test_file_errors(tmp_path):
    from modal_tbi.bridges.catalogue import BRIDGE_DIR

    header = (BRIDGE_DIR / "ava-fe.toml").read_text()
    (tmp_path / "a.csv").write_text((BRIDGE_DIR / "ava-fe.csv").read_text())
    no_unit = header.replace('length_unit = "m"\n', "").replace('"ava-fe.csv"', '"a.csv"')
    (tmp_path / "a.toml").write_text(no_unit)
    with pytest.raises(DataFileError, match="length_unit"):
        mt.load_bridge(tmp_path / "a.toml")
    (tmp_path / "b.toml").write_text(header.replace('"ava-fe.csv"', '"missing.csv"'))
    with pytest.raises(DataFileError, match="file not found"):
        mt.load_bridge(tmp_path / "b.toml")
    (tmp_path / "c.csv").write_text("s,phi_1\n0,0\n1,1\n")
    (tmp_path / "c.toml").write_text(header.replace('"ava-fe.csv"', '"c.csv"'))
    with pytest.raises(DataFileError, match="first column must be 'x'"):
        mt.load_bridge(tmp_path / "c.toml")
    with pytest.raises(InvalidModelError, match="the table has 6 modes"):
        mt.load_bridge("ava-fe").modes(n_modes=7)


def test_static_lines_and_the_design_check_are_refused_for_a_table(capsys):
    """A modal table has no statics: load_effects and the design check refuse it with one line
    naming the bridge (exit code 2 at the command line); sweeps and modes run."""
    from modal_tbi.cli import main

    with pytest.raises(InvalidModelError, match="ava-fe.*static lines"):
        mt.load_effects("ava-fe", "HSLM-A1", [200.0 * KMH])
    assert main(["check", "ava-fe", "--line-speed", "200"]) == 2
    err = capsys.readouterr().err
    assert "bridge='ava-fe'" in err and "modal table" in err and len(err.strip().splitlines()) == 1
    assert main(["modes", "ava-fe"]) == 0


def _jumps_at(ms, x_node, order):
    """|left - right| limit of the order-th derivative of every mode at an inner node (from the
    two segments' own expansions)."""
    from modal_tbi.modes.table import basis

    s = int(np.searchsorted(ms.nodes, x_node)) - 1
    ell = np.diff(ms.nodes)
    out = []
    for n in range(ms.n_modes):
        left = basis(ms.beta[n, s], np.array([ell[s]]), ell[s], order)[0] @ ms.coeffs[n, s]
        right = (
            basis(ms.beta[n, s + 1], np.array([0.0]), ell[s + 1], order)[0] @ ms.coeffs[n, s + 1]
        )
        out.append(abs(left - right) / np.max(np.abs(ms.phi(np.linspace(0, ms.span, 401))[n])))
    return np.array(out) * ms.span**order


def test_noisy_tables_stay_continuous_where_the_deck_is():
    """FE output carries rounding: with 1e-4 noise on the shapes the representation still has
    phi and phi' continuous at the inner supports of a continuous deck and phi'' (EI phi'',
    uniform EI) at the breakpoints of the portal frame, to rounding (1e-9; an unconstrained fit
    would jump by about the noise)."""
    rng = np.random.default_rng(7)
    ref = mt.load_bridge("sbd-three-span")
    ms = ref.modes()
    x = np.linspace(0.0, ref.span, 115)
    noisy = ms.phi(x) + 1e-4 * rng.standard_normal((ms.n_modes, x.size))
    table = mt.ModalTable(x=x, phi=noisy, frequencies=ms.f, modal_mass=ms.modal_mass,
                          damping_ratio=0.01, supports=tuple(ref.support_positions))  # fmt: skip
    for xb in ref.support_positions[1:-1]:
        for order in (0, 1):
            assert np.all(_jumps_at(table.modes(), xb, order) < 1e-9), (xb, order)
    fe = fe_export.ava_fe_modes()
    phi = fe.w * (1 + 1e-4 * rng.standard_normal(fe.w.shape))
    t = _ava_table(phi=phi, dphi=None, fit_tolerance=0.01)
    for xb in (0.1, 6.4):
        for order in (0, 1, 2):
            assert np.all(_jumps_at(t.modes(), xb, order) < 1e-9), (xb, order)


def test_geometry_from_a_table_in_track_coordinates():
    """Stations and supports in the FE model's track coordinate (here from 100 m on): the deck
    starts at the first station, supports and spans are relative to it, and the default output
    points (every midspan) give the closed-form deck's sweep."""
    ref = mt.load_bridge("sbd-three-span")
    ms = ref.modes()
    x = np.linspace(0.0, ref.span, 115)
    table = mt.ModalTable(x=x + 100.0, phi=ms.phi(x), frequencies=ms.f, modal_mass=ms.modal_mass,
                          damping_ratio=0.01, supports=tuple(ref.support_positions + 100.0))  # fmt: skip
    np.testing.assert_allclose(table.support_positions, ref.support_positions, atol=1e-12)
    np.testing.assert_allclose(table.spans, ref.spans, rtol=1e-12)
    assert table.span == pytest.approx(ref.span)
    ra = mt.sweep(table, "ICE2", V[::4]).results["MF"]
    rb = mt.sweep(ref, "ICE2", V[::4]).results["MF"]
    np.testing.assert_allclose(ra.acceleration, rb.acceleration, rtol=1e-4)


def test_en_mode_rule_counts_the_table_modes():
    """Modes by f <= fmax of the tabulated frequencies, exactly at the boundary; the EN rule
    max(30 Hz, 1.5 f1, f3) gives the 3 modes of ava-fe (f4 = 69 Hz), a 100 Hz cut-off 4."""
    t = mt.load_bridge("ava-fe")
    f3 = float(t.frequencies[2])
    assert t.frequencies_below(f3) == 3 and t.frequencies_below(f3 * (1 - 1e-9)) == 2
    assert t.modes().n_modes == 3 and t.modes(fmax=100.0).n_modes == 4


def test_mass_normalised_header_and_field_types(tmp_path):
    """mass_normalised = true: shapes scaled to 1 kg (here the FE vectors divided by the square
    root of their generalised mass) give the same bridge; a field of the wrong type is named."""
    fe = fe_export.ava_fe_modes()
    from modal_tbi.bridges.catalogue import BRIDGE_DIR

    header = (BRIDGE_DIR / "ava-fe.toml").read_text().splitlines()
    kept = [ln for ln in header if not ln.startswith(("modal_mass_kg", "modes_file"))]
    scale = np.sqrt(fe.generalized_mass)[:, None]
    np.savez(tmp_path / "n.npz", x=fe.x, phi=fe.w / scale, dphi=fe.theta / scale)
    text = "\n".join(kept + ['modes_file = "n.npz"', "mass_normalised = true"]) + "\n"
    (tmp_path / "n.toml").write_text(text)
    a = mt.load_bridge(tmp_path / "n.toml").modes()
    b = mt.load_bridge("ava-fe").modes()
    np.testing.assert_allclose(a.modal_mass, b.modal_mass, rtol=1e-8)
    (tmp_path / "w.toml").write_text(
        text.replace("mass_normalised = true", 'mass_normalised = "yes"')
    )
    with pytest.raises(
        DataFileError, match="mass_normalised.* is not true or false: write true or false"
    ):
        mt.load_bridge(tmp_path / "w.toml")


def test_a_table_ending_below_the_en_cut_off_warns():
    """Only the 3 lowest FE modes exported (f3 = 22.1 Hz): the EN 1991-2 cut-off is 30 Hz, so
    the default sweep warns that modes above the table are missing (and records it)."""
    fe = fe_export.ava_fe_modes()
    short = _ava_table(
        phi=fe.w[:3], dphi=fe.theta[:3], frequencies=fe.f[:3], modal_mass=fe.generalized_mass[:3]
    )
    with pytest.warns(mt.analysis.AccuracyWarning, match="table ends at 22.09 Hz.*30 Hz"):
        r = mt.sweep(short, "ICE2", V[:3])
    assert any("table ends at" in w["message"] for w in r.info.extra["warnings"])
    full = mt.load_bridge("ava-fe")  # 6 modes up to 253 Hz: no such warning
    with warnings.catch_warnings():
        warnings.simplefilter("error", mt.analysis.AccuracyWarning)
        mt.sweep(full, "ICE2", V[:3])
