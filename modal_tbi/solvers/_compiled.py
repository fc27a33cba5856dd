"""Compiled kernels of the exact moving-force peak search (numba, optional).

`jit` and `AVAILABLE` are shared with `solvers.interaction._compiled`.  Each kernel computes
what a numpy function of the package computes, which stays the reference it is tested
against (same numbers to rounding):

- `evaluate`: `ModalSolution.evaluate` at arbitrary samples (one complex ``exp`` per sample,
  mode and occupied term, no temporaries).
- `interval_moduli`: the moduli sums and start values of `peaks._modulus_bounds` and
  `peaks._start_values` in one pass, without temporaries.
- `accumulate`: `moving_forces._accumulate` (the homogeneous amplitudes carried from event
  to event) as a plain recurrence.
- `group_max`: `peaks._group_max` (per-speed maxima of samples and their first index) in one
  pass instead of a sort and two ``reduceat``.
- `dense_abs`: |y^(p)| at the dense samples of `peaks._sample`, i.e. `peaks._abs_response`
  at the samples of `peaks._dense_samples`, without materialising the samples' modal states.
  Along the uniform samples of one interval the exponentials are advanced by one complex
  multiplication per sample (``e^{s (tau + dh)} = e^{s tau} e^{s dh}``; relative rounding
  ~n eps after n samples, 1e-13 for the longest tails) instead of one ``exp`` per sample,
  growing particular terms too (``Re mu > 0``, the hyperbolic terms of spring-supported and
  continuous modes) unless the interval's end would pass the clip of the exponent of
  `ModalSolution.evaluate`: those are evaluated directly, clipped the same way.

``numba`` is an optional extra (``pip install modal-tbi[fast]``): without it `AVAILABLE` is
False and the numpy paths run.
"""

from __future__ import annotations

import cmath
import functools
import importlib.util
import math
import threading
from collections.abc import Callable
from typing import Any

import numpy as np

#: numba is installed (it is imported, and the kernels compiled or loaded from their on-disk
#: cache, only when a kernel first runs: ``import modal_tbi`` does not pay for it)
AVAILABLE = importlib.util.find_spec("numba") is not None
_NUMBA: Any = None  # the numba module once imported; False if it cannot be imported


def _numba() -> Any:
    global _NUMBA
    if _NUMBA is None:
        try:
            import numba

            _NUMBA = numba
        except Exception:  # pragma: no cover - an installed but broken numba
            _NUMBA = False
    return _NUMBA


def jit(fn):
    """``numba.njit`` (cached on disk, no GIL), made on the first call of any kernel of the
    module: every kernel of `fn`'s module is then rebound to its numba dispatcher, so that
    kernels calling each other compile together.  Without numba: `fn` itself."""
    if not AVAILABLE:  # pragma: no cover
        return fn
    module_globals = fn.__globals__
    module_globals.setdefault("_LAZY_KERNELS", []).append(fn.__name__)

    @functools.wraps(fn)
    def first_call(*args):
        _activate(module_globals)
        return module_globals[fn.__name__](*args)

    first_call.py_func = fn  # type: ignore[attr-defined]
    return first_call


def _activate(module_globals: dict) -> None:
    """Rebind every kernel of a module to its numba dispatcher (once)."""
    numba = _numba()
    if not numba:  # pragma: no cover
        raise ImportError("numba is installed but cannot be imported: pip install -U numba")
    _listen()
    for name in module_globals.get("_LAZY_KERNELS", ()):
        f = module_globals[name]
        if not isinstance(f, numba.core.registry.CPUDispatcher):
            flags = getattr(f.py_func, "_fastmath", False)
            module_globals[name] = numba.njit(cache=True, nogil=True, fastmath=flags)(f.py_func)


def vector_jit(fn):
    """`jit` allowing the compiler to reassociate sums and contract multiply-adds
    (``fastmath={"reassoc", "contract"}``: NaN and infinity semantics kept), so that the sums
    over the terms of a sample vectorise; the results differ from the numpy reference in
    the summation order only."""
    fn._fastmath = {"reassoc", "contract"}
    return jit(fn)


#: the compiled kernels are the default where numba is installed; False makes the numpy
#: reference paths the default everywhere (e.g. to compare both in one run: benchmarks/)
ENABLED = True


