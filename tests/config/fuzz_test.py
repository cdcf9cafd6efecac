#!/usr/bin/env python3
"""Configuration fuzzing of `mrlc_inprocess --check` (issue 11).

    python3 fuzz_test.py <path-to-mrlc_inprocess> <project-source-dir> [--count N] [--seed S] [--jobs J]

Mutates config/seiko_tt3000.yaml with a fixed seed, several hundred ways: numbers scaled by 1e+-k,
negated, set to 0, NaN, infinities, huge integers, strings in number places, keys deleted, duplicated or
misspelt, sections removed, lists shortened and lengthened, force-noise chains of any length, and a fixed
list of hostile documents (a YAML alias bomb, deep nesting, a file of 2 MiB, binary bytes, several
documents) and of the values the issue measured. Each mutation is run once through `--check`, as the
robot file or as --set overrides, under a memory cap (RLIMIT_AS) and a time limit (RLIMIT_CPU, and a
generous wall-clock backstop).

The only acceptable outcomes:
  exit 2  with "configuration refused: ..." (the configuration was refused before anything ran)
  exit 0  with the verdict "convergence predicted" and only finite figures in the analysis
  exit 1  with a verdict of non-convergence, or an error message
Anything else fails the test: a signal (abort, segfault, the kernel's OOM kill, SIGXCPU at the CPU
limit), a timeout, another exit status, an exit 0 or 1 without a message, a "convergence predicted" next
to a NaN or an infinity.
Last, the run directory: an --out that cannot be created is exit 2, before any trial runs.

Prints the count of each outcome; exits 0 when every run was acceptable, 1 otherwise.
"""
import argparse
import os
import random
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

MEMORY_CAP = 1 << 30  # bytes of address space per run; the default --check needs ~200 MB
CPU_LIMIT = 20        # seconds of CPU per run (SIGXCPU beyond, SIGKILL 5 s later); the default --check takes ~0.5 s
WALL_LIMIT = 120.0    # seconds of wall clock per run: the backstop, generous for a machine busy with others

LINE = re.compile(r"^(?P<indent>\s*)(?P<key>[A-Za-z_][A-Za-z_0-9]*):(?P<space>\s*)(?P<value>[^#\s][^#]*?)?(?P<comment>\s*#.*)?$")
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

# ------------------------------------------------------------------------------------------------ mutations


class Base:
    """The robot file as lines, with the key path and the kind of each value line."""

    def __init__(self, text):
        self.text = text
        self.lines = text.splitlines()
        self.values = []    # (line index, key path, value text)
        self.sections = {}  # top-level key -> (first line, last line) of its block
        section, start = None, None
        for i, line in enumerate(self.lines):
            m = LINE.match(line)
            if not m:
                continue
            top = m.group("indent") == ""
            if top:
                if section is not None:
                    self.sections[section] = (start, i - 1)
                section, start = m.group("key"), i
            path = m.group("key") if top else f"{section}.{m.group('key')}"
            if m.group("value"):
                self.values.append((i, path, m.group("value").strip()))
        if section is not None:
            self.sections[section] = (start, len(self.lines) - 1)

    def replace_value(self, lines, index, value):
        """Replaces the value on line index (its last line, if a mutation made it several); a line that
        another mutation turned into something else (deleted) is left as it is."""
        m = LINE.match(lines[index].split("\n")[-1])
        if m is None:
            return
        lines[index] = f"{m.group('indent')}{m.group('key')}: {value}{m.group('comment') or ''}"


def scaled(text, k):
    """text (a number) times 10^k, written without evaluating it (1e300 x 1e300 stays 1e+600)."""
    value = float(text) or 1.0
    mantissa, exponent = f"{value:.6e}".split("e")
    return f"{mantissa}e{int(exponent) + k}"


