"""A bridge defined by mode shapes tabulated along the track line (FE-imported): `ModalTable`.

The table holds stations x and, for every mode, its frequency, the shape at the stations (and
optionally the slope) and the modal mass of the shape as tabulated (or ``mass_normalised``:
1 kg).  `modal_tbi.modes.table.fit_table` represents it as a `ModeSet` in the exact
Euler–Bernoulli segment basis, so every analysis of the package (the exact MF solver, every
interaction model, sweeps, the Δζ fit) runs on it unchanged.

Checks (each a one-line error naming the value and the fix): stations ascending and distinct,
no NaN, at least three modes with ascending positive frequencies, supports and breakpoints on
the deck, each mode's worst station residual of the representation below `fit_tolerance`,
no two shapes alike (MAC between different modes below `MAX_MAC`), and, when the mass per
length is given, mass orthogonality along the track line (worst normalised off-diagonal mass
below `MAX_CROSS_MASS`) and track-line modal masses not above the stated ones (shapes
normalised as declared).

The file layout (TOML header + CSV or NPZ table) is read by `modal_table_from_toml`.
"""

from __future__ import annotations

import functools
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .._toml import flag, read_bytes, read_text, short_repr, typed, unknown_keys
from .._validate import fraction
from ..errors import DataFileError, InvalidModelError, bad_value
from ..modes import ModeSet
from ..modes.table import FitReport, fit_table
from .beams import ModalBridge

#: default largest station residual of the representation, relative to max |phi_n|
FIT_TOLERANCE = 0.005
#: largest MAC between two different tabulated modes (above: the same shape twice)
MAX_MAC = 0.9
#: largest |M_mn| / sqrt(M_mm M_nn) between different modes along the track line when the
#: mass per length is given (beam-like FE models give ~1e-5; a 3-D model whose track line
#: does not carry the whole modal mass may not be orthogonal there: check_orthogonality=False)
MAX_CROSS_MASS = 0.05
#: the track-line modal mass may exceed the stated modal mass by this fraction at most
MASS_EXCESS = 0.05


def _array(name: str, value, ndim: int) -> np.ndarray:
    try:
        a = np.array(value, dtype=float, ndmin=ndim)
    except (TypeError, ValueError):
        raise bad_value(name, short_repr(value), "give numbers") from None
    if a.ndim != ndim:
        raise bad_value(name, f"shape {a.shape}", f"give a {ndim}-D array of numbers")
    if np.any(np.isnan(a)):
        idx = tuple(int(i) for i in np.argwhere(np.isnan(a))[0])
        raise bad_value(name, f"NaN at index {idx}", "give a number at every station")
    return a


def _per_segment(name: str, value, n_seg: int) -> np.ndarray | None:
    if value is None:
        return None
    a = np.broadcast_to(_array(name, value, 1), (n_seg,)) if np.size(value) == 1 else None
    if a is None:
        a = _array(name, value, 1)
        if a.size != n_seg:
            raise bad_value(
                name, f"{a.size} values", f"give one value or one per segment ({n_seg})"
            )
    if np.any(~np.isfinite(a)) or np.any(a <= 0):
        raise bad_value(name, short_repr(a.tolist()), "give positive, finite numbers (SI units)")
    return np.array(a, dtype=float)


