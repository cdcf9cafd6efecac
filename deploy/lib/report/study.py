#!/usr/bin/env python3
"""Robustness study of the bound (17): how the final impedance error depends on the force-noise bound
eps_n and on the forgetting factor psi.

    study.py --bin MRLC_INPROCESS --src PROJECT_ROOT --out DIR [--bounds LIST] [--psi LIST]
             [--psi-bound B] [--seeds S] [--trials K] [--last L]

Every point is an in-process run of the ideal scenario (exact sensors, no disturbance) with uniform force
noise of bound B (--set 'force_noise=[{model: uniform, bound_N: B}]'), seeds 1..S, K trials, --no-steps.
Final bound of a run, per joint: the median of w_true_inf_i (the error from the true state and force, the
w_k of (17)) over its last L trials. Fits final bound = slope x parameter + intercept by least squares over
every run (every seed), with R^2, per joint, and plots it. Writes DIR/eps_n.png, DIR/psi.png, DIR/index.md
and keeps every run under DIR/runs/.

Exit status: 0 done, 2 bad command line, 1 a run failed.
"""

import argparse
import csv
import os
import statistics
import subprocess
import sys

W_UNITS = ["m/s", "rad/s", "rad/s"]
JOINT_NAMES = ["joint 1 (z1)", "joint 2 (theta2)", "joint 3 (theta3)"]
DPI = 120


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


def run_one(args, out, sets):
    if os.path.isfile(os.path.join(out, "summary.csv")):
        return  # an earlier, complete run of the same point (the runner refuses to overwrite)
    command = [args.bin, "--robot", os.path.join(args.src, "config", "seiko_tt3000.yaml"),
               "--config", os.path.join(args.src, "config", "scenarios", "ideal.yaml"),
               "--trials", str(args.trials), "--no-steps", "--quiet", "--out", out]
    for s in sets:
        command += ["--set", s]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        print(result.stdout, file=sys.stderr)
        fail(f"run failed (exit {result.returncode}): {' '.join(command)}", status=1)


def final_bound(run_dir, last):
    with open(os.path.join(run_dir, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) < last:
        fail(f"{run_dir}/summary.csv: {len(rows)} trials, fewer than --last {last}", status=1)
    tail = rows[-last:]
    return [statistics.median(float(r[f"w_true_inf_{i}"]) for r in tail) for i in (1, 2, 3)]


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


def plot(plt, points, values, seeds, xlabel, title, path):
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


def table(out, name, unit, points, values, seeds, fits):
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


def main():
    parser = argparse.ArgumentParser(prog="deploy/study", description=__doc__.split("\n")[0])
    parser.add_argument("--bin", required=True, help="path of mrlc_inprocess")
    parser.add_argument("--src", required=True, help="project root (for config/)")
    parser.add_argument("--out", required=True, help="study directory")
    parser.add_argument("--bounds", default="0,0.05,0.1,0.2,0.4", help="eps_n values [N]")
    parser.add_argument("--psi", default="0,0.01,0.02,0.05,0.1", help="psi values ('' or none: skip)")
    parser.add_argument("--psi-bound", type=float, default=0.1, help="eps_n of the psi sweep [N]")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--trials", type=int, default=60)
    parser.add_argument("--last", type=int, default=20, help="final bound: median over the last L trials")
    args = parser.parse_args()
    if not os.access(args.bin, os.X_OK):
        fail(f"{args.bin}: not an executable")
    if args.seeds < 1 or args.trials < 1 or not 1 <= args.last <= args.trials:
        fail("need --seeds >= 1, --trials >= 1 and 1 <= --last <= --trials")
    bounds = number_list(args.bounds, "--bounds")
    psis = [] if args.psi in ("", "none") else number_list(args.psi, "--psi")
    if len(set(bounds)) < 2 or (psis and len(set(psis)) < 2):
        fail("a sweep needs at least two different values")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    seeds = list(range(1, args.seeds + 1))
    noise = lambda b: f"force_noise=[{{model: uniform, bound_N: {b:g}}}]"

    print(f"== force-noise bound eps_n: {', '.join(f'{b:g}' for b in bounds)} N, seeds 1..{args.seeds}")
    eps_points = sweep(args, "eps_n", bounds, lambda b: [noise(b)])
    eps_fits = plot(plt, eps_points, bounds, seeds, "force-noise bound eps_n [N] (uniform in +-eps_n)",
                    f"(17): final impedance error against the force-noise bound (psi = 0, {args.trials} trials, "
                    f"median of the last {args.last})", os.path.join(args.out, "eps_n.png"))
    psi_fits = None
    if psis:
        print(f"== forgetting factor psi: {', '.join(f'{p:g}' for p in psis)}, eps_n = {args.psi_bound:g} N")
        psi_points = sweep(args, "psi", psis, lambda p: [noise(args.psi_bound), f"learning.forgetting_factor_psi={p:g}"])
        psi_fits = plot(plt, psi_points, psis, seeds, "forgetting factor psi [-]",
                        f"(17), Remark 1: final impedance error against psi (eps_n = {args.psi_bound:g} N)",
                        os.path.join(args.out, "psi.png"))

    out = ["# Robustness of the bound (17)", ""]
    out.append(f"Each point: one in-process run of the `ideal` scenario (exact encoders and velocity, no "
               f"disturbance, fixed surface) with uniform force noise of bound eps_n "
               f"(`--set 'force_noise=[{{model: uniform, bound_N: B}}]'`), {args.trials} trials, "
               f"seeds {', '.join(map(str, seeds))} (`experiment.seed`). Final bound of a run: per joint, the "
               f"median of `w_true_inf_i` (summary.csv: the impedance error from the true state and force, "
               f"the w_k of (17)) over its last {args.last} trials. Fit: least squares over every run. "
               f"The runs are in `runs/`.")
    out.append("")
    out.append("## Force-noise bound eps_n (psi = 0)")
    out.append("")
    out.append("![final bound against eps_n](eps_n.png)")
    out.append("")
    table(out, "eps_n", "N", eps_points, bounds, seeds, eps_fits)
    if psis:
        out.append(f"## Forgetting factor psi (eps_n = {args.psi_bound:g} N)")
        out.append("")
        out.append("![final bound against psi](psi.png)")
        out.append("")
        table(out, "psi", "-", psi_points, psis, seeds, psi_fits)
    out.append("Reading the fits: a slope is the growth of the final bound per unit of the parameter; the "
               "intercept of the eps_n fit is what remains without noise after the trials run (the contact "
               "joint 1 converges more slowly, so it is not yet zero there). R^2 near 1 says the dependence "
               "is linear over the swept range; look at the plot for curvature.")
    out.append("")
    with open(os.path.join(args.out, "index.md"), "w") as f:
        f.write("\n".join(out))
    print(os.path.join(args.out, "index.md"))


if __name__ == "__main__":
    main()