def default() -> bool:
    """Whether a solver called without ``compiled=`` runs its compiled kernel."""
    return ENABLED and AVAILABLE and bool(_numba())


# -- compilations: numba compiles a kernel on its first call in a process unless its on-disk
# cache (``cache=True``: ``__pycache__`` beside this file, or NUMBA_CACHE_DIR) holds it; a
# compile takes seconds, a cache load milliseconds.  numba broadcasts its ``numba:compile``
# event only for a compile (after a cache miss), never for a load, so counting those events
# of the package's kernels tells the two apart.

_LOCK = threading.Lock()
_LISTENING = False
_COMPILES = 0  # kernels of the package compiled (not loaded from the cache) in this process
_NOTICE: Callable[[], None] | None = None


def on_first_compile(callback: Callable[[], None] | None) -> None:
    """Have `callback()` called once per process, just before numba starts compiling the
    first kernel of the package (not when the kernels load from numba's on-disk cache); None
    removes it.  The library itself says nothing: the command line prints a one-line note
    on stderr with it (`modal_tbi.cli`)."""
    global _NOTICE
    _NOTICE = callback


def compilations() -> int:
    """How many kernels of the package numba has compiled (cache misses) in this process."""
    return _COMPILES


def _listen() -> None:
    """Register the listener of numba's ``numba:compile`` events (once per process)."""
    global _LISTENING
    with _LOCK:
        if _LISTENING:
            return
        _LISTENING = True
    from numba.core import event

    class _Compiles(event.Listener):
        def on_start(self, ev):
            _compile_started(ev.data)

        def on_end(self, ev):
            pass

    event.register("numba:compile", _Compiles())


def _compile_started(data: dict | None) -> None:
    global _COMPILES
    fn = getattr((data or {}).get("dispatcher"), "py_func", None)
    if not getattr(fn, "__module__", "").startswith(__name__.split(".")[0] + "."):
        return  # numba compiling something else of the process (or its own helpers)
    with _LOCK:
        _COMPILES += 1
        notice = _NOTICE if _COMPILES == 1 else None
    if notice is not None:
        notice()


#: clip of the exponent of growing terms (``exp(700)`` ~ 1e304), shared with `moving_forces`
_EXP_CLIP = 700.0


@jit
def _ipow(z, p):  # pragma: no cover - compiled
    """z**p for a small integer p >= 0 by multiplication (numba's complex ** int goes
    through exp and log)."""
    r = 1.0 + 0.0j
    for _ in range(p):
        r *= z
    return r


@jit
def _rpow(x, p):  # pragma: no cover - compiled
    """x**p for a real x and a small integer p >= 0 by multiplication (no pow call)."""
    r = 1.0
    for _ in range(p):
        r *= x
    return r