@dataclass(frozen=True, eq=False)
class ModalTable(ModalBridge):
    """Bridge given by tabulated modes (e.g. exported from an FE program).

    Parameters
    ----------
    x : (n_x,) stations along the track line [m], ascending; the deck runs from the first to
        the last station.
    phi : (n_modes, n_x) shapes at the stations (any scale; see `modal_mass`).
    frequencies : (n_modes,) natural frequencies [Hz], ascending, at least three.
    modal_mass : (n_modes,) modal masses of the shapes as tabulated [kg]; ``None`` with
        ``mass_normalised=True`` (shapes scaled to 1 kg).
    damping_ratio : modal damping ratio of every mode [-] (fraction, 0.01 = 1 %).
    damping_per_mode : (n_modes,), optional: one ratio per mode instead [-].
    supports : support positions along the track [m] (the same origin as `x`), at least the
        deck ends; segments run between supports and `breakpoints`.
    breakpoints : inner positions where the section changes [m] (bending moment continuous).
    dphi : (n_modes, n_x), optional slopes d phi/dx at the stations [1/m] (FE rotations).
    EI, mass_per_length : one value or one per segment [N m^2], [kg/m], optional: with both,
        each segment's basis uses its own sqrt(EI/mu); EI gives internal forces.
    fit_tolerance : largest station residual of the representation (relative).
    check_orthogonality : check mass orthogonality along the track when the mass is given.
    """

    x: np.ndarray
    phi: np.ndarray
    frequencies: np.ndarray
    modal_mass: np.ndarray | None = None
    damping_ratio: float = 0.0
    damping_per_mode: np.ndarray | None = None
    supports: tuple[float, ...] = ()
    breakpoints: tuple[float, ...] = ()
    dphi: np.ndarray | None = None
    EI: object = None
    mass_per_length: object = None
    mass_normalised: bool = False
    fit_tolerance: float = FIT_TOLERANCE
    check_orthogonality: bool = True
    name: str = ""
    source: str = field(default="", compare=False)

    if TYPE_CHECKING:  # set in __post_init__ (not a dataclass field; ClassVar keeps it out)
        _zeta: ClassVar[np.ndarray]

    def __post_init__(self) -> None:
        x = _array("x", self.x, 1)
        phi = _array("phi", self.phi, 2)
        f = _array("frequencies", self.frequencies, 1)
        if x.size < 2 or np.any(np.diff(x) <= 0):
            i = int(np.argmax(np.diff(x) <= 0)) + 1 if x.size >= 2 else 0
            raise bad_value(
                "x",
                f"station {i} at {x[i]:g} m" if x.size else "[]",
                "stations must be distinct and ascending along the track: sort the table",
            )
        if phi.shape[1] != x.size:
            raise bad_value("phi", f"shape {phi.shape}", f"give (n_modes, {x.size}) values")
        if f.size != phi.shape[0] or f.size < 3:
            raise bad_value(
                "frequencies",
                f"{f.size} values for {phi.shape[0]} shapes",
                "give one frequency per shape, at least three modes (the EN 1991-2 mode rule "
                "needs f1, f2, f3)",
            )
        if np.any(f <= 0) or np.any(np.diff(f) < 0) or not np.all(np.isfinite(f)):
            raise bad_value(
                "frequencies", short_repr(f.tolist()), "give positive frequencies in Hz, ascending"
            )
        M = self._masses(f.size)
        given = self.damping_ratio if self.damping_per_mode is None else self.damping_per_mode
        try:
            z = np.broadcast_to(np.asarray(given, dtype=float), f.shape).copy()
        except (TypeError, ValueError):
            raise bad_value(
                "damping_ratio",
                short_repr(np.asarray(given).tolist()),
                f"give one value or one per mode ({f.size}), fractions (0.01 = 1 %; in a file: "
                "damping_percent)",
            ) from None
        if np.any(~np.isfinite(z)) or np.any(z < 0) or np.any(z >= 1):
            raise bad_value(
                "damping_ratio",
                short_repr(z.tolist()),
                f"give fractions 0 <= z < 1 (0.01 = 1 %), one value or one per mode ({f.size})",
            )
        object.__setattr__(self, "damping_ratio", float(z[0]))
        dphi = None if self.dphi is None else _array("dphi", self.dphi, 2)
        if dphi is not None and dphi.shape != phi.shape:
            raise bad_value("dphi", f"shape {dphi.shape}", f"give the shape of phi {phi.shape}")
        for key, a in (
            ("x", x),
            ("phi", phi),
            ("frequencies", f),
            ("modal_mass", M),
            ("_zeta", z),
            ("dphi", dphi),
        ):
            object.__setattr__(self, key, a)
        object.__setattr__(self, "supports", self._positions("supports", self.supports))
        object.__setattr__(self, "breakpoints", self._positions("breakpoints", self.breakpoints))
        if len(self.supports) < 1:
            raise bad_value("supports", (), "give the support positions along the track in m")
        self._check_mac()
        _ = self._fitted  # fit (and check) now: a bad table fails where it is given

    def _masses(self, n: int) -> np.ndarray:
        if self.mass_normalised:
            if self.modal_mass is not None:
                raise InvalidModelError(
                    "modal_mass and mass_normalised: give one of them, not both"
                )
            return np.ones(n)
        if self.modal_mass is None:
            raise bad_value(
                "modal_mass",
                None,
                "give the modal mass of each tabulated shape in kg, or mass_normalised=True",
            )
        M = _array("modal_mass", self.modal_mass, 1)
        if M.size != n or np.any(M <= 0) or not np.all(np.isfinite(M)):
            raise bad_value("modal_mass", short_repr(M.tolist()), f"give {n} positive masses in kg")
        return M

    def _positions(self, name: str, values) -> tuple[float, ...]:
        p = _array(name, list(values), 1) if len(values) else np.zeros(0)
        lo, hi = float(self.x[0]), float(self.x[-1])
        tol = 1e-9 * (hi - lo)
        if np.any(p < lo - tol) or np.any(p > hi + tol) or np.any(np.diff(p) <= 0):
            raise bad_value(
                name,
                short_repr(p.tolist()),
                f"give ascending positions on the deck, {lo:g} ... {hi:g} m (the stations' range)",
            )
        return tuple(float(v) for v in np.clip(p, lo, hi))

    def _check_mac(self) -> None:
        w = np.gradient(self.x)  # trapezoid-like weights of the stations
        G = (self.phi * w) @ self.phi.T
        d = np.sqrt(np.diag(G))
        if np.any(d == 0):
            raise bad_value(
                "phi", f"mode {int(np.argmin(d)) + 1}", "a shape is zero at every station"
            )
        i, j, c = _worst_pair(G)
        if c**2 > MAX_MAC:
            raise bad_value(
                "phi",
                f"modes {min(i, j) + 1} and {max(i, j) + 1} (MAC = {c**2:.4f})",
                f"two shapes are alike (MAC above {MAX_MAC:g}): the same mode exported twice? "
                "give each mode once",
            )

    # -- geometry ---------------------------------------------------------------------------

    @property
    def span(self) -> float:
        """Deck length along the track [m]."""
        return float(self.x[-1] - self.x[0])

    @property
    def support_positions(self) -> np.ndarray:
        """Supports measured from the deck start [m]."""
        return np.asarray(self.supports) - float(self.x[0])

    @property
    def spans(self) -> tuple[float, ...]:
        """Lengths between adjacent supports [m] (the deck length with a single support)."""
        s = self.support_positions
        return tuple(np.diff(s)) if s.size > 1 else (self.span,)

    @property
    def nodes(self) -> np.ndarray:
        """Segment ends from the deck start [m]: deck ends, supports and breakpoints."""
        pts = np.concatenate(
            [
                [0.0, self.span],
                self.support_positions,
                np.asarray(self.breakpoints) - float(self.x[0]),
            ]
        )
        pts = np.unique(np.round(pts, 12))
        return pts[np.concatenate([[True], np.diff(pts) > 1e-9 * self.span])]

    @property
    def highest_frequency(self) -> float:
        return float(self.frequencies[-1])

    def with_damping(self, damping_ratio: float) -> ModalTable:
        """Copy with every mode's damping ratio set to `damping_ratio` [-] (the fit is kept)."""
        z = fraction("damping_ratio", damping_ratio, "0.01 for 1 %", "0.01 means 1 %")
        new = object.__new__(ModalTable)
        new.__dict__.update(self.__dict__)
        new.__dict__.update(
            damping_ratio=z, damping_per_mode=None, _zeta=np.full(self._zeta.size, z)
        )
        return new

    # -- modes ------------------------------------------------------------------------------

    def frequencies_below(self, fmax: float) -> int:
        """Number of tabulated modes with f <= fmax [Hz]."""
        return int(np.sum(self.frequencies <= fmax))

    @functools.cached_property
    def _fitted(self) -> tuple[ModeSet, FitReport]:
        modal_mass = self.modal_mass
        assert modal_mass is not None  # set by __post_init__
        nodes = self.nodes
        n_seg = nodes.size - 1
        sup = self.support_positions
        moment = np.array(
            [np.min(np.abs(sup - v)) > 1e-9 * self.span for v in nodes[1:-1]], dtype=bool
        )
        ms, rep = fit_table(
            self.x - self.x[0],
            self.phi,
            2 * math.pi * self.frequencies,
            modal_mass,
            self._zeta,
            nodes,
            moment_nodes=moment,
            dphi=self.dphi,
            EI=_per_segment("EI", self.EI, n_seg),
            mass_per_length=_per_segment("mass_per_length", self.mass_per_length, n_seg),
            label=self.name,
        )
        self._check_fit(rep)
        if self.mass_per_length is not None and self.check_orthogonality:
            _check_mass(ms, modal_mass)
        return ms, rep

    def _check_fit(self, rep: FitReport) -> None:
        n = int(np.argmax(rep.residual))
        if rep.residual[n] > self.fit_tolerance:
            raise bad_value(
                "phi",
                f"mode {n + 1} ({self.frequencies[n]:.4g} Hz) off by {100 * rep.residual[n]:.3g} % "
                f"of its maximum at x = {rep.worst_station[n] + self.x[0]:g} m",
                f"the segment representation misses the table by more than fit_tolerance = "
                f"{self.fit_tolerance:g}: declare breakpoints where the section changes, give EI "
                "and mass per length per segment, or check that station and shape columns match",
            )

    @property
    def fit_report(self) -> FitReport:
        """How closely the representation reproduces the table (`FitReport`)."""
        return self._fitted[1]

    def _modes(self, n: int) -> ModeSet:
        ms = self._fitted[0]
        if n > ms.n_modes:
            raise bad_value(
                "n_modes", n, f"the table has {ms.n_modes} modes: give at most that many"
            )
        return ms.with_damping(self._zeta).subset(n)


