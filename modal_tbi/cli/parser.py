"""The argument parser of ``modal-tbi``: sub-commands map one-to-one to API functions.

Flags and sub-command names are a contract with users' scripts: add, never rename.
"""

from __future__ import annotations

import argparse
import math

from .._version import __version__
from ..analysis.options import MAX_WORKERS, TBI_METHODS
from ..analysis.speeds import FREIGHT_SPEED_BAND_KMH
from ..codes.erri_d214 import SPEED_BAND_KMH
from ..errors import InvalidModelError
from ..excitation.io import SPECTRA
from ..excitation.track import DEFAULT_LEAD_IN
from ..modes.approach import DEFAULT_APPROACH_LENGTH, check_approach_length
from ..solvers.vehicle_models import MODELS
from ..studies.damping_fit import CRITERIA
from . import warmup

#: the ERRI D214 band as the default speed text of the damping studies [km/h]
_ERRI_BAND = f"{SPEED_BAND_KMH[0]:g}:{SPEED_BAND_KMH[1]:g}:1"
_FREIGHT_BAND = "{:g}:{:g}:1".format(*FREIGHT_SPEED_BAND_KMH)


class _HelpFormatter(argparse.HelpFormatter):
    """Shows every option's default value in ``--help`` (unless its help text already says it,
    or there is none to show: no default, a flag that is off)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            default is None
            or default is False
            or default is argparse.SUPPRESS
            or "default" in text
            or not action.option_strings
        ):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # one line, exit code 2
        self.exit(2, f"modal-tbi: error: {message} (see {self.prog} --help)\n")


def _positive_int(text: str) -> int:
    """argparse type: a whole number >= 1 (worker processes, counts)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a whole number: give a number >= 1, e.g. 2"
        ) from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: give a whole number >= 1, e.g. 2")
    return value


def _workers(text: str) -> int:
    """argparse type of --workers: 1 ... MAX_WORKERS processes."""
    n = _positive_int(text)
    if n > MAX_WORKERS:
        raise argparse.ArgumentTypeError(
            f"{text!r} is more than {MAX_WORKERS} local processes: give fewer, or use --scheduler"
        )
    return n


def _address(text: str) -> str:
    """argparse type of --scheduler: a dask address such as tcp://HOST:PORT."""
    t = text.strip()
    if not t or any(c.isspace() for c in t) or (":" not in t):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a scheduler address: give it as tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786"
        )
    return t


def _mode_args(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--n-modes", type=int, help="number of modes (default: EN 1991-2 rule)")
    g.add_argument("--fmax", type=float, help="mode cut-off [Hz] (default: max(30 Hz, 1.5 f1, f3))")


def _approach_length(text: str) -> float:
    """argparse type of --approach-length: a length >= 0 [m]."""
    try:
        return check_approach_length(text)
    except InvalidModelError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a length >= 0 in m: give e.g. 0.845 (the default), or 0 for no "
            "approach (the wheel path jumps onto the deck)"
        ) from None


def _approach_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--approach-length",
        type=_approach_length,
        default=DEFAULT_APPROACH_LENGTH,
        metavar="M",
        help="decks whose ends move (portal frames, spring supports): characteristic length of "
        "the track approach carrying the wheels onto the deck [m] (rails on an elastic "
        "foundation; default %(default).3f m from two 60E1 rails on an assumed 100 MN/m^2); "
        "0: the wheel path jumps onto the deck; with --rail-bending the rails' length on "
        "every deck (> 0)",
    )


def _worker_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=_workers, default=None, help="local worker processes (>= 1)")
    p.add_argument(
        "--scheduler", metavar="ADDRESS", type=_address, help="dask.distributed scheduler address"
    )


def _damping_points_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--delta-zeta", type=float, default=0.0, metavar="PCT", help="additional damping [%%]"
    )
    p.add_argument("--points", metavar="X1,X2,...", help="output points [m] (default: midspan)")


