"""Monte Carlo studies on Dask (ambrotor.sweep): each row equals a single run of the same varied
rotor file (bit for bit), the table does not depend on the cluster, and a variation with a known
answer (a symmetric rigid rotor under PD) gives the probability of instability its distribution
implies, within the Monte Carlo confidence interval. Small rotors, few samples, short speed
grids: the whole file runs in well under a minute on 2 cores."""
import difflib
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import ambrotor as ab
from ambrotor import _native
from ambrotor.sweep import RelNormal, Uniform, sweep, wilson

from test_bindings import run_cli

HERE = Path(__file__).resolve().parent
RIGID = HERE / "data" / "rigid_pd.toml"
ROOT = HERE.parents[1]
SEED = ROOT / "examples" / "seed_rotor.toml"
# The static stiffness of each AMB's loop, k_i k_p (rigid_pd.toml: 50 N/A x 4000 A/m).
K_LOOP = 50.0 * 4000.0
SPEEDS = [0.0, 100.0]


def test_path_grammar_expands_stars_names_indices_and_keeps_the_layout():
    text = SEED.read_text()
    got = _native.expand_path(text, "amb.*.bias_current", "seed.toml")
    assert got == [("amb[0].bias_current", "amb.B2.bias_current", 0.4),
                   ("amb[1].bias_current", "amb.B6.bias_current", 0.4)]
    assert _native.expand_path(text, "disk.flywheel.z") == [("disk[0].z", "disk.flywheel.z", 0.1007)]
    assert _native.expand_path(text, "erom.stations[2]")[0][2] == 0.46051
    # A key the file leaves at its default: no value, created when set.
    assert _native.expand_path(text, "controller.chain.delay_s")[0][2] is None
    out = _native.apply_overrides(text, [("amb[1].bias_current", 0.41),
                                         ("controller.chain.delay_s", 2e-5)])
    old, new = text.splitlines(), out.splitlines()
    ops = [o for o in difflib.SequenceMatcher(a=old, b=new, autojunk=False).get_opcodes()
           if o[0] != "equal"]
    # One line replaced in place (comments and layout kept), the new key inserted into the
    # file's own [controller.chain] table.
    assert [o[0] for o in ops] == ["replace", "insert"]
    (_, i0, i1, j0, j1), (_, _, _, k0, k1) = ops
    second = [i for i, line in enumerate(old) if line == "bias_current = 0.4"][1]
    assert (i0, i1, j0, j1) == (second, second + 1, second, second + 1)
    assert new[second] == "bias_current = 0.41"
    assert new[k0:k1] == ["delay_s = 0.00002"]
    header = max(i for i, line in enumerate(new[:k0]) if line.startswith("["))
    assert new[header] == "[controller.chain]"
    assert ab.Rotor.from_toml(out).info().ambs[1]["circuit"]["bias_current"] == 0.41
    for bad, why in [("amb.B9.z", 'no entry named "B9" (names: B2, B6)'),
                     ("amb[5].z", "has 2 entries, no [5]"), ("rotor.*", "`*` stands for every entry"),
                     ("amb.*", "is a table or an array, not a value"), ("amb..z", "an empty segment")]:
        with pytest.raises(ab.AmbrotorError, match=None) as e:
            _native.expand_path(text, bad)
        assert why in str(e.value), (bad, str(e.value))


def test_a_bad_value_is_the_files_error_and_a_failed_sample_is_data():
    text = RIGID.read_text()
    line = 1 + next(i for i, l in enumerate(text.splitlines()) if l.startswith("negative_stiffness"))
    with pytest.raises(ab.RotorFileError) as e:
        _native.run_sample(text, [("amb[0].negative_stiffness", -1.0)], ["stability"], ["pid"],
                           SPEEDS, "rigid_pd.toml")
    assert str(e.value).startswith(f"rigid_pd.toml:{line}:")
    assert "`amb[0].negative_stiffness`: must not be negative, got -1" in str(e.value)
    r = sweep(RIGID, {"amb.A.negative_stiffness": Uniform(-2e5, 1e5)}, samples=8, seed=3,
              speeds_hz=SPEEDS)
    t = r.table
    bad = t["amb.A.negative_stiffness"] < 0
    assert bad.any() and (~bad).any()
    assert t.loc[bad, "error"].str.contains("must not be negative").all()
    assert t.loc[bad, "stable_pid"].isna().all()
    assert t.loc[~bad, "error"].isna().all() and t.loc[~bad, "stable_pid"].astype(bool).all()
    p = r.probabilities()
    assert p["failed"]["true"] == int(bad.sum()) and p["stable_pid"]["n"] == int((~bad).sum())