def mutate_number(text, rng):
    """(description, new text) for a number."""
    kind = rng.choices(["scale", "negate", "zero", "nan", "inf", "huge", "plus one", "fraction", "string", "null",
                        "sequence", "map"], weights=[36, 8, 8, 4, 4, 6, 4, 3, 8, 3, 2, 2])[0]
    if kind == "scale":
        k = rng.choice([1, 2, 3, 6, 12, 30, 300, 400, -1, -2, -3, -6, -12, -300, -400])
        return f"x1e{k}", scaled(text, k)
    if kind == "negate":
        return "negated", text[1:] if text.startswith("-") else "-" + text
    if kind == "zero":
        return "zero", "0"
    if kind == "nan":
        return "NaN", rng.choice([".nan", ".NaN", "nan", "NaN"])
    if kind == "inf":
        return "inf", rng.choice([".inf", "-.inf", "inf", "-inf", "1e999"])
    if kind == "huge":
        return "huge int", rng.choice(["2147483647", "2147483648", "-2147483649", "9223372036854775807",
                                       "18446744073709551616", "99999999999999999999999999"])
    if kind == "plus one":
        return "plus one", str(int(float(text)) + 1)
    if kind == "fraction":
        return "fraction", "2.5"
    if kind == "string":
        return "string", rng.choice(["abc", "'1.0'", '"2"', "''", "true", "~", "0x10", "1_000", "+5", "1e3", "- 1", "1,5"])
    if kind == "null":
        return "null", ""
    if kind == "sequence":
        return "sequence", "[1, 2, 3]"
    return "map", "{a: 1}"


def split_list(text):
    return [item.strip() for item in text[1:-1].split(",") if item.strip()]


def mutate_list(text, rng):
    items = split_list(text)
    kind = rng.choice(["entry", "entry", "entry", "all", "shorter", "longer", "empty", "scalar", "nested"])
    if kind == "entry" and items:
        i = rng.randrange(len(items))
        what, new = mutate_number(items[i], rng) if NUMBER.match(items[i]) else ("word", "x")
        items[i] = new if new else "~"
        return f"entry {i + 1} {what}", "[" + ", ".join(items) + "]"
    if kind == "all" and items:
        k = rng.choice([3, 6, 300, -300])
        return f"all x1e{k}", "[" + ", ".join(scaled(v, k) if NUMBER.match(v) else v for v in items) + "]"
    if kind == "shorter":
        return "shorter", "[" + ", ".join(items[:-1]) + "]"
    if kind == "longer":
        return "longer", "[" + ", ".join(items + [items[-1] if items else "1"] * rng.choice([1, 1, 10, 1000])) + "]"
    if kind == "empty":
        return "empty", "[]"
    if kind == "scalar":
        return "a scalar", items[0] if items else "1"
    return "nested", "[" + text + "]"


def noise_stage(rng):
    value = lambda: rng.choice(["0", "0.1", "1", "1e4", "1e5", "1e300", "-1", ".nan", ".inf", "x", "2"])
    model = rng.choice(["uniform", "gaussian", "quantised", "bias_drift", "outlier", "pink", "3"])
    params = {"uniform": ["bound_N"], "gaussian": ["sigma_N"], "quantised": ["step_N"],
              "bias_drift": ["bias_N", "drift_N_per_sqrt_s"], "outlier": ["probability", "magnitude_N"]}.get(model, ["bound_N"])
    if rng.random() < 0.15:
        params = params[:-1] if rng.random() < 0.5 else params + ["sigma_N"]
    return "{model: " + model + "".join(f", {p}: {value()}" for p in params) + "}"