def _analysis_args(p: argparse.ArgumentParser) -> None:
    _mode_args(p)
    _approach_arg(p)
    _damping_points_args(p)
    p.add_argument(
        "--deck-max",
        action="store_true",
        help="maximum over a 51-point grid along the deck and where it is (sweep: the "
        "deck maximum only, moving-force points far below it are not searched; per-point "
        "maxima with --points)",
    )
    p.add_argument(
        "--out", metavar="FILE", help="write results (.json, .csv, .npz; sweep also .nc)"
    )
    p.add_argument("--plot", metavar="PNG", help="write a figure")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--force", action="store_true", help="overwrite existing --out/--plot files")
    p.add_argument(
        "--no-convective",
        action="store_true",
        help="interaction models: drop the convective terms v phi', v^2 phi'' of the wheel motion",
    )
    p.add_argument(
        "--no-sim-wheel-mass",
        action="store_true",
        help="SIM: neglect the wheelset mass (as ERRI D214 did)",
    )
    p.add_argument(
        "--steps-per-period",
        type=float,
        default=10.0,
        help="interaction models: fixed steps per period of the highest frequency",
    )
    _profile_args(p)


def _lead_in(text: str) -> float:
    """argparse type of --lead-in: a length > 0 [m]."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a length > 0 in m: give e.g. {DEFAULT_LEAD_IN:g} (the default)"
        )
    return value


def _profile_args(p: argparse.ArgumentParser, profile: bool = True) -> None:
    if profile:
        p.add_argument(
            "--profile",
            metavar="FILE",
            help="interaction models: track profile the wheels follow (.toml: sinusoid, dip, "
            "step, random; .csv: x_m,r_m[,dr,d2r]); default smooth track",
        )
    if profile:
        p.add_argument(
            "--contact-stiffness",
            type=float,
            metavar="N_PER_M",
            help="interaction models: linear wheel-rail spring per axle [N/m] instead of "
            "wheels kept on the rail (e.g. 2.6e9: Hertz at 170 kN); default none",
        )
    p.add_argument(
        "--rail-bending",
        action="store_true",
        help="run the wheels on the rails bending over the deck ends (beam of the approach "
        "length on an elastic layer): no kink in the wheel path, the axle loads spread; use it "
        "with --contact-stiffness",
    )
    p.add_argument(
        "--lead-in",
        type=_lead_in,
        default=None,
        metavar="M",
        help=f"track run over the profile ahead of the deck [m] (default {DEFAULT_LEAD_IN:g})",
    )


def _probability(text: str) -> float:
    """argparse type of --fractile / --confidence: 0 < p < 1."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a probability: give e.g. 0.95")
    return value


