#!/usr/bin/env python3
"""The in-process rows of the README's "Measured figures" table, computed: every row is printed as the
README holds it (a Markdown table row: what, command, figure), from in-process runs and checks, which are
deterministic (a fixed seed: the same build gives the same figures on any machine).

    measured.py --bin MRLC_INPROCESS --src PROJECT_ROOT [--out DIR] [--check README.md]

--out DIR keeps the runs there (default: a temporary directory, removed). --check FILE: exit 1, naming
each row, when a printed row is not a line of FILE (the README is out of date, or the code changed the
figures). Exit status: 0 done (and, with --check, every row is in FILE), 1 a row differs or a run failed,
2 bad command line.
"""

import argparse
import csv
import os
import re
import statistics
import subprocess
import sys
import tempfile

PSI = 0.05                # the forgetting factor of the Remark 1 row
BOUNDS = [0.1, 0.2, 0.4]  # uniform force-noise bounds eps_n of the (17) row [N]
SETTLE = (40, 60)         # "settled": the median of trials 40-59 of a 60-trial run


def fail(message, status=1):
    print(f"deploy/measured: error: {message}", file=sys.stderr)
    sys.exit(status)


def sci(x, digits=3):
    """x in the README's short scientific form: 4.24e-3, 1.56e18, 256 (no exponent for 1 <= x < 1000)."""
    if 1.0 <= abs(x) < 1000.0:
        return f"{x:.{digits}g}"
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".") if "." in mantissa else mantissa
    return f"{mantissa}e{int(exponent)}"


class Runner:
    def __init__(self, binary, src, out):
        self.binary, self.src, self.out = binary, src, out

    def base(self, scenario):
        command = [self.binary, "--robot", os.path.join(self.src, "config", "seiko_tt3000.yaml")]
        if scenario:
            command += ["--config", os.path.join(self.src, "config", "scenarios", f"{scenario}.yaml")]
        return command

    def run(self, name, scenario, trials=None, sets=()):
        """The summary.csv rows of an in-process run (no steps.csv: only the summary is read)."""
        out = os.path.join(self.out, name)
        command = self.base(scenario) + ["--quiet", "--no-steps", "--out", out]
        if trials:
            command += ["--trials", str(trials)]
        for s in sets:
            command += ["--set", s]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if result.returncode != 0:
            print(result.stdout, file=sys.stderr)
            fail(f"run failed (exit {result.returncode}): {' '.join(command)}")
        with open(os.path.join(out, "summary.csv"), newline="") as f:
            return list(csv.DictReader(f))

    def check(self, scenario):
        """(exit status, p_bar, peak growth, its joint and trial) of --check."""
        command = self.base(scenario) + ["--check"]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        p_bar = re.search(r"p_bar, left side[^:]*:\s*(\S+)", result.stdout)
        peak = re.search(r"peak growth x(\S+) \(joint (\d+), trial (\d+)\)", result.stdout)
        if result.returncode not in (0, 1) or not p_bar or not peak:
            print(result.stdout, file=sys.stderr)
            fail(f"--check failed (exit {result.returncode}): {' '.join(command)}")
        return result.returncode, float(p_bar.group(1)), float(peak.group(1)), int(peak.group(2)), int(peak.group(3))


def settled(rows, key):
    return statistics.median(float(r[key]) for r in rows[SETTLE[0]:SETTLE[1]])


def row(what, command, figure):
    return f"| {what} | {command} | {figure} |"


