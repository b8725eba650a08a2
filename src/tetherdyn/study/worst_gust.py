"""The study's worst gust, searched (tetherdyn.sweep.worst) rather than taken from the gust set.

The search runs on the study's ship-based VHATB scenario at the study's element count over
the case bands of :mod:`.cases` (jet 10 m/s, near the balloon 5 m/s, full height 5 m/s),
both axes, open loop and (when control is available) the nominal closed loop, for the gust
duration from half the shortest to twice the longest period of the relevant modes
(:func:`tetherdyn.sweep.worst.relevant_modes`: down to the axial mode near 22 s). Its runs
are stored in ``<out>/worst-gust/`` like any sweep, so an interrupted study resumes them.
The full search extends the range by up to two grid points past an end where a maximum lies
(to about 3.3x its top); ``quick`` keeps it short: a coarser grid, no extension, one
refinement of few runs.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from tetherdyn.study import cases as C

SEARCH = {"full": {"coarse": 8, "refine": 2, "max_evaluations": 8, "extend": 2},
          "quick": {"coarse": 4, "refine": 1, "max_evaluations": 4, "extend": 0}}


def search_setup(quick: bool, loops: list[str]):
    """The :class:`~tetherdyn.sweep.worst.WorstCaseSetup` of the study (module docstring)."""
    from tetherdyn.scenarios.loader import load_scenario  # noqa: PLC0415
    from tetherdyn.solvers.modes import modes  # noqa: PLC0415 (the study imports its sections lazily)
    from tetherdyn.sweep import worst  # noqa: PLC0415

    base, extra = C.base_scenario_name()
    overrides = {**extra, "tether.elements": C.QUICK_ELEMENTS if quick else C.FULL_ELEMENTS}
    table = worst.relevant_modes(modes(load_scenario(base, overrides), 20).table())
    profiles = tuple(worst.Profile(name, amp, alt, taper) for name, (alt, taper, amp, _) in C.BANDS.items())
    space = worst.SearchSpace(worst.duration_range(table), profiles, tuple(C.AXES),
                              tuple(loops), **SEARCH["quick" if quick else "full"])
    after = C.QUICK_AFTER_GUST if quick else C.AFTER_GUST
    return worst.WorstCaseSetup(base, overrides, space, C.GUST_START, after, tuple(table))


def worst_gust_section(outdir: Path, quick: bool, loops: list[str], workers: int,
                       progress: bool = True, tell: Callable[[str], None] = lambda text: None) -> dict:
    """The search's worst gust per objective and loop, its summary lines and where its runs are;
    ``{"status": "not available: ..."}`` when the sweep machinery (Dask) is missing. ``tell``
    hears the step after the runs' bar (gathering them)."""
    try:
        import distributed  # noqa: F401, PLC0415 (the optional sweep extra)
    except ImportError as exc:
        return {"status": f"not available: {exc.name} missing"}
    from tetherdyn.scenarios.loader import load_scenario  # noqa: PLC0415
    from tetherdyn.sweep.execute import ClusterOptions, Progress, Runner, dask_client  # noqa: PLC0415
    from tetherdyn.sweep.store import Store  # noqa: PLC0415
    from tetherdyn.sweep.worst import find_worst, write_search  # noqa: PLC0415

    setup = search_setup(quick, loops)
    store = Store(Path(outdir) / "worst-gust")
    bar = Progress(None, enabled=progress, label="worst-gust search")
    try:
        with dask_client(ClusterOptions(workers=workers)) as client:
            has_control = load_scenario(setup.source, setup.overrides).control is not None
            result = find_worst(setup, Runner(client, store, bar), has_control)
    finally:
        bar.close()
    tell(f"gathering the search's {len(result.evaluations)} runs into {store.folder}")
    doc = write_search(result, setup, store)
    return {"status": "ok", "worst": doc["worst"], "summary": doc["summary"],
            "evaluations": doc["evaluations"], "durations_s": doc["space"]["durations_s"],
            "folder": str(store.folder)}
