"""``make bench``: cost of the right-hand side, the Jacobian and the time integration.

Prints tables (numbers only; nothing here asserts on time):

1. cost against N (10 .. 400) of one right-hand side (called from Python, and inside
   compiled code), one Jacobian (analytic, and coloured differences for comparison), and
   one simulated hour of ``vhatb`` (gust included), with the fitted exponent of each;
2. the real-time factor (simulated s per wall s) of ``vhatb`` with its gust at N = 50 and
   100 (the built-in 1800 s run, and 600 s with the gust 100 s in);
3. the integrators on the same problems: the native Radau IIA against SciPy's BDF, Radau
   and LSODA (steps, wall time, error against a converged run);
4. the cold start of ``tetherdyn run`` in a fresh process, with the numba cache warm and
   with an empty cache (``--no-cold`` skips the latter: it compiles everything, ~1 min).

    .venv/bin/python benchmarks/run_all.py [--quick] [--no-cold]
"""
from __future__ import annotations

import argparse
import importlib
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import cases  # noqa: E402
from tetherdyn.model.build import build_model  # noqa: E402
from tetherdyn.model.extensible import evaluate  # noqa: E402
from tetherdyn.numerics.banded import band_half_width  # noqa: E402
from tetherdyn.numerics.differences import acceleration_jacobian  # noqa: E402
from tetherdyn.numerics.jacobian import (  # noqa: E402
    acceleration_jacobian_analytic,
    analytic_jacobian_work,
)
from tetherdyn.solvers.simulate import simulate  # noqa: E402
from tetherdyn.solvers.steady import solve_steady  # noqa: E402

ROOT = HERE.parent


# --------------------------------------------------------------------------- helpers
@njit(cache=True)
def _rhs_loop(k, t, y, args, out):
    for _ in range(k):
        evaluate(t, y, args, out)


@njit(cache=True)
def _jac_loop(k, t, y, args, dof, reach, kb, work):
    for _ in range(k):
        acceleration_jacobian_analytic(t, y, args, dof, reach, kb, work)


@njit(cache=True)
def _fd_loop(k, t, y, f0, args, dof, reach, kb, ps, vs, ytmp, ftmp, jq, jv):
    for _ in range(k):
        acceleration_jacobian(t, y, f0, args, dof, reach, kb, ps, vs, ytmp, ftmp, jq, jv)


def best_of(fn, repeat=5, target=0.05):
    """Seconds per call: the best of ``repeat`` batches of about ``target`` s each."""
    fn(1)
    n = 1
    while True:
        start = time.perf_counter()
        fn(n)
        if time.perf_counter() - start > target / 4 or n > 1 << 20:
            break
        n *= 4
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn(n)
        best = min(best, (time.perf_counter() - start) / n)
    return best


def exponent(ns, values):
    """Least-squares slope of log(value) against log(N)."""
    ns, values = np.asarray(ns, float), np.asarray(values, float)
    return float(np.polyfit(np.log(ns), np.log(values), 1)[0])


def table(head, rows):
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    print("  ".join(h.rjust(w) for h, w in zip(head, widths)))
    print("-" * (sum(widths) + 2 * (len(widths) - 1)))
    for r in rows:
        print("  ".join(x.rjust(w) for x, w in zip(r, widths)))


def vhatb_state(N):
    sc = cases.vhatb_scenario(N, 3600.0, 600.0)
    model = build_model(sc)
    st = solve_steady(model)
    y = st.state.copy()
    rng = np.random.default_rng(0)
    y[model.n_dof:] = 0.1 * rng.standard_normal(model.n_dof)  # a moving state
    return sc, model, y


# --------------------------------------------------------------------------- 1. cost vs N
def cost_growth(ns, hour=True):
    rows, rhs_py, rhs_c, jac_a, jac_fd, walls = [], [], [], [], [], []
    for N in ns:
        sc, model, y = vhatb_state(N)
        t = 700.0  # inside the gust
        out = np.empty_like(y)
        args = model.kernel_args()
        reach = model.coupling_reach()
        kb = band_half_width(model.dof, reach)
        work = analytic_jacobian_work(model.n_nodes, model.n_dof, reach, kb)
        f0 = np.empty_like(y)
        model.rhs_into(t, y, f0)
        ytmp, ftmp = np.empty_like(y), np.empty_like(y)
        jq, jv = np.zeros_like(work[-2]), np.zeros_like(work[-1])
        ps = vs = model.tether.element_length

        def py(n):
            for _ in range(n):
                model.rhs_into(t, y, out)

        rhs_py.append(best_of(py))
        rhs_c.append(best_of(lambda n: _rhs_loop(n, t, y, args, out)))
        jac_a.append(best_of(lambda n: _jac_loop(n, t, y, args, model.dof, reach, kb, work)))
        jac_fd.append(best_of(lambda n: _fd_loop(n, t, y, f0, args, model.dof, reach, kb, ps, vs,
                                                 ytmp, ftmp, jq, jv)))
        wall = math.nan
        steps = 0
        if hour:
            result = simulate(sc)
            wall, steps = result.summary["wall_time_s"], result.summary["steps"]
        walls.append(wall)
        rows.append([str(N), str(2 * model.n_dof), f"{rhs_py[-1] * 1e6:.1f}", f"{rhs_c[-1] * 1e6:.2f}",
                     f"{jac_a[-1] * 1e6:.1f}", f"{jac_fd[-1] * 1e6:.1f}", str(steps),
                     f"{wall:.3f}", f"{3600.0 / wall:.0f}" if hour else "-"])
    print("\n1. vhatb (bending, USSA-1976, table wind, jet gust): cost against N")
    table(["N", "states", "rhs py (us)", "rhs kernel (us)", "jac analytic (us)", "jac FD (us)",
           "steps/h", "wall 1 h (s)", "rtf"], rows)
    big = [i for i, n in enumerate(ns) if n >= 50]
    fits = [("rhs (kernel)", rhs_c), ("rhs (from Python)", rhs_py), ("Jacobian (analytic)", jac_a),
            ("Jacobian (coloured FD)", jac_fd)] + ([("1 simulated hour", walls)] if hour else [])
    print("fitted exponent p of cost ~ N^p:  " + ";  ".join(
        f"{name} {exponent(ns, v):.2f} (N>=50: {exponent([ns[i] for i in big], [v[i] for i in big]):.2f})"
        for name, v in fits))
    return dict(ns=ns, rhs_py=rhs_py, rhs_kernel=rhs_c, jac_analytic=jac_a, jac_fd=jac_fd, hour=walls)


