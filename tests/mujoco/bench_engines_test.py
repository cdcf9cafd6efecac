#!/usr/bin/env python3
"""mrlc_bench_engines BINARY SOURCE_DIR: one repeat, its text lines and its --json figures (no time asserted)."""
import json
import os
import subprocess
import sys
import tempfile

binary, source = sys.argv[1], sys.argv[2]
engines = ("analytic", "mujoco_hertz", "mujoco_native")
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "bench_engines.json")
    run = subprocess.run([binary, "--robot", os.path.join(source, "config/seiko_tt3000.yaml"), "--repeats", "1",
                          "--json", out], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    for engine in engines:
        assert any(line.startswith(f"engine {engine} step_us ") for line in lines), run.stdout
    for engine in engines[1:]:
        assert any(line.startswith(f"ratio {engine}/analytic ") for line in lines), run.stdout
    figures = json.load(open(out))
    assert all(figures["engines"][e]["step_us"] > 0 for e in engines), figures
    assert set(figures["ratios"]) == {f"{e}/analytic" for e in engines[1:]}, figures
    assert figures["steps"] == 720 and figures["repeats"] == 1, figures
    # A refused configuration: exit 2 with the loader's message.
    bad = subprocess.run([binary, "--robot", os.path.join(source, "config/seiko_tt3000.yaml"), "--set",
                          "plant.substeps=0"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2, (bad.returncode, bad.stderr)
print("ok")