def _single_run_file(r, i, tmp_path, source):
    """The rotor file of sample ``i`` written out, as a user would vary it by hand."""
    row = r.table.iloc[i]
    overrides = [(v.path, row[v.label].item() if hasattr(row[v.label], "item") else row[v.label])
                 for v in r.varied]
    f = tmp_path / f"sample_{i}.toml"
    f.write_text(_native.apply_overrides(source.read_text(), overrides))
    return f


def test_rows_equal_single_runs_of_the_varied_files(tmp_path):
    """Against `Rotor.design` (PID stability fast path vs the full design) and the CLI's
    `design --json` (sensitivity at the controller input): equal, not close."""
    vary = {"amb.*.negative_stiffness": Uniform(1.0e5, 1.9e5), "controller.kd": RelNormal(0.2)}
    fast = sweep(RIGID, vary, samples=4, seed=11, speeds_hz=SPEEDS)
    full = sweep(RIGID, vary, samples=2, seed=11, analyses=["stability", "sensitivity", "api617"],
                 controller="all", speeds_hz=SPEEDS)
    pd.testing.assert_frame_equal(full.table[fast.table.columns].drop(columns="error"),
                                  fast.table.iloc[:2].drop(columns="error"), check_exact=True)
    for i in range(4):
        d = ab.Rotor.from_file(_single_run_file(fast, i, tmp_path, RIGID)).design(SPEEDS)
        row = fast.table.iloc[i]
        assert row["stable_pid"] == bool(d.stable_pid.all())
        assert row["max_real_pid"] == d.max_real_pid.max()  # bit for bit
    for i in range(2):
        # The Python layer and the CLI analyse the same loop as built (the file's DSP rate, or
        # the default rate where it gives none).
        c = run_cli("design", _single_run_file(full, i, tmp_path, RIGID), "--speeds", "0:100:2")
        row = full.table.iloc[i]
        for ctl, suffix in [("pid", "_pid"), ("lqg", "")]:
            assert row[f"s_max_{ctl}"] == max(c["sensitivity_peaks" + suffix].values())
            assert row[f"iso_zone_{ctl}"] == max(c["iso_zone" + suffix].values())
            pm = [v for v in c["phase_margin_deg" + suffix].values() if v is not None]
            assert row[f"phase_margin_deg_{ctl}"] == (min(pm) if pm else None)
        assert row["s_max_lq"] == max(c["sensitivity_peaks_lq_input_side"].values())
        for ctl in ("pid", "lq", "lqg"):
            # The sweep's stability columns are the analog design model's closed-loop Campbell
            # (design.json `campbell`, `analog_design_model_unstable_speeds_hz`).
            assert row[f"stable_{ctl}"] == (c["analog_design_model_unstable_speeds_hz"][ctl] == [])
            damping = [m["damping_ratio"] for p in c["campbell"][ctl] for m in p["modes"]]
            assert row[f"min_damping_{ctl}"] == min(damping)
            peaks = c["api617" + ("" if ctl == "pid" else f"_{ctl}")]
            assert row[f"api617_amplitude_m_{ctl}"] == max(p["amplitude_m"] for p in peaks)
            assert row[f"api617_pass_{ctl}"] is None  # no [operating]: no separation verdict
        assert row["unbalance_g_mm"] == c["api617_unbalance_g_mm"]


