#!/usr/bin/env python3
"""Studies of the MRLC experiment, in-process runs: robustness of the bound (17), the learning gain against
the two convergence checks, and baselines.

    study.py --bin MRLC_INPROCESS --src PROJECT_ROOT --out DIR [--only LIST] [--bounds LIST] [--scales LIST]
             [--psi LIST] [--psi-bound B] [--rho LIST] [--seeds S] [--trials K] [--last L]

Robustness (eps_n, eps_d, eps_x0, psi). Every point is a run of the ideal scenario (exact sensors, no
disturbance) with one source of error switched on: uniform force noise of bound eps_n; the dynamics
fluctuation eps_d (A5) or the re-initialisation error eps_x0 (A4), as a multiple of the paper scenario's
values; the forgetting factor psi (Remark 1) at force-noise bound --psi-bound. Seeds 1..S, K trials,
--no-steps. Final bound of a run, per joint: the median of w_true_inf_i (the error from the true state and
force, the w_k of (17)) over its last L trials. Fits final bound = slope x parameter + intercept by least
squares over every run, with R^2, per joint.

Gains (rho). The inertia-scaled gain L2 = rho K_drive^-1 M(theta) / Delta of the ideal scenario, for each
rho: the verdicts of (16) (p_bar < 1) and of the lifted-map check (the run's analysis.txt, made before
trial 0) beside what the run did (the error's growth over K trials).

Baselines. The same task under MRLC, a trajectory-tracking ILC (config/baselines/trajectory-ilc.yaml) and
no learning (config/baselines/pd-only.yaml), K trials each, with steps.csv and each run's own report
(report.py: the same figures for each law), on the default surface and on a steel-like one.

Writes DIR/index.md, DIR/<sweep>.png and keeps every run under DIR/runs/; a run already complete there is
reused. Exit status: 0 done, 2 bad command line, 1 a run failed.
"""

import argparse
import csv
import os
import re
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report import parse_config  # noqa: E402  (the same reader of a run's config.yaml)

W_UNITS = ["m/s", "rad/s", "rad/s"]
E_UNITS = ["m", "rad", "rad"]
JOINT_NAMES = ["joint 1 (z1)", "joint 2 (theta2)", "joint 3 (theta3)"]
DPI = 120
STUDIES = ["eps_n", "eps_d", "eps_x0", "psi", "rho", "baselines"]

# The paper scenario's (config/scenarios/paper.yaml) fluctuation and re-initialisation bounds: the unit of
# the eps_d and eps_x0 sweeps.
PAPER_EPS_D = [0.2, 0.01, 0.01]       # [u] on z1, theta2, theta3
PAPER_EPS_X0 = [1.0e-4, 5.0e-4, 5.0e-4]  # [m, rad, rad]
STIFF_SURFACE = "surface.stiffness=1.0e6"  # steel-like, as config/scenarios/stiff-surface.yaml [N/m^1.5]

BASELINES = [  # (name, label, overlay file under config/ or None)
    ("mrlc", "MRLC (impedance error (48))", None),
    ("trajectory-ilc", "trajectory ILC (theta_d - theta)", "baselines/trajectory-ilc.yaml"),
    ("pd-only", "no learning (PD, trial 0)", "baselines/pd-only.yaml"),
]


def fail(message, status=2):
    print(f"deploy/study: error: {message}", file=sys.stderr)
    sys.exit(status)


def number_list(text, name):
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        fail(f"{name}: '{text}' is not a comma-separated list of numbers")
    if not values:
        fail(f"{name}: empty list")
    return values


def vector(values, scale):
    return "[" + ", ".join(f"{v * scale:g}" for v in values) + "]"


def run_one(args, out, sets, overlays=(), steps=False):
    if os.path.isfile(os.path.join(out, "summary.csv")):
        return  # an earlier, complete run of the same point (the runner refuses to overwrite)
    command = [args.bin, "--robot", os.path.join(args.src, "config", "seiko_tt3000.yaml"),
               "--config", os.path.join(args.src, "config", "scenarios", "ideal.yaml")]
    for overlay in overlays:
        command += ["--config", os.path.join(args.src, "config", overlay)]
    command += ["--trials", str(args.trials), "--quiet", "--out", out]
    if not steps:
        command.append("--no-steps")
    for s in sets:
        command += ["--set", s]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        print(result.stdout, file=sys.stderr)
        fail(f"run failed (exit {result.returncode}): {' '.join(command)}", status=1)