def _monte_carlo_command(sub) -> None:
    p = sub.add_parser(
        "monte-carlo", help="peak statistics over random track profiles (irregularities)"
    )
    p.add_argument("bridge", help="catalogue name or bridge TOML file")
    p.add_argument("train", help="catalogue name, regular:N,d,P, or train TOML/CSV file")
    p.add_argument("--speeds", required=True, metavar="START:STOP:STEP", help="speeds [km/h]")
    p.add_argument("--model", default="SIM", help="interaction model (MM, QC, SIM, RB1, RB2)")
    p.add_argument(
        "--spectrum",
        default="german-low",
        choices=list(SPECTRA),
        help="vertical track spectrum (German high-speed low/high disturbance, FRA classes)",
    )
    p.add_argument(
        "--realisations", type=_positive_int, default=20, help="number of random profiles"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the profiles (>= 0)")
    p.add_argument(
        "--wavelengths",
        default="1,80",
        metavar="MIN,MAX",
        help="wavelength band of the profiles [m]",
    )
    p.add_argument("--n-waves", type=_positive_int, default=1000, help="cosines per profile")
    _profile_args(p, profile=False)
    _approach_arg(p)
    p.add_argument(
        "--contact-stiffness",
        type=float,
        metavar="N_PER_M",
        help="linear wheel-rail spring per axle [N/m] instead of wheels kept on the rail "
        "(with --rail-bending; without it use --steps-per-period 80 or more: see the README)",
    )
    p.add_argument(
        "--fractile", type=_probability, default=0.95, help="fractile reported per speed"
    )
    p.add_argument("--confidence", type=_probability, default=0.95, help="level of the intervals")
    p.add_argument(
        "--maintenance",
        choices=["careful", "standard"],
        default="careful",
        help="EN 1991-2 Annex C comparison: phi''/2 (careful) or phi'' (standard)",
    )
    _mode_args(p)
    _damping_points_args(p)
    p.add_argument(
        "--steps-per-period",
        type=float,
        default=10.0,
        help="fixed steps per period of the highest frequency",
    )
    _worker_args(p)
    p.add_argument(
        "--checkpoint",
        metavar="FILE",
        help="JSON-lines checkpoint: an interrupted run resumes from it",
    )
    p.add_argument("--out", metavar="FILE", help="write the result (.json, .npz)")
    p.add_argument("--plot", metavar="PNG", help="write the band of the peaks over speed")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--force", action="store_true", help="overwrite existing --out/--plot files")
    _quiet_arg(p)


def _listing_commands(sub) -> None:
    p = sub.add_parser("bridges", help="list the catalogue bridges")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p = sub.add_parser("trains", help="list the catalogue trains")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--sources", action="store_true", help="print the source of every train")
    p = sub.add_parser("modes", help="natural frequencies and modal masses of a bridge")
    p.add_argument("bridge", help="catalogue name or bridge TOML file")
    _mode_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--plot", metavar="PNG", help="write a figure of the mode shapes")
    p.add_argument("--force", action="store_true", help="overwrite an existing --plot file")


def _analysis_commands(sub) -> None:
    p = sub.add_parser("run", help="one passage at one speed (time history)")
    p.add_argument("bridge", help="catalogue name or bridge TOML file")
    p.add_argument("train", help="catalogue name, regular:N,d,P, or train TOML/CSV file")
    p.add_argument("--speed", type=float, required=True, metavar="KMH", help="speed [km/h]")
    p.add_argument("--model", default="MF", help=f"vehicle model: {', '.join(MODELS)}")
    p.add_argument(
        "--method",
        default="fixed-step",
        choices=list(TBI_METHODS),
        help="interaction models: fast fixed-step path or the solve_ivp reference",
    )
    p.add_argument(
        "--unilateral",
        action="store_true",
        help="with --contact-stiffness and --method ivp: wheels lift off and land (events) "
        "instead of a spring that can pull",
    )
    _analysis_args(p)

    p = sub.add_parser("sweep", help="peak response over a range of speeds")
    p.add_argument("bridge", help="catalogue name or bridge TOML file")
    p.add_argument("train", help="catalogue name, regular:N,d,P, or train TOML/CSV file")
    p.add_argument("--speeds", required=True, metavar="START:STOP:STEP", help="speeds [km/h]")
    p.add_argument(
        "--models", default="MF", help=f"comma-separated vehicle models: {','.join(MODELS)}"
    )
    p.add_argument(
        "--refine",
        action="store_true",
        help="locate every local maximum between the grid speeds (to 0.01 km/h or 1e-4): the "
        "peaks and critical speeds reported are then the refined ones",
    )
    _analysis_args(p)


def _study_commands(sub) -> None:
    p = sub.add_parser(
        "fit-damping", help="additional damping for which MF reproduces an interaction model"
    )
    p.add_argument("bridge", help="catalogue name or bridge TOML file")
    p.add_argument("train", help="catalogue name, regular:N,d,P, or train TOML/CSV file")
    p.add_argument("--model", default="SIM", help="interaction model (SIM, RB2, ...)")
    p.add_argument(
        "--speeds",
        default=None,
        metavar="START:STOP:STEP",
        help=f"band [km/h]; default {_ERRI_BAND}, {_FREIGHT_BAND} for freight trains",
    )
    p.add_argument(
        "--criterion",
        default="highest-peak",
        choices=list(CRITERIA),
        help="ERRI D214 highest peak (default), one value per resonance order, or least squares",
    )
    _no_refine_arg(p)
    _mode_args(p)
    _approach_arg(p)
    p.add_argument(
        "--out", metavar="FILE", help="write the fit (.json: the --json document; .csv: per speed)"
    )
    p.add_argument("--plot", metavar="PNG", help="write a figure of the fitted envelopes")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--force", action="store_true", help="overwrite existing --out/--plot files")

    p = sub.add_parser("screen", help="two-level factorial screening of a train-bridge system")
    p.add_argument("design", help="design TOML file (see README)")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--plot", metavar="PNG", help="write the half-normal plot of the effects")
    p.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        type=_address,
        help="run on this dask.distributed scheduler (a 'scheduler' key in the design file is "
        "used only when given here: dask exchanges pickled data)",
    )
    _quiet_arg(p)


