"""tetherdyn against MoorDyn, side by side on the peer cases (``make bench-peers``).

The cases, parameters, load conventions, excitation and metrics are the same on both
sides: built in tetherdyn by ``benchmarks/cases.py``, in MoorDyn by
``benchmarks/moordyn_runner.py``; references in ``benchmarks/references.py``, frequency
extraction in ``benchmarks/signals.py``:

* hanging chain, L = 2 m: f1, f2 of the tip x(t) (spectral peaks refined by a
  damped-sinusoid fit) against the lumped-chain theory; real-time factor of the run;
* 20 km balloon tether, cases A (Irvine) and B (drag-cable ODE): steady top x, z and end
  forces against the references, and the time to get the steady state (our Newton solve,
  MoorDyn's 5000 s settle);
* case B with the 1 - cos gust: peak top excursion and anchor force, real-time factor of
  the 600 s window.

MoorDyn runs in the same invocation, case after case, through ``benchmarks/moordyn_runner.py``
with the interpreter of ``.peers-venv`` (``--peers-python``). Without it only our side runs
and the table says so. Prints numbers only; nothing here asserts on time.

    .venv/bin/python benchmarks/peers.py [--quick] [--peers-python .peers-venv/bin/python]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import cases  # noqa: E402
import signals  # noqa: E402

ROOT = HERE.parent
OUT = Path(os.environ.get("PEERS_OUT", ROOT / "peers-outputs"))

CHAIN_RTOL = 1e-7  # rtol = atol_position of our chain runs (see docs/performance.md)
CHAIN_TIGHT_RTOL = 1e-11  # our run at MoorDyn's integration accuracy (its dt is set by stability)
CHAIN_REF_RTOL = 1e-12  # our converged reference of the same lumped chain
TETHER_RTOL = 1e-7  # 1e-6 (the default) leaves 1e-3 in the peak anchor force at N = 200
TETHER_REF_RTOL = 1e-10
SETTLE, WINDOW = 5000.0, 600.0  # MoorDyn's settle and timed window (README section 2)


# --------------------------------------------------------------------------- our side
def _timed_simulate(scenario, **kw):
    from tetherdyn.solvers.simulate import simulate

    start = time.perf_counter()
    result = simulate(scenario, **kw)
    return result, time.perf_counter() - start


def our_chain(L: float, N: int, rtol: float = CHAIN_RTOL) -> dict:
    """Our hanging chain: same pulse, same sampling, same frequency extraction."""
    from tetherdyn.model.build import build_model

    scenario, s = cases.chain_scenario(L, N, OUT / "chain", rtol=rtol, atol_position=rtol)
    model = build_model(scenario)
    y0 = cases.chain_equilibrium(model)
    result, total = _timed_simulate(scenario, model=model, y0=y0)
    ds = result.dataset
    t = ds["time"].values
    x = ds["position"].values[:, -1, 0]  # the free tip (node N)
    sel = slice(s["n_pulse"], None)
    f_fft = signals.spectral_peaks(t[sel], x[sel], s["f_lump"][:3])
    f_fit, _, rms = signals.damped_sinusoid_fit(t[sel], x[sel], f_fft)
    stats = result.summary
    return dict(L=L, N=N, f1=f_fit[0], f2=f_fit[1], f1_lump=s["f_lump"][0], f2_lump=s["f_lump"][1],
                err1_lump=f_fit[0] / s["f_lump"][0] - 1, err2_lump=f_fit[1] / s["f_lump"][1] - 1,
                err1=f_fit[0] / s["f_cont"][0] - 1, err2=f_fit[1] / s["f_cont"][1] - 1,
                sim=s["duration"], wall=stats["wall_time_s"], total_wall=total,
                rtf=s["duration"] / stats["wall_time_s"], steps=stats["steps"],
                solver=ds.attrs.get("solver_method"), reason=ds.attrs.get("solver_reason"), fit_rms=rms)


def _top_and_anchor(model, y, t=0.0):
    """Top position (relative to the anchor at the origin) and |line force| at both ends [N].

    At the anchor: the net force of node 0 (its element's tension plus half its loads,
    MoorDyn's GetLineNodeForce). At the top: the same for node N, i.e. the node's net force
    without the balloon's loads, which is minus the balloon force at rest.
    """
    from tetherdyn.physics.balloon import balloon_forces

    r, v = model.nodes(t, y)
    f_anchor = float(np.linalg.norm(model.work.force[0]))
    f_top = model.work.force[-1].copy()
    balloon = np.zeros(3)
    balloon_forces(t, r[-1], v[-1], model.balloon_props, model.kernel_args().air, np.zeros(3),
                   np.zeros(3), balloon)
    return r[-1].copy(), float(np.linalg.norm(f_top - balloon)), f_anchor


def our_tether_steady(case: str, N: int, vertical: bool = False) -> dict:
    """Steady state by Newton (``solve_steady``); ``vertical``: from the straight vertical
    tether with continuation in wind speed only (the continuous-cable guess switched off)."""
    from tetherdyn.model.build import build_model
    from tetherdyn.solvers import steady

    ref = cases.tether_reference(case)
    model = build_model(cases.tether_scenario(case, N, gust=False))
    saved = steady._cable_guess
    if vertical:
        steady._cable_guess = lambda *a, **k: None
    try:
        start = time.perf_counter()
        st = steady.solve_steady(model)
        wall = time.perf_counter() - start
    finally:
        steady._cable_guess = saved
    top, t_top, t_anchor = _top_and_anchor(model, st.state)
    return dict(case=case, N=N, converged=st.converged, iterations=st.iterations,
                start=getattr(st, "start", "?"), wall=wall, x_top=top[0], z_top=top[2],
                dx=top[0] - ref["top"][0], dz=top[2] - ref["top"][2], T_top=t_top, T_anchor=t_anchor,
                eT_top=t_top / ref["T_top"] - 1, eT_anchor=t_anchor / ref["T_anchor"] - 1,
                x_ref=ref["top"][0], z_ref=ref["top"][2])


def our_tether_gust(N: int, rtol: float = TETHER_RTOL) -> dict:
    """Case B from the steady state, the gust 100 s in, 600 s: peaks and real-time factor."""
    scenario = cases.tether_scenario("B", N, duration=WINDOW, rtol=rtol, atol_position=rtol)
    result, total = _timed_simulate(scenario)
    ds = result.dataset
    x = ds["position"].values[:, -1, 0]
    f_anchor = np.linalg.norm(ds["base_force"].values, axis=1)
    stats = result.summary
    return dict(case="B+gust", N=N, gust_max_dx=float(x.max() - x[0]),
                gust_max_T_anchor=float(f_anchor.max()), wall=stats["wall_time_s"],
                total_wall=total, rtf=WINDOW / stats["wall_time_s"], steps=stats["steps"],
                solver=ds.attrs.get("solver_method"), reason=ds.attrs.get("solver_reason"))


def warm_up() -> float:
    """Load (or compile) the numba kernels once, outside every timed section."""
    start = time.perf_counter()
    our_chain(2.0, 4)
    sc = cases.tether_scenario("B", 4, duration=20.0, gust_start=5.0)
    from tetherdyn.solvers.simulate import simulate

    simulate(sc)
    return time.perf_counter() - start


# --------------------------------------------------------------------------- MoorDyn side
class MoorDyn:
    def __init__(self, python: str | None):
        self.python = python
        self.version = None
        self.why = ""
        if not python or not Path(python).exists():
            self.why = f"no interpreter {python!r} (make bench-peers creates .peers-venv)"
            self.python = None
            return
        try:
            out = subprocess.run([python, str(HERE / "moordyn_runner.py"), "version"],
                                 capture_output=True, text=True, timeout=120)
            self.version = json.loads(out.stdout.strip().splitlines()[-1])["moordyn"]
            if self.version in (None, "?"):
                raise ValueError(out.stderr[-300:])
        except Exception as exc:  # noqa: BLE001 (any failure means: run without MoorDyn)
            self.why = f"moordyn not importable in {python}: {exc}"
            self.python = None

    @property
    def available(self) -> bool:
        return self.python is not None

    def run(self, *args) -> dict | None:
        if not self.available:
            return None
        env = dict(os.environ, PEERS_OUT=str(OUT / "moordyn"))
        out = subprocess.run([self.python, str(HERE / "moordyn_runner.py"), *map(str, args)],
                             capture_output=True, text=True, env=env, timeout=3600)
        for line in out.stdout.splitlines():
            if line.startswith("MOORDYN-RESULT "):
                return json.loads(line[len("MOORDYN-RESULT "):])
        print(f"  MoorDyn {args} failed:\n{out.stdout[-800:]}\n{out.stderr[-800:]}", flush=True)
        return None


# --------------------------------------------------------------------------- table
def _fmt(value, spec):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec)


def print_table(rows: list[dict], have_md: bool) -> None:
    head = ["case", "N", "accuracy metric", "tetherdyn", "MoorDyn", "speed metric", "tetherdyn",
            "MoorDyn", "ratio"]
    body = [[r["case"], str(r["N"]), r["acc_name"], r["acc_ours"], r["acc_md"], r["speed_name"],
             r["speed_ours"], r["speed_md"], r["ratio"]] for r in rows]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]
    line = "  ".join(h.ljust(w) if i in (0, 2, 5) else h.rjust(w) for i, (h, w) in enumerate(zip(head, widths)))
    print(line)
    print("-" * len(line))
    for b in body:
        print("  ".join(x.ljust(w) if i in (0, 2, 5) else x.rjust(w) for i, (x, w) in enumerate(zip(b, widths))))
    if not have_md:
        print("(MoorDyn not available: its columns are empty)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="N = 50 only (chain), 50 and 100 (tether)")
    ap.add_argument("--peers-python", default=str(ROOT / ".peers-venv" / "bin" / "python"),
                    help="interpreter with moordyn installed (default: .peers-venv/bin/python)")
    ap.add_argument("--no-moordyn", action="store_true", help="our side only")
    ap.add_argument("--no-reference", action="store_true",
                    help="skip our tight-tolerance reference runs (integration-error columns)")
    a = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    md = MoorDyn(None if a.no_moordyn else a.peers_python)
    print(f"MoorDyn: {md.version if md.available else 'not available - ' + (md.why or 'disabled')}")
    chain_ns = [50] if a.quick else [50, 100]
    steady_ns = [50, 100] if a.quick else [50, 100, 200]
    gust_ns = [50, 100] if a.quick else [50, 100, 200]
    print(f"warm-up (numba kernels: load from cache or compile): {warm_up():.1f} s", flush=True)
    rows, details = [], {"chain": [], "steady": [], "gust": [], "moordyn": md.version}

    # ---- hanging chain
    for N in chain_ns:
        ours = our_chain(2.0, N)
        tight = None if a.no_reference else our_chain(2.0, N, rtol=CHAIN_TIGHT_RTOL)
        ref = None if a.no_reference else our_chain(2.0, N, rtol=CHAIN_REF_RTOL)
        theirs = md.run("chain", 2.0, N)
        details["chain"].append(dict(ours=ours, tight=tight, reference=ref, moordyn=theirs))
        print(f"  chain L=2 N={N}: ours f1={ours['f1']:.6f} f2={ours['f2']:.6f} "
              f"rtf={ours['rtf']:.1f}" + (f"; MoorDyn f1={theirs['f1']:.6f} f2={theirs['f2']:.6f} "
                                          f"rtf={theirs['rtf']:.1f}" if theirs else ""), flush=True)
        acc = lambda r: max(abs(r["err1_lump"]), abs(r["err2_lump"]))  # noqa: E731
        rows.append(dict(case="chain L=2 m", N=N, acc_name="max|f/f_lump-1| (f1,f2)",
                         acc_ours=_fmt(acc(ours), ".2e"), acc_md=_fmt(acc(theirs) if theirs else None, ".2e"),
                         speed_name="real-time factor", speed_ours=_fmt(ours["rtf"], ".1f"),
                         speed_md=_fmt(theirs["rtf"] if theirs else None, ".1f"),
                         ratio=_fmt(ours["rtf"] / theirs["rtf"] if theirs else None, ".1f") + ("x" if theirs else "")))
        if ref is not None:
            dev = lambda r: max(abs(r["f1"] / ref["f1"] - 1), abs(r["f2"] / ref["f2"] - 1))  # noqa: E731
            rows.append(dict(case="  integration error", N=N, acc_name="max|f/f_ref-1| (f1,f2)",
                             acc_ours=_fmt(dev(ours), ".1e"), acc_md=_fmt(dev(theirs) if theirs else None, ".1e"),
                             speed_name="", speed_ours="", speed_md="", ratio=""))
            rows.append(dict(case=f"  rtol {CHAIN_TIGHT_RTOL:g}", N=N, acc_name="max|f/f_ref-1| (f1,f2)",
                             acc_ours=_fmt(dev(tight), ".1e"), acc_md=_fmt(dev(theirs) if theirs else None, ".1e"),
                             speed_name="real-time factor", speed_ours=_fmt(tight["rtf"], ".1f"),
                             speed_md=_fmt(theirs["rtf"] if theirs else None, ".1f"),
                             ratio=_fmt(tight["rtf"] / theirs["rtf"] if theirs else None, ".1f") + ("x" if theirs else "")))

    # ---- steady states A and B
    for case in ("A", "B"):
        for N in steady_ns:
            ours = our_tether_steady(case, N)
            vert = our_tether_steady(case, N, vertical=True)
            theirs = md.run("tether", case, N, SETTLE, WINDOW, 1 if case == "B" else 0)
            details["steady"].append(dict(ours=ours, vertical=vert, moordyn=theirs))
            if theirs and case == "B":
                details["gust"].append(dict(moordyn=theirs, N=N))
            err = lambda r: math.hypot(r["dx"], r["dz"])  # noqa: E731
            print(f"  case {case} N={N}: ours dx={ours['dx']:+.3f} dz={ours['dz']:+.3f} "
                  f"({ours['wall']:.3f} s, vertical start {vert['wall']:.3f} s)"
                  + (f"; MoorDyn dx={theirs['dx']:+.3f} dz={theirs['dz']:+.3f} settle "
                     f"{theirs['settle_wall']:.2f} s" if theirs else ""), flush=True)
            rows.append(dict(case=f"tether {case} steady", N=N, acc_name="|top - ref| (m)",
                             acc_ours=_fmt(err(vert), ".3f"), acc_md=_fmt(err(theirs) if theirs else None, ".3f"),
                             speed_name="time to steady state (s)", speed_ours=_fmt(vert["wall"], ".3f"),
                             speed_md=_fmt(theirs["settle_wall"] if theirs else None, ".2f"),
                             ratio=_fmt(theirs["settle_wall"] / vert["wall"] if theirs else None, ".0f") + ("x" if theirs else "")))

    # ---- gust response (case B); MoorDyn's window is timed inside its case-B run above
    md_gust = {g["N"]: g["moordyn"] for g in details["gust"]}
    ref_gust = None if a.no_reference else our_tether_gust(max(gust_ns), rtol=TETHER_REF_RTOL)
    for N in gust_ns:
        ours = our_tether_gust(N)
        theirs = md_gust.get(N)
        details["gust"].append(dict(ours=ours, N=N))
        print(f"  gust N={N}: ours max dx={ours['gust_max_dx']:.3f} m, max T_anchor="
              f"{ours['gust_max_T_anchor']:.0f} N, rtf={ours['rtf']:.0f}"
              + (f"; MoorDyn {theirs['gust_max_dx']:.3f} m, {theirs['gust_max_T_anchor']:.0f} N, "
                 f"rtf={theirs['rtf']:.0f}" if theirs else ""), flush=True)
        if ref_gust is not None:
            acc_name = f"|peak dx - ref| (m), ref {ref_gust['gust_max_dx']:.3f}"
            acc = lambda r: abs(r["gust_max_dx"] - ref_gust["gust_max_dx"])  # noqa: E731
        else:
            acc_name, acc = "peak dx (m)", (lambda r: r["gust_max_dx"])
        rows.append(dict(case="tether B 1-cos gust", N=N, acc_name=acc_name,
                         acc_ours=_fmt(acc(ours), ".3f"), acc_md=_fmt(acc(theirs) if theirs else None, ".3f"),
                         speed_name="real-time factor (600 s)", speed_ours=_fmt(ours["rtf"], ".0f"),
                         speed_md=_fmt(theirs["rtf"] if theirs else None, ".0f"),
                         ratio=_fmt(ours["rtf"] / theirs["rtf"] if theirs else None, ".1f") + ("x" if theirs else "")))
        if ref_gust is not None:
            accT = lambda r: abs(r["gust_max_T_anchor"] / ref_gust["gust_max_T_anchor"] - 1)  # noqa: E731
            rows.append(dict(case="", N=N, acc_name=f"|peak T_anchor/ref - 1|, ref {ref_gust['gust_max_T_anchor']:.0f} N",
                             acc_ours=_fmt(accT(ours), ".1e"), acc_md=_fmt(accT(theirs) if theirs else None, ".1e"),
                             speed_name="", speed_ours="", speed_md="", ratio=""))
    details["gust_reference"] = ref_gust

    print()
    print(f"tetherdyn vs MoorDyn {md.version or '(not available)'}, same cases, same run, this machine "
          f"({os.cpu_count()} cores); chain rtol = {CHAIN_RTOL:g}, tether rtol = {TETHER_RTOL:g}")
    print_table(rows, md.available)
    print(f"accuracy: chain vs the lumped-chain theory (both codes hit the same floor, set by the pulse\n"
          f"amplitude), and the integration error alone: f against our converged run (rtol "
          f"{CHAIN_REF_RTOL:g}) of the same\nlumped chain, ours at rtol {CHAIN_RTOL:g} and at "
          f"{CHAIN_TIGHT_RTOL:g}; tether steady vs Irvine (A) / the drag-cable ODE (B); gust peaks vs\n"
          f"our converged N = {max(gust_ns)} run (rtol {TETHER_REF_RTOL:g}). Steady speed: our Newton "
          "solve from the vertical tether (wind continuation)\nagainst MoorDyn's 5000 s settle; "
          "ratio = MoorDyn time / ours.")
    (OUT / "bench-peers.json").write_text(json.dumps(details, indent=1, default=float))
    print(f"details: {OUT / 'bench-peers.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
