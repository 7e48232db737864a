"""``.plot()`` of the result objects draws the result's own arrays (compared exactly with what
matplotlib holds), and without matplotlib it says how to get it."""
import sys
from pathlib import Path

import numpy as np
import pytest

import ambrotor as ab

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "examples" / "seed_rotor.toml"
RIGID = ROOT / "python" / "tests" / "data" / "rigid_pd.toml"

mpl = pytest.importorskip("matplotlib")
mpl.use("Agg")


@pytest.fixture(scope="module")
def seed():
    return ab.Rotor.from_file(SEED)


def test_campbell_plot_draws_every_branch_the_1x_line_and_the_crossings(seed):
    c = seed.campbell(np.linspace(0.0, 400.0, 21), count=4)
    ax = c.plot()
    lines = ax.get_lines()
    # One line per branch, then 1x, then the critical speeds.
    assert len(lines) == len(c.branches) + 2
    for b, line in enumerate(lines[: len(c.branches)]):
        np.testing.assert_array_equal(line.get_xdata(), c.speeds_hz)
        np.testing.assert_array_equal(line.get_ydata(), c.frequency_hz[b])
        assert line.get_linestyle() == ("--" if c.whirl[b] == "backward" else "-")
    np.testing.assert_array_equal(lines[-2].get_ydata(), c.speeds_hz)
    np.testing.assert_array_equal(lines[-1].get_xdata(), c.critical_speeds_hz)
    assert len(c.critical_speeds_hz) > 0


def test_frf_plot_is_the_magnitude_and_phase(seed):
    f = seed.frf("B2_x", "B1_x", np.logspace(1, 3, 50))
    mag, ph = f.plot()
    np.testing.assert_array_equal(mag.get_lines()[0].get_ydata(), np.abs(f.h))
    np.testing.assert_array_equal(ph.get_lines()[0].get_ydata(), f.phase_deg)


def test_modes_plot_scales_each_shape_to_one(seed):
    m = seed.modes(0.0, count=4)
    ax = m.plot()
    for line, mode in zip(ax.get_lines(), m.modes):
        y = np.asarray(line.get_ydata())
        assert np.max(np.abs(y)) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_array_equal(line.get_xdata(), m.nodes_z_m)


def test_design_plot_is_the_largest_real_part_per_speed():
    d = ab.Rotor.from_file(RIGID).design(np.linspace(0.0, 200.0, 11))
    ax = d.plot()
    pid, lq = ax.get_lines()[:2]
    np.testing.assert_array_equal(pid.get_ydata(), d.max_real_pid)
    np.testing.assert_array_equal(lq.get_ydata(), d.max_real_lq)


def test_without_matplotlib_plot_says_how_to_get_it(seed, monkeypatch):
    c = seed.campbell(np.linspace(0.0, 100.0, 5), count=2)
    for name in [n for n in sys.modules if n == "matplotlib" or n.startswith("matplotlib.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ImportError, match="pip install matplotlib"):
        c.plot()