# long function: one loop nest over intervals, samples and terms, compiled as one
@vector_jit
def dense_abs(iv_s, ie_s, n_pts, dh, A, B, s0, mu, active, phi_obs, orders):  # pragma: no cover
    """|sum_m phi_obs[o, m] q_m^(p)| at n_pts[b] samples tau = 0, dh[b], ... of each interval
    b = (speed iv_s[b], interval ie_s[b]): array (n_orders, sum n_pts, n_obs), the samples
    of interval b consecutive.  ``A`` (n_ev, n_v, n_m), ``B`` (n_ev, n_v, n_m, n_k), ``s0``
    (n_m,), ``mu`` (n_v, n_m, n_k) as in `ModalSolution`; ``active`` (n_ev, n_k) the
    particular terms that can be non-zero in each interval (its occupied segments).

    Per interval and order the homogeneous and the occupied particular terms of every mode
    are gathered into one list (real and imaginary parts of amplitude times exponent^p and
    of its step factor, its weights phi_obs at the output points: contiguous arrays, so the
    loops over the terms vectorise); a sample costs one complex multiplication and n_obs
    multiply-adds per listed term.  A growing term whose interval end would pass the clip
    of `evaluate` goes to a second list evaluated directly, clipped (the recurrence would
    overflow)."""
    n_m = s0.size
    n_k = mu.shape[2]
    n_o = orders.size
    n_obs = phi_obs.shape[0]
    out = np.empty((n_o, n_pts.sum(), n_obs))
    n_max = n_m * (1 + n_k)
    cr = np.empty(n_max)
    ci = np.empty(n_max)
    fr = np.empty(n_max)
    fi = np.empty(n_max)
    wgt = np.empty((n_obs, n_max))
    d_amp = np.empty(n_max, dtype=np.complex128)
    d_rate = np.empty(n_max, dtype=np.complex128)
    d_wgt = np.empty((n_obs, n_max))
    row0 = 0
    for b in range(iv_s.size):
        iv = iv_s[b]
        ie = ie_s[b]
        h = dh[b]
        for j in range(n_o):
            p = orders[j]
            n = 0
            nd = 0
            for m in range(n_m):
                c = A[ie, iv, m] * _ipow(s0[m], p)
                f = cmath.exp(s0[m] * h)
                cr[n], ci[n], fr[n], fi[n] = c.real, c.imag, f.real, f.imag
                for o in range(n_obs):
                    wgt[o, n] = phi_obs[o, m]
                n += 1
                for k in range(n_k):
                    if not active[ie, k]:
                        continue
                    z = mu[iv, m, k]
                    c = B[ie, iv, m, k] * _ipow(z, p)
                    if z.real * h * (n_pts[b] - 1) > _EXP_CLIP:
                        d_amp[nd] = c
                        d_rate[nd] = z
                        for o in range(n_obs):
                            d_wgt[o, nd] = phi_obs[o, m]
                        nd += 1
                    else:
                        if z.imag == 0.0:  # a real exponent (hyperbolic terms): a real exp
                            fr[n], fi[n] = math.exp(z.real * h), 0.0
                        else:
                            f = cmath.exp(z * h)
                            fr[n], fi[n] = f.real, f.imag
                        cr[n], ci[n] = c.real, c.imag
                        for o in range(n_obs):
                            wgt[o, n] = phi_obs[o, m]
                        n += 1
            for i in range(n_pts[b]):
                for o in range(n_obs):
                    acc = 0.0
                    for t in range(n):
                        acc += cr[t] * wgt[o, t]
                    if nd:
                        tau = i * h
                        for t in range(nd):
                            z = d_rate[t]
                            e = cmath.exp(complex(min(z.real * tau, _EXP_CLIP), z.imag * tau))
                            acc += (d_amp[t] * e).real * d_wgt[o, t]
                    out[j, row0 + i, o] = abs(acc)
                for t in range(n):
                    r = cr[t]
                    cr[t] = r * fr[t] - ci[t] * fi[t]
                    ci[t] = r * fi[t] + ci[t] * fr[t]
        row0 += n_pts[b]
    return out


@jit
def evaluate(iv, ie, tau, A, B, s0, mu, active, orders):  # pragma: no cover - compiled
    """`ModalSolution.evaluate`: array (n_orders, N, n_m) of the modal derivatives of the
    given orders at (speed iv, interval ie, local time tau), the particular terms only where
    ``active`` (n_ev, n_k) and growing exponents clipped at `_EXP_CLIP`."""
    n_m = s0.size
    n_k = mu.shape[2]
    n_o = orders.size
    out = np.empty((n_o, iv.size, n_m))
    sp = np.empty((n_m, n_o), dtype=np.complex128)
    for m in range(n_m):
        for j in range(n_o):
            sp[m, j] = _ipow(s0[m], orders[j])
    mpw = np.empty((mu.shape[0], n_m, n_k, n_o), dtype=np.complex128)
    for v_ in range(mu.shape[0]):
        for m in range(n_m):
            for k in range(n_k):
                for j in range(n_o):
                    mpw[v_, m, k, j] = _ipow(mu[v_, m, k], orders[j])
    for r in range(iv.size):
        v_ = iv[r]
        e_ = ie[r]
        t = tau[r]
        for m in range(n_m):
            h = A[e_, v_, m] * cmath.exp(s0[m] * t)
            for j in range(n_o):
                out[j, r, m] = (h * sp[m, j]).real
            for k in range(n_k):
                if not active[e_, k]:
                    continue
                x = mu[v_, m, k] * t
                if x.real > _EXP_CLIP:
                    x = complex(_EXP_CLIP, x.imag)
                if x.imag == 0.0:  # a real exponent (hyperbolic terms): a real exp
                    be = B[e_, v_, m, k] * math.exp(x.real)
                else:
                    be = B[e_, v_, m, k] * cmath.exp(x)
                for j in range(n_o):
                    out[j, r, m] += (be * mpw[v_, m, k, j]).real
    return out