def mutate_once(base, lines, rng):
    """Applies one mutation to lines; returns its description."""
    kind = rng.choices(["value", "delete", "duplicate", "misspell", "section", "unknown", "noise"],
                       weights=[70, 7, 3, 3, 3, 2, 7])[0]
    index, path, value = rng.choice(base.values)
    if kind == "value":
        if NUMBER.match(value):
            what, new = mutate_number(value, rng)
        elif value.startswith("["):
            what, new = mutate_list(value, rng) if value != "[]" else ("stages", "[" + noise_stage(rng) + "]")
        else:  # a word: an enum, a boolean, the robot's name
            what, new = rng.choice([("number", "3"), ("other word", "sometimes"), ("null", ""), ("sequence", "[a]"),
                                    ("quoted", f'"{value}"'), ("upper case", value.upper())])
        base.replace_value(lines, index, new)
        return f"{path}: {what} ({new[:60]})"
    if kind == "delete":
        lines[index] = "# (deleted)"
        return f"{path}: deleted"
    if kind == "duplicate":
        lines[index] = lines[index] + "\n" + lines[index]  # in place: the other mutations' line indices stay
        return f"{path}: duplicated"
    if kind == "misspell":
        m = LINE.match(lines[index])
        lines[index] = lines[index].replace(m.group("key") + ":", m.group("key")[:-1] + ":", 1)
        return f"{path}: misspelt"
    if kind == "section":
        name = rng.choice(sorted(base.sections))
        first, last = base.sections[name]
        for i in range(first, last + 1):
            lines[i] = "#"
        return f"section {name} deleted"
    if kind == "unknown":
        lines.append("extra_key: 1")
        return "unknown key"
    stages = [noise_stage(rng) for _ in range(rng.choice([1, 2, 3, 5, 17, 200]))]
    for i, line in enumerate(lines):
        if line.startswith("force_noise:"):
            lines[i] = "force_noise: [" + ", ".join(stages) + "]"
    return f"force_noise: {len(stages)} stages"


def hostile_documents(base):
    """(description, file text or None, --set overrides): the fixed cases."""
    bomb = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n"
    for level in "bcdefghi":
        previous = chr(ord(level) - 1)
        bomb += f"{level}: &{level} [" + ", ".join(["*" + previous] * 9) + "]\n"
    text = base.text
    return [
        ("alias bomb (billion laughs) as the robot file", bomb, []),
        ("alias bomb appended to the robot file", text + "\n" + bomb, []),
        ("alias inside the robot file", text.replace("gravity_mps2: 9.81", "gravity_mps2: &g 9.81").replace(
            "counterbalance_N: 115.0", "counterbalance_N: *g"), []),
        ("alias in a --set value", None, ["servo.kp=[&k 1, *k, *k]"]),
        ("merge key <<", text + "\nx: &x {a: 1}\ny:\n  <<: *x\n", []),
        ("deep nesting", "task: " + "[" * 50000 + "]" * 50000 + "\n", []),
        ("deep nesting of maps", "task:\n" + "".join("  " * i + f"k{i}:\n" for i in range(1, 200)), []),
        ("a file of 2 MiB", text + "#" + "x" * (2 << 20) + "\n", []),
        ("20000 nodes", text.replace("force_noise: []", "force_noise: [" + "0, " * 20000 + "0]"), []),
        ("binary bytes", "\x00\x01\x02\xff\xfe" * 100, []),
        ("empty file", "", []),
        ("only comments", "# nothing\n", []),
        ("two documents", text + "\n---\n" + text, []),
        ("a top-level sequence", "- 1\n- 2\n", []),
        ("tabs for indentation", text.replace("  sample_rate_Hz", "\tsample_rate_Hz"), []),
        ("CRLF line ends", text.replace("\n", "\r\n"), []),
        ("a byte-order mark", "\ufeff" + text, []),
        ("a NUL in a value", text.replace("gravity_mps2: 9.81", "gravity_mps2: 9.8\x001"), []),
        ("unicode key", text + "\nplänt: 1\n", []),
        ("a tag on a number", text.replace("gravity_mps2: 9.81", "gravity_mps2: !!float 9.81"), []),
        ("a binary tag", text.replace("robot: seiko_tt3000", "robot: !!binary aGVsbG8="), []),
        # The values the issue measured, and the boundaries.
        ("horizon_trials 2^31 - 1", None, ["analysis.horizon_trials=2147483647"]),
        ("substeps 10000", None, ["plant.substeps=10000"]),
        ("steps 9000", None, ["task.steps=9000"]),
        ("steps 8193", None, ["task.steps=8193"]),
        ("steps 8192 (accepted; the analysis needs ~10 GB)", None, ["task.steps=8192"]),
        ("masses 1e300", None, ["plant.link_mass_kg=[1e300, 1e300, 1e300]"]),
        ("lengths 1e300", None, ["plant.link2_length_m=1e300", "plant.link3_length_m=1e300"]),
        ("viscous friction 1e4", None, ["plant.viscous_friction=[1e4, 1e4, 1e4]"]),
        ("start pose outside the limits", None, ["task.theta_start=[0, 3.5, 1.885]"]),
        ("start z1 outside the limits", None, ["task.z1_start_m=0.5"]),
        ("trials 2^31", None, ["experiment.trials=2147483648"]),
        ("seed 2^64", None, ["experiment.seed=18446744073709551616"]),
        ("a set of an unknown key", None, ["plant.nothing=1"]),
        ("a set without a value", None, ["plant.substeps="]),
        ("a malformed set", None, ["=1"]),
        ("the default", None, []),
    ]


