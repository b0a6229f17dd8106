#!/usr/bin/env python3
"""Step accuracy of the built-in `fall` (docs/scenario-format.md, BENCHMARKS.md).

Runs `fall` at several lean angles with the semi-implicit Euler step fixed at 0.5, 1 and 2 ms,
and with step control (semi-implicit-euler-adaptive, max_step 2 ms) at two tolerances, against
a fixed 0.125 ms reference, all with the results sampled at 500 Hz. Prints for each the
evaluations, the largest distance of the mass centre from the reference's over the first
second, the impulse of the landing (the total vertical ground force integrated over 0.5-1.6 s)
and the peak total vertical ground force relative to the reference, and the RMS error of all
joint moments over the run relative to the reference's RMS.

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


def fixed(step):
    return 'method = "semi-implicit-euler"\nstep = %r' % step


def adaptive(tol):
    return ('method = "semi-implicit-euler-adaptive"\nrtol = %r\natol = %r\nmax_step = 0.002'
            % (tol, tol))


def run(integrator, lean, tag):
    a, b = BASE.index("[integrator]"), BASE.index("[initial]")
    s = BASE[:a] + "[integrator]\n" + integrator + "\n\n" + BASE[b:]
    s = re.sub(r"\noutput_rate = [0-9.e-]+", "\noutput_rate = 500.0", s)
    s = s.replace('"pelvis" = [0, 5, 0]', '"pelvis" = [0, %d, 0]' % lean)
    d = os.path.join(OUT, "%s_%d" % (tag, lean))
    with open(d + ".toml", "w") as f:
        f.write(s)
    r = subprocess.run([BIN, "simulate", d + ".toml", "--out", d, "--quiet"], check=False,
                       capture_output=True, text=True)
    evaluations = re.search(r"(\d+) evaluations", r.stdout)
    c = np.genfromtxt(os.path.join(d, "contacts.csv"), delimiter=",", names=True)
    m = np.genfromtxt(os.path.join(d, "momentum.csv"), delimiter=",", names=True)
    j = np.genfromtxt(os.path.join(d, "joint_moments.csv"), delimiter=",", skip_header=1)
    com = np.stack([m["comx_m"], m["comy_m"], m["comz_m"]], 1)
    n = j.shape[1] // 2
    return (c["time_s"], c["totalfz_N"], com, j[:, 1:1 + n],
            evaluations.group(1) if evaluations else "failed")


CASES = [("fixed 0.5 ms", fixed(0.0005)), ("fixed 1 ms", fixed(0.001)),
         ("fixed 2 ms", fixed(0.002)), ("adaptive 1e-2", adaptive(1e-2)),
         ("adaptive 3e-2", adaptive(3e-2))]

for lean in [3, 5, 8, 15]:
    t, f_ref, com_ref, jm_ref, _ = run(fixed(0.000125), lean, "reference")
    dt = t[1] - t[0]
    window = (t > 0.5) & (t < 1.6)
    impulse_ref = f_ref[window].sum() * dt
    print("lean %d deg: reference peak %.0f N at t = %.3f s, impulse %.1f N s"
          % (lean, f_ref.max(), t[f_ref.argmax()], impulse_ref), flush=True)
    for name, integrator in CASES:
        tt, f, com, jm, evaluations = run(integrator, lean, name.replace(" ", "_"))
        n = min(len(f), len(f_ref))
        d = np.abs(com[:n] - com_ref[:n]).max(1)
        impulse = f[window[:n]].sum() * dt
        moments = np.sqrt(np.mean((jm[:n] - jm_ref[:n]) ** 2) / np.mean(jm_ref[:n] ** 2))
        print("  %-13s %5s evaluations: mass centre %.1f mm (first second), %.1f mm (all);"
              " impulse %+.2f%%; peak %+.1f%%; joint moments %.1f%% rms"
              % (name, evaluations, 1e3 * d[t[:n] <= 1.0].max(), 1e3 * d.max(),
                 100 * (impulse / impulse_ref - 1), 100 * (f.max() / f_ref.max() - 1),
                 100 * moments), flush=True)
