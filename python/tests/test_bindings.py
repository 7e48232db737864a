"""The Python bindings return what the Rust library returns (compared with the CLI's JSON, which
prints the same library results), raise with the CLI's message, and give documented shapes and
names; from_ross gives ROSS's own frequencies (fixtures saved by ROSS 3.1.0)."""
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import ambrotor as ab

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "examples" / "seed_rotor.toml"
ROSS = ROOT / "tests" / "fixtures" / "ross"


def cli():
    """The ambrotor CLI of this checkout, if built (AMBROTOR_CLI or target/release)."""
    for c in (os.environ.get("AMBROTOR_CLI"),
              os.path.join(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"), "release", "ambrotor"),
              shutil.which("ambrotor")):
        if c and Path(c).is_file():
            return str(c)
    pytest.skip("ambrotor CLI not built (set AMBROTOR_CLI)")


def run_cli(*args):
    out = subprocess.run([cli(), *map(str, args), "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def rotor():
    return ab.Rotor.from_file(SEED)


def test_info_equals_cli(rotor):
    i = rotor.info()
    c = run_cli("info", SEED)
    for k in ("mass_kg", "cg_z_m", "diametral_inertia_cg_kg_m2", "polar_inertia_kg_m2", "length_m"):
        assert getattr(i, k) == c[k], k  # same numbers: exact
    assert i.elements == c["elements"] and i.dof == c["dof"]
    assert i.nodes_z_m.shape == (c["nodes"],)
    assert i.to_dict()["mass_kg"] == i.mass_kg


def test_modes_equal_cli(rotor):
    m = rotor.modes(100.0, 6)
    c = run_cli("modes", SEED, "--speed", 100, "--count", 6)
    f = [x["frequency_hz"] for x in c["modes"]]
    np.testing.assert_allclose(m.frequency_hz, f, rtol=1e-12)  # same call: round-off only
    assert m.frequency_hz.shape == (6,) and len(m.whirl) == 6
    assert m.modes[0].x.shape == m.nodes_z_m.shape and m.modes[0].x.dtype == complex
    assert set(m.whirl) == {"forward", "backward"}


def test_campbell_equals_cli_and_shapes(rotor):
    speeds = np.linspace(0.0, 400.0, 21)
    camp = rotor.campbell(speeds, count=4)
    c = run_cli("campbell", SEED, "--speeds", "0:400:21", "--count", 4)
    assert camp.frequency_hz.shape == (len(camp.branch_labels), 21)
    assert camp.speeds_hz.shape == (21,)
    ref = {b["label"]: b["frequency_hz"] for b in c["branches"]}
    assert set(ref) == set(camp.branch_labels)
    for label, row in zip(camp.branch_labels, camp.frequency_hz):
        r = np.array([np.nan if v is None else v for v in ref[label]])
        np.testing.assert_allclose(row, r, rtol=1e-12, equal_nan=True)
    np.testing.assert_allclose(camp.critical_speeds_hz, [x["speed_hz"] for x in c["critical_speeds"]], rtol=1e-9)
    d = camp.to_dict()
    assert isinstance(d["frequency_hz"], list) and len(d["frequency_hz"]) == len(camp.branch_labels)


def test_statespace_equals_cli_and_names(rotor):
    ss = rotor.statespace(50.0, amb=True)
    c = run_cli("statespace", SEED, "--speed", 50, "--amb")
    for k in "abcd":
        np.testing.assert_array_equal(getattr(ss, k), np.array(c[k]).reshape(getattr(ss, k).shape))
    nx, nu, ny = len(ss.states), len(ss.inputs), len(ss.outputs)
    assert ss.a.shape == (nx, nx) and ss.b.shape == (nx, nu)
    assert ss.c.shape == (ny, nx) and ss.d.shape == (ny, nu)
    assert ss.states == c["states"] and ss.inputs == c["inputs"] and ss.outputs == c["outputs"]


def test_to_control(rotor):
    control = pytest.importorskip("control")
    ss = rotor.statespace(0.0, amb=False)
    sys = ss.to_control()
    assert isinstance(sys, control.StateSpace)
    np.testing.assert_array_equal(sys.A, ss.a)
    assert list(sys.input_labels) == ss.inputs and list(sys.output_labels) == ss.outputs


def test_erom(rotor):
    e = rotor.erom()
    c = run_cli("erom", SEED)
    np.testing.assert_allclose(e.modal_frequency_hz[: len(c["frequencies_hz"]["fe"])],
                               c["frequencies_hz"]["fe"], rtol=1e-9)
    # Like for like (both undamped): the example's EROM reproduces its FE modes to 1 %.
    np.testing.assert_allclose(e.erom_frequency_hz, e.modal_frequency_hz, rtol=1e-2)
    np.testing.assert_allclose(e.erom_frequency_hz, c["frequencies_hz"]["erom"], rtol=1e-12)
    n = len(e.element_names)
    assert e.springs_n_per_m.shape[0] == e.springs_n_per_m.shape[1]
    assert n == len(c["elements"])


def test_frf_against_modes(rotor):
    st = rotor.info().stations()
    name = next(iter(st))
    f = rotor.frf(f"{name}_x", f"{name}_x", np.logspace(0, 3, 50))
    assert f.h.shape == (50,) and f.magnitude.shape == (50,)
    assert np.all(np.isfinite(f.h))
    g = rotor.frf((st[name], "x"), (st[name], "x"), np.logspace(0, 3, 50))
    np.testing.assert_array_equal(f.h, g.h)


def test_errors_carry_the_cli_text(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SEED.read_text().replace("youngs_modulus = ", "youngs_modulus = -", 1))
    with pytest.raises(ab.RotorFileError) as e:
        ab.Rotor.from_file(bad)
    msg = str(e.value)
    out = subprocess.run([cli(), "info", str(bad)], capture_output=True, text=True)
    assert out.returncode != 0 and msg in out.stderr
    assert msg.startswith(f"{bad}:") and "youngs_modulus" in msg
    with pytest.raises(ab.AmbrotorError):
        ab.Rotor.from_file(SEED).campbell([3.0, 1.0])
    with pytest.raises(ab.RotorFileError, match="PointMass"):
        p = tmp_path / "r.toml"
        p.write_text((ROSS / "rotor_example.toml").read_text() + '\n["PointMass_p"]\nn = 1\n')
        ab.Rotor.from_ross(p)


@pytest.mark.parametrize("name", ["rotor_example", "tapered_hollow"])
def test_from_ross_has_ross_frequencies(name):
    """ROSS's damped natural frequencies (12 lowest lateral modes at 0 Hz) to 1e-6 relative."""
    ref = json.loads((ROSS / f"{name}_frequencies.json").read_text())
    assert ref["speeds_rad_s"][0] == 0.0
    r = ab.Rotor.from_ross(ROSS / f"{name}.toml")
    # count 12 of the (default-truncated) modal basis max(3*12+10, 24) = 46 modes: the lowest
    # 12 converge to round-off in that basis for these small rotors.
    m = r.modes(0.0, 12)
    np.testing.assert_allclose(m.frequency_hz, ref["frequency_hz"][0], rtol=1e-6)
    again = ab.Rotor.from_toml(r.to_toml(), "imported.toml").modes(0.0, 12)
    np.testing.assert_array_equal(again.frequency_hz, m.frequency_hz)


def test_simulate_levitation_equals_cli(rotor, tmp_path):
    """The time simulation from Python is the library's run, `Study::simulate`, which the CLI
    prints: lift-off of the example from its backup bearings (tests/data/sim_tables.toml) with
    PID + LQG, the same numbers bit for bit (the JSON's shortest round-trip floats)."""
    f = tmp_path / "seed_sim.toml"
    f.write_text(SEED.read_text() + "\n" + (ROOT / "tests" / "data" / "sim_tables.toml").read_text())
    r = ab.Rotor.from_file(f)
    s = r.simulate("levitation", controller="lqg")
    c = run_cli("simulate", f, "levitation", "--controller", "lqg")
    assert s["lqg"]["max_current_a"][0] > 0.01  # it does lift off
    assert s["lqg"]["levitation"]["rise_time_s"] > 0
    assert s["sample_rate_hz"] == c["sample_rate_hz"] and s["duration_s"] == c["duration_s"]
    for k in ("touchdown", "current_saturated", "passed_critical_speeds_hz"):
        assert s["lqg"][k] == c["lqg"][k], k
    np.testing.assert_array_equal(s["lqg"]["max_current_a"], c["lqg"]["max_current_a"])
    np.testing.assert_array_equal(s["lqg"]["max_displacement_m"], c["lqg"]["max_displacement_m"])
    assert s["lq_target_speeds_hz"] == c["lq_target_speeds_hz"] and s["steps"] == c["steps"]
    with pytest.raises(ab.AmbrotorError, match="unbalance needs speed_hz"):
        rotor.simulate("unbalance", controller="pid")