def read_summary(run_dir):
    with open(os.path.join(run_dir, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"{run_dir}/summary.csv: no trials", status=1)
    return rows


def column(rows, name):
    return [float(r[name]) for r in rows]


def final_bound(run_dir, last):
    rows = read_summary(run_dir)
    if len(rows) < last:
        fail(f"{run_dir}/summary.csv: {len(rows)} trials, fewer than --last {last}", status=1)
    return [statistics.median(column(rows[-last:], f"w_true_inf_{i}")) for i in (1, 2, 3)]


def fit(xs, ys):
    """Least squares y = slope x + intercept; returns (slope, intercept, r2)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    slope = sxy / sxx if sxx > 0 else float("nan")
    intercept = my - slope * mx
    ss_tot = sum((y - my) ** 2 for y in ys)
    ss_res = sum((y - (slope * x + intercept)) ** 2 for x, y in zip(xs, ys))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    return slope, intercept, r2


# ------------------------------------------------------------------------------------ robustness (17)

def sweep(args, name, values, sets_of):
    """Runs every (value, seed). Returns points[(value, seed)] = [bound per joint]."""
    points = {}
    for value in values:
        for seed in range(1, args.seeds + 1):
            out = os.path.join(args.out, "runs", f"{name}_{value:g}_seed{seed}")
            run_one(args, out, sets_of(value) + [f"experiment.seed={seed}"])
            points[(value, seed)] = final_bound(out, args.last)
            print(f"  {name} = {value:g}, seed {seed}: final bound "
                  + ", ".join(f"{b:.4g}" for b in points[(value, seed)]), flush=True)
    return points


def plot_sweep(plt, points, values, seeds, xlabel, title, path):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), constrained_layout=True)
    fits = []
    for i, ax in enumerate(axes):
        xs = [v for v in values for s in seeds]
        ys = [points[(v, s)][i] for v in values for s in seeds]
        slope, intercept, r2 = fit(xs, ys)
        fits.append((slope, intercept, r2))
        for k, s in enumerate(seeds):
            ax.plot(values, [points[(v, s)][i] for v in values], "o", ms=5, alpha=0.75,
                    label=f"seed {s}", color=plt.get_cmap("tab10")(k))
        lo, hi = min(values), max(values)
        ax.plot([lo, hi], [slope * lo + intercept, slope * hi + intercept], "k-", lw=1.2,
                label=f"fit: {slope:.3g} x {'-' if intercept < 0 else '+'} {abs(intercept):.3g}, R^2 = {r2:.4f}")
        ax.set_title(JOINT_NAMES[i], fontsize=11, loc="left")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"final bound: median w_true_inf over last trials [{W_UNITS[i]}]", fontsize=9)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    fig.suptitle(title, fontsize=13)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return fits


def sweep_table(out, name, unit, points, values, seeds, fits):
    out.append(f"| {name} [{unit}] | seed | joint 1 [m/s] | joint 2 [rad/s] | joint 3 [rad/s] |")
    out.append("|---|---|---|---|---|")
    for v in values:
        for s in seeds:
            b = points[(v, s)]
            out.append(f"| {v:g} | {s} | {b[0]:.4g} | {b[1]:.4g} | {b[2]:.4g} |")
    out.append("")
    out.append("| least-squares fit over every run | joint 1 | joint 2 | joint 3 |")
    out.append("|---|---|---|---|")
    out.append("| slope | " + " | ".join(f"{f[0]:.4g}" for f in fits) + " |")
    out.append("| intercept | " + " | ".join(f"{f[1]:.4g}" for f in fits) + " |")
    out.append("| R^2 | " + " | ".join(f"{f[2]:.6f}" for f in fits) + " |")
    out.append("")


def robustness(args, plt, seeds, out):
    noise = lambda b: f"force_noise=[{{model: uniform, bound_N: {b:g}}}]"
    specs = {  # name: (heading, unit, values, sets_of(value), x label, title)
        "eps_n": ("Force-noise bound eps_n (A6), psi = 0", "N", args.bounds, lambda b: [noise(b)],
                  "force-noise bound eps_n [N] (uniform in +-eps_n)",
                  "(17): final impedance error against the force-noise bound eps_n"),
        "eps_d": ("Dynamics fluctuation eps_d (A5)", f"x {vector(PAPER_EPS_D, 1)} u", args.scales,
                  lambda s: [f"disturbance.fluctuation_bound={vector(PAPER_EPS_D, s)}"],
                  f"eps_d as a multiple of the paper scenario's {vector(PAPER_EPS_D, 1)} [u]",
                  "(17): final impedance error against the dynamics-fluctuation bound eps_d"),
        "eps_x0": ("Re-initialisation error eps_x0 (A4)", f"x {vector(PAPER_EPS_X0, 1)} m, rad, rad", args.scales,
                   lambda s: [f"disturbance.initial_position_error={vector(PAPER_EPS_X0, s)}"],
                   f"eps_x0 as a multiple of the paper scenario's {vector(PAPER_EPS_X0, 1)} [m, rad, rad]",
                   "(17): final impedance error against the initial-state error bound eps_x0"),
        "psi": (f"Forgetting factor psi (Remark 1), eps_n = {args.psi_bound:g} N", "-", args.psi,
                lambda p: [noise(args.psi_bound), f"learning.forgetting_factor_psi={p:g}"],
                "forgetting factor psi [-]", f"(17), Remark 1: final impedance error against psi "
                f"(eps_n = {args.psi_bound:g} N)"),
    }
    for name in [n for n in STUDIES if n in specs and n in args.only]:
        heading, unit, values, sets_of, xlabel, title = specs[name]
        print(f"== {heading}: {', '.join(f'{v:g}' for v in values)}, seeds 1..{args.seeds}", flush=True)
        points = sweep(args, name, values, sets_of)
        fits = plot_sweep(plt, points, values, seeds, xlabel,
                          f"{title} ({args.trials} trials, median of the last {args.last})",
                          os.path.join(args.out, f"{name}.png"))
        out += [f"## {heading}", "", f"![final bound against {name}]({name}.png)", ""]
        sweep_table(out, name, unit, points, values, seeds, fits)


# ------------------------------------------------------------------------------------------ gains (rho)

def parse_analysis(run_dir):
    """p_bar, peak growth and the verdict from a run's analysis.txt (mrlc::format_analysis)."""
    path = os.path.join(run_dir, "analysis.txt")
    text = open(path).read()
    p_bar = re.search(r"p_bar, left side of \(16\)/\(50\)[^:]*:\s*(\S+)", text)
    growth = re.search(r"peak growth x(\S+)", text)
    verdict = re.search(r"verdict: (.*)", text)
    if not (p_bar and growth and verdict):
        fail(f"{path}: no p_bar / peak growth / verdict line", status=1)
    return float(p_bar.group(1)), float(growth.group(1)), verdict.group(1).strip()


def gains(args, plt, out):
    print(f"== learning gain rho (inertia_scaled): {', '.join(f'{r:g}' for r in args.rho)}", flush=True)
    rows = []
    for rho in args.rho:
        run_dir = os.path.join(args.out, "runs", f"rho_{rho:g}")
        run_one(args, run_dir, ["learning.gain=inertia_scaled", f"learning.rho={rho:g}"])
        p_bar, predicted_growth, verdict = parse_analysis(run_dir)
        summary = read_summary(run_dir)
        w = [column(summary, f"w_inf_{i}") for i in (1, 2, 3)]
        growth = max(max(w[i]) / w[i][0] for i in range(3))            # worst joint, worst trial
        final = max(w[i][-1] / w[i][0] for i in range(3))              # worst joint, last trial
        converged = final < 1.0 and growth <= 10.0
        lifted_ok = verdict.startswith("convergence predicted")
        rows.append((rho, p_bar, p_bar < 1.0, lifted_ok, predicted_growth, verdict, growth, final, converged, w))
        print(f"  rho = {rho:g}: p_bar {p_bar:.3g}, lifted check {'pass' if lifted_ok else 'FLAG'}, run: "
              f"peak growth x{growth:.3g}, last/first x{final:.3g} -> {'converges' if converged else 'does not'}",
              flush=True)

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), constrained_layout=True)
    cmap = plt.get_cmap("viridis")
    for i, ax in enumerate(axes):
        for k, row in enumerate(rows):
            rho, _, ok16, lifted_ok = row[0], row[1], row[2], row[3]
            style = "-" if lifted_ok else "--"
            ax.semilogy(range(len(row[9][i])), row[9][i], style, color=cmap(k / max(1, len(rows) - 1)), lw=1.3,
                        label=f"rho = {rho:g}: (16) {'ok' if ok16 else 'fails'}, lifted {'ok' if lifted_ok else 'flags'}")
        ax.set_title(JOINT_NAMES[i], fontsize=11, loc="left")
        ax.set_xlabel("trial k")
        ax.set_ylabel(f"sup_j |w_k(j)| [{W_UNITS[i]}]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle("Learning gain rho (L2 = rho K^-1 M / Delta): impedance error per trial; dashed where the "
                 "lifted check flags the design", fontsize=12)
    fig.savefig(os.path.join(args.out, "rho.png"), dpi=DPI)
    plt.close(fig)

    out += ["## Learning gain rho against the two convergence checks", "",
            "The `ideal` scenario with `learning.gain=inertia_scaled`: L2 = rho K_drive^-1 M(theta) / Delta, so "
            "(16)/(50) gives p_bar = |1 - rho| and holds for 0 < rho < 2. The lifted check (transient growth of "
            "the trial-to-trial map, made before trial 0) is the second verdict. 'Run converges' means the "
            f"worst joint ends below its trial-0 error after {args.trials} trials and never exceeds 10x it.", "",
            "![impedance error per trial for each rho](rho.png)", "",
            "| rho | p_bar | (16) | lifted check | predicted peak growth | run: peak growth | run: last / first | run converges |",
            "|---|---|---|---|---|---|---|---|"]
    for rho, p_bar, ok16, lifted_ok, predicted, verdict, growth, final, converged, _ in rows:
        out.append(f"| {rho:g} | {p_bar:.3g} | {'holds' if ok16 else 'violated'} | "
                   f"{'pass' if lifted_ok else 'flags: ' + verdict.split(':')[0]} | x{predicted:.3g} | "
                   f"x{growth:.3g} | x{final:.3g} | {'yes' if converged else 'no'} |")
    agree16 = sum(1 for r in rows if r[2] == r[8])
    agree_lifted = sum(1 for r in rows if r[3] == r[8])
    out += ["", f"The run's outcome agrees with (16) for {agree16} of {len(rows)} gains and with the lifted check "
            f"for {agree_lifted} of {len(rows)}.", ""]


