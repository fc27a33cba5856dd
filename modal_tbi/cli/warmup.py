"""``modal-tbi warmup`` and the one-line note of a first numba compilation (issue 24).

With numba installed (``pip install modal-tbi[fast]``) the kernels of the exact moving-force
search (`solvers._compiled`) and of the fixed-step interaction loop
(`solvers.interaction._compiled`) are compiled on their first call and kept in numba's
on-disk cache (``cache=True``); later processes load them in milliseconds.  The compilation
takes seconds, so the command line says so once per process when it actually happens (numba
reports a compile, never a cache load: `solvers._compiled.on_first_compile`), and ``warmup``
does it ahead with two small real sweeps.  Without numba both are no-ops.
"""

from __future__ import annotations

import sys
import time
import warnings

#: printed on stderr just before the first kernel compiles in a process
COMPILE_NOTE = (
    "modal-tbi: compiling the numba kernels once (about 15-30 s); later runs use the on-disk cache"
)

#: the small real runs that compile every kernel kind:
#: (what, bridge, train, speeds in km/h, vehicle model)
RUNS = (
    ("moving-force kernels", "erri-d214-10m", "HSLM-A1", "140:160:10", "MF"),
    ("interaction kernels", "erri-d214-10m", "ICE2", "150:160:10", "RB2"),
)


def _note() -> None:
    print(COMPILE_NOTE, file=sys.stderr, flush=True)


def enable_compile_note() -> None:
    """Print `COMPILE_NOTE` on stderr when numba first compiles a kernel in this process."""
    from ..solvers import _compiled

    _compiled.on_first_compile(_note)


def add_command(sub) -> None:
    """Register ``warmup`` in the sub-command parsers `sub`."""
    sub.add_parser(
        "warmup",
        help="compile the numba kernels ahead (about 15-30 s, once; a no-op without numba)",
        description=(
            "Compile every numba kernel with two small real sweeps (moving forces, and the "
            "RB2 interaction model), report the seconds and where numba keeps its cache.  "
            "Later runs load the kernels from that cache."
        ),
    )


def _kernels() -> list:
    """The dispatchers (or, before their first call, the plain functions) of every kernel."""
    from ..solvers import _compiled
    from ..solvers.interaction import _compiled as _interaction

    return [getattr(m, n) for m in (_compiled, _interaction) for n in m.__dict__["_LAZY_KERNELS"]]


def _cache_dirs() -> list[str]:
    """numba's cache folders of the kernels (beside the sources, or NUMBA_CACHE_DIR)."""
    dirs = {getattr(getattr(k, "_cache", None), "_cache_path", None) for k in _kernels()}
    return sorted(d for d in dirs if d)


def cmd_warmup(a) -> int:
    """``modal-tbi warmup``: compile (or load) every kernel and say which it was."""
    from ..analysis import sweep
    from ..analysis.speeds import parse_speeds
    from ..solvers import _compiled

    if not _compiled.AVAILABLE:
        print(
            "modal-tbi warmup: numba is not installed: nothing to compile (the numpy paths "
            "run; pip install 'modal-tbi[fast]' for the compiled kernels)"
        )
        return 0
    if not _compiled.default():
        print("modal-tbi warmup: the compiled kernels are off (numba cannot be imported)")
        return 0
    total = time.perf_counter()
    for what, bridge, train, speeds, model in RUNS:
        before, t0 = _compiled.compilations(), time.perf_counter()
        with warnings.catch_warnings():  # a short band's edge warnings are beside the point
            warnings.simplefilter("ignore")
            sweep(bridge, train, parse_speeds(speeds), models=(model,), workers=1)
        n, dt = _compiled.compilations() - before, time.perf_counter() - t0
        how = f"compiled {n} kernel(s)" if n else "loaded from the on-disk cache"
        print(f"modal-tbi warmup: {what}: {how} in {dt:.1f} s")
    print(f"modal-tbi warmup: done in {time.perf_counter() - total:.1f} s; numba's cache:")
    for d in _cache_dirs():
        print(f"  {d}")
    return 0