def rows_of(runner):
    rows = []
    # ideal: exact sensors, no disturbance: the error falls by orders of magnitude.
    ideal = runner.run("ideal", "ideal")
    last = len(ideal) - 1
    ratio = [float(ideal[0][f"w_inf_{i}"]) / float(ideal[-1][f"w_inf_{i}"]) for i in (1, 2, 3)]
    rows.append(row(f"`ideal`: error reduction over {len(ideal)} trials",
                    f"`deploy/launch --in-process --scenario ideal` (summary.csv, w_inf, trial 0 / trial {last})",
                    f"joint 1 (contact) {sci(ratio[0])}x; joints 2, 3 (free) {sci(ratio[1])}x, {sci(ratio[2])}x"))
    onsets = [int(r["contact_first_step"]) for r in ideal]
    rows.append(row("`ideal`: contact onset moves", "same run, `contact_first_step`",
                    f"{onsets[0]} at trial 0, then {onsets[1]}, {onsets[2]} ... {onsets[-1]} at trial {last}"))

    # paper: noise, fluctuation, re-initialisation error: the error falls, then settles at a bound (17).
    paper = runner.run("paper", "paper", trials=SETTLE[1])
    units = ["m/s", "rad/s", "rad/s"]
    cells = [f"{sci(float(paper[0][f'w_true_inf_{i}']))} -> {sci(settled(paper, f'w_true_inf_{i}'))}"
             for i in (1, 2, 3)]
    rows.append(row("`paper`: falls and settles",
                    f"`deploy/launch --in-process --scenario paper --trials {SETTLE[1]}` (w_true_inf, trial 0 against "
                    f"the median of trials {SETTLE[0]}-{SETTLE[1] - 1})",
                    f"{cells[0]} {units[0]}, {cells[1]}, {cells[2]} {units[2]}"))

    # (17): the settled bound is linear in the force-noise bound eps_n; Remark 1: psi > 0 raises it.
    noise = lambda b: f"force_noise=[{{model: uniform, bound_N: {b:g}}}]"  # noqa: E731
    bounds = [settled(runner.run(f"eps_n_{b:g}", "ideal", trials=SETTLE[1], sets=[noise(b)]), "w_true_inf_2")
              for b in BOUNDS]
    factors = ", ".join(f"x{bounds[i + 1] / bounds[i]:.2f}" for i in range(len(bounds) - 1))
    rows.append(row("(17): bound linear in eps_n",
                    f"`deploy/launch --in-process --scenario ideal --trials {SETTLE[1]} --set 'force_noise=[{{model: "
                    f"uniform, bound_N: B}}]'`, B = {', '.join(f'{b:g}' for b in BOUNDS)} (median w_true_inf_2 of "
                    f"trials {SETTLE[0]}-{SETTLE[1] - 1})",
                    f"{', '.join(sci(b) for b in bounds)} rad/s: {factors}"))
    psi = settled(runner.run("psi", "ideal", trials=SETTLE[1],
                             sets=[noise(BOUNDS[0]), f"learning.forgetting_factor_psi={PSI:g}"]), "w_true_inf_2")
    rows.append(row("Remark 1: psi raises the bound",
                    f"the B = {BOUNDS[0]:g} run with `--set learning.forgetting_factor_psi={PSI:g}`",
                    f"{sci(bounds[0])} -> {sci(psi)} rad/s"))

    # stiff-surface: (16) holds, the lifted check flags the transient growth, and the run diverges.
    status, p_bar, peak, joint, trial = runner.check("stiff-surface")
    stiff = runner.run("stiff-surface", "stiff-surface")
    w0, w_last = float(stiff[0][f"w_inf_{joint}"]), float(stiff[-1][f"w_inf_{joint}"])
    rows.append(row("`stiff-surface` flagged before any trial",
                    "`deploy/launch --check --scenario stiff-surface`; the run: `deploy/launch --in-process "
                    "--scenario stiff-surface`",
                    f"exit {status}: p_bar = {p_bar:.3g} (< 1), yet joint {joint} predicted to grow {sci(peak)}x in "
                    f"{trial} trials; the run does diverge: w_inf_{joint} {sci(w0)} -> {sci(w_last)} {units[joint - 1]} "
                    f"at trial {len(stiff) - 1}"))
    status, p_bar, peak, _, _ = runner.check(None)
    rows.append(row("default accepted", "`deploy/launch --check`",
                    f"exit {status}: p_bar = {p_bar:.3g}, peak growth x{sci(peak)}"))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bin", required=True, help="mrlc_inprocess")
    parser.add_argument("--src", required=True, help="the project's root (its config/)")
    parser.add_argument("--out", help="keep the runs in DIR (default: a temporary directory)")
    parser.add_argument("--check", metavar="FILE", help="exit 1 when a row is not a line of FILE")
    args = parser.parse_args()
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        rows = rows_of(Runner(args.bin, args.src, args.out))
    else:
        with tempfile.TemporaryDirectory(prefix="mrlc_measured.") as tmp:
            rows = rows_of(Runner(args.bin, args.src, tmp))
    print("\n".join(rows))
    if args.check:
        with open(args.check) as f:
            lines = set(f.read().split("\n"))
        stale = [r for r in rows if r not in lines]
        for r in stale:
            print(f"deploy/measured: {args.check} does not hold this row, as computed:\n  {r}", file=sys.stderr)
        if stale:
            sys.exit(1)
        print(f"{args.check}: all {len(rows)} rows as computed")


if __name__ == "__main__":
    main()