def _batch_command(sub, name: str, helptext: str):
    """The options shared by the bridge-family batches (damping-curve, span-sweep)."""
    p = sub.add_parser(name, help=helptext)
    p.add_argument("--spans", default="5:30:5", metavar="START:STOP:STEP", help="spans [m]")
    p.add_argument(
        "--speeds",
        default=None,
        metavar="START:STOP:STEP",
        help=f"band [km/h]; default {_ERRI_BAND}, {_FREIGHT_BAND} for freight trains",
    )
    p.add_argument(
        "--bridge-type",
        default="prestressed-concrete",
        help="EN 1991-2 damping class: steel-composite, prestressed-concrete, reinforced-concrete",
    )
    p.add_argument(
        "--kind",
        default="simply-supported",
        choices=["simply-supported", "continuous", "series"],
        help="bridges of the family: simply supported, continuous beams of --n-spans equal "
        "spans, or series of --n-spans identical decks",
    )
    p.add_argument(
        "--n-spans",
        type=_positive_int,
        default=3,
        help="spans (decks) of a continuous beam (series)",
    )
    _worker_args(p)
    p.add_argument("--out", metavar="FILE", help="write the table (.csv, .json, .nc)")
    p.add_argument("--plot", metavar="PNG", help="write a figure")
    p.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    p.add_argument("--force", action="store_true", help="overwrite existing --out/--plot files")
    _quiet_arg(p)
    return p


def _no_refine_arg(p) -> None:
    p.add_argument(
        "--no-refine",
        action="store_true",
        help="match and report the peaks of the speed grid (default: refined between the "
        "grid speeds)",
    )


def _quiet_arg(p) -> None:
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar (one is shown on a terminal when tqdm is installed)",
    )


def _batch_commands(sub) -> None:
    p = _batch_command(
        sub, "damping-curve", "regenerate the additional-damping curve over a bridge family"
    )
    p.add_argument(
        "--trains",
        default="ICE2",
        help="comma-separated trains with vehicle data (a regular:N,d,P or "
        "freight:WAGON,N[,LOCO] keeps its own commas)",
    )
    p.add_argument(
        "--model", default="SIM", help="interaction model (SIM, RB2; RB1 or QC for freight)"
    )
    p.add_argument(
        "--criterion", default="highest-peak", choices=list(CRITERIA), help="fit criterion"
    )
    p.add_argument(
        "--frequencies", type=_positive_int, default=3, help="first frequencies per span"
    )
    p.add_argument("--masses", default="10000,20000", help="masses per length [kg/m]")
    _no_refine_arg(p)
    p = _batch_command(sub, "span-sweep", "peak response per span and model (ERRI style)")
    p.add_argument("--train", default="ICE2", help="catalogue train or train file")
    p.add_argument("--models", default="MF,SIM", help="comma-separated vehicle models")
    p.add_argument("--mass", type=float, default=15000.0, help="mass per length [kg/m]")


def _check_command(sub) -> None:
    p = sub.add_parser(
        "check", help="EN 1991-2 / EN 1990 A2 dynamic design check (one command, a report)"
    )
    p.add_argument("bridge", help="catalogue name or bridge TOML file")
    p.add_argument(
        "--line-speed", type=float, required=True, metavar="KMH", help="maximum line speed [km/h]"
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--ballasted",
        dest="track",
        action="store_const",
        const="ballasted",
        help="ballasted track: deck acceleration limit 3.5 m/s^2 (the default)",
    )
    g.add_argument(
        "--direct-fastening",
        dest="track",
        action="store_const",
        const="direct-fastening",
        help="direct-fastened track: limit 5 m/s^2",
    )
    p.set_defaults(track="ballasted")
    p.add_argument(
        "--trains",
        metavar="T1,T2,...",
        help="real trains besides the HSLM (catalogue names or files)",
    )
    p.add_argument(
        "--tbi",
        metavar="MODELS",
        help="interaction models for the real trains with vehicle data, e.g. RB2",
    )
    p.add_argument(
        "--load-models", metavar="HSLM-A,HSLM-B", help="override the Table 6.4 selection"
    )
    _check_design_args(p)
    _check_output_args(p)


