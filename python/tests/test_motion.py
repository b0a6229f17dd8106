"""soma.load_motion and soma.inverse_dynamics_of_motion against `soma inverse --motion`: its
JSON summary and its moments CSV; bad motion files raise MotionError with their place."""

import csv
import pathlib

import numpy as np
import pytest

import soma

MOTIONS = pathlib.Path(__file__).resolve().parents[2] / "crates/soma-cli/tests/fixtures/motion"
CASES = [
    ("elbow.mot", []),
    ("elbow.mot", ["--no-filter"]),
    ("elbow.mot", ["--cutoff", "10"]),
    ("gait2392.mot", []),
    ("cmu-like.bvh", []),
]


def kwargs_of(flags):
    """The keyword arguments of the CLI's flags."""
    if flags == ["--no-filter"]:
        return {"filter": False}
    if flags and flags[0] == "--cutoff":
        return {"cutoff_hz": float(flags[1])}
    return {}


@pytest.mark.parametrize("name,flags", CASES)
def test_inverse_dynamics_of_motion_equals_the_cli(cli_json, male, tmp_path, name, flags):
    out = tmp_path / "moments.csv"
    j = cli_json("inverse", "--motion", MOTIONS / name, *flags, "-o", out)
    motion = soma.load_motion(MOTIONS / name)
    assert motion.source == j["source"]
    assert len(motion) == j["samples"] == len(motion.time)
    r = soma.inverse_dynamics_of_motion(male, motion, **kwargs_of(flags))
    assert r.cutoff_hz == j["cutoff_hz"]
    assert r.sample_hz == j["sample_hz"]
    assert (r.time[0], r.time[-1]) == (j["start_s"], j["end_s"])
    peaks = r.peaks()
    assert peaks[0] == (j["root_force_peak_N"], j["root_force_peak_at_s"])
    for b in j["joints"]:
        assert peaks[b["number"]] == (b["peak_moment_Nm"], b["at_s"])
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    assert header == ["time_s"] + r.joint_moment_names
    n = male.nv
    assert r.tau.shape == r.q.shape == r.y.shape == r.ydot.shape == (len(rows), n)
    for i, row in enumerate(rows):
        assert float(row[0]) == float(f"{r.time[i]:.9f}")
        for k in range(n):
            assert float(row[1 + k]) == float(f"{r.tau[i, k]:.9e}"), (i, k)
    df = r.to_pandas()
    assert list(df.columns) == header
    assert np.array_equal(df.to_numpy()[:, 1:], r.tau)
    assert np.array_equal(r.joint_moments, r.tau)


def test_motion_arrays(male):
    m = soma.load_motion(MOTIONS / "elbow.mot", model=male)
    assert m.coordinate_names == male.coordinate_names
    assert m.q.shape == (len(m), male.nq)
    # elbow.mot holds root_ty = 1 (OpenSim's Y up: soma's Z) and angles in degrees.
    assert np.all(m.q[:, 2] == 1.0)
    beta = male.coordinate_index("left_elbow.beta")
    assert m.q[1, beta] == pytest.approx(np.radians(-2.511620781), rel=1e-9)
    df = m.to_pandas()
    assert list(df.columns) == ["time_s"] + male.coordinate_names
    assert np.array_equal(df.to_numpy()[:, 1:], m.q)
    assert m.model.name == male.name


def test_loads_from_a_scenario(cli_json, male):
    j = cli_json("inverse", "--motion", MOTIONS / "elbow.mot", "--loads-from", "self-rotation")
    r = soma.inverse_dynamics_of_motion(male, soma.load_motion(MOTIONS / "elbow.mot"), loads_from="self-rotation")
    assert r.peaks()[0] == (j["root_force_peak_N"], j["root_force_peak_at_s"])
    plain = soma.inverse_dynamics_of_motion(male, soma.load_motion(MOTIONS / "elbow.mot"))
    assert r.peaks()[0] != plain.peaks()[0]


def test_bad_motion_files_raise_motion_error_with_the_place(cli, tmp_path):
    bad = tmp_path / "bad.mot"
    # A row cut short (a row count that differs from nRows alone is a warning).
    bad.write_text("version=1\nnRows=2\nnColumns=2\nendheader\ntime\tx\n0\t1\n1\n")
    with pytest.raises(soma.MotionError) as e:
        soma.load_motion(bad)
    assert e.value.file == str(bad) and e.value.line == 7
    p = cli("inverse", "--motion", bad, check=False)
    assert p.returncode != 0 and str(e.value) in p.stderr
    with pytest.raises(soma.MotionError) as e:
        soma.load_motion(tmp_path / "missing.mot")
    assert e.value.file == str(tmp_path / "missing.mot") and e.value.line is None
    with pytest.raises(soma.MotionError, match="different axes"):
        soma.load_motion(MOTIONS / "cmu-like.bvh", bvh_up="y", bvh_forward="y")
    with pytest.raises(soma.MotionError, match="unknown"):
        soma.load_motion(MOTIONS / "elbow.mot", mapping=MOTIONS / "map-unknown-joint.toml")


def test_bad_inverse_settings(male):
    m = soma.load_motion(MOTIONS / "elbow.mot")
    with pytest.raises(soma.MotionError, match="give one or the other"):
        soma.inverse_dynamics_of_motion(male, m, cutoff_hz=5.0, filter=False)
    with pytest.raises(soma.ScenarioError):
        soma.inverse_dynamics_of_motion(male, m, loads_from="no-such-scenario")
    female = soma.Model.builtin("huston-female-50")
    r = soma.inverse_dynamics_of_motion(female, m)
    assert r.tau.shape == (len(m), female.nv)
