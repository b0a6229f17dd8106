#!/usr/bin/env python3
"""soma's joint moments for OpenSim's Gait2392 walk against OpenSim's inverse dynamics.

Runs `soma inverse --motion MOTION --grf subject01_walk1_grf.mot --external-loads
subject01_walk1_grf.xml --per-kg` on a soma body of the subject's mass (72.6 kg, the body
masses of OutputReference/subject01_simbody.osim) and leg length (stature 1.823 m for
Huston's proportions), then compares the hip, knee and ankle flexion moments of both sides
with OpenSim's OutputReference/InverseDynamicsOutput.sto: the correlation and the RMS
difference in N m/kg over the samples both cover, and a figure (PNG) of the curves.

The motion defaults to OpenSim's IK coordinates (subject01_walk1_ik.mot); give soma's own IK
output instead to compare the whole pipeline. A motion in OpenSim's coordinates
(`pelvis_tilt` ...) gives OpenSim's pelvis origin as the root, which lies 7.24 cm in front of
and 6.77 cm above the hip centres: with --align-pelvis (the default for such files) the root
is moved to where soma's O1 sits above the hip centres (docs/motion-import.md).

Sign convention: OpenSim's <coordinate>_moment is the generalized force about the joint's
axis (+Z of the OpenSim joint frame for hip flexion, knee angle and, nearly, the ankle);
soma's y is left, so that axis is soma's -y and the moment compared is -<joint>.my.

With --model, that soma model (e.g. the one `soma generate --static` scaled for soma's own IK,
scripts/gait2392_pipeline.sh) instead of the scaled huston-male-50.

Usage: scripts/gait2392_id_compare.py [MOTION] [--model MODEL] [--soma BIN] [--out PNG]
       [--no-align-pelvis] [--title TEXT]
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "tests", "data", "opensim-models", "Gait2392_Simbody")
SUBJECT_KG = 72.6
STATURE_M = 1.8233  # Huston's stature scaled by the subject's hip-to-ankle length / Huston's
HIP_X_M, HIP_Y_M = -0.0724376, -0.0677245  # hip_r from the pelvis origin, OpenSim pelvis frame
GRF_END_S = 2.5
PAIRS = [
    ("hip_flexion_r_moment", "right_hip", "hip, right"),
    ("knee_angle_r_moment", "right_knee", "knee, right"),
    ("ankle_angle_r_moment", "right_ankle", "ankle, right"),
    ("hip_flexion_l_moment", "left_hip", "hip, left"),
    ("knee_angle_l_moment", "left_knee", "knee, left"),
    ("ankle_angle_l_moment", "left_ankle", "ankle, left"),
]


def read_storage(path):
    """(labels, rows) of an OpenSim .mot/.sto file."""
    with open(path) as f:
        lines = f.read().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    k = next(i for i in range(end + 1, len(lines)) if lines[i].strip())
    labels = lines[k].split()
    rows = np.array([[float(v) for v in l.split()] for l in lines[k + 1:] if l.strip()])
    return lines[:k], labels, rows


def rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def prepared_motion(src, dst, align, hip_below_o1):
    """The motion up to the GRF's end; with `align`, the root moved from OpenSim's pelvis
    origin to soma's O1 (hip centres aligned; OpenSim's pelvis rotation Z-X-Y body-fixed)."""
    header, labels, rows = read_storage(src)
    rows = rows[rows[:, 0] <= GRF_END_S + 1e-9]
    ix = {n: i for i, n in enumerate(labels)}
    if align:
        deg = "inDegrees=no" not in "\n".join(header)
        d = np.array([HIP_X_M, HIP_Y_M + hip_below_o1, 0.0])
        for r in rows:
            a = [r[ix[c]] for c in ("pelvis_tilt", "pelvis_list", "pelvis_rotation")]
            a = np.radians(a) if deg else np.array(a)
            off = rot("z", a[0]) @ rot("x", a[1]) @ rot("y", a[2]) @ d
            for j, c in enumerate(("pelvis_tx", "pelvis_ty", "pelvis_tz")):
                r[ix[c]] += off[j]
    header = [f"nRows={len(rows)}" if h.startswith("nRows") else h for h in header]
    with open(dst, "w") as f:
        f.write("\n".join(header) + "\n" + "\t".join(labels) + "\n")
        for r in rows:
            f.write("\t".join(f"{v:.10g}" for v in r) + "\n")


def soma_command(arg):
    if arg:
        return [arg]
    for b in ("target/release/soma", "target/debug/soma"):
        p = os.path.join(ROOT, b)
        if os.path.exists(p):
            return [p]
    if shutil.which("soma"):
        return ["soma"]
    return ["cargo", "run", "-q", "--release", "-p", "soma-cli", "--"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("motion", nargs="?", default=os.path.join(DATA, "subject01_walk1_ik.mot"))
    ap.add_argument("--soma", help="the soma binary [default: target/release or debug, PATH]")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "img", "gait2392-moments.png"))
    ap.add_argument("--model", help="a soma model file [default: huston-male-50 scaled to the subject]")
    ap.add_argument("--title", help="the figure's first title line")
    ap.add_argument("--no-align-pelvis", action="store_true",
                    help="use the motion's root as soma's O1 unchanged")
    a = ap.parse_args()
    soma = soma_command(a.soma)
    _, labels, _ = read_storage(a.motion)
    align = "pelvis_tilt" in labels and not a.no_align_pelvis
    with tempfile.TemporaryDirectory() as tmp:
        model = a.model or os.path.join(tmp, "subject.toml")
        if not a.model:
            subprocess.run(soma + ["generate", "--table", "huston", "--sex", "male", "--stature",
                                   str(STATURE_M), "--mass", str(SUBJECT_KG), "-o", model],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        shown = subprocess.run(soma + ["show", model], check=True, capture_output=True,
                               text=True).stdout
        row = next(l for l in shown.splitlines() if l.split()[:4] == ["12", "upper", "right", "leg"])
        hip_below_o1 = -float(row.split("[")[1].split("]")[0].split(",")[2])
        motion = os.path.join(tmp, "motion.mot")
        prepared_motion(a.motion, motion, align, hip_below_o1)
        csv = os.path.join(tmp, "moments.csv")
        r = subprocess.run(soma + ["inverse", model, "--motion", motion,
                                   "--grf", os.path.join(DATA, "subject01_walk1_grf.mot"),
                                   "--external-loads", os.path.join(DATA, "subject01_walk1_grf.xml"),
                                   "--per-kg", "-o", csv], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(r.stderr)
        print("\n".join(l for l in r.stdout.splitlines() if l.startswith("root residual")))
        head = open(csv).readline().strip().split(",")
        s = np.loadtxt(csv, delimiter=",", skiprows=1)
    _, rl, ref = read_storage(os.path.join(DATA, "OutputReference", "InverseDynamicsOutput.sto"))
    st = s[:, 0]
    t = ref[:, 0]
    keep = (t >= st[0] - 1e-6) & (t <= st[-1] + 1e-6)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 2, figsize=(10, 9), sharex=True)
    print(f"motion {a.motion}{' (pelvis aligned)' if align else ''}")
    for n, (col, joint, title) in enumerate(PAIRS):
        o = ref[:, rl.index(col)] / SUBJECT_KG
        m = -s[:, head.index(f"{joint}.my_Nm_per_kg")]
        mi = np.interp(t[keep], st, m)
        rr = np.corrcoef(o[keep], mi)[0, 1]
        rms = np.sqrt(np.mean((o[keep] - mi) ** 2))
        print(f"{col:24s} r = {rr:.3f}  RMS difference = {rms:.3f} N m/kg")
        ax = axes[n % 3][n // 3]
        ax.plot(t, o, "k-", lw=2, label="OpenSim ID (gait2392)")
        ax.plot(st, m, "r--", lw=1.6, label="soma (Huston, 17 segments)")
        ax.set_title(f"{title}: r = {rr:.3f}, RMS {rms:.3f} N m/kg", fontsize=10)
        ax.axhline(0, color="0.8", lw=0.8)
        ax.set_ylabel("moment (N m/kg)")
        ax.grid(alpha=0.3)
    for ax in axes[2]:
        ax.set_xlabel("time (s)")
    axes[0][0].legend(fontsize=8)
    fig.suptitle((a.title or "Gait2392 walk: joint moments with measured ground reactions") + "\n"
                 f"motion {os.path.basename(a.motion)}{' (pelvis aligned)' if align else ''}; "
                 "OpenSim's sign (+ about the joint's Z axis)", fontsize=11)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"written: {a.out}")


if __name__ == "__main__":
    main()