def _check_design_args(p) -> None:
    """The check's design inputs (damping, variants, flow-chart inputs, load options)."""
    p.add_argument(
        "--bridge-type",
        help="Table 6.6 damping: steel-composite, prestressed-concrete or reinforced-concrete "
        "(default: the bridge's own damping)",
    )
    p.add_argument(
        "--maintenance",
        choices=["careful", "standard"],
        default="careful",
        help="track maintenance: Phi2 with phi''/2, or Phi3 with phi''",
    )
    p.add_argument(
        "--delta-zeta",
        type=float,
        metavar="PCT",
        help="additional damping of the moving-force runs [%%] (default: eq. 6.13 for a "
        "simply supported span)",
    )
    p.add_argument(
        "--fit-delta-zeta",
        metavar="MODEL",
        help="fit Delta zeta of the moving-force runs against this interaction model (e.g. "
        "SIM) with the first of --trains that has vehicle data",
    )
    p.add_argument(
        "--mass-factors", default="1", metavar="F1,F2", help="deck mass variants, e.g. 0.9,1.1"
    )
    p.add_argument(
        "--stiffness-factors", default="1", metavar="F1,F2", help="EI variants, e.g. 1.0,1.2"
    )
    p.add_argument(
        "--sections",
        metavar="X1,X2",
        help="sections for moments and deflections [m] (default: midspan)",
    )
    p.add_argument(
        "--torsion-frequency", type=float, metavar="HZ", help="first torsional frequency [Hz]"
    )
    p.add_argument(
        "--annex-f-limit",
        type=float,
        metavar="M",
        help="(v/n0)_lim read from EN 1991-2 Annex F Table F.1/F.2 [m] (without it the flow "
        "chart requires a dynamic analysis)",
    )
    p.add_argument(
        "--determinant-length", type=float, metavar="M", help="L_Phi [m] (default: Table 6.2)"
    )
    p.add_argument(
        "--force-dynamic", action="store_true", help="run the dynamic analysis even if not required"
    )
    p.add_argument(
        "--sleepers",
        type=float,
        nargs="?",
        const=0.6,
        metavar="A",
        help="spread each axle load over three sleepers at spacing A [m] (default 0.6)",
    )
    p.add_argument("--alpha", type=float, default=1.0, help="LM71 classification factor")
    p.add_argument(
        "--comfort",
        choices=["very good", "good", "acceptable"],
        default="very good",
        help="comfort level (b_v 1.0 / 1.3 / 2.0 m/s^2)",
    )
    p.add_argument("--speed-step", type=float, default=1.0, metavar="KMH", help="speed step [km/h]")
    p.add_argument(
        "--v-min",
        type=float,
        default=144.0,
        metavar="KMH",
        help="lowest check speed [km/h] (EN 1991-2 6.4.6.2: 40 m/s = 144 km/h)",
    )
    p.add_argument(
        "--end-rotation-limit", type=float, metavar="RAD", help="end rotation limit [rad]"
    )


def _check_output_args(p) -> None:
    p.add_argument(
        "--no-refine", action="store_true", help="do not refine the maxima between grid speeds"
    )
    p.add_argument("--workers", type=_workers, help="parallel workers of the sweeps")
    p.add_argument("--report", metavar="HTML", help="write the report (one self-contained .html)")
    p.add_argument("--out", metavar="JSON", help="write the JSON document to a file")
    p.add_argument("--json", action="store_true", help="print the JSON document on stdout")
    p.add_argument("--force", action="store_true", help="overwrite existing --report/--out files")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (sub-commands map one-to-one to API functions)."""
    ap = _Parser(
        prog="modal-tbi", description="Railway bridge dynamics under trains (modal superposition)."
    )
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    ap.add_argument("--version", action="version", version=f"modal-tbi {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _listing_commands(sub)
    _analysis_commands(sub)
    _study_commands(sub)
    _batch_commands(sub)
    _check_command(sub)
    _monte_carlo_command(sub)
    warmup.add_command(sub)
    return ap
