"""`tetherdyn control SCENARIO`: LQR gain on the ship's thrust, margins, robustness, trade-off."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tetherdyn.cli import interrupts
from tetherdyn.cli.format import format_table, print_json
from tetherdyn.cli.options import (
    add_scenario_arguments,
    check_output,
    default_output,
    load_from_args,
    output_path,
)
from tetherdyn.cli.progress import Phases, announce_compile
from tetherdyn.cli.registry import command
from tetherdyn.errors import ScenarioError

ROBUSTNESS_COLUMNS = ["case", "value", "max_real_pole", "sampled_gap", "disk_margin",
                      "in-plane_altitude_linear_pct", "in-plane_stress_linear_pct",
                      "out-of-plane_lean_linear_pct"]
NONLINEAR_COLUMNS = ["in-plane_altitude_nonlinear_pct", "in-plane_stress_nonlinear_pct",
                     "out-of-plane_altitude_nonlinear_pct", "out-of-plane_stress_nonlinear_pct"]
TRADEOFF_COLUMNS = ["weight", "value", "gain_norm", "max_real_pole", "min_phase_margin_deg",
                    "simultaneous_disk_margin", "in-plane_altitude_reduction_pct",
                    "in-plane_stress_reduction_pct", "in-plane_ship_displacement_m",
                    "in-plane_ship_speed_m_s", "in-plane_thrust_change_N",
                    "out-of-plane_lean_reduction_pct", "out-of-plane_ship_displacement_m",
                    "out-of-plane_thrust_change_N"]

INPUT_COLUMNS = ["input", "feedback", "plane", "disk_margin", "altitude_reduction_pct", "stress_reduction_pct",
                 "closed_ship_peak_thrust_N_horizontal", "max_thrust_N",
                 "closed_ship_peak_speed_m_s_horizontal", "closed_ship_peak_acceleration_m_s2_horizontal",
                 "closed_ship_peak_displacement_m_horizontal"]
CROSS_WIND_COLUMNS = ["plane", "gust_s", "lean_altitude_reduction_pct", "lean_stress_reduction_pct",
                      "lean_lean_reduction_pct", "gusted_altitude_reduction_pct",
                      "gusted_stress_reduction_pct", "gusted_lean_reduction_pct",
                      "lean_thrust_fraction", "gusted_thrust_fraction",
                      "gusted_nominal_max_real_pole"]


def _arguments(p: argparse.ArgumentParser) -> None:
    add_scenario_arguments(p)
    p.add_argument("--weights", type=Path, metavar="FILE",
                   help="TOML with the Bryson allowances (keys of [control.weights]; default: the scenario's)")
    p.add_argument("--out", type=output_path, metavar="K.nc",
                   help="gain file to write (default: results/<scenario name>-lqr.nc)")
    p.add_argument("--robustness", action="store_true",
                   help="nominal gain on off-nominal plants (linear; add --nonlinear for gust runs)")
    p.add_argument("--nonlinear", action="store_true",
                   help="with --robustness: nonlinear open/closed gust runs for every plant (slow)")
    p.add_argument("--tradeoff", action="store_true", help="sweep the LQR weights")
    p.add_argument("--plots", type=output_path, metavar="DIR", help="write the figures into DIR")
    p.add_argument("--integral", choices=("on", "off"),
                   help="integral action (station keeping), default: the scenario's [control.integral] (on)")
    p.add_argument("--lqg", action="store_true",
                   help="output feedback: Kalman filter on the sensors of [control.estimator]; LQG margins")
    p.add_argument("--sensors", metavar="LIST",
                   help="with --lqg: comma-separated sensors (ship_position, ship_velocity, balloon_position, "
                        "base_tension, base_angle, top_tension)")
    p.add_argument("--mpc", action="store_true",
                   help="model-predictive control on the same cost and limits: QP size and OSQP solve times "
                        "in the sampled linear loop")
    p.add_argument("--compare-inputs", action="store_true",
                   help="the ship's input models side by side on the jet-level gust set (nonlinear, slow)")
    p.add_argument("--feedback", choices=("full-state", "output", "both"), default="full-state",
                   help="with --compare-inputs: the state fed back, full state, the Kalman estimate of "
                        "[control.estimator] (output) or both (default: full-state)")
    p.add_argument("--cross-wind-design", action="store_true",
                   help="out-of-plane: the gusted-state design against the lean-cost one (nonlinear, slow)")


def read_weights(path: Path):
    """ControlWeights from a TOML file: the keys at top level, or under [weights] or
    [control.weights]; ScenarioError naming the file, the key and what is allowed."""
    from tetherdyn.scenarios.loader import read_toml_file, validate_table  # noqa: PLC0415
    from tetherdyn.scenarios.schema.control import ControlWeights  # noqa: PLC0415

    label = f"--weights {str(path)!r}"
    data = read_toml_file(path, label)
    control = data.get("control")
    if isinstance(control, dict) and "weights" in control:
        data = control["weights"]
    elif "weights" in data:
        data = data["weights"]
    return validate_table(ControlWeights, data, label, "the weights")


def variant_overrides(args: argparse.Namespace) -> list[str]:
    """``--set`` items of the --integral, --lqg, --sensors and --mpc options (validated by the
    schema with the rest of the scenario)."""
    out = []
    if args.integral is not None:
        out.append(f"control.integral.enabled={'true' if args.integral == 'on' else 'false'}")
    if args.sensors is not None and not args.lqg:
        raise ScenarioError(f"--sensors {args.sensors!r} needs --lqg")
    if args.feedback != "full-state" and not args.compare_inputs:
        raise ScenarioError(f"--feedback {args.feedback} needs --compare-inputs")
    if args.lqg:
        out.append("control.estimator.enabled=true")
    if args.sensors is not None:
        names = [n.strip() for n in args.sensors.split(",")]
        out.append("control.estimator.use=[" + ", ".join(f'"{n}"' for n in names) + "]")
    if args.mpc:
        out.append("control.mpc.enabled=true")
    return out


@command("control", "design the LQR ship controller (integral action, LQG, MPC); margins, robustness and "
         "weight trade-off", _arguments)
def cmd_control(args: argparse.Namespace) -> int:
    args.overrides = list(args.overrides) + variant_overrides(args)
    scenario = load_from_args(args)
    if scenario.base.ship is None:
        raise ScenarioError(f"{scenario.name}: `control` needs base.kind = 'ship', not "
                            f"'{scenario.base.kind.value}' (try the built-in vhatb-ship)")
    out = check_output("--out", args.out or default_output(scenario.name, "-lqr.nc"), default=args.out is None)
    if args.plots:
        check_output("--plots", args.plots, folder=True)
    with interrupts.deferred():  # Ctrl-C inside a library import acts after it
        from tetherdyn.control.design import design_for_scenario
        from tetherdyn.control.design_io import save_design
        from tetherdyn.control.margins import design_margins
        from tetherdyn.control.performance import SampledPlant, linear_gust_table
        from tetherdyn.control.rolloff import sampled_radius
        from tetherdyn.jit_cache import MODEL_KERNELS
        from tetherdyn.model.build import build_model
        from tetherdyn.scenarios.loader import scenario_to_toml
        from tetherdyn.scenarios.schema.control import Control
        from tetherdyn.solvers.linearize import linearize
        from tetherdyn.solvers.steady import solve_steady

    announce_compile(MODEL_KERNELS)
    control = scenario.control or Control()
    weights = read_weights(args.weights) if args.weights else control.weights
    with Phases() as phase:
        phase("steady state")
        model = build_model(scenario)
        steady = solve_steady(model)
        phase("linearisation")
        lm = linearize(model, steady=steady)
        phase("LQR design (Riccati)")
        lm, design = design_for_scenario(scenario, weights, linear_model=lm)
        save_design(design, out, scenario_to_toml(scenario))
        phase("margins")
        margins = design_margins(lm, design)
        phase("linear gust responses")
        plant = SampledPlant.from_linear_model(lm, control.interval)
        report = {
            "scenario": scenario.name, "gain_file": str(out), "weights": design.weights,
            "states": len(design.state_names), "solver": design.solver,
            "gain_norm": design.gain_norm, "max_real_pole": design.max_real_pole,
            "open_loop_max_real_pole": float(design.open_loop_poles.real.max()),
            "control_interval_s": control.interval,
            "sampled_spectral_radius": sampled_radius(plant, design.K, design.rolloff, control.interval),
            "slowest_poles": [[p.real, p.imag] for p in sorted(design.poles, key=lambda p: -p.real)[:6]],
            "margins": margins,
            "linear_gusts": linear_gust_table(lm, design.K, control.interval, plant=plant, integral=design.integral,
                                              rolloff=design.rolloff),
        }
        if design.integral is not None:
            report["integral"] = {"outputs": design.integral.outputs, "allowance_m_s": design.integral.allowance,
                                  "anti_windup": design.integral.anti_windup,
                                  "Ki_norm": float(abs(design.integral.Ki).max())}
        if scenario.control is not None and (scenario.control.estimator.enabled or scenario.control.mpc.enabled):
            from tetherdyn.control.variants import variant_report

            phase("output feedback and MPC")
            report.update(variant_report(scenario, lm, design, plant))
        if args.robustness:
            from tetherdyn.control.robustness import flat_rows, robustness_steps, robustness_table

            phase("robustness on the off-nominal plants" + (" (linear and nonlinear)" if args.nonlinear else ""))
            items = phase.items(robustness_steps(nonlinear=args.nonlinear), "plant" if not args.nonlinear else "step")
            try:
                rows = robustness_table(scenario, design, interval=control.interval, nonlinear=args.nonlinear,
                                        nominal=(lm, steady), progress=items)
            finally:
                items.close()
            report["robustness"] = flat_rows(rows)
        if args.tradeoff:
            from tetherdyn.control.tradeoff import tradeoff_table

            phase("weight trade-off")
            from tetherdyn.control.lqr import input_allowance

            report["tradeoff"] = tradeoff_table(lm, weights, max_thrust=input_allowance(scenario.base.ship),
                                                interval=control.interval)
        if args.compare_inputs:
            from tetherdyn.control.comparison import ASSUMPTIONS, VARIANTS, compare_inputs

            phase("input models side by side (nonlinear gust runs)")
            feedback = ("full-state", "output") if args.feedback == "both" else (args.feedback,)
            models = compare_inputs(scenario, variants=VARIANTS, feedback=feedback,
                                    interval=control.interval, progress=phase.detail)
            if "full-state" in feedback:  # what it takes: the thesis's assumptions, full state
                extra = compare_inputs(scenario, variants=ASSUMPTIONS, interval=control.interval,
                                       progress=phase.detail)
                models = {key: models[key] + extra[key] for key in models}
            report["input_models"] = models
        if args.cross_wind_design:
            from tetherdyn.control.comparison import JET_GUSTS
            from tetherdyn.control.cross_wind import gusted_comparison

            phase("out-of-plane: gusted-state design (nonlinear gust runs)")
            report["cross_wind_design"] = gusted_comparison(
                scenario, gusts=[d for plane, d in JET_GUSTS if plane == "out-of-plane"],
                planes=("out-of-plane", "in-plane"), interval=control.interval, progress=phase.detail)
        if args.plots:
            from tetherdyn.plotting.control import plot_frequency_responses, plot_poles, plot_tradeoff

            phase("plots")
            files = plot_frequency_responses(lm, design, args.plots) + plot_poles(design, args.plots)
            if "tradeoff" in report:
                files += plot_tradeoff(report["tradeoff"], args.plots, scenario.base.ship.max_thrust)
            report["plots"] = [str(f) for f in files]
        phase.done()
    if args.json:
        print_json(report)
    else:
        _print_report(report, args.nonlinear)
    return 0


def _print_report(report: dict, nonlinear: bool) -> None:
    out = sys.stdout
    out.write(f"scenario             {report['scenario']} ({report['states']} states, {report['solver']})\n")
    out.write(f"gain written         {report['gain_file']}\n")
    out.write(f"|K| (largest s.v.)   {report['gain_norm']:.4g} N per state unit\n")
    out.write(f"max real pole        {report['max_real_pole']:.4g} 1/s closed loop, "
              f"{report['open_loop_max_real_pole']:.3g} 1/s open loop\n")
    out.write(f"sampled loop         spectral radius 1 - {1 - report['sampled_spectral_radius']:.3g} at "
              f"{report['control_interval_s']:g} s\n")
    rows = [{"channel": k, **v} for k, v in report["margins"].items() if k != "simultaneous"]
    out.write("\nloop-at-input margins (other channel closed)\n")
    out.write(format_table(rows, ["channel", "gain_margin_lower", "gain_margin_upper", "phase_margin_deg",
                                  "gain_crossover_rad_s", "disk_margin", "disk_gain_lower",
                                  "disk_gain_upper", "disk_phase_margin_deg"]) + "\n")
    sim = report["margins"]["simultaneous"]
    out.write(f"simultaneous disk margin {sim['disk_margin']:.4g}: gains {sim['disk_gain_lower']:.3g}-"
              f"{sim['disk_gain_upper']:.3g}, phase +-{sim['disk_phase_margin_deg']:.3g} deg\n")
    out.write("\nlinear gust responses (10 m/s 1-cos, 180 s, jet band; sampled loop, no saturation)\n")
    gust_rows = [{"gust": case, "loop": loop, **g[loop]} for case, g in report["linear_gusts"].items()
                 for loop in ("open", "closed")]
    out.write(format_table(gust_rows, ["gust", "loop", "altitude_deviation_m", "stress_increase_Pa",
                                       "lean_m", "ship_displacement_m", "ship_speed_m_s",
                                       "thrust_change_N"]) + "\n")
    if "robustness" in report:
        out.write("\nrobustness: nominal gain on off-nominal plants (reductions in %)\n")
        out.write(format_table(report["robustness"], ROBUSTNESS_COLUMNS + (NONLINEAR_COLUMNS if nonlinear else []))
                  + "\n")
    if "tradeoff" in report:
        out.write("\ntrade-off: one weight swept, the others at the design's (linear, reductions in %)\n")
        out.write(format_table(report["tradeoff"], TRADEOFF_COLUMNS) + "\n")
    if "lqg" in report:
        g = report["lqg"]
        out.write(f"\noutput feedback (LQG): {len(g['sensors'])} signals ({', '.join(g['sensors'])}), "
                  f"{g['channels']} channels, delay {g['delay_intervals']} interval(s)\n")
        out.write(f"  Kalman filter spectral radius {g['kalman_spectral_radius']:.6g}; disk margin at the plant "
                  f"input {g['lqg_disk_margin']:.4g} (sampled full-state loop {g['full_state_disk_margin']:.4g})\n")
    if "mpc" in report:
        m = report["mpc"]
        out.write(f"\nMPC: horizon {m['horizon']} x {m['interval_s']:g} s, {m['variables']} QP variables, "
                  f"{m['constraints']} constraints; in-plane gust (sampled linear loop): {m['solves']} solves, "
                  f"median {1e3 * m['solve_time_median_s']:.3g} ms, p95 {1e3 * m['solve_time_p95_s']:.3g} ms, "
                  f"max {1e3 * m['solve_time_max_s']:.3g} ms, {m['fallbacks']} fallbacks\n")
    if "input_models" in report:
        out.write("\ninput models side by side: median reductions over the jet-level gusts [%], "
                  "peak effort over them (full-state feedback)\n")
        out.write(format_table(report["input_models"]["medians"], INPUT_COLUMNS) + "\n")
    if "cross_wind_design" in report:
        out.write("\nlean-cost design about the nominal state vs the gusted-state design "
                  "(nonlinear reductions in %)\n")
        out.write(format_table(report["cross_wind_design"], CROSS_WIND_COLUMNS) + "\n")
    for f in report.get("plots", []):
        out.write(f"plot                 {f}\n")