# -------------------------------------------------------------------------------------------- baselines

def baselines(args, plt, out):
    print("== baselines: " + ", ".join(b[0] for b in BASELINES), flush=True)
    surfaces = [("default", "default surface", []), ("stiff", "steel-like surface", [STIFF_SURFACE])]
    results = {}
    for surface, _, sets in surfaces:
        for name, _, overlay in BASELINES:
            run_dir = os.path.join(args.out, "runs", f"baseline_{name}_{surface}")
            run_one(args, run_dir, sets, [overlay] if overlay else [], steps=(surface == "default"))
            results[(name, surface)] = read_summary(run_dir)
            if surface == "default":  # the same figures as any run, one report per law
                report = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "report.py"),
                                         run_dir, "--out", os.path.join(args.out, f"baseline_{name}")],
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                if report.returncode != 0:
                    print(report.stdout, file=sys.stderr)
                    fail(f"report of {run_dir} failed", status=1)
            print(f"  {name}, {surface} surface: done", flush=True)

    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5), constrained_layout=True)
    colors = {"mrlc": "tab:blue", "trajectory-ilc": "tab:red", "pd-only": "tab:gray"}
    for i in range(3):
        for name, label, _ in BASELINES:
            rows = results[(name, "default")]
            axes[0][i].semilogy(column(rows, f"w_inf_{i + 1}"), color=colors[name], lw=1.5, label=label)
            axes[1][i].semilogy(column(rows, f"e_inf_{i + 1}"), color=colors[name], lw=1.5, label=label)
        axes[0][i].set_title(JOINT_NAMES[i], fontsize=11, loc="left")
        axes[0][i].set_ylabel(f"impedance error sup_j |w_k(j)| [{W_UNITS[i]}]")
        axes[1][i].set_ylabel(f"tracking error sup_j |theta_d - theta| [{E_UNITS[i]}]")
        for ax in (axes[0][i], axes[1][i]):
            ax.set_xlabel("trial k")
            ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=8, loc="best")
    fig.suptitle("Baselines on the ideal task: what each law drives to zero", fontsize=13)
    fig.savefig(os.path.join(args.out, "baselines.png"), dpi=DPI)
    plt.close(fig)

    def figures(rows):
        first, last = rows[0], rows[-1]
        return {key: (float(first[key]), float(last[key]))
                for key in ("w_inf_1", "w_inf_2", "w_inf_3", "e_inf_1", "e_inf_2", "e_inf_3", "f_max")}

    out += ["## Baselines: MRLC, a trajectory-tracking ILC, no learning", "",
            "The same task and plant (`ideal`), three learning laws: MRLC (11) on the impedance error (48); a "
            "conventional PD-type ILC on the tracking error theta_d - theta (`config/baselines/trajectory-ilc.yaml`, "
            "gains = the servo's K_p, K_v); no learning (`config/baselines/pd-only.yaml`, the paper's trial 0 "
            f"repeated). {args.trials} trials each. Each law's own report (the same figures as for any run): "
            + ", ".join(f"[{name}](baseline_{name}/index.md)" for name, _, _ in BASELINES) + ".", "",
            "![baselines: impedance and tracking error per trial](baselines.png)", "",
            f"| surface | law | w_inf_1 first -> last [m/s] | w_inf_2 [rad/s] | w_inf_3 [rad/s] | e_inf_1 [m] | "
            f"e_inf_2 [rad] | e_inf_3 [rad] | f_max first -> last [N] |",
            "|---|---|---|---|---|---|---|---|---|"]
    for surface, surface_label, _ in surfaces:
        for name, label, _ in BASELINES:
            f = figures(results[(name, surface)])
            out.append(f"| {surface} | {label} | " + " | ".join(
                f"{f[k][0]:.3g} -> {f[k][1]:.3g}" for k in ("w_inf_1", "w_inf_2", "w_inf_3", "e_inf_1", "e_inf_2",
                                                              "e_inf_3", "f_max")) + " |")
    m, t = figures(results[("mrlc", "default")]), figures(results[("trajectory-ilc", "default")])
    ts, ms = figures(results[("trajectory-ilc", "stiff")]), figures(results[("mrlc", "stiff")])

    def force_to_reach_theta_d(surface):
        """f = k d^e at the deepest point of z1_d below the surface: what tracking theta_d in contact asks."""
        c = parse_config(os.path.join(args.out, "runs", f"baseline_trajectory-ilc_{surface}", "config.yaml"))
        depth = float(c["surface.height_m"]) - (float(c["task.z1_start_m"]) - float(c["task.z1_depth_m"]))
        return float(c["surface.stiffness"]) * max(depth, 0.0) ** float(c["surface.exponent"]), \
            float(c["surface.stiffness"]), float(c["plant.effort_limit"].strip("[]").split(",")[0])

    need, k_default, limit = force_to_reach_theta_d("default")
    need_stiff, k_stiff, _ = force_to_reach_theta_d("stiff")
    out += ["", "What the numbers say:", "",
            f"- MRLC drives the impedance error of every joint down with one law through free motion, contact and "
            f"both transitions: joint 1 (contact) x{m['w_inf_1'][0] / m['w_inf_1'][1]:.3g} lower, joints 2 and 3 "
            f"(free) x{m['w_inf_2'][0] / m['w_inf_2'][1]:.3g} and x{m['w_inf_3'][0] / m['w_inf_3'][1]:.3g}; "
            f"its contact force ends at {m['f_max'][1]:.3g} N, the force the target impedance sets.",
            f"- The trajectory ILC learns the free joints as well (tracking error of joint 2 "
            f"x{t['e_inf_2'][0] / t['e_inf_2'][1]:.3g} lower), but in contact it can only reach theta_d by pushing "
            f"into the surface. On the default surface (k = {k_default:g} N/m^1.5) that takes {need:.3g} N at the deepest "
            f"point: its contact force rises to {t['f_max'][1]:.3g} N (x{t['f_max'][1] / m['f_max'][1]:.3g} "
            f"MRLC's) and the impedance error of joint 1 ends at x{t['w_inf_1'][1] / t['w_inf_1'][0]:.3g} its "
            f"trial-0 value: it converges, to the wrong target. On the steel-like surface (k = {k_stiff:g} N/m^1.5) "
            f"reaching theta_d would take {need_stiff:.3g} N, beyond the drive's {limit:g} N: the tracking error of "
            f"joint 1 stays at {ts['e_inf_1'][1]:.3g} m (trial 0: {ts['e_inf_1'][0]:.3g} m) with the force at "
            f"{ts['f_max'][1]:.3g} N.",
            f"- On the steel-like surface MRLC with the default gains does not converge either (joint 1 "
            f"{ms['w_inf_1'][0]:.3g} -> {ms['w_inf_1'][1]:.3g} m/s); the lifted check flags that before trial 0 "
            f"(`runs/baseline_mrlc_stiff/analysis.txt`), where (16) sees nothing wrong.",
            "- Without learning every trial repeats trial 0.", ""]


