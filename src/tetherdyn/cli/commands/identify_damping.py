"""`tetherdyn identify-damping`: axial damping BA and c_j from a free-decay record (eqs. 3.4-3.7)."""
from __future__ import annotations

import argparse
from pathlib import Path

from tetherdyn.cli.format import print_json
from tetherdyn.cli.options import about_option, check_output, output_path
from tetherdyn.cli.registry import command


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", type=Path, metavar="FILE.csv",
                   help="free decay: columns time_s, displacement (any unit); one header line allowed")
    p.add_argument("--axial-rigidity", type=float, required=True, metavar="EA",
                   help="EA of the sample [N]")
    p.add_argument("--sample-length", type=float, required=True, metavar="LS",
                   help="length of the sample that was tested [m]")
    p.add_argument("--sample-mass", type=float, metavar="MS",
                   help="mass on the sample [kg]: also give BA by eq. 3.6 (exact for a massless sample only)")
    p.add_argument("--elements", type=int, metavar="N", help="elements of the model (with --length: c_j)")
    p.add_argument("--length", type=float, metavar="L", help="tether length of the model [m]")
    p.add_argument("--plot", type=output_path, metavar="PNG", help="draw the record, its crests and envelope")


_LABELS = (
    ("extrema_used", "extrema used", ""), ("damped_period_s", "damped period", "s"),
    ("natural_frequency_rad_s", "natural frequency", "rad/s"),
    ("log_decrement", "logarithmic decrement (eq. 3.4)", ""),
    ("log_decrement_std_error", "  standard error", ""),
    ("damping_ratio", "damping ratio (eq. 3.5)", ""), ("noise_rms", "noise rms", "record units"),
    ("sample_stiffness_N_m", "sample stiffness k_s = EA/L_s", "N/m"),
    ("effective_mass_kg", "effective mass k_s/omega_n^2", "kg"),
    ("sample_damping_N_s_m", "sample dashpot A_s = BA/L_s", "N s/m"),
    ("axial_damping_BA_N_s", "BA = 2 zeta EA/omega_n", "N s"),
    ("axial_damping_BA_eq36_N_s", "BA by eq. 3.6 with --sample-mass", "N s"),
    ("element_damping_N_s_m", "element dashpot c_j = BA N/L (eq. 3.7)", "N s/m"),
)


@command("identify-damping",
         "axial damping (BA, c_j) from a free-decay record: log decrement, damping ratio",
         _arguments)
def cmd_identify_damping(args: argparse.Namespace) -> int:
    from tetherdyn.analysis.damping import identify_damping, read_decay_csv

    if args.plot is not None:
        check_output("--plot", args.plot)

    t, x = read_decay_csv(args.file)
    with about_option(f"identify-damping {str(args.file)!r}"):
        found = identify_damping(t, x, axial_rigidity=args.axial_rigidity,
                                 sample_length=args.sample_length, sample_mass=args.sample_mass,
                                 elements=args.elements, tether_length=args.length)
    summary = found.summary()
    if args.plot is not None:
        from tetherdyn.plotting.validation import plot_decay_record

        args.plot.parent.mkdir(parents=True, exist_ok=True)
        plot_decay_record(t, x, found.decay, args.plot, f"free decay {args.file.name}")
        summary["plot"] = str(args.plot)
    if args.json:
        print_json(summary)
        return 0
    for key, label, unit in _LABELS:
        value = summary[key]
        if value is not None:
            print(f"{label:<42} {value:.6g} {unit}".rstrip() if isinstance(value, float)
                  else f"{label:<42} {value}")
    print(f"scenario: [tether] axial_damping = {found.axial_damping:.6g}  # BA [N s]")
    return 0