def _worst_pair(G: np.ndarray) -> tuple[int, int, float]:
    """The two modes with the largest normalised cross term |G_ij| / sqrt(G_ii G_jj) of a Gram
    matrix (G_ii > 0), and that value."""
    d = np.sqrt(np.diag(G))
    c = np.abs(G) / np.outer(d, d)
    np.fill_diagonal(c, 0.0)
    i, j = np.unravel_index(int(np.argmax(c)), c.shape)
    return int(i), int(j), float(c[i, j])


def _check_mass(ms: ModeSet, stated: np.ndarray) -> None:
    """Mass orthogonality along the track line and modal masses not above the stated ones
    (Gauss-Legendre on every segment, exact to rounding for the smooth fitted shapes)."""
    g, wg = np.polynomial.legendre.leggauss(24)
    pts, wts = [], []
    for s, (a, b) in enumerate(zip(ms.nodes[:-1], ms.nodes[1:], strict=True)):
        n_sub = max(1, int(np.ceil(np.max(ms.beta[:, s]) * (b - a) / math.pi)))
        edges = np.linspace(a, b, n_sub + 1)
        for u, v in zip(edges[:-1], edges[1:], strict=True):
            pts.append(0.5 * (u + v) + 0.5 * (v - u) * g)
            wts.append(0.5 * (v - u) * wg * ms.mass_per_length[s])
    x, w = np.concatenate(pts), np.concatenate(wts)
    x = np.clip(x, 0.0, ms.span)
    ph = ms.phi(x)
    M = (ph * w) @ ph.T
    i, j, cross = _worst_pair(M)
    if cross > MAX_CROSS_MASS:
        raise bad_value(
            "phi",
            f"modes {min(i, j) + 1} and {max(i, j) + 1} (mass cross term {cross:.3g})",
            f"the shapes are not mass-orthogonal along the track line (limit {MAX_CROSS_MASS:g}): "
            "check the export, or set check_orthogonality = false for a 3-D model whose track "
            "line does not carry the modes' whole mass",
        )
    ratio = np.diag(M) / ms.modal_mass
    k = int(np.argmax(ratio))
    if ratio[k] > 1 + MASS_EXCESS:
        raise bad_value(
            "modal_mass",
            f"mode {k + 1}: the track line alone carries {ratio[k]:.3g} x the stated modal mass",
            "the shapes are not normalised as declared: give the modal mass of each shape as "
            "tabulated (or mass_normalised only for shapes scaled to 1 kg)",
        )


