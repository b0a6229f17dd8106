#!/usr/bin/env python3
"""Step accuracy of the built-in `fall` (docs/scenario-format.md, BENCHMARKS.md).

Runs `fall` at several lean angles with the semi-implicit Euler step at 0.5, 1 and 2 ms and
at a 0.125 ms reference, all with the results sampled at 500 Hz, and prints for each the
largest distance of the mass centre from the reference's over the first second and over the
whole run, the impulse of the landing (the total vertical ground force integrated over
0.5-1.6 s) and the peak total vertical ground force, relative to the reference.

Usage (from the repository root, after `cargo build --release -p soma-cli`; needs numpy,
e.g. the .venv that scripts/test.sh makes):

    .venv/bin/python scripts/step-study.py [path/to/soma]
"""
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "soma")
BASE = open(os.path.join(ROOT, "data", "scenarios", "fall.toml")).read()
OUT = tempfile.mkdtemp(prefix="soma-step-study-")


def run(step, lean):
    s = re.sub(r"\nstep = [0-9.e-]+", "\nstep = %r" % step, BASE)
    s = re.sub(r"\noutput_rate = [0-9.e-]+", "\noutput_rate = 500.0", s)
    s = s.replace('"pelvis" = [0, 5, 0]', '"pelvis" = [0, %d, 0]' % lean)
    d = os.path.join(OUT, "%g_%d" % (step, lean))
    with open(d + ".toml", "w") as f:
        f.write(s)
    subprocess.run([BIN, "simulate", d + ".toml", "--out", d, "--quiet"], check=False,
                   capture_output=True)
    c = np.genfromtxt(os.path.join(d, "contacts.csv"), delimiter=",", names=True)
    m = np.genfromtxt(os.path.join(d, "momentum.csv"), delimiter=",", names=True)
    com = np.stack([m["comx_m"], m["comy_m"], m["comz_m"]], 1)
    return c["time_s"], c["totalfz_N"], com


for lean in [3, 5, 8, 15]:
    t, f_ref, com_ref = run(0.000125, lean)
    dt = t[1] - t[0]
    window = (t > 0.5) & (t < 1.6)
    impulse_ref = f_ref[window].sum() * dt
    print("lean %d deg: reference peak %.0f N at t = %.3f s, impulse %.1f N s"
          % (lean, f_ref.max(), t[f_ref.argmax()], impulse_ref))
    for step in [0.0005, 0.001, 0.002]:
        tt, f, com = run(step, lean)
        n = min(len(f), len(f_ref))
        d = np.abs(com[:n] - com_ref[:n]).max(1)
        impulse = f[window[:n]].sum() * dt
        print("  step %g ms: mass centre %.1f mm (first second), %.1f mm (all); impulse %+.2f%%;"
              " peak %+.1f%%" % (step * 1e3, 1e3 * d[t[:n] <= 1.0].max(), 1e3 * d.max(),
                                 100 * (impulse / impulse_ref - 1), 100 * (f.max() / f_ref.max() - 1)))
