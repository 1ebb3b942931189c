"""``balancecam measure``: oscilloscope trigger-wheel records → speed.csv, torque.csv, plots."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .. import measured
from .._plotting import pyplot
from ..errors import UserError
from ..output import check_out, result_dir, write_csv, write_json

DESCRIPTION = """\
Turn trigger-wheel oscilloscope records (one CSV per run) into the crank speed
over the cycle, its run-to-run scatter and the net crank torque T = I dω/dt
(thesis §3.4). Formats: plain CSV (time + voltage columns), Keysight/Agilent
InfiniiVision, Tektronix and Rigol exports. Speed from the time between zero
crossings (both directions by default, Schmitt hysteresis, sub-sample
interpolation); angle reference from a missing-tooth gap and/or a reference
channel; four-stroke phase from the reference channel, the scope trigger or the
speed signature. Writes speed.csv, torque.csv, runs.csv, summary.json and plots.
"""


MIN_SPEED_RAD_S = 1.0
"""A mean speed below this from a record is taken for a unit error (milliseconds read as seconds)."""
MAX_SPEED_RAD_S = 10_000.0
"""... and above this (about 95 000 rpm)."""


def register(subparsers):
    p = subparsers.add_parser("measure", help="trigger-wheel oscilloscope records -> speed and torque",
                              description=DESCRIPTION)
    p.add_argument("signals", nargs="+", metavar="SIGNAL.csv", help="one oscilloscope record per run")
    p.add_argument("--teeth", type=int, required=True,
                   help="tooth positions on the wheel, missing ones included (thesis: 36)")
    p.add_argument("--inertia-kg-m2", type=float, required=True,
                   help="inertia referred to the crank [kg m^2] (GX120 with flywheel: 0.01474)")
    p.add_argument("--missing-teeth", type=int, default=0, help="teeth missing in the gap (36-1 wheel: 1)")
    p.add_argument("--channel", default=None, help="tooth-signal channel (default: the first)")
    p.add_argument("--reference-channel", default=None,
                   help="once-per-cycle reference channel (cam sensor), e.g. ch2")
    p.add_argument("--phase-offset-deg", type=float, default=0.0,
                   help="crank angle [deg, 0 = TDC start of intake] of the reference mark (first tooth "
                        "edge after the gap) in the reference revolution; see docs/measurement.md")
    p.add_argument("--cycle-phase", choices=measured.CYCLE_PHASE_METHODS, default=None,
                   help="how the four-stroke phase is found (default: reference with "
                        "--reference-channel, else speed)")
    p.add_argument("--cycle", choices=sorted(measured.CYCLE_DEG), default="four-stroke")
    p.add_argument("--edges", choices=("both", "rising", "falling"), default="both",
                   help="zero crossings used (thesis: both)")
    p.add_argument("--hysteresis", type=float, default=0.3,
                   help="Schmitt thresholds as a fraction of the signal half range (default 0.3)")
    p.add_argument("--no-dc-removal", action="store_true", help="do not subtract the signal mid-range")
    p.add_argument("--grid-deg", type=float, default=None,
                   help="output angle step [deg] (default: half the tooth pitch with both edges)")
    p.add_argument("--smooth-deg", type=float, default=25.0,
                   help="periodic moving-average width on the mean speed before differentiating "
                        "[deg] (default 25; 0 = none)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--out", default=None,
                   help="output folder (default results/<first signal stem>/measure)")
    p.set_defaults(func=run)


def _progress(msg):
    print(f"measure: {msg}", file=sys.stderr)


def run(args) -> int:
    if not 0 <= args.smooth_deg <= 360:
        raise UserError(f"--smooth-deg: {args.smooth_deg:g} must be from 0 to 360")
    if not 2 <= args.teeth <= 10_000:
        raise UserError(f"--teeth: {args.teeth} must be from 2 to 10000")
    if not 0 < args.inertia_kg_m2 <= 100:
        raise UserError(f"--inertia-kg-m2: {args.inertia_kg_m2:g} must be > 0 and at most 100")
    if not -720 <= args.phase_offset_deg <= 720:
        raise UserError(f"--phase-offset-deg: {args.phase_offset_deg:g} must be from -720 to 720")
    if args.grid_deg is not None and not 0.01 <= args.grid_deg <= 30:
        raise UserError(f"--grid-deg: {args.grid_deg:g} must be from 0.01 to 30")
    if not 0 < args.hysteresis < 1:
        raise UserError(f"--hysteresis {args.hysteresis:g}: allowed 0 < h < 1")
    pitch = 360.0 / args.teeth if args.teeth > 0 else 0.0
    step = args.grid_deg or (pitch / 2 if args.edges == "both" else pitch)
    points = max(1, int(round(args.smooth_deg / step))) if step > 0 else 1
    out = Path(args.out) if args.out else Path("results") / Path(args.signals[0]).stem / "measure"
    check_out(out)
    result = measured.measure(
        args.signals, args.teeth, args.inertia_kg_m2, missing_teeth=args.missing_teeth,
        channel=args.channel, reference_channel=args.reference_channel, cycle=args.cycle,
        cycle_phase=args.cycle_phase, offset_deg=args.phase_offset_deg, edges=args.edges,
        hysteresis=args.hysteresis, remove_dc=not args.no_dc_removal, grid_deg=args.grid_deg,
        smooth_points=points, progress=_progress)
    mean = result.summary["mean"]["mean_rad_s"]
    if not (np.isfinite(mean) and MIN_SPEED_RAD_S <= mean <= MAX_SPEED_RAD_S):
        raise UserError(f"SIGNAL.csv: mean speed {mean:.4g} rad/s is outside {MIN_SPEED_RAD_S:g} to "
                        f"{MAX_SPEED_RAD_S:g} rad/s; check the record's time unit and --teeth")
    result.summary["parameters"]["smooth_deg"] = points * step if points > 1 else 0.0
    with result_dir(out) as tmp:
        write_results(result, tmp, plots=not args.no_plots)
    s = result.summary
    _progress(f"{len(result.runs)} runs: mean {s['mean']['mean_rad_s']:.2f} rad/s, "
              f"std {s['mean']['std_rad_s']:.2f} rad/s, amplitude {s['mean']['amplitude_rad_s']:.2f} rad/s; "
              f"torque std {s['torque']['std_Nm']:.2f} N m, peak {s['torque']['max_Nm']:.1f} N m "
              f"at {s['torque']['max_at_deg']:.0f} deg")
    print(f"wrote {out}/")
    return 0


def write_results(result: measured.MeasureResult, folder, plots=True):
    """Write speed.csv, torque.csv, runs.csv, summary.json (and plots) into ``folder``."""
    folder = Path(folder)
    write_csv(folder / "speed.csv", {"crank_angle_deg": result.theta_deg, "omega_rad_s": result.omega_rad_s,
                                     "omega_std_rad_s": result.omega_std_rad_s})
    write_csv(folder / "torque.csv", {"crank_angle_deg": result.theta_deg, "torque_Nm": result.torque_Nm})
    runs = {"crank_angle_deg": result.theta_deg}
    runs.update({f"run{i + 1:02d}_omega_rad_s": r.omega_rad_s for i, r in enumerate(result.runs)})
    write_csv(folder / "runs.csv", runs)
    write_json(folder / "summary.json", result.summary)
    if plots:
        plot_results(result, folder)


def plot_results(result: measured.MeasureResult, folder):
    """Plots in the style of thesis Fig. 65/71 (runs), 72/74 (mean), 75 (torque), 76 (both)."""
    plt = pyplot()

    folder = Path(folder)
    th = result.theta_deg
    cyc = th[-1] + (th[1] - th[0])
    ticks = np.arange(0, cyc + 1, 90)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, r in enumerate(result.runs):
        ax.plot(th, r.omega_rad_s, lw=0.9, label=f"run {i + 1}")
    ax.set(xlabel="crank angle [deg]", ylabel="ω [rad/s]", title="Speed per run", xticks=ticks, xlim=(0, cyc))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=5)
    fig.tight_layout()
    fig.savefig(folder / "speed_runs.png", dpi=120)
    plt.close(fig)

    s = result.summary["mean"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.fill_between(th, result.omega_rad_s - result.omega_std_rad_s, result.omega_rad_s + result.omega_std_rad_s,
                    color="tab:red", alpha=0.25, label="±1 std between runs")
    ax.plot(th, result.omega_rad_s, color="tab:red", label=f"mean of {len(result.runs)} runs")
    ax.axhline(s["mean_rad_s"], color="k", lw=0.8, label=f"mean {s['mean_rad_s']:.2f} rad/s")
    ax.set(xlabel="crank angle [deg]", ylabel="ω [rad/s]", xticks=ticks, xlim=(0, cyc),
           title=f"Mean speed: std {s['std_rad_s']:.2f} rad/s, amplitude {s['amplitude_rad_s']:.2f} rad/s")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "speed_mean.png", dpi=120)
    plt.close(fig)

    tq = result.summary["torque"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(th, result.torque_raw_Nm, color="tab:orange", lw=0.8, label="I dω/dt, unsmoothed")
    ax.plot(th, result.torque_Nm, color="tab:purple", label="smoothed (torque.csv)")
    ax.set(xlabel="crank angle [deg]", ylabel="net torque [N m]", xticks=ticks, xlim=(0, cyc),
           title=f"Net torque: std {tq['std_Nm']:.2f} N m, amplitude {tq['amplitude_Nm']:.2f} N m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "torque.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(th, result.omega_rad_s, color="tab:red", label="speed")
    ax.set(xlabel="crank angle [deg]", ylabel="ω [rad/s]", xticks=ticks, xlim=(0, cyc))
    ax2 = ax.twinx()
    ax2.plot(th, result.torque_Nm, color="tab:purple", label="net torque (smoothed)")
    ax2.set_ylabel("net torque [N m]")
    ax.grid(alpha=0.3)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower right", fontsize=8)
    ax.set_title("Mean speed and net torque")
    fig.tight_layout()
    fig.savefig(folder / "speed_torque.png", dpi=120)
    plt.close(fig)
