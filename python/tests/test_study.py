"""A Rotor is one study of the library: each result computed once per set of inputs and kept,
so a second design() over the same speeds computes nothing (counted by the library's counters,
not timed), another grid is another design; results are numpy arrays equal to the CLI's (the
same library call: exact)."""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import ambrotor as ab
from test_bindings import cli

ROOT = Path(__file__).resolve().parents[2]
RIGID = ROOT / "python" / "tests" / "data" / "rigid_pd.toml"
SEED = ROOT / "examples" / "seed_rotor.toml"
SPEEDS = np.linspace(0.0, 400.0, 41)


@pytest.fixture(scope="module")
def rigid():
    return ab.Rotor.from_file(RIGID)


def test_second_design_computes_nothing(rigid):
    before = rigid.computations()
    d1 = rigid.design(SPEEDS)
    after_one = rigid.computations()
    d2 = rigid.design(SPEEDS)
    after_two = rigid.computations()
    assert after_one["design"] == before["design"] + 1
    assert after_one["process_design"] == before["process_design"] + 1
    assert after_one["synthesis"] == before["synthesis"] + 1
    assert after_two == after_one  # no design, no Campbell diagram, no EROM the second time
    np.testing.assert_array_equal(d1.gains, d2.gains)
    np.testing.assert_array_equal(d1.max_real_pid, d2.max_real_pid)
    assert d1.summary == d2.summary
    # Another speed grid is another design, never the first one returned.
    d3 = rigid.design(np.linspace(0.0, 200.0, 21))
    assert rigid.computations()["design"] == after_two["design"] + 1
    assert d3.speeds_hz.shape == (21,) and d1.speeds_hz.shape == (41,)


def test_modes_and_campbell_are_kept(rigid):
    c0 = rigid.computations()
    m1 = rigid.modes(10.0, 4)
    m2 = rigid.modes(10.0, 4)
    np.testing.assert_array_equal(m1.frequency_hz, m2.frequency_hz)
    assert rigid.computations()["modes"] == c0["modes"] + 1
    rigid.campbell(SPEEDS[:5], count=4)
    rigid.campbell(SPEEDS[:5], count=4)
    assert rigid.computations()["campbell"] == c0["campbell"] + 1


def test_design_equals_cli(rigid):
    d = rigid.design(SPEEDS)
    out = subprocess.run([cli(), "design", str(RIGID), "--speeds", "0:400:41", "--json"],
                         check=True, capture_output=True, text=True)
    c = json.loads(out.stdout)
    assert isinstance(d.gains, np.ndarray) and d.gains.dtype == float
    np.testing.assert_array_equal(d.gains, c["gains_a_per_m"])
    np.testing.assert_array_equal(d.lq_target_speeds_hz, c["lq_target_speeds_hz"])
    np.testing.assert_array_equal(d.rigid_modes_hz, c["rigid_modes_hz"])
    for k in ("stable", "stable_pid", "stable_lqg", "lq_weight", "riccati_residual", "campbell"):
        assert d.summary[k] == c[k], k


def test_threads_share_one_study(rigid):
    """Python threads on one rotor (the extension releases the GIL) get one result: the same
    numbers in every thread, and once they are done the diagram is kept (a further call
    computes nothing). Threads asking for the same diagram at the same moment may each compute
    it (the study's cache holds no lock while it computes); the first one stored is kept."""
    from concurrent.futures import ThreadPoolExecutor
    grid = np.linspace(0.0, 300.0, 7)
    c0 = rigid.computations()["campbell"]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: rigid.campbell(grid, count=4), range(4)))
    for r in results[1:]:
        np.testing.assert_array_equal(r.frequency_hz, results[0].frequency_hz)
    done = rigid.computations()["campbell"]
    assert c0 + 1 <= done <= c0 + 4
    np.testing.assert_array_equal(rigid.campbell(grid, count=4).frequency_hz,
                                  results[0].frequency_hz)
    assert rigid.computations()["campbell"] == done


def test_runup_is_a_typed_result_equal_to_the_cli(tmp_path):
    """The example's PID run-up as a RunUp: arrays per sensor and AMB, the verdict in words;
    the CLI's run of the same file is the same library call (`Study::simulate`): equal bit for
    bit."""
    r = ab.Rotor.from_file(SEED)
    run = r.runup(controller="pid")
    out = subprocess.run([cli(), "simulate", str(SEED), "runup", "--controller", "pid", "--json"],
                         check=True, capture_output=True, text=True)
    c = json.loads(out.stdout)
    pid = run.runs["pid"]
    assert isinstance(pid.max_displacement_m, np.ndarray) and pid.max_displacement_m.shape == (2,)
    np.testing.assert_array_equal(pid.max_displacement_m, c["pid"]["max_displacement_m"])
    np.testing.assert_array_equal(pid.max_current_a, c["pid"]["max_current_a"])
    assert pid.touchdown == c["pid"]["touchdown"] and pid.verdict == c["pid"]["verdict"]
    np.testing.assert_array_equal(run.lq_target_speeds_hz, c["lq_target_speeds_hz"])
    assert run.sample_rate_hz == c["sample_rate_hz"] and run.steps == c["steps"]


def test_a_simulation_computes_one_campbell_which_the_design_shares():
    """`simulate` takes the rotor's open-loop Campbell diagram from the study's memo: the
    process computes one diagram for the run, and a design over the default speeds (0 to 400
    Hz) reads the same entry; their critical speeds are one set (bit for bit)."""
    r = ab.Rotor.from_file(SEED)
    p0 = r.computations()["process_campbell"]
    s = r.simulate("levitation", controller="pid")
    c = r.computations()
    assert (c["campbell"], c["process_campbell"]) == (1, p0 + 1), c
    d = r.design(SPEEDS)
    c = r.computations()
    assert (c["campbell"], c["process_campbell"], c["design"]) == (1, p0 + 1, 1), c
    np.testing.assert_array_equal(s["lq_target_speeds_hz"], d.lq_target_speeds_hz)