def test_runup_row_equals_a_single_run(tmp_path):
    """A short run-up of the example (to 40 Hz at 80 Hz/s, PID; the file has no [[unbalance]]:
    the CLI's G 2.5 default): the row is `Rotor.simulate` of the varied file and the CLI's
    `simulate` (one library call, `Study::simulate`), bit for bit."""
    vary = [("amb.*.bias_current", "rel_uniform:-0.05:0.05"), ("runup.end_hz", [40.0]),
            ("runup.rate_hz_per_s", [80.0])]
    r = sweep(SEED, vary, samples=2, seed=4, analyses=["runup"], controller="pid")
    for i in range(2):
        f = _single_run_file(r, i, tmp_path, SEED)
        s = ab.Rotor.from_file(f).simulate("runup", controller="pid")["pid"]
        row = r.table.iloc[i]
        assert row["runup_peak_m_pid"] == max(s["max_displacement_m"])
        assert row["runup_peak_current_a_pid"] == max(s["max_current_a"])
        assert row["touchdown_pid"] == s["touchdown"] and not row["ran_away_pid"]
        assert row["runup_default_unbalance"] == True  # noqa: E712 (numpy bool)
    c = run_cli("simulate", f, "runup", "--controller", "pid")["pid"]
    assert row["runup_peak_m_pid"] == max(c["max_displacement_m"])


def test_same_seed_same_table_on_1_2_4_workers_and_on_a_scheduler():
    from dask.distributed import LocalCluster

    vary = [("amb.*.negative_stiffness", "uniform:1e5:3e5"), ("controller.kp", "rel_uniform:-0.1:0.1")]
    one = sweep(RIGID, vary, samples=12, seed=5, speeds_hz=SPEEDS, workers=1)
    assert list(one.table.columns[:4]) == ["sample", "amb.A.negative_stiffness",
                                           "amb.B.negative_stiffness", "controller.kp"]
    for kw in [dict(workers=2), dict(workers=4, batch_size=1), dict(workers=2, processes=True)]:
        other = sweep(RIGID, vary, samples=12, seed=5, speeds_hz=SPEEDS, **kw)
        pd.testing.assert_frame_equal(one.table, other.table, check_exact=True)
    # An existing cluster by its address: a scheduler on the loopback, over TCP.
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                      host="127.0.0.1", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        other = sweep(RIGID, vary, samples=12, seed=5, speeds_hz=SPEEDS,
                      scheduler=cluster.scheduler_address)
    pd.testing.assert_frame_equal(one.table, other.table, check_exact=True)
    # Sample i's values depend on (seed, i) only: a longer study starts with the same rows.
    longer = sweep(RIGID, vary, samples=14, seed=5, speeds_hz=SPEEDS)
    pd.testing.assert_frame_equal(one.table, longer.table.iloc[:12], check_exact=True)
    assert not sweep(RIGID, vary, samples=12, seed=6, speeds_hz=SPEEDS).table.equals(one.table)


def test_stations_set_the_static_condition():
    """Sensors inboard of the AMBs (z = 0.1, 0.2 against 0.05, 0.25): the tilt of a rigid rotor
    about its middle reads b = 0.05 m at a sensor for a = 0.1 m at its AMB, so its static
    stiffness is 2 a (k_i k_p b − k_s a): with equal k_s the loop is stable iff
    k_s < k_i k_p b/a = 1e5 N/m (the parallel mode's k_s < k_i k_p is looser). 0.1 % either side."""
    text = RIGID.read_text()
    for b, sensors in [(0.05, (0.1, 0.2)), (0.07, (0.08, 0.22))]:
        limit = K_LOOP * b / 0.1
        for f, stable in [(0.999, True), (1.001, False)]:
            o = [("sensor[0].z", sensors[0]), ("sensor[1].z", sensors[1]),
                 ("amb[0].negative_stiffness", f * limit), ("amb[1].negative_stiffness", f * limit)]
            r = _native.run_sample(text, o, ["stability"], ["pid"], SPEEDS, "rigid_pd.toml")
            assert r["stable_pid"] is stable, (b, f, r)


