"""The old module paths stay importable and give the very objects of their new homes
(contract of issue 8: users' scripts and notebooks that import them keep working)."""

from __future__ import annotations

import importlib

import pytest

import modal_tbi

# old path -> (name, new module) for one representative public name each, and the full
# public list each old module had before the split (names users may have imported)
MOVED = {
    "modal_tbi.eurocode": (
        "modal_tbi.codes.en1991_2",
        [
            "ACC_LIMIT_BALLASTED",
            "ACC_LIMIT_DIRECT_FASTENED",
            "additional_damping_percent",
            "check_speeds",
            "first_frequency_limits_hz",
            "lower_bound_damping_percent",
            "max_check_speed",
            "mode_cutoff_hz",
        ],
    ),
    "modal_tbi.damping": (
        "modal_tbi.studies.damping_fit",
        [
            "CRITERIA",
            "DampingFit",
            "ResonanceFit",
            "characteristic_length",
            "fit_additional_damping",
        ],
    ),
    "modal_tbi.curve": (
        "modal_tbi.studies.damping_curve",
        [
            "CurveResult",
            "FIELDS",
            "bridge_family",
            "damping_curve",
            "dimensionless",
            "fit_definitions",
            "run_tasks",
            "span_sweep",
        ],
    ),
    "modal_tbi.screening": (
        "modal_tbi.studies.factorial",
        [
            "Factor",
            "FractionalDesign",
            "Lenth",
            "ScreeningResult",
            "effect_columns",
            "estimate_effects",
            "fractional_factorial",
            "full_factorial",
            "half_normal_scores",
            "lenth",
            "predict",
            "screen",
            "screen_from_toml",
        ],
    ),
    "modal_tbi.vehicles": (
        "modal_tbi.solvers.interaction.vehicles",
        [
            "TBI_MODELS",
            "TWO_LAYER_FIELDS",
            "VehicleSystem",
            "build_vehicle_system",
            "rb2_car_frequencies",
        ],
    ),
    "modal_tbi.interaction": ("modal_tbi.solvers.interaction", ["CoupledProblem", "TBIPeaks"]),
    "modal_tbi.moving_forces": (
        "modal_tbi.solvers.moving_forces",
        [
            "Events",
            "ModalSolution",
            "PeakSearch",
            "build_events",
            "peaks",
            "solve_modal",
            "time_history",
        ],
    ),
}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_paths_export_their_names(old):
    """Every public name of the old module is still there."""
    mod = importlib.import_module(old)
    _, names = MOVED[old]
    missing = [n for n in names if not hasattr(mod, n)]
    assert not missing, f"{old} lost {missing}"


def test_old_paths_are_the_new_objects():
    """The shims re-export, they do not copy: the same function objects."""
    from modal_tbi import curve, damping, eurocode, moving_forces, screening, vehicles
    from modal_tbi.codes import en1991_2
    from modal_tbi.solvers import load_models
    from modal_tbi.solvers import moving_forces as mf
    from modal_tbi.stats import doe
    from modal_tbi.studies import damping_curve, damping_fit, factorial

    assert eurocode.additional_damping_percent is en1991_2.additional_damping_percent
    assert damping.fit_additional_damping is damping_fit.fit_additional_damping
    assert curve.damping_curve is damping_curve.damping_curve
    assert screening.lenth is doe.lenth and screening.screen is factorial.screen
    assert vehicles.build_vehicle_system is load_models.build_vehicle_system
    assert moving_forces.solve_modal is mf.solve_modal


def test_public_api_unchanged():
    """`modal_tbi.__all__` keeps every name of the first wave (a contract)."""
    names = {
        "DampingFit", "fit_additional_damping", "DataFileError", "InvalidModelError",
        "ModalTBIError", "ModeSet", "Peak", "RunInfo", "SimplySupportedBeam", "SolverError",
        "SpringSupportedBeam", "Support", "SweepResult", "TimeResponse", "Train", "TrainSet",
        "UnknownNameError", "Vehicle", "VehicleData", "__version__", "hslm_a", "hslm_a_set",
        "ice2", "list_bridges", "list_trains", "load_bridge", "load_train", "regular_train",
        "simulate", "sweep",
    }  # fmt: skip
    assert names <= set(modal_tbi.__all__)
    for n in names:
        assert hasattr(modal_tbi, n), n
