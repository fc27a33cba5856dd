"""The design check's report: one self-contained HTML page (`check_report_html`) and its
figures (`plot_check_acceleration`, `plot_check_dynamic_factors`).

The page needs no network: the figures are PNG images embedded as base64 data URIs, the style
is inline, there is no script.  Its content is the `CheckResult.to_dict` document: inputs and
their sources, the flow chart's path, the load models and speeds, every check's governing case
with its utilisation, the figures with the limit lines, the cases behind the checks, the modes
used, the notes, the package version and the command that reproduces the page.
"""

from __future__ import annotations

import base64
import io
from html import escape
from typing import Any

_STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 70em; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; }
th { background: #eee; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #186a1e; font-weight: bold; } .fail { color: #b3261e; font-weight: bold; }
.info { color: #555; } .verdict { font-size: 1.3em; padding: 0.5em; border: 2px solid; }
code { background: #f4f4f4; padding: 0.1em 0.3em; }
"""


def plot_check_acceleration(result, ax=None):
    """Deck acceleration envelopes over speed of every case, with the limit line."""
    from .base import axes

    ax = axes(ax)
    limit = next((c.limit for c in result.checks if c.check == "deck_acceleration"), None)
    for curve in result.curves.get("deck_acceleration", []):
        ax.plot(curve["speed_kmh"], curve["value"], lw=1.2, label=curve["label"])
    cases = [c for c in result.cases if c.get("peak_acc_ms2") is not None]
    if cases:
        ax.plot(
            [c["speed_kmh"] for c in cases],
            [c["peak_acc_ms2"] for c in cases],
            "kx",
            label="peak of each case (refined in speed)",
        )
    if limit is not None:
        ax.axhline(limit, color="k", ls="--", lw=1.0, label=f"limit {limit:g} m/s$^2$")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("max deck acceleration [m/s$^2$]")
    ax.set_title(f"{result.bridge}: deck acceleration (whole deck)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return ax


def plot_check_dynamic_factors(result, ax=None):
    """phi'_dyn over speed (max over the trains of a load model) at the first section."""
    from .base import axes

    ax = axes(ax)
    for key, ls in (("dynamic_factor_moment", "-"), ("dynamic_factor_deflection", ":")):
        what = "moment" if key.endswith("moment") else "deflection"
        for curve in result.curves.get(key, []):
            ax.plot(
                curve["speed_kmh"], curve["value"], ls=ls, lw=1.2, label=f"{what}: {curve['label']}"
            )
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("$\\varphi'_{dyn}$ = max y$_{dyn}$ / y$_{stat}$ - 1")
    ax.set_title(f"{result.bridge}: dynamic factors")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return ax


def _png(draw, result) -> str:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.8))
    draw(result, ax)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _cell(x: Any, verdict: bool = False) -> str:
    if x is None or (isinstance(x, list) and not x):
        return "<td class='info'>-</td>"
    if isinstance(x, bool) and verdict:
        return f"<td class='{'pass' if x else 'fail'}'>{'pass' if x else 'FAIL'}</td>"
    if isinstance(x, bool):
        return f"<td>{'yes' if x else 'no'}</td>"
    if isinstance(x, dict):
        return f"<td>{escape('; '.join(f'{k}: {v}' for k, v in x.items()))}</td>"
    if isinstance(x, list):
        return (
            f"<td>{escape(', '.join(f'{v:g}' if isinstance(v, float) else str(v) for v in x))}</td>"
        )
    if isinstance(x, float):
        return f"<td class='num'>{x:.4g}</td>"
    if isinstance(x, int):
        return f"<td class='num'>{x}</td>"
    return f"<td>{escape(str(x))}</td>"


def _table(rows: list[dict], columns: list[str]) -> str:
    head = "".join(f"<th>{escape(c)}</th>" for c in columns)
    body = "".join(
        "<tr>" + "".join(_cell(r.get(c), c == "passed") for c in columns) + "</tr>" for r in rows
    )
    return f"<table><tr>{head}</tr>{body}</table>"


def _kv(pairs: dict) -> str:
    rows = "".join(f"<tr><th>{escape(str(k))}</th>{_cell(v)}</tr>" for k, v in pairs.items())
    return f"<table>{rows}</table>"


def _summary(d: dict) -> str:
    speeds = "-" if d["speeds_kmh"] is None else "{:g} - {:g}".format(*d["speeds_kmh"])
    return _kv(
        {
            "dynamic analysis required": d["dynamic_analysis_required"],
            "dynamic analysis run": d["dynamic_analysis_run"],
            "L_Phi [m]": d["L_Phi_m"],
            "Phi2": d["Phi2"],
            "Phi3": d["Phi3"],
            "load models": ", ".join(d["load_models"]),
            "speeds [km/h]": speeds,
            "damping [%]": d["damping_percent"],
            "Delta zeta [%] (moving forces)": d["delta_zeta_percent"],
        }
    )


def _dynamic_parts(d: dict, result) -> list[str]:
    """The figures and tables of the dynamic analysis."""
    return [
        "<h2>Deck acceleration over speed</h2>",
        f"<img alt='deck acceleration envelopes' src='data:image/png;base64,{_png(plot_check_acceleration, result)}'>",
        "<h2>Dynamic factors over speed</h2>",
        f"<img alt='dynamic factors' src='data:image/png;base64,{_png(plot_check_dynamic_factors, result)}'>",
        "<h2>Design comparison (EN 1991-2 6.4.6.5(3))</h2>",
        "<p>max[(1 + phi'_dyn + w phi'') x train] against Phi x LM71 x alpha; shear at the "
        "left support.</p>",
        _table(
            d["effects"],
            ["quantity", "variant", "load_model", "x_m", "unit", "design", "Phi_LM71"]
            + ["utilisation", "phi_dyn", "phi_double_prime", "train", "speed_kmh"],
        ),
        "<h2>Cases</h2>",
        _table(
            d["cases"],
            [
                "variant",
                "load_model",
                "model",
                "how",
                "peak_acc_ms2",
                "train",
                "speed_kmh",
                "x_m",
                "peak_disp_m",
            ],
        ),
    ]


def check_report_html(result) -> str:
    """The report of a `CheckResult` as one self-contained HTML document (a str)."""
    d = result.to_dict()
    cls = "pass" if d["passed"] else "fail"
    failed = [c["check"] for c in d["checks"] if c["passed"] is False]
    n_limits = sum(c["passed"] is not None for c in d["checks"])
    verdict = (
        f"PASSED: all {n_limits} checks with a limit are met"
        if d["passed"]
        else f"NOT PASSED: {len(failed)} of {n_limits} checks with a limit exceed it "
        f"({', '.join(dict.fromkeys(failed))})"
    )
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>EN 1991-2 dynamic check: {escape(d['bridge'])}</title>",
        f"<style>{_STYLE}</style></head><body>",
        f"<h1>EN 1991-2 / EN 1990 A2 dynamic check: {escape(d['bridge'])}, "
        f"line speed {d['line_speed_kmh']:g} km/h</h1>",
        f"<p class='verdict {cls}'>{escape(verdict)}.</p>",
        "<h2>Inputs</h2>",
        _kv(d["inputs"]),
        "<h2>Is a dynamic analysis required? (EN 1991-2 6.4.4, Figure 6.9)</h2><ol>",
        *(f"<li>{escape(s)}</li>" for s in d["decision"]),
        "</ol>",
        _summary(d),
        "<h2>Checks (governing case of each)</h2>",
        _table(
            d["checks"],
            [
                "check",
                "value",
                "limit",
                "unit",
                "utilisation",
                "passed",
                "train",
                "speed_kmh",
                "x_m",
                "variant",
                "note",
            ],
        ),
    ]
    if d["curves"].get("deck_acceleration"):
        parts += _dynamic_parts(d, result)
    parts += [
        "<h2>Modes used</h2>",
        _table(d["modes"], ["mode", "f_hz", "modal_mass_kg"]),
        "<h2>Notes and assumptions</h2><ul>",
        *(f"<li>{escape(s)}</li>" for s in d["notes"]),
        "</ul>",
        f"<p class='info'>modal_tbi {escape(d['version'])}. Reproduce with: "
        f"<code>{escape(d['command'] or '(called from Python)')}</code></p>",
        "</body></html>",
    ]
    return "\n".join(parts)