# --------------------------------------------------------------------------- 2. vhatb rtf
def vhatb_rtf():
    from tetherdyn.scenarios import load_scenario

    rows = []
    for N in (50, 100):
        for label, sc in (("built-in 1800 s, gust at 600 s", load_scenario("vhatb", {"tether.elements": N})),
                          ("600 s, gust at 100 s", cases.vhatb_scenario(N, 600.0, 100.0))):
            start = time.perf_counter()
            result = simulate(sc)
            total = time.perf_counter() - start
            s = result.summary
            rows.append([str(N), label, s["solver"], str(s["steps"]), f"{s['wall_time_s']:.3f}",
                         f"{total:.2f}", f"{s['real_time_factor']:.0f}"])
    print("\n2. vhatb real-time factor (integration wall; 'total' adds model build and steady state)")
    table(["N", "run", "solver", "steps", "wall (s)", "total (s)", "rtf"], rows)


# --------------------------------------------------------------------------- 3. solvers
def solver_comparison():
    rows = []
    problems = []
    sc_v = cases.vhatb_scenario(50, 600.0, 100.0)
    problems.append(("vhatb N=50, 600 s, gust", lambda solver, rtol: cases.vhatb_scenario(
        50, 600.0, 100.0, solver=solver, rtol=rtol, atol_position=rtol), None, 1e-6))
    del sc_v

    def chain(solver, rtol):
        sc, _ = cases.chain_scenario(2.0, 20, ROOT / "peers-outputs" / "chain", solver=solver,
                                     rtol=rtol, atol_position=rtol, cycles=4)
        return sc

    def chain_y0(sc):
        return cases.chain_equilibrium(build_model(sc))

    problems.append(("chain L=2 m N=20, 4 periods", chain, chain_y0, 1e-7))
    for name, make, y0_of, rtol in problems:
        ref_sc = make("radau", 1e-10)
        ref = simulate(ref_sc, y0=y0_of(ref_sc) if y0_of else None).dataset["position"].values
        for solver in ("auto", "radau-scipy", "bdf", "lsoda"):
            sc = make("radau" if solver == "radau-scipy" else solver, rtol)
            y0 = y0_of(sc) if y0_of else None
            saved = None
            if solver == "radau-scipy":
                S = importlib.import_module("tetherdyn.solvers.simulate")  # the module, not the function
                saved = S.native_supported
                S.native_supported = lambda model: False
            try:
                result = simulate(sc, y0=y0)  # timed by its own summary
            finally:
                if saved is not None:
                    S.native_supported = saved
            pos = result.dataset["position"].values
            err = float(np.max(np.abs(pos - ref)))
            s = result.summary
            rows.append([name, solver if solver != "auto" else "auto (native radau)", f"{rtol:g}",
                         str(s["steps"]), f"{s['wall_time_s']:.3f}", f"{s['real_time_factor']:.0f}",
                         f"{err:.2e}"])
    print("\n3. integrators on the same problems (error: max |position - converged run| over the samples, m)")
    table(["problem", "solver", "rtol", "steps", "wall (s)", "rtf", "error (m)"], rows)


# --------------------------------------------------------------------------- 4. cold start
def cold_start(cold=True):
    exe = ROOT / ".venv" / "bin" / "tetherdyn"
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.nc"
        cmd = [str(exe), "run", "vhatb", "--duration", "60", "--no-progress", "--out", str(out)]
        runs = [("warm cache", dict(os.environ))]
        if cold:
            runs.insert(0, ("empty cache (compile)", dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"))))
            runs.append(("warm cache, second", dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"))))
        else:
            subprocess.run(cmd, capture_output=True, env=runs[0][1])  # make sure it is warm
        for label, env in runs:
            start = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
            rows.append([label, f"{time.perf_counter() - start:.2f}", "ok" if proc.returncode == 0 else proc.stderr[-200:]])
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import tetherdyn.solvers.simulate"], capture_output=True)
        rows.append(["import tetherdyn.solvers.simulate only", f"{time.perf_counter() - start:.2f}", ""])
    print("\n4. cold start: `tetherdyn run vhatb --duration 60` in a fresh process (wall s)")
    table(["numba cache", "process wall (s)", "status"], rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="N up to 200, no simulated hours beyond N=100")
    ap.add_argument("--no-cold", action="store_true", help="skip the empty-cache cold start")
    a = ap.parse_args(argv)
    ns = [10, 25, 50, 100, 200] if a.quick else [10, 25, 50, 100, 200, 400]
    print(f"tetherdyn benchmarks on {os.cpu_count()} cores (best of 5 for kernels; wall times)")
    cost_growth(ns)
    vhatb_rtf()
    solver_comparison()
    cold_start(cold=not a.no_cold)
    return 0


if __name__ == "__main__":
    sys.exit(main())