@jit
def interval_moduli(A, B, s0, mu, dur, mod_orders, start_orders):  # pragma: no cover
    """`peaks._modulus_bounds` and `peaks._start_values` before their projection on the output
    points, in one pass: per (event interval e, speed v, mode m) the sum of the terms' moduli
    times |exponent|^p (growing terms times their growth over the interval, ``dur`` (n_v,
    n_ev), exponent clipped at `_EXP_CLIP`) for every p of `mod_orders`, and the modal
    derivative Re(s^p A + sum_k mu_k^p B_k) at the interval's start for every p of
    `start_orders`: arrays (n_mod, n_ev, n_v, n_m), (n_start, n_ev, n_v, n_m)."""
    n_ev, n_v, n_m = A.shape
    n_k = B.shape[3]
    n_a, n_b = mod_orders.size, start_orders.size
    mods = np.empty((n_a, n_ev, n_v, n_m))
    starts = np.empty((n_b, n_ev, n_v, n_m))
    # the powers of the exponents do not depend on the interval: computed once
    s_mod = np.empty((n_m, n_a))
    s_start = np.empty((n_m, n_b), dtype=np.complex128)
    for m in range(n_m):
        for j in range(n_a):
            s_mod[m, j] = _rpow(abs(s0[m]), mod_orders[j])
        for j in range(n_b):
            s_start[m, j] = _ipow(s0[m], start_orders[j])
    mu_mod = np.empty((n_v, n_m, n_k, n_a))
    mu_start = np.empty((n_v, n_m, n_k, n_b), dtype=np.complex128)
    for v in range(n_v):
        for m in range(n_m):
            for k in range(n_k):
                z = mu[v, m, k]
                for j in range(n_a):
                    mu_mod[v, m, k, j] = _rpow(abs(z), mod_orders[j])
                for j in range(n_b):
                    mu_start[v, m, k, j] = _ipow(z, start_orders[j])
    for e in range(n_ev):
        for v in range(n_v):
            d = dur[v, e]
            for m in range(n_m):
                a = A[e, v, m]
                aa = abs(a)
                for j in range(n_a):
                    mods[j, e, v, m] = aa * s_mod[m, j]
                for j in range(n_b):
                    starts[j, e, v, m] = (a * s_start[m, j]).real
                for k in range(n_k):
                    b = B[e, v, m, k]
                    if b == 0:
                        continue
                    g = mu[v, m, k].real
                    ab = abs(b)
                    if g > 0.0:
                        ab *= math.exp(min(g * d, _EXP_CLIP))
                    for j in range(n_a):
                        mods[j, e, v, m] += ab * mu_mod[v, m, k, j]
                    for j in range(n_b):
                        starts[j, e, v, m] += (b * mu_start[v, m, k, j]).real
    return mods, starts


@jit
def accumulate(J, t, s):  # pragma: no cover - compiled
    """`moving_forces._accumulate` as the recurrence A[e] = A[e-1] exp(s (t_e - t_{e-1})) +
    J[e] (``J`` (n_ev, n_v, n_m), event times ``t`` (n_ev, n_v), ``s`` (n_v, n_m)): one
    complex multiplication and one exp per element; the factor has modulus <= 1 (damped
    modes), so no block rescaling is needed."""
    n_ev, n_v, n_m = J.shape
    A = np.empty_like(J)
    for v in range(n_v):
        for m in range(n_m):
            a = J[0, v, m]
            A[0, v, m] = a
            for e in range(1, n_ev):
                a = a * cmath.exp(s[v, m] * (t[e, v] - t[e - 1, v])) + J[e, v, m]
                A[e, v, m] = a
    return A


@jit
def group_max(rows, y, n_rows):  # pragma: no cover - compiled
    """`peaks._group_max` in one pass: per row index, the maximum of the samples `y`
    (N, n_obs) with that row and the index of its first occurrence (N and -1 where a row has
    none).  Samples are |y| >= 0, so every sample beats the initial -1; ties keep the first."""
    n, n_obs = y.shape
    value = np.full((n_rows, n_obs), -1.0)
    first = np.full((n_rows, n_obs), n)
    for i in range(n):
        r = rows[i]
        for o in range(n_obs):
            if y[i, o] > value[r, o]:
                value[r, o] = y[i, o]
                first[r, o] = i
    return value, first
