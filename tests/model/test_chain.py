"""The inextensible chain model: modes, statics, drift, moving base, energy, slack, runs."""
from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
import pytest
from scipy import linalg, special

from scenario_factory import hanging_chain, tethered_balloon
from tetherdyn.cli import main
from tetherdyn.model.build import build_model
from tetherdyn.model.chain import ChainModel, SlackLinkWarning
from tetherdyn.numerics.differences import SparseDifferentiator
from tetherdyn.scenarios.loader import list_builtin, load_scenario
from tetherdyn.solvers.simulate import simulate
from tetherdyn.solvers.steady import solve_steady

INEXTENSIBLE = {"model": "inextensible"}
TIGHT = {"rtol": 1e-9, "atol_position": 1e-10}  # integration error well below the checks


def chain(**changes):
    return hanging_chain(tether={**INEXTENSIBLE, **changes.pop("tether", {})}, **changes)


def balloon(**changes):
    return tethered_balloon(tether={**INEXTENSIBLE, **changes.pop("tether", {})}, **changes)


def effective_gravity(model) -> float:
    """g (1 - rho A / mu) [m/s^2]: weight less buoyancy per unit mass of the tether."""
    tp = model.tether
    rho = model.scenario.environment.air_density
    return model.gravity * (1.0 - rho * tp.outer_area / tp.mass_per_length)


def lumped_chain_frequencies(n: int, length: float, g: float, count: int) -> np.ndarray:
    """Lateral frequencies [rad/s] of N point masses on N rigid links hanging from a pin.

    Node 0 (free end) carries half a link's mass, the others a whole one; link j (nodes
    j, j+1) carries the weight of nodes 0..j, so its lateral stiffness is T_j / l.
    """
    ell = length / n
    mass = np.ones(n)
    mass[0] = 0.5
    k = g * np.cumsum(mass) / ell  # per unit mass of a whole link
    stiff = np.zeros((n, n))
    for j in range(n):
        stiff[j, j] += k[j]
        if j + 1 < n:
            stiff[j + 1, j + 1] += k[j]
            stiff[j, j + 1] = stiff[j + 1, j] = -k[j]
    return np.sqrt(linalg.eigh(stiff, np.diag(mass), eigvals_only=True)[:count])


def lateral_modes(model, y_eq, count) -> tuple[np.ndarray, np.ndarray]:
    """Lowest in-plane lateral frequencies [rad/s] and shapes (node, mode) of the
    linearised right-hand side (x of every node; zero at driven nodes)."""
    n = model.n_dof
    jac = SparseDifferentiator(model.jacobian_sparsity(), np.full(2 * n, 1e-3), rel_step=1e-7)(
        lambda y: model.rhs(0.0, y), y_eq).toarray()
    free = model.dof[:, 0] >= 0
    x = model.dof[free, 0]
    omega2, vectors = np.linalg.eig(-jac[n:, :n][np.ix_(x, x)])
    order = np.argsort(omega2.real)[:count]
    shapes = np.zeros((model.n_nodes, count))
    shapes[free] = vectors[:, order].real
    return np.sqrt(omega2[order].real), shapes


def chain_energy(model, r, v) -> float:
    """Kinetic (with the balloon's added mass) + gravity + buoyancy [J], constant density."""
    rho = model.scenario.environment.air_density
    g = model.gravity
    mass = model.node_mass.copy()
    lift = np.zeros(model.n_nodes)
    lift[:-1] += 0.5 * rho * model.tether.outer_area * model.l0
    lift[1:] += 0.5 * rho * model.tether.outer_area * model.l0
    if model.balloon is not None:
        mass[-1] += model.balloon.added_mass_coefficient * rho * model.balloon.volume
        lift[-1] += rho * model.balloon.volume
    return 0.5 * np.sum(mass * np.sum(v * v, axis=1)) + g * np.sum((model.node_mass - lift) * r[:, 2])


