"""Peer for crates/soma/tests/peer_c3d.rs: what ezc3d (PyPI `ezc3d`, pinned in
peers/requirements.txt) reads from each C3D file given on the command line.

Prints one JSON object: {file: {...}} with, per file, the frame count, the point rate, the
marker labels, the first frame's marker values (file units; null where ezc3d gives NaN), the
analog channel count and rate, the first analog sample of every channel (physical units), and
per force platform (ezc3d's `extract_forceplat_data=True`): its type, and at sampled analog
indices where the plate is loaded (|F| > 50 N; for a plate never loaded, its 10
largest forces above 1 N), the force on the plate (N), the centre of
pressure (file length units), the free moment Tz (N x file length units), all in the file's
axes. An error ezc3d raises is reported as {"error": message}.
"""

import json
import math
import sys

import ezc3d


def num(x):
    x = float(x)
    return None if math.isnan(x) or math.isinf(x) else x


def vec(a):
    return [num(v) for v in a]


def platform(p, t):
    f, cop, tz = p["force"], p["center_of_pressure"], p["Tz"]
    n = f.shape[1]
    mag = [(f[0, i] ** 2 + f[1, i] ** 2 + f[2, i] ** 2) ** 0.5 for i in range(n)]
    loaded = [i for i in range(n) if mag[i] > 50.0]
    if not loaded:  # a plate never loaded: its 10 largest forces above 1 N
        loaded = sorted(i for i in sorted(range(n), key=lambda i: -mag[i])[:10] if mag[i] > 1.0)
    step = max(1, len(loaded) // 40)
    samples = [
        {"index": i, "force": vec(f[:, i]), "cop": vec(cop[:, i]), "tz": vec(tz[:, i])}
        for i in loaded[::step]
    ]
    return {"type": int(t), "samples_count": n, "samples": samples}


def read(path):
    try:
        c = ezc3d.c3d(path, extract_forceplat_data=True)
        with_platforms = True
    except Exception:  # ezc3d refuses some platforms; read the rest without them
        c = ezc3d.c3d(path)
        with_platforms = False
    p = c["parameters"]
    pts = c["data"]["points"]
    an = c["data"]["analogs"]
    labels = p["POINT"].get("LABELS", {}).get("value", [])
    out = {
        "frames": int(pts.shape[2]),
        "point_rate": float(p["POINT"]["RATE"]["value"][0]) if len(p["POINT"]["RATE"]["value"]) else None,
        "markers": int(pts.shape[1]),
        "labels": [str(l).strip() for l in labels][: pts.shape[1]],
        "first_frame": [vec(pts[:3, m, 0]) for m in range(pts.shape[1])] if pts.shape[2] else [],
        "analogs": int(an.shape[1]),
        "analog_samples": int(an.shape[2]),
        "analog_rate": float(p["ANALOG"]["RATE"]["value"][0]) if len(p["ANALOG"]["RATE"]["value"]) else None,
        "first_analog": vec(an[0, :, 0]) if an.shape[2] else [],
        "platforms": [],
        "platforms_read": with_platforms,
    }
    if with_platforms and "platform" in c["data"]:
        types = p["FORCE_PLATFORM"]["TYPE"]["value"]
        out["platforms"] = [platform(q, types[i]) for i, q in enumerate(c["data"]["platform"])]
    return out


def main():
    result = {}
    for path in sys.argv[1:]:
        try:
            result[path] = read(path)
        except Exception as e:
            result[path] = {"error": str(e)}
    json.dump(result, sys.stdout)


if __name__ == "__main__":
    main()
