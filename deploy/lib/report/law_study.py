#!/usr/bin/env python3
"""Studies of the model-based law (learning.law: model_based) against the paper's law, in-process runs.

    law_study.py --bin MRLC_INPROCESS --src PROJECT_ROOT --out DIR [--only LIST] [--stiffness LIST]
                 [--trials K] [--seeds S]

stiffness   Surface stiffness k from 1e4 to 1e7 N/m^1.5 on the default task (exact sensors): the paper's
            law (11), the model-based law, the trajectory ILC and PD only, K trials each; final w_inf of
            joint 1 per k, and the verdict of the lifted check (the run's analysis.txt, before trial 0).
robustness  stiff-surface with the learner's model deliberately wrong: masses x0.8 and x1.2, the surface
            stiffness x0.5 and x2 (with the contact fitted to the measured force, and as configured).
scenarios   default, ideal, paper: the trial at which the model-based law reaches the paper's law's final
            error; on paper the final bound (median w_true_inf of the last 20 of 60 trials) of both; and
            (17)'s linear dependence on the force-noise bound eps_n for the model-based law.

Writes DIR/index.md and DIR/*.png, keeps every run under DIR/runs/ (a complete run there is reused).
Exit status: 0 done, 2 bad command line, 1 a run failed.
"""

import argparse
import csv
import os
import re
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study import fit  # noqa: E402  (least squares with R^2, as the other studies)

STUDIES = ["stiffness", "robustness", "scenarios"]
DPI = 120
LAWS = [  # name, label, overlays (under config/), sets
    ("paper", "paper's law (11)", [], []),
    ("model_based", "model-based (norm_optimal)", [], ["learning.law=model_based"]),
    ("trajectory-ilc", "trajectory ILC", ["baselines/trajectory-ilc.yaml"], []),
    ("pd-only", "PD only", ["baselines/pd-only.yaml"], []),
]


def fail(message, status=2):
    print(f"deploy/study: error: {message}", file=sys.stderr)
    sys.exit(status)


def run(args, name, overlays=(), sets=(), trials=None):
    out = os.path.join(args.out, "runs", name)
    if not os.path.isfile(os.path.join(out, "summary.csv")):
        command = [args.bin, "--robot", os.path.join(args.src, "config", "seiko_tt3000.yaml")]
        for overlay in overlays:
            command += ["--config", os.path.join(args.src, "config", overlay)]
        command += ["--trials", str(trials or args.trials), "--quiet", "--no-steps", "--out", out]
        for s in sets:
            command += ["--set", s]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if result.returncode != 0:
            print(result.stdout, file=sys.stderr)
            fail(f"run failed (exit {result.returncode}): {' '.join(command)}", status=1)
    with open(os.path.join(out, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    verdict = re.search(r"verdict: (.*)", open(os.path.join(out, "analysis.txt")).read())
    return rows, (verdict.group(1).strip() if verdict else "?")


def w(rows, joint, key="w_inf"):
    return [float(r[f"{key}_{joint}"]) for r in rows]


def check(verdict):
    if verdict.startswith("convergence predicted"):
        return "converges"
    return "flags: no learning" if verdict.startswith("no learning") else "flags: " + verdict.split(":")[0]


def monotone(values, floor=1e-13):
    """Falls trial after trial until a rounding floor."""
    return all(b <= a for a, b in zip(values, values[1:]) if a > floor)


# ------------------------------------------------------------------------------------------- stiffness

def stiffness(args, plt, out):
    print(f"== stiffness: {', '.join(f'{k:g}' for k in args.stiffness)}", flush=True)
    results = {}
    for k in args.stiffness:
        for name, _, overlays, sets in LAWS:
            rows, verdict = run(args, f"stiffness_{k:g}_{name}", overlays, list(sets) + [f"surface.stiffness={k:g}"])
            results[(k, name)] = (rows, verdict)
            print(f"  k = {k:g}, {name}: w_inf_1 {w(rows, 1)[0]:.3g} -> {w(rows, 1)[-1]:.3g}, check {check(verdict)}",
                  flush=True)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), constrained_layout=True)
    colors = {"paper": "tab:blue", "model_based": "tab:green", "trajectory-ilc": "tab:red", "pd-only": "tab:gray"}
    for name, label, _, _ in LAWS:
        ks = args.stiffness
        final = [w(results[(k, name)][0], 1)[-1] for k in ks]
        worst = [max(w(results[(k, name)][0], i)[-1] / w(results[(k, name)][0], i)[0] for i in (1, 2, 3)) for k in ks]
        ok = [check(results[(k, name)][1]) == "converges" for k in ks]
        for ax, ys in ((axes[0], final), (axes[1], worst)):
            ax.loglog(ks, ys, "-", color=colors[name], lw=1.3, label=label)
            ax.loglog([k for k, o in zip(ks, ok) if o], [y for y, o in zip(ys, ok) if o], "o", color=colors[name])
            ax.loglog([k for k, o in zip(ks, ok) if not o], [y for y, o in zip(ys, ok) if not o], "o",
                      mfc="none", color=colors[name])
    axes[0].set_ylabel(f"w_inf of joint 1 at trial {args.trials - 1} [m/s]")
    axes[1].set_ylabel(f"worst joint: w_inf trial {args.trials - 1} / trial 0")
    for ax in axes:
        ax.set_xlabel("surface stiffness k [N/m^1.5]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Final impedance error against surface stiffness ({args.trials} trials); filled: the lifted check "
                 "predicts convergence, hollow: it flags the design", fontsize=11)
    fig.savefig(os.path.join(args.out, "stiffness.png"), dpi=DPI)
    plt.close(fig)
    out += ["## Surface stiffness: final error per law, and the lifted check", "",
            f"The default task (exact sensors), `surface.stiffness` = k, {args.trials} trials per run. Each cell: "
            f"w_inf of joint 1 at trial 0 -> trial {args.trials - 1} [m/s], the worst joint's ratio, and the verdict "
            "of the lifted check made before trial 0.", "", "![final error against stiffness](stiffness.png)", "",
            "| k [N/m^1.5] | " + " | ".join(label for _, label, _, _ in LAWS) + " |",
            "|---|" + "---|" * len(LAWS)]
    for k in args.stiffness:
        cells = []
        for name, _, _, _ in LAWS:
            rows, verdict = results[(k, name)]
            ratio = max(w(rows, i)[-1] / w(rows, i)[0] for i in (1, 2, 3))
            cells.append(f"{w(rows, 1)[0]:.2g} -> {w(rows, 1)[-1]:.2g} (worst x{ratio:.2g}); check {check(verdict)}")
        out.append(f"| {k:g} | " + " | ".join(cells) + " |")
    out.append("")