def link_errors(model, positions) -> np.ndarray:
    """max_j | |r_{j+1} - r_j| / l_j - 1 | per sample of a (time, node, xyz) array."""
    return np.max(np.abs(np.linalg.norm(np.diff(positions, axis=1), axis=2) / model.l0 - 1.0), axis=1)


def tilted_chain(model, angle: float) -> np.ndarray:
    """Nodes of the chain straight, turned by ``angle`` [rad] about its pin (x-z plane)."""
    s = np.linspace(1.0, 0.0, model.n_nodes)  # arc length from the pin / L
    top = np.asarray(model.scenario.top.position, float)
    r = np.tile(top, (model.n_nodes, 1))
    r[:, 0] += s * model.tether.length * math.sin(angle)
    r[:, 2] -= s * model.tether.length * math.cos(angle)
    return r


# --------------------------------------------------------------------------- modes
@pytest.mark.parametrize("n", [20, 40])
def test_hanging_chain_frequencies(n):
    """Lumped chain exactly; Bessel J0 zeros within the O(1/N^2) discretisation error."""
    model = build_model(chain(tether={"elements": n}))
    assert isinstance(model, ChainModel)
    st = solve_steady(model)
    assert st.converged, st.message
    omega, _ = lateral_modes(model, st.state, 2)
    g, length = effective_gravity(model), model.tether.length
    np.testing.assert_allclose(omega, lumped_chain_frequencies(n, length, g, 2), rtol=1e-6)
    bessel = special.jn_zeros(0, 2) / 2.0 * math.sqrt(g / length)
    error = omega / bessel - 1.0
    # measured: -7.4e-4, -9.6e-3 at N = 20 and a quarter of that at N = 40 (cf. MoorDyn)
    assert np.all(error < 0.0)
    assert np.all(np.abs(error) * n**2 < [0.35, 4.0])


def test_first_mode_period_in_time_domain():
    """A small swing in the first mode keeps the linearised frequency."""
    model = build_model(chain(tether={"elements": 20}, simulation={"output_interval": 0.01}))
    st = solve_steady(model)
    omega, shape = lateral_modes(model, st.state, 1)
    omega = omega[0]
    r = st.positions.copy()
    r[:, 0] += 1e-3 * shape[:, 0] / np.max(np.abs(shape))
    result = simulate(model.scenario, duration=4 * 2 * math.pi / omega, model=model, y0=model.pack(r))
    ds = result.dataset
    x, t = ds["position"].values[:, 0, 0], ds["time"].values
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    crossing = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    period = np.mean(np.diff(crossing))
    assert abs(period * omega / (2 * math.pi) - 1.0) < 1e-4


# --------------------------------------------------------------------------- statics
def test_hanging_chain_tension_is_the_weight_below():
    model = build_model(chain(tether={"elements": 20}))
    st = solve_steady(model)
    assert st.converged, st.message
    nodes_below = 0.5 + np.arange(model.n_nodes - 1)  # half node 0, then whole nodes
    weight = effective_gravity(model) * model.tether.mass_per_length * model.l0 * nodes_below
    np.testing.assert_allclose(st.tension, weight, rtol=1e-9)
    np.testing.assert_allclose(st.positions[:, 2], np.linspace(0.0, 1.0, model.n_nodes), atol=1e-12)


def test_tethered_balloon_still_air_tension():
    """T_j = net lift - net weight of the tether above the middle of link j; the top at z = L."""
    model = build_model(balloon())
    st = solve_steady(model)
    assert st.converged, st.message
    tp, b = model.tether, model.balloon
    rho = model.scenario.environment.air_density
    lift = (rho * b.volume - b.mass) * model.gravity
    s_mid = (np.arange(tp.elements) + 0.5) * tp.element_length
    expected = lift - effective_gravity(model) * tp.mass_per_length * (tp.length - s_mid)
    np.testing.assert_allclose(st.tension, expected, rtol=1e-9)
    assert abs(st.positions[-1, 2] - tp.length) < 1e-9 * tp.length