# ------------------------------------------------------------------------------------------------- main

def main():
    parser = argparse.ArgumentParser(prog="deploy/study", description=__doc__.split("\n")[0])
    parser.add_argument("--bin", required=True, help="path of mrlc_inprocess")
    parser.add_argument("--src", required=True, help="project root (for config/)")
    parser.add_argument("--out", required=True, help="study directory")
    parser.add_argument("--only", default=",".join(STUDIES), help=f"studies to run, of: {','.join(STUDIES)}")
    parser.add_argument("--bounds", default="0,0.05,0.1,0.2,0.4", help="eps_n values [N]")
    parser.add_argument("--scales", default="0,1,2,4", help="eps_d and eps_x0, multiples of the paper's values")
    parser.add_argument("--psi", default="0,0.01,0.02,0.05,0.1", help="psi values")
    parser.add_argument("--psi-bound", type=float, default=0.1, help="eps_n of the psi sweep [N]")
    parser.add_argument("--rho", default="0.25,0.5,0.75,1,1.25,1.5,1.75,2.25", help="learning gain scales rho")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--trials", type=int, default=60)
    parser.add_argument("--last", type=int, default=20, help="final bound: median over the last L trials")
    args = parser.parse_args()
    if not os.access(args.bin, os.X_OK):
        fail(f"{args.bin}: not an executable")
    if args.seeds < 1 or args.trials < 2 or not 1 <= args.last <= args.trials:
        fail("need --seeds >= 1, --trials >= 2 and 1 <= --last <= --trials")
    args.only = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = [s for s in args.only if s not in STUDIES]
    if unknown or not args.only:
        fail(f"--only: unknown study {', '.join(unknown) or '(none given)'}; choose from {', '.join(STUDIES)}")
    for name in ("bounds", "scales", "psi", "rho"):
        setattr(args, name, number_list(getattr(args, name), f"--{name}"))
        if len(set(getattr(args, name))) < 2:
            fail(f"--{name}: a sweep needs at least two different values")
    if any(r <= 0 or r >= 10 for r in args.rho):
        fail("--rho: values must be in (0, 10) (learning.rho)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    seeds = list(range(1, args.seeds + 1))
    out = ["# MRLC studies", "",
           f"In-process runs of the `ideal` scenario (exact encoders and velocity, no disturbance, fixed surface), "
           f"{args.trials} trials each, with one thing changed per study; every run is in `runs/` (its "
           f"`config.yaml` says exactly what ran). Robustness: final bound of a run = per joint, the median of "
           f"`w_true_inf_i` (summary.csv: the impedance error from the true state and force, the w_k of (17)) over "
           f"its last {args.last} trials, seeds {', '.join(map(str, seeds))} (`experiment.seed`); the fit is least "
           f"squares over every run: a slope is the growth of the final bound per unit of the parameter, R^2 near 1 "
           f"says the dependence is linear over the swept range (look at the plot for curvature).", ""]
    robustness(args, plt, seeds, out)
    if "rho" in args.only:
        gains(args, plt, out)
    if "baselines" in args.only:
        baselines(args, plt, out)
    with open(os.path.join(args.out, "index.md"), "w") as f:
        f.write("\n".join(out))
    print(os.path.join(args.out, "index.md"))


if __name__ == "__main__":
    main()