# ------------------------------------------------------------------------------------------ robustness

def robustness(args, plt, out):
    cases = [("exact model", []),
             ("masses x0.8", ["learning.model_based.model_mass_scale=0.8"]),
             ("masses x1.2", ["learning.model_based.model_mass_scale=1.2"]),
             ("stiffness x0.5, contact measured", ["learning.model_based.model_stiffness_scale=0.5"]),
             ("stiffness x2, contact measured", ["learning.model_based.model_stiffness_scale=2"]),
             ("stiffness x0.5, contact configured", ["learning.model_based.model_stiffness_scale=0.5",
                                                     "learning.model_based.contact=configured"]),
             ("stiffness x2, contact configured", ["learning.model_based.model_stiffness_scale=2",
                                                   "learning.model_based.contact=configured"])]
    print("== robustness: " + ", ".join(c[0] for c in cases), flush=True)
    fig, ax = plt.subplots(figsize=(8, 4.8), constrained_layout=True)
    out += ["## The model deliberately wrong (stiff-surface)", "",
            f"`stiff-surface` with `learning.law=model_based`, {args.trials} trials; the learner's model has "
            "the plant's masses (links and rotors) scaled, or its configured surface stiffness scaled. With "
            "`contact: measured` (the default) the contact is fitted to each trial's force and position, so a wrong "
            "configured stiffness only matters as the fallback; `contact: configured` uses it.", "",
            "![joint 1 per trial with a wrong model](robustness.png)", "",
            f"| model | w_inf_1 trial 0 -> {args.trials - 1} [m/s] | ratio | best trial | monotone | joints 2, 3 last | lifted check |",
            "|---|---|---|---|---|---|---|"]
    for label, sets in cases:
        name = "robust_" + re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")
        rows, verdict = run(args, name, ["scenarios/stiff-surface.yaml"], ["learning.law=model_based"] + sets)
        w1 = w(rows, 1)
        ax.semilogy(w1, lw=1.3, label=label)
        print(f"  {label}: {w1[0]:.3g} -> {w1[-1]:.3g}", flush=True)
        out.append(f"| {label} | {w1[0]:.3g} -> {w1[-1]:.3g} | x{w1[0] / w1[-1]:.3g} | {min(w1):.3g} (trial "
                   f"{w1.index(min(w1))}) | {'yes' if monotone(w1) else 'no'} | {w(rows, 2)[-1]:.2g}, "
                   f"{w(rows, 3)[-1]:.2g} | {check(verdict)} |")
    ax.set_xlabel("trial k")
    ax.set_ylabel("w_inf of joint 1 [m/s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle("stiff-surface, model-based law with a wrong model", fontsize=11)
    fig.savefig(os.path.join(args.out, "robustness.png"), dpi=DPI)
    plt.close(fig)
    out.append("")


# ------------------------------------------------------------------------------------------- scenarios

def first_at_or_below(values, target):
    return next((k for k, v in enumerate(values) if v <= target), None)


def scenarios(args, plt, out):
    print("== scenarios: default, ideal, paper; eps_n", flush=True)
    out += ["## Against the paper's law: default, ideal, paper", "",
            f"Trials the model-based law needs to reach the paper's law's error of trial {args.trials - 1} "
            "(w_inf per joint), and the paper scenario's final bound (median w_true_inf of the last 20 of 60 trials).",
            "", "| scenario | joint | paper's law, trial " + str(args.trials - 1) + " | model-based reaches it at trial | "
            "model-based, trial " + str(args.trials - 1) + " |", "|---|---|---|---|---|"]
    for scenario, overlays in (("default", []), ("ideal", ["scenarios/ideal.yaml"])):
        paper, _ = run(args, f"scenario_{scenario}_paper", overlays, [])
        model, _ = run(args, f"scenario_{scenario}_model_based", overlays, ["learning.law=model_based"])
        for i in (1, 2, 3):
            target = w(paper, i)[-1]
            reached = first_at_or_below(w(model, i), target)
            out.append(f"| {scenario} | {i} | {target:.3g} | {reached if reached is not None else 'not within'} | "
                       f"{w(model, i)[-1]:.3g} |")
    out += ["", "| paper scenario, 60 trials, seeds 1-3 | joint 1 [m/s] | joint 2 [rad/s] | joint 3 [rad/s] |",
            "|---|---|---|---|"]
    for name, sets in (("paper's law", []), ("model-based", ["learning.law=model_based"])):
        bounds = []
        for seed in range(1, args.seeds + 1):
            rows, _ = run(args, f"scenario_paper_{name.split()[0].strip(chr(39) + 's')}_seed{seed}",
                          ["scenarios/paper.yaml"], sets + [f"experiment.seed={seed}"], trials=60)
            bounds.append([statistics.median(w(rows[-20:], i, "w_true_inf")) for i in (1, 2, 3)])
        mean = [statistics.mean(b[i] for b in bounds) for i in range(3)]
        out.append(f"| {name} (mean of the seeds' medians) | " + " | ".join(f"{m:.3g}" for m in mean) + " |")
    # (17): the final bound of the model-based law against the force-noise bound, ideal, 3 seeds.
    bounds_n = [0.0, 0.05, 0.1, 0.2, 0.4]
    xs, ys = [], {1: [], 2: [], 3: []}
    for b in bounds_n:
        for seed in range(1, args.seeds + 1):
            rows, _ = run(args, f"eps_n_{b:g}_seed{seed}", ["scenarios/ideal.yaml"],
                          ["learning.law=model_based", f"force_noise=[{{model: uniform, bound_N: {b:g}}}]",
                           f"experiment.seed={seed}"], trials=60)
            xs.append(b)
            for i in (1, 2, 3):
                ys[i].append(statistics.median(w(rows[-20:], i, "w_true_inf")))
    fits = [fit(xs, ys[i]) for i in (1, 2, 3)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    for i, ax in zip((1, 2, 3), axes):
        ax.plot(xs, ys[i], "o")
        slope, intercept, r2 = fits[i - 1]
        ax.plot([0, max(xs)], [intercept, slope * max(xs) + intercept], "k-", label=f"R^2 = {r2:.4f}")
        ax.set_xlabel("force-noise bound eps_n [N]")
        ax.set_ylabel(f"final bound, joint {i}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("(17) under the model-based law: final bound against eps_n (ideal, 60 trials, 3 seeds)", fontsize=11)
    fig.savefig(os.path.join(args.out, "eps_n_model_based.png"), dpi=DPI)
    plt.close(fig)
    out += ["", "(17) with the model-based law: final bound (median w_true_inf of the last 20 of 60 trials) against the "
            "uniform force-noise bound eps_n = " + ", ".join(f"{b:g}" for b in bounds_n) + f" N, seeds 1-{args.seeds}, `ideal`.",
            "", "![final bound against eps_n](eps_n_model_based.png)", "",
            "| | joint 1 | joint 2 | joint 3 |", "|---|---|---|---|",
            "| slope per N | " + " | ".join(f"{f[0]:.3g}" for f in fits) + " |",
            "| R^2 | " + " | ".join(f"{f[2]:.4f}" for f in fits) + " |", ""]


def main():
    parser = argparse.ArgumentParser(prog="deploy/study", description=__doc__.split("\n")[0])
    parser.add_argument("--bin", required=True)
    parser.add_argument("--src", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--only", default=",".join(STUDIES))
    parser.add_argument("--stiffness", default="1e4,3e4,1e5,3e5,1e6,3e6,1e7")
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    args.only = [s.strip() for s in args.only.split(",") if s.strip()]
    if not args.only or any(s not in STUDIES for s in args.only):
        fail(f"--only: choose from {', '.join(STUDIES)}")
    try:
        args.stiffness = [float(v) for v in args.stiffness.split(",") if v.strip()]
    except ValueError:
        fail("--stiffness: a comma-separated list of numbers")
    if args.trials < 2 or args.seeds < 1:
        fail("need --trials >= 2 and --seeds >= 1")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(args.out, exist_ok=True)
    out = ["# The model-based law (learning.law: model_based)", ""]
    for name, study in (("stiffness", stiffness), ("robustness", robustness), ("scenarios", scenarios)):
        if name in args.only:
            study(args, plt, out)
    with open(os.path.join(args.out, "index.md"), "w") as f:
        f.write("\n".join(out))
    print(os.path.join(args.out, "index.md"))


if __name__ == "__main__":
    main()