# --------------------------------------------------------------------------- dynamics
def test_link_lengths_do_not_drift_in_a_long_large_swing():
    """30 deg release of a 10-link chain, 50 first-mode periods (~100 s). The whipping end
    makes the steps accuracy-limited, so the link errors follow the tolerances (4.6e-6 at
    the default rtol = 1e-6); they stay bounded, they do not grow."""
    model = build_model(chain(tether={"elements": 10}, simulation={
        "output_interval": 0.05, "rtol": 1e-10, "atol_position": 1e-11}))
    y0 = model.pack(tilted_chain(model, math.radians(30.0)))
    result = simulate(model.scenario, duration=100.0, model=model, y0=y0)
    errors = link_errors(model, result.dataset["position"].values)
    assert np.max(errors) < 1e-8
    assert np.max(np.abs(result.dataset["position"].values[:, 0, 0])) > 0.4  # it did swing


@pytest.mark.parametrize("case", ["chain", "balloon"])
def test_energy_is_conserved_without_drag(case):
    """No drag, no tether added mass, constant density: kinetic + potential stays put
    (to 2e-5 of the peak kinetic energy at the default rtol = 1e-6, 6e-8 at 1e-8)."""
    if case == "chain":
        model = build_model(chain(tether={"elements": 12}, simulation=TIGHT | {"output_interval": 0.02}))
        r0, v0 = tilted_chain(model, math.radians(40.0)), None
        duration = 6.0
    else:
        model = build_model(balloon(tether={"elements": 8, "length": 20.0},
                                    simulation=TIGHT | {"output_interval": 0.1}))
        st = solve_steady(model)
        r0 = st.positions.copy()
        r0[:, 0] += 2.0 * np.sin(np.pi * r0[:, 2] / (2 * r0[-1, 2]))
        v0 = np.zeros_like(r0)
        v0[-1, 1] = 0.5
        duration = 30.0
    y0 = model.pack(r0, v0)
    ds = simulate(model.scenario, duration=duration, model=model, y0=y0).dataset
    energy = np.array([chain_energy(model, r, v) for r, v in
                       zip(ds["position"].values, ds["velocity"].values)])
    kinetic = np.array([chain_energy(model, np.zeros_like(r), v) for r, v in
                        zip(ds["position"].values, ds["velocity"].values)])
    assert np.max(kinetic) > 1e-4
    assert np.max(np.abs(energy - energy[0])) < 1e-6 * np.max(kinetic)


def harmonic_base(amplitude, period):
    """Base motion r0 + a (cos(w t) - 1): starts at rest, so the steady state is consistent."""
    return {"kind": "prescribed", "motion": {"kind": "harmonic", "amplitude": amplitude,
                                             "period": period, "phase_deg": 90.0}}


def test_vertically_moving_base_carries_the_rigid_chain():
    """Base heaving under a vertical tethered balloon, no drag: the chain moves as one body,
    so T_j = static T_j - (mass of the nodes above link j, with added mass) * a_base."""
    amp, period = 0.5, 10.0
    model = build_model(balloon(base=harmonic_base([0.0, 0.0, amp], period),
                                simulation={"output_interval": 0.25}))
    ds = simulate(model.scenario, duration=period, model=model).dataset
    t, pos, tension = ds["time"].values, ds["position"].values, ds["tension"].values
    omega = 2 * math.pi / period
    heave = amp * (np.cos(omega * t) - 1.0)
    np.testing.assert_allclose(pos[:, :, 2] - pos[0, :, 2], np.repeat(heave[:, None], model.n_nodes, 1),
                               atol=1e-8)
    b = model.balloon
    rho = model.scenario.environment.air_density
    mass_above = np.cumsum(model.node_mass[::-1])[::-1][1:]  # nodes j+1..N of link j
    mass_above += b.added_mass_coefficient * rho * b.volume
    a_base = -amp * omega**2 * np.cos(omega * t)
    np.testing.assert_allclose(tension, tension[0] - np.outer(a_base - a_base[0], mass_above),
                               rtol=1e-7)