def make_cases(base, count, seed):
    rng = random.Random(seed)
    cases = [(f"fixed: {what}", text, sets) for what, text, sets in hostile_documents(base)]
    while len(cases) < count:
        if rng.random() < 0.12:  # as --set overrides on the intact file
            index, path, value = rng.choice(base.values)
            if NUMBER.match(value):
                what, new = mutate_number(value, rng)
            elif value.startswith("[") and value != "[]":
                what, new = mutate_list(value, rng)
            else:
                continue
            cases.append((f"--set {path}: {what}", None, [f"{path}={new}"]))
            continue
        lines = list(base.lines)
        descriptions = [mutate_once(base, lines, rng) for _ in range(rng.choices([1, 2, 3], weights=[75, 18, 7])[0])]
        cases.append(("; ".join(descriptions), "\n".join(lines) + "\n", []))
    return cases


# ------------------------------------------------------------------------------------------------ runs


def limits():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT, CPU_LIMIT + 5))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


# The caps through util-linux's prlimit, which sets them and execs the program (same process, so its
# status and signals are the program's); a preexec_fn is not safe in a process with threads.
PRLIMIT = shutil.which("prlimit")


FINITE_FIGURE = re.compile(r"\b(nan|inf|-nan|-inf)\b", re.IGNORECASE)


def classify(status, output):
    """(outcome, acceptable) for one run."""
    verdict = next((line for line in output.splitlines() if "verdict:" in line), "")
    error = next((line for line in output.splitlines() if "[error]" in line), "")
    if status is None:
        return "timeout", False
    if status < 0:
        names = {6: "abort (SIGABRT)", 9: "killed (SIGKILL)", 11: "segfault (SIGSEGV)", 24: "CPU time limit (SIGXCPU)"}
        return names.get(-status, f"signal {-status}"), False
    if status == 2:
        return ("refused (exit 2)", True) if "configuration refused: " in error else ("exit 2 without a message", False)
    if status == 0:
        if "verdict: convergence predicted" not in verdict:
            return "exit 0 without a convergence verdict", False
        analysis = output[output.find("convergence analysis"):]
        if FINITE_FIGURE.search(analysis):
            return "exit 0 with a non-finite figure", False
        return "convergence predicted (exit 0)", True
    if status == 1:
        if verdict and "convergence predicted" not in verdict:
            return ("numerically unstable (exit 1)", True) if "numerically unstable" in verdict else ("not predicted to converge (exit 1)", True)
        if error:
            return "failed with a message (exit 1)", True
        return "exit 1 without a message", False
    return f"exit {status}", False


def run(binary, args, cwd):
    start = time.monotonic()
    try:
        command = [binary, *args]
        if PRLIMIT:
            command = [PRLIMIT, f"--as={MEMORY_CAP}", f"--cpu={CPU_LIMIT}:{CPU_LIMIT + 5}", "--core=0", "--", *command]
        result = subprocess.run(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                timeout=WALL_LIMIT, preexec_fn=None if PRLIMIT else limits)
        status, output = result.returncode, result.stdout.decode("utf-8", "replace")
    except subprocess.TimeoutExpired as e:
        status, output = None, (e.stdout or b"").decode("utf-8", "replace")
    return status, output, time.monotonic() - start


