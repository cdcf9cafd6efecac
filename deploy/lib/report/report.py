#!/usr/bin/env python3
"""Figures and a report page from an MRLC run directory (in-process or distributed: the same files).

    report.py RUN_DIR [--trials LIST] [--out DIR] [--alpha A]

Reads RUN_DIR/summary.csv (required), RUN_DIR/steps.csv (time series; without it only the convergence
figure is drawn), RUN_DIR/config.yaml (Delta and the configuration table) and RUN_DIR/analysis.txt.
Writes into DIR (default RUN_DIR/report):

    impedance_error.png   w_i (w_hat_2 of (52)) of each joint against time, chosen trials (paper Figs. 4-6)
    tracking_error.png    theta_d_i - theta_i of each joint against time, chosen trials (Figs. 7-9)
    contact_force.png     measured f_1 against time, chosen trials, contact onset marked (Fig. 10)
    convergence.png       sup-norm and alpha-norm (13) of w_i against trial (log scale), and p_bar (16)
    index.md              configuration, convergence analysis, the figures, the per-trial table

Exit status: 0 done, 2 bad command line or missing input (the message names the file), 1 other failure.
"""

import argparse
import csv
import math
import os
import sys

ALPHA_DEFAULT = 1.01
JOINT_NAMES = ["joint 1 (z1)", "joint 2 (theta2)", "joint 3 (theta3)"]
W_UNITS = ["m/s", "rad/s", "rad/s"]
E_UNITS = ["m", "rad", "rad"]
DPI = 120


def fail(message, status=2):
    print(f"deploy/report: error: {message}", file=sys.stderr)
    sys.exit(status)


# ---------------------------------------------------------------------------------------------- inputs

