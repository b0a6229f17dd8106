"""Peer for soma's Yeadon model: build the `yeadon` package's Human (PyPI `yeadon`, pinned in
peers/requirements.txt) from a soma measurement file and print its solids, segments and whole
body as JSON.

Usage: python peers/yeadon_peer.py MEASUREMENTS.toml

The file is read with tomllib; lengths are converted to metres by its `units`; `density`
selects Yeadon's density set, `mass` calls Human.scale_human_by_mass, `symmetric` is passed to
Human (default False here, as in soma). The Human is in its zero configuration (all joint
angles 0). Everything is printed in yeadon's global frame: origin at the centre of the Ls0
stadium, x to the subject's left, z up (y = z cross x, backwards); SI units. For each solid
and segment: mass (kg), center_of_mass (m, from the origin), inertia (kg m^2, about its own
mass centre, in the global frame); for solids also rel_inertia (in the solid's own frame).
"""

import json
import sys
import tomllib

UNITS = {"m": 1.0, "metre": 1.0, "meter": 1.0, "metres": 1.0, "meters": 1.0,
         "cm": 0.01, "mm": 0.001, "in": 0.0254, "inch": 0.0254, "inches": 0.0254,
         "ft": 0.3048, "foot": 0.3048, "feet": 0.3048}
DENSITY = {"dempster": "Dempster", "chandler": "Chandler", "clauser": "Clauser"}


def vec(a):
    return [float(x) for x in a.reshape(-1)]


def mat(a):
    return [[float(x) for x in row] for row in a]


def props(obj):
    return {"mass": float(obj.mass), "center_of_mass": vec(obj.center_of_mass),
            "inertia": mat(obj.inertia)}


def main():
    with open(sys.argv[1], "rb") as f:
        doc = tomllib.load(f)
    import numpy
    import yeadon
    factor = UNITS[doc["units"].strip()]
    meas = {k: float(v) * factor for k, v in doc["measurements"].items()}
    human = yeadon.Human(meas, symmetric=bool(doc.get("symmetric", False)),
                         density_set=DENSITY[doc.get("density", "dempster").lower()])
    if "mass" in doc:
        human.scale_human_by_mass(float(doc["mass"]))
    solids = []
    segments = []
    for seg in human.segments:
        segments.append({"label": seg.label.split(":")[0].strip(), **props(seg)})
        for s in seg.solids:
            solids.append({"label": s.label.split(":")[0].strip(), "segment": segments[-1]["label"],
                           "rel_inertia": mat(s.rel_inertia), **props(s)})
    print(json.dumps({"yeadon": yeadon.__version__, "numpy": numpy.__version__,
                      "solids": solids, "segments": segments, "whole": props(human)}))


if __name__ == "__main__":
    main()