# ---------------------------------------------------------------------------------------------
# The file layout: a TOML header (type = "modal-table") and a CSV or NPZ table
# ---------------------------------------------------------------------------------------------

TABLE_KEYS = {
    "name",
    "type",
    "source",
    "modes_file",
    "length_unit",
    "frequencies_hz",
    "modal_mass_kg",
    "mass_normalised",
    "damping_percent",
    "supports_m",
    "breakpoints_m",
    "EI_Nm2",
    "mass_kg_per_m",
    "fit_tolerance",
    "check_orthogonality",
}
_LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}


def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Columns x, phi_1 ... phi_n [, dphi_1 ... dphi_n]; '#' comments; one header line."""
    text = read_text(path, ".csv")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 3:
        raise DataFileError(f"{path}: needs a header line and at least two stations")
    header = [h.strip() for h in lines[0].split(",")]
    try:
        data = np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)
    except ValueError as exc:
        raise DataFileError(f"{path}: a row is not numbers ({exc}): give numbers only") from None
    if data.shape[1] != len(header):
        raise DataFileError(f"{path}: {data.shape[1]} columns but {len(header)} header names")
    return _columns(path, header, data)


def _columns(path, header, data):
    if header[0] != "x":
        raise DataFileError(
            f"{path}: the first column must be 'x' (the stations), not {header[0]!r}"
        )
    phi = [i for i, h in enumerate(header) if h.startswith("phi_")]
    dphi = [i for i, h in enumerate(header) if h.startswith("dphi_")]
    bad = [h for i, h in enumerate(header[1:], 1) if i not in phi + dphi]
    if bad or not phi or (dphi and len(dphi) != len(phi)):
        raise DataFileError(
            f"{path}: columns must be x, phi_1 ... phi_n and optionally dphi_1 ... dphi_n "
            f"(got {header[:6]}{'...' if len(header) > 6 else ''})"
        )
    return data[:, 0], data[:, phi].T, (data[:, dphi].T if dphi else None)


def _read_npz(path: Path):
    raw = read_bytes(path, ".npz")
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (ValueError, OSError) as exc:
        raise DataFileError(f"{path}: is not a readable .npz file ({exc})") from None
    for key in ("x", "phi"):
        if key not in arrays:
            raise DataFileError(f"{path}: array {key!r} is missing (need x, phi, optional dphi)")
    return arrays["x"], arrays["phi"], arrays.get("dphi")


def modal_table_from_dict(data: dict, where: str) -> ModalTable:
    """type = "modal-table": the header keys of `TABLE_KEYS`; the table file is relative to
    the TOML file; lengths (x, supports, breakpoints) in `length_unit`."""
    unknown_keys(data, sorted(TABLE_KEYS), where)
    need = "add it (see README)"
    unit = typed(data, "length_unit", where, str, 'give "m" or "mm"', missing=need)
    if unit not in _LENGTH_UNITS:
        raise DataFileError(f'{where}: length_unit = {unit!r}: give "m" or "mm"')
    scale = _LENGTH_UNITS[unit]
    file = Path(where).parent / typed(
        data, "modes_file", where, str, "give the .csv or .npz table file", missing=need
    )
    x, phi, dphi = _read_npz(file) if file.suffix.lower() == ".npz" else _read_csv(file)
    nums = (int, float, list)
    per_segment = "give one value or one per segment (SI units)"
    length = f"give positions in {unit}"
    zeta = typed(
        data, "damping_percent", where, nums, "give one value or one per mode [%]", missing=need
    )
    try:
        return ModalTable(
            x=np.asarray(x, dtype=float) * scale,
            phi=phi,
            frequencies=typed(
                data, "frequencies_hz", where, list, "give one per mode [Hz]", missing=need
            ),
            modal_mass=typed(data, "modal_mass_kg", where, list, "give one per mode [kg]", None),
            damping_ratio=float(np.ravel(zeta)[0]) / 100.0,
            damping_per_mode=np.asarray(zeta, dtype=float) / 100.0
            if isinstance(zeta, list)
            else None,
            supports=tuple(
                np.asarray(typed(data, "supports_m", where, list, length, missing=need)) * scale
            ),
            breakpoints=tuple(
                np.asarray(typed(data, "breakpoints_m", where, list, length, [])) * scale
            ),
            dphi=None if dphi is None else np.asarray(dphi, dtype=float) / scale,
            EI=typed(data, "EI_Nm2", where, nums, per_segment, None),
            mass_per_length=typed(data, "mass_kg_per_m", where, nums, per_segment, None),
            mass_normalised=flag(data, "mass_normalised", where, False),
            fit_tolerance=typed(
                data,
                "fit_tolerance",
                where,
                (int, float),
                "give a fraction, e.g. 0.005",
                FIT_TOLERANCE,
            ),
            check_orthogonality=flag(data, "check_orthogonality", where, True),
            name=str(data.get("name", Path(where).stem)),
            source=str(data.get("source", "")),
        )
    except DataFileError:
        raise
    except InvalidModelError as exc:
        raise DataFileError(f"{where}: {exc}") from None
