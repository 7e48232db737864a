"""The study's histograms draw their bars: every sample in a bar, each bar wide enough on the page
to be seen (a bar narrower than its white edge is drawn as nothing), whatever the data: a narrow
cluster far from its reference line, values all equal, data across the line."""
import numpy as np
import pandas as pd
import pytest

from ambrotor.sweep import SweepResult
from ambrotor.sweep._summary import marks_in_view

mpl = pytest.importorskip("matplotlib")
mpl.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def result(column, values, stable=None):
    t = {"sample": list(range(len(values))), column: values}
    if stable is not None:
        t["stable_pid"] = stable
    t["error"] = [None] * len(values)
    return SweepResult(table=pd.DataFrame(t), rotor="seed_rotor.toml", varied=[], seed=1,
                       analyses=["stability"], controllers=["pid"], speeds_hz=[0.0],
                       wall_s=0.0)


def bars(fig):
    """The drawn bars with samples: (count, width on the page in pixels)."""
    ax = fig.axes[0]
    fig.canvas.draw()
    out = []
    for p in ax.patches:
        if p.get_height() > 0:
            (x0, _), (x1, _) = ax.transData.transform([(p.get_x(), 0),
                                                       (p.get_x() + p.get_width(), 0)])
            out.append((p.get_height(), x1 - x0))
    return out, ax


def check(r, column):
    fig = r._histogram(plt, column, "label")
    drawn, ax = bars(fig)
    legend = [t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend() else []
    plt.close(fig)
    # Stacked groups: the bars' heights are cumulative per group, the top group's sum is n.
    assert drawn, "no bar drawn"
    # 20 px: a third of the ~500 px axis over the ~31 bins of a 1000-sample study is ~5 px, the
    # squeezed bars of a far limit line were 0.14 px.
    assert sum(w for _, w in drawn) > 20, drawn
    return drawn, legend


def test_a_narrow_cluster_far_from_the_stability_limit_draws_its_bars():
    # The 1000-sample study's max_real_pid: every sample unstable near 9.4-9.5 1/s, the limit
    # at 0 is 60 spans away.
    rng = np.random.default_rng(3)
    v = 9.45 + 0.02 * rng.standard_normal(1000)
    drawn, legend = check(result("max_real_pid", v, [False] * 1000), "max_real_pid")
    assert max(h for h, _ in drawn) <= 1000 and min(w for _, w in drawn) > 2.0
    assert sum(h for h, _ in drawn) == 1000  # the stable group is empty: one group of bars
    assert "stable (pid): 0" in legend and "unstable (pid): 1000" in legend
    assert any("off the axis: 0 (below every sample)" in t for t in legend)


def test_values_all_equal_draw_one_bar():
    drawn, _ = check(result("runup_peak_current_a_pid", [3.0] * 50, [False] * 50),
                     "runup_peak_current_a_pid")
    assert [h for h, _ in drawn] == [50]


def test_data_across_the_limit_keep_the_line():
    v = list(np.linspace(-2.0, 3.0, 200))
    drawn, legend = check(result("max_real_pid", v, [x < 0 for x in v]), "max_real_pid")
    assert "stability limit 0" in legend
    # Stacked: the stable bars, then the unstable ones drawn on top of them (heights are each
    # group's own counts), all 200 samples.
    assert sum(h for h, _ in drawn) == 200


def test_marks_in_view_closed_cases():
    assert marks_in_view([0.0], 9.4, 9.5) == ([], [0.0])
    assert marks_in_view([0.0], 1.0, 3.0) == ([0.0], [])  # one span below: drawn
    assert marks_in_view([0.0], 1.0, 2.0) == ([0.0], [])  # exactly one span: drawn
    assert marks_in_view([0.0], 1.1, 2.0) == ([], [0.0])
    # Log axis: decades; 3, 4, 5 within a decade of 1.2-2.5, 0 is never on a log axis.
    assert marks_in_view([3.0, 4.0, 5.0, 0.0], 1.2, 2.5, log=True) == ([3.0, 4.0, 5.0], [0.0])
    assert marks_in_view([3.0], 1.01, 1.02, log=True)[1] == [3.0]