def read_summary(path):
    """Returns (header, rows): rows as lists of the CSV's strings, untouched."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            fail(f"{path}: empty file")
        rows = [row for row in reader if row]
    for name in ("trial", "w_inf_1", "w_inf_2", "w_inf_3", "p_bar", "contact_first_step"):
        if name not in header:
            fail(f"{path}: no column {name}")
    if not rows:
        fail(f"{path}: no trial rows")
    return header, rows


def parse_config(path):
    """The effective config.yaml the runners write, flattened: {'section.key' (nested: 'a.b.c'): value text}.
    A scalar is its text as written (yaml.BaseLoader resolves no types: 1.0e4 stays 1.0e4); a sequence or a
    mapping is written back in flow form, [0.0, 2.017, 1.885], [{model: uniform, bound_N: 0.1}]. A file that
    is no YAML mapping is refused (exit 2, naming it)."""
    if not os.path.isfile(path):
        return {}
    try:
        import yaml
    except ImportError:
        fail("PyYAML is missing: install the Debian package python3-yaml", status=1)
    try:
        with open(path) as f:
            document = yaml.load(f, Loader=yaml.BaseLoader)
    except yaml.YAMLError as e:
        fail(f"{path}: not YAML: {e}")
    if document is None:
        return {}
    if not isinstance(document, dict):
        fail(f"{path}: expected a mapping of sections")
    values = {}

    def flatten(prefix, mapping):
        for key, value in mapping.items():
            if isinstance(value, dict) and value:
                flatten(f"{prefix}{key}.", value)
            else:
                values[f"{prefix}{key}"] = flow(value)

    flatten("", document)
    return values


def flow(node):
    if isinstance(node, dict):
        return "{" + ", ".join(f"{key}: {flow(value)}" for key, value in node.items()) + "}"
    if isinstance(node, list):
        return "[" + ", ".join(flow(value) for value in node) + "]"
    return node


def control_period(config, config_path):
    try:
        samples = float(config["task.control_period_samples"])
        rate = float(config["task.sample_rate_Hz"])
    except (KeyError, ValueError):
        fail(f"{config_path}: needs task.control_period_samples and task.sample_rate_Hz")
    if rate <= 0 or samples <= 0:
        fail(f"{config_path}: task.control_period_samples and task.sample_rate_Hz must be > 0")
    return samples / rate


def read_steps(path, wanted, alpha):
    """Reads steps.csv once. Returns (series, alpha_norms): series[trial][column] = list of floats for the
    wanted trials; alpha_norms[trial] = [sup_j alpha^-j |w_i(j)| for i = 1..3] for every trial."""
    columns = ["step"] + [f"{n}_{i}" for n in ("theta_d", "theta", "f", "w") for i in (1, 2, 3)]
    series = {}
    alpha_norms = {}
    log_alpha = math.log(alpha)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            fail(f"{path}: empty file")
        missing = [c for c in ["trial"] + columns if c not in header]
        if missing:
            fail(f"{path}: no column {', '.join(missing)}")
        index = {c: header.index(c) for c in ["trial"] + columns}
        w_index = [index[f"w_{i}"] for i in (1, 2, 3)]
        for row in reader:
            if not row:
                continue
            trial = int(row[index["trial"]])
            step = int(row[index["step"]])
            scale = math.exp(-step * log_alpha)
            norms = alpha_norms.setdefault(trial, [0.0, 0.0, 0.0])
            for i, k in enumerate(w_index):
                v = abs(float(row[k])) * scale
                if v > norms[i]:
                    norms[i] = v
            if trial in wanted:
                s = series.setdefault(trial, {c: [] for c in columns})
                for c in columns:
                    s[c].append(float(row[index[c]]))
    return series, alpha_norms


def default_trials(trials):
    """The first, the last and four in between, denser early (trials 1, 3, K/5, K/2 of K), where the
    error changes most from one trial to the next; fewer when the run is short."""
    n = len(trials)
    positions = {0, 1, 3, round(n / 5), round(n / 2), n - 1}
    return sorted(trials[p] for p in positions if 0 <= p < n)


def parse_trial_list(text, available):
    chosen = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            value = int(part)
        except ValueError:
            fail(f"--trials: '{part}' is not a trial number (LIST is comma-separated, e.g. 0,10,49; -1 = last)")
        if value < 0:
            value = available[-1] + 1 + value
        if value not in available:
            fail(f"--trials: trial {part} is not in the run (trials {available[0]}..{available[-1]})")
        if value not in chosen:
            chosen.append(value)
    if not chosen:
        fail("--trials: empty list")
    return sorted(chosen)


# --------------------------------------------------------------------------------------------- figures

def trial_colours(plt, trials):
    cmap = plt.get_cmap("viridis")
    n = len(trials)
    return {t: cmap(0.85 * k / max(n - 1, 1)) for k, t in enumerate(trials)}


def time_figure(plt, series, trials, delta, quantity, ylabels, title, path):
    """Left column: the signal, linear (as the paper draws it); right column: its magnitude, log scale,
    where the later, much smaller trials stay visible."""
    colours = trial_colours(plt, trials)
    fig, axes = plt.subplots(3, 2, figsize=(14, 9.5), sharex=True)
    for i in range(3):
        lin, log = axes[i]
        for t in trials:
            s = series[t]
            time = [step * delta for step in s["step"]]
            values = quantity(s, i + 1)
            lin.plot(time, values, color=colours[t], lw=1.3, label=f"trial {t}")
            log.semilogy(time, positive([abs(v) for v in values]), color=colours[t], lw=1.1)
        lin.set_ylabel(ylabels[i])
        log.set_ylabel("|" + ylabels[i].replace(" [", "| ["))
        lin.set_title(JOINT_NAMES[i] + ", linear", fontsize=11, loc="left")
        log.set_title(JOINT_NAMES[i] + ", magnitude, log scale", fontsize=11, loc="left")
        lin.axhline(0.0, color="0.5", lw=0.6)
        lin.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        for ax in (lin, log):
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time t = step x Delta [s]")
    fig.suptitle(title, fontsize=13)
    fig.tight_layout(rect=(0, 0.045, 1, 1))
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(trials), fontsize=10, frameon=False)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def force_figure(plt, series, trials, delta, onset, path):
    colours = trial_colours(plt, trials)
    fig, ax = plt.subplots(figsize=(10, 4.5), constrained_layout=True)
    for t in trials:
        s = series[t]
        time = [step * delta for step in s["step"]]
        label = f"trial {t}"
        if onset.get(t, -1) >= 0:
            label += f" (contact from step {onset[t]}, t = {onset[t] * delta:.2f} s)"
            ax.axvline(onset[t] * delta, color=colours[t], lw=0.9, ls="--")
        else:
            label += " (no contact)"
        ax.plot(time, s["f_1"], color=colours[t], lw=1.3, label=label)
    ax.set_xlabel("time t = step x Delta [s]")
    ax.set_ylabel("measured contact force f_1 [N]")
    ax.set_title("Contact force on joint 1, measured; dashed: contact onset of each trial", fontsize=12)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=9)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def positive(values):
    return [v if v > 0 else float("nan") for v in values]


def convergence_figure(plt, header, rows, alpha_norms, alpha, path):
    trial_col = header.index("trial")
    trials = [int(r[trial_col]) for r in rows]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), constrained_layout=True)
    for i in range(3):
        ax = axes.flat[i]
        sup = [float(r[header.index(f"w_inf_{i + 1}")]) for r in rows]
        ax.semilogy(trials, positive(sup), "o-", ms=3, lw=1.3, label="sup-norm, w_inf (summary.csv)")
        if alpha_norms:
            at = [t for t in trials if t in alpha_norms]
            ax.semilogy(at, positive([alpha_norms[t][i] for t in at]), "s--", ms=3, lw=1.1,
                        label=f"alpha-norm (13), alpha = {alpha:g}")
        true_name = f"w_true_inf_{i + 1}"
        if true_name in header:
            true = [float(r[header.index(true_name)]) for r in rows]
            ax.semilogy(trials, positive(true), ":", lw=1.3, color="0.35", label="sup-norm of true w (w_true_inf)")
        ax.set_title(JOINT_NAMES[i], fontsize=11, loc="left")
        ax.set_xlabel("trial k")
        ax.set_ylabel(f"impedance error norm [{W_UNITS[i]}]\n(alpha-norm: sup_j {alpha:g}^-j |w(j)|)", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    ax = axes.flat[3]
    pbar = [float(r[header.index("p_bar")]) for r in rows]
    ax.plot(trials, pbar, "o-", ms=3, lw=1.3, color="tab:red", label="p_bar along the trial")
    ax.axhline(1.0, color="k", ls="--", lw=1.0, label="p_bar = 1 (limit of (16))")
    ax.set_ylim(0.0, max(1.1, max(pbar) * 1.1))
    ax.set_title("p_bar of (16)/(50)", fontsize=11, loc="left")
    ax.set_xlabel("trial k")
    ax.set_ylabel("p_bar [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.suptitle("Convergence of the impedance error over trials (log scale)", fontsize=13)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


# ------------------------------------------------------------------------------------------ index.md

CONFIG_KEYS = [
    ("task.sample_rate_Hz", "f_s [Hz]"),
    ("task.control_period_samples", "Delta [samples of f_s]"),
    ("task.steps", "N, steps per trial"),
    ("reference_model.mass_Mm", "M_m"),
    ("reference_model.damping_Cm", "C_m"),
    ("reference_model.stiffness_Km", "K_m"),
    ("reference_model.discretisation", "discretisation of (45)"),
    ("servo.kp", "K_p"),
    ("servo.kv", "K_v"),
    ("learning.gain", "learning gain"),
    ("learning.L1", "L1"),
    ("learning.L2", "L2"),
    ("learning.rho", "rho (inertia_scaled)"),
    ("learning.forgetting_factor_psi", "psi"),
    ("surface.enabled", "surface"),
    ("surface.height_m", "surface height [m]"),
    ("surface.height_variation_m", "height variation [m]"),
    ("surface.stiffness", "surface stiffness k"),
    ("surface.exponent", "contact exponent"),
    ("surface.damping", "Hunt-Crossley damping"),
    ("force_noise", "force noise (A6)"),
    ("measurement.encoder_quantisation", "encoder quantisation"),
    ("measurement.velocity", "velocity"),
    ("disturbance.fluctuation_bound", "epsilon_d (A5)"),
    ("disturbance.initial_position_error", "sigma_k position (A4)"),
    ("disturbance.initial_velocity_error", "sigma_k velocity (A4)"),
    ("timing.mode", "timing"),
    ("experiment.trials", "trials"),
    ("experiment.seed", "seed"),
]


def md_cell(text):
    return text.replace("|", "\\|")


def write_index(path, run_dir, config, delta, analysis, figures, chosen, alpha, header, rows, notes):
    out = []
    out.append(f"# MRLC run report: {os.path.basename(os.path.normpath(run_dir))}")
    out.append("")
    out.append(f"{len(rows)} trials. Figures of the time series show trials {', '.join(map(str, chosen))}"
               if chosen else f"{len(rows)} trials.")
    out.append("")
    out.append("## Configuration")
    out.append("")
    if config:
        out.append("Key values of `config.yaml` (the effective configuration, every key is in that file).")
        out.append("")
        out.append("| key | meaning | value |")
        out.append("|---|---|---|")
        for key, meaning in CONFIG_KEYS:
            if key in config:
                value = config[key] if config[key] != "" else "(empty)"
                out.append(f"| `{key}` | {meaning} | `{md_cell(value)}` |")
        out.append(f"| Delta | control period = control_period_samples / sample_rate_Hz | {delta:.6g} s |")
    else:
        out.append("No `config.yaml` in the run directory.")
    out.append("")
    out.append("## Convergence analysis (`analysis.txt`)")
    out.append("")
    if analysis is not None:
        out.append("```")
        out.append(analysis.rstrip("\n"))
        out.append("```")
    else:
        out.append("No `analysis.txt` in the run directory.")
    out.append("")
    out.append("## Figures")
    out.append("")
    for name, caption in figures:
        out.append(f"### {caption}")
        out.append("")
        out.append(f"![{caption}]({name})")
        out.append("")
    for note in notes:
        out.append(note)
        out.append("")
    out.append("## Per-trial figures (`summary.csv`)")
    out.append("")
    out.append("Values copied from `summary.csv` as written there. w_inf: sup-norm of the impedance error "
               "(m/s, rad/s, rad/s); e_inf: sup of theta_d - theta (m, rad, rad); f_max in N; "
               "contact steps are control steps; p_bar of (16); w_true_inf: the error from the true state "
               "and force.")
    out.append("")
    out.append("| " + " | ".join(header) + " |")
    out.append("|" + "---|" * len(header))
    for row in rows:
        out.append("| " + " | ".join(md_cell(v) for v in row) + " |")
    out.append("")
    with open(path, "w") as f:
        f.write("\n".join(out))


# ----------------------------------------------------------------------------------------------- main

def main():
    parser = argparse.ArgumentParser(
        prog="deploy/report",
        description="Draws PNG figures and RUN_DIR/report/index.md from an MRLC run directory.")
    parser.add_argument("run_dir", metavar="RUN_DIR")
    parser.add_argument("--trials", metavar="LIST",
                        help="comma-separated trials for the time-series figures, -1 = last "
                             "(default: first, three in between, last)")
    parser.add_argument("--out", metavar="DIR", help="output directory (default RUN_DIR/report)")
    parser.add_argument("--alpha", type=float, default=ALPHA_DEFAULT,
                        help=f"alpha of the alpha-norm (13), > 1 (default {ALPHA_DEFAULT})")
    args = parser.parse_args()

    run_dir = args.run_dir
    if not os.path.isdir(run_dir):
        fail(f"{run_dir}: no such run directory")
    summary_path = os.path.join(run_dir, "summary.csv")
    if not os.path.isfile(summary_path):
        fail(f"{summary_path}: missing (not a run directory?)")
    if not args.alpha > 1.0:
        fail("--alpha must be > 1")
    header, rows = read_summary(summary_path)
    trial_col = header.index("trial")
    available = [int(r[trial_col]) for r in rows]
    chosen = parse_trial_list(args.trials, available) if args.trials else default_trials(available)

    config_path = os.path.join(run_dir, "config.yaml")
    if not os.path.isfile(config_path):
        fail(f"{config_path}: missing (needed for Delta)")
    config = parse_config(config_path)
    delta = control_period(config, config_path)
    analysis_path = os.path.join(run_dir, "analysis.txt")
    analysis = open(analysis_path).read() if os.path.isfile(analysis_path) else None

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is missing: install the Debian package python3-matplotlib", status=1)

    out_dir = args.out or os.path.join(run_dir, "report")
    os.makedirs(out_dir, exist_ok=True)

    figures = []
    notes = []
    steps_path = os.path.join(run_dir, "steps.csv")
    alpha_norms = {}
    if os.path.isfile(steps_path):
        series, alpha_norms = read_steps(steps_path, set(chosen), args.alpha)
        absent = [t for t in chosen if t not in series]
        if absent:
            fail(f"{steps_path}: no steps of trial {', '.join(map(str, absent))}")
        time_figure(plt, series, chosen, delta, lambda s, i: s[f"w_{i}"],
                    [f"w_{i + 1} [{W_UNITS[i]}]" for i in range(3)],
                    "Impedance error w_i (w_hat_2 of (52)) against time (paper Figs. 4-6)",
                    os.path.join(out_dir, "impedance_error.png"))
        figures.append(("impedance_error.png", "Impedance error w_i against time (Figs. 4-6)"))
        time_figure(plt, series, chosen, delta,
                    lambda s, i: [d - x for d, x in zip(s[f"theta_d_{i}"], s[f"theta_{i}"])],
                    [f"theta_d_{i + 1} - theta_{i + 1} [{E_UNITS[i]}]" for i in range(3)],
                    "Reference-trajectory error theta_d - theta (measured) against time (paper Figs. 7-9)",
                    os.path.join(out_dir, "tracking_error.png"))
        figures.append(("tracking_error.png", "Reference-trajectory error theta_d_i - theta_i (Figs. 7-9)"))
        onset_col = header.index("contact_first_step")
        onset = {int(r[trial_col]): int(float(r[onset_col])) for r in rows}
        force_figure(plt, series, chosen, delta, onset, os.path.join(out_dir, "contact_force.png"))
        figures.append(("contact_force.png", "Measured contact force f_1 and its onset (Fig. 10)"))
    else:
        notes.append("No `steps.csv` in the run directory (run with `--no-steps`?): no time-series figures "
                     "and no alpha-norm.")
    convergence_figure(plt, header, rows, alpha_norms, args.alpha, os.path.join(out_dir, "convergence.png"))
    figures.append(("convergence.png",
                    f"Sup-norm and alpha-norm (13, alpha = {args.alpha:g}) of w_i against trial, and p_bar"))

    index_path = os.path.join(out_dir, "index.md")
    write_index(index_path, run_dir, config, delta, analysis, figures, chosen if alpha_norms else [],
                args.alpha, header, rows, notes)
    for name, _ in figures:
        print(os.path.join(out_dir, name))
    print(index_path)


if __name__ == "__main__":
    main()