def test_known_answer_probability_of_instability():
    """k_s of each AMB uniform in [1e5, 3e5] N/m, drawn independently; with collocated sensors
    the loop is stable iff both are below k_i k_p = 2e5 N/m (rigid_pd.toml): P(unstable) =
    1 − (1/2)² = 0.75. Every row obeys the condition (but within 0.1 % of the boundary, where
    the margin of the eigenvalue computation is not claimed), and P(unstable) lies in the
    study's 95 % Wilson interval (a fixed seed: the test is deterministic)."""
    r = sweep(RIGID, {"amb.*.negative_stiffness": Uniform(1.0e5, 3.0e5)}, samples=300, seed=2026,
              speeds_hz=[0.0], workers=2)
    t = r.table
    assert t["error"].isna().all()
    ks = t[["amb.A.negative_stiffness", "amb.B.negative_stiffness"]].to_numpy()
    clear = (np.abs(ks / K_LOOP - 1.0) > 1e-3).all(axis=1)
    expected = (ks < K_LOOP).all(axis=1)
    assert (t["stable_pid"].astype(bool).to_numpy()[clear] == expected[clear]).all()
    s = r.summary()
    p = s["probabilities"]["stable_pid"]
    assert p["n"] == 300 and s["interval"] == "Wilson score"
    p_unstable, lo, hi = 1 - p["p"], 1 - p["ci_high"], 1 - p["ci_low"]
    assert lo <= 0.75 <= hi, (p_unstable, lo, hi)
    assert hi - lo < 0.11  # 300 samples: ±0.05 around 0.75
    # The worst samples by the largest real part are the stiffest negative springs.
    worst = next(w for w in s["worst"] if w["by"] == "max_real_pid")["samples"][0]
    assert max(worst["values"].values()) > 0.95 * 3.0e5


def test_wilson_interval_closed_forms():
    z = 1.959963984540054
    p, lo, hi = wilson(0, 10)
    assert p == 0 and lo == 0 and math.isclose(hi, z * z / (10 + z * z), rel_tol=1e-12)
    p, lo, hi = wilson(10, 10)
    assert p == 1 and hi == 1 and math.isclose(lo, 10 / (10 + z * z), rel_tol=1e-12)
    p, lo, hi = wilson(50, 100)
    assert math.isclose(0.5 - lo, hi - 0.5, rel_tol=1e-12)
    # Textbook value: 50 of 100 at 95 % gives [0.4038, 0.5962].
    assert round(lo, 4) == 0.4038 and round(hi, 4) == 0.5962


def test_command_line_writes_table_summary_and_figures(tmp_path):
    out = tmp_path / "study"
    cmd = [sys.executable, "-m", "ambrotor.sweep", str(RIGID), "--samples", "6", "--seed", "1",
           "--vary", "amb.*.negative_stiffness=uniform:1e5:3e5", "--vary", "controller.kd=rel_normal:0.1",
           "--speeds", "0:100:2", "--workers", "2", "--out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "P(stable_pid) =" in p.stdout and "6/6" in p.stderr  # the progress bar (plain or tqdm)
    t = pd.read_csv(out / "samples.csv")
    assert len(t) == 6 and list(t.columns[:4]) == ["sample", "amb.A.negative_stiffness",
                                                   "amb.B.negative_stiffness", "controller.kd"]
    again = sweep(RIGID, [("amb.*.negative_stiffness", "uniform:1e5:3e5"),
                          ("controller.kd", "rel_normal:0.1")], samples=6, seed=1, speeds_hz=SPEEDS)
    np.testing.assert_array_equal(t["max_real_pid"], again.table["max_real_pid"].astype(float))
    s = json.loads((out / "summary.json").read_text())
    assert set(s["probabilities"]["stable_pid"]) >= {"p", "ci_low", "ci_high"}
    assert s["worst"] and s["samples"] == 6
    try:
        import matplotlib  # noqa: F401
        assert (out / "hist_max_real_pid.png").stat().st_size > 1000
    except ImportError:
        assert "matplotlib" in p.stderr
    bad = subprocess.run(cmd[:4] + ["--samples", "2", "--vary", "amb.C.z=normal:0:1", "--out",
                                    str(out)], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and 'no entry named "C"' in bad.stderr