def test_horizontally_moving_base_keeps_the_links():
    """A base swinging sideways drives the balloon: lengths hold, tensions stay positive."""
    model = build_model(balloon(base=harmonic_base([3.0, 0.0, 0.0], 8.0),
                                simulation={"output_interval": 0.2}))
    ds = simulate(model.scenario, duration=16.0, model=model).dataset
    pos = ds["position"].values
    base = 3.0 * (np.cos(2 * math.pi * ds["time"].values / 8.0) - 1.0)
    np.testing.assert_allclose(pos[:, 0, 0], base, atol=1e-12)
    assert np.max(link_errors(model, pos)) < 1e-8
    assert np.ptp(pos[:, -1, 0]) > 1.0  # the balloon follows
    assert np.min(ds["tension"].values) > 0.0


def test_compressed_link_is_reported():
    """A 'balloon' heavier than air on a vertical chain: every link would have to push."""
    model = build_model(balloon(balloon={"envelope_mass": 400.0}))
    r = np.zeros((model.n_nodes, 3))
    r[:, 2] = np.linspace(0.0, model.tether.length, model.n_nodes)
    y = model.pack(r)
    with pytest.warns(SlackLinkWarning, match="compressive"):
        model.nodes(1.5, y)
    assert np.all(model.work.tension < 0.0)
    assert model.slack_times == {j: 1.5 for j in range(1, model.n_nodes)}


# --------------------------------------------------------------------------- scenarios
def test_builtin_inextensible_hanging_chain_runs():
    sc = load_scenario("hanging-chain-inextensible")
    assert sc.tether.model.value == "inextensible"
    result = simulate(sc, duration=1.0)
    ds = result.dataset
    assert result.status == "completed"
    assert "tension" in ds and ds["tension"].dims == ("time", "element")
    assert np.all(ds["tension"].values > 0.0)
    assert np.max(link_errors(result.model, ds["position"].values)) < 1e-8


def test_ship_base_runs():
    """Ship base: node 0 moves horizontally with the ship, z fixed at the sea surface."""
    model = build_model(balloon(base={"kind": "ship"}, environment={
        "wind": {"profile": "uniform", "speed": 3.0}}, tether={"drag_coefficient": 1.0},
        balloon={"drag_coefficient": 0.4},
        simulation={"output_interval": 1.0, "initial": "vertical"}))
    result = simulate(model.scenario, duration=20.0, model=model)
    pos = result.dataset["position"].values
    assert np.all(pos[:, 0, 2] == 0.0)
    assert pos[-1, 0, 0] > 0.0  # the balloon has started to pull the (heavy) ship downwind
    assert np.max(link_errors(model, pos)) < 1e-8


def run_cli(name: str, model: str, tmp_path, duration: float = 2.0) -> dict:
    """``tetherdyn run NAME --set tether.model=MODEL`` (no bending for the chain); its JSON."""
    args = ["run", name, "--json", "--no-progress", "--duration", str(duration),
            "--out", str(tmp_path / f"{name}-{model}.nc"), "--set", f'tether.model="{model}"']
    if model == "inextensible" and load_scenario(name).tether.bending:
        args += ["--set", "tether.bending=false"]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(args)
    doc = json.loads(out.getvalue())
    assert code == 0 and doc["status"] == "completed", doc
    return doc


@pytest.mark.parametrize("name", ["hanging-chain", "lab-balloon", "aerostat", "vhatb"])
def test_cli_runs_builtins_as_chains(name, tmp_path):
    """The base built-ins (the vhatb study cases, closed loop, are in the slow test)."""
    doc = run_cli(name, "inextensible", tmp_path)
    assert doc["summary"]["max_top_tension_N"] > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("model", ["extensible", "inextensible"])
def test_cli_runs_every_builtin_with_both_models(model, tmp_path):
    """Every built-in that can take the model (an inextensible scenario has no modulus)."""
    for name, _ in list_builtin():
        if model == "extensible" and load_scenario(name).tether.youngs_modulus is None:
            continue
        run_cli(name, model, tmp_path)