def out_directory_checks(binary, robot, tmp):
    """An --out that cannot be created is refused with exit 2 before any trial runs. Returns failures."""
    failures = []
    blocker = os.path.join(tmp, "a-file")
    with open(blocker, "w") as f:
        f.write("not a directory\n")
    cases = [("--out under a regular file", os.path.join(blocker, "run")),
             ("--out in /proc", "/proc/mrlc-fuzz-run")]
    if os.geteuid() != 0:  # root writes into a read-only directory all the same
        readonly = os.path.join(tmp, "read-only")
        os.mkdir(readonly, 0o555)
        cases.append(("--out in a read-only directory", os.path.join(readonly, "run")))
    for what, out in cases:
        status, output, _ = run(binary, ["--robot", robot, "--trials", "1", "--out", out], tmp)
        ran = "before trial 0" in output or "trial |" in output
        ok = status == 2 and "run directory refused" in output and not ran
        print(f"  {what}: exit {status}{', a trial ran' if ran else ''} -> {'ok' if ok else 'FAIL'}")
        if not ok:
            failures.append((what, status, output))
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("binary")
    parser.add_argument("source")
    parser.add_argument("--count", type=int, default=480)
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    args = parser.parse_args()
    args.binary = os.path.abspath(args.binary)
    robot = os.path.join(os.path.abspath(args.source), "config", "seiko_tt3000.yaml")
    with open(robot) as f:
        base = Base(f.read())
    cases = make_cases(base, args.count, args.seed)

    tmp = tempfile.mkdtemp(prefix="mrlc_config_fuzz.")
    try:
        def one(numbered):
            n, (what, text, sets) = numbered
            args_ = ["--check"]
            if text is None:
                args_ += ["--robot", robot]
            else:
                path = os.path.join(tmp, f"mutation{n}.yaml")
                with open(path, "w", encoding="utf-8", errors="surrogateescape", newline="") as f:
                    f.write(text)
                args_ += ["--robot", path]
            for s in sets:
                args_ += ["--set", s]
            status, output, seconds = run(args.binary, args_, tmp)
            outcome, acceptable = classify(status, output)
            return n, what, outcome, acceptable, seconds, output

        start = time.monotonic()
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            results = list(pool.map(one, enumerate(cases)))
        wall = time.monotonic() - start

        counts = {}
        for _, _, outcome, _, _, _ in results:
            counts[outcome] = counts.get(outcome, 0) + 1
        print(f"{len(results)} mutations of {robot} through --check (seed {args.seed}, {args.jobs} jobs, "
              f"{MEMORY_CAP >> 20} MiB address space, {CPU_LIMIT} s of CPU each): {wall:.1f} s")
        for outcome, count in sorted(counts.items(), key=lambda item: -item[1]):
            example = next(r[1] for r in results if r[2] == outcome)
            print(f"  {count:5d}  {outcome:36s} e.g. {example[:80]}")
        slowest = sorted(results, key=lambda r: -r[4])[:3]
        print("slowest: " + "; ".join(f"{r[4]:.1f} s {r[1][:70]}" for r in slowest))

        failures = [r for r in results if not r[3]]
        for n, what, outcome, _, seconds, output in failures:
            print(f"FAIL: mutation {n} ({what}): {outcome} after {seconds:.1f} s", file=sys.stderr)
            print("  | " + "\n  | ".join(output.strip().splitlines()[-12:]), file=sys.stderr)

        print("run directory:")
        out_failures = out_directory_checks(args.binary, robot, tmp)
        for what, status, output in out_failures:
            print(f"FAIL: {what}: exit {status}", file=sys.stderr)
            print("  | " + "\n  | ".join(output.strip().splitlines()[-8:]), file=sys.stderr)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if failures or out_failures:
        print(f"FAIL: {len(failures)} of {len(results)} mutations and {len(out_failures)} run-directory checks "
              "ended unacceptably", file=sys.stderr)
        return 1
    print(f"PASS: every one of {len(results)} mutations ended in an acceptable outcome; the run directory checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
