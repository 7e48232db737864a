"""The result of a Monte Carlo study: the table, the summary, the files and figures.

The probability of a boolean verdict (``stable_pid``, ``zone_ab_lqg``, ``touchdown_pid``, ...)
is estimated over the samples that have it (a failed sample, or a verdict the analysis could not
make, such as an API 617 separation without ``[operating]``, is left out and counted), with the
**Wilson score interval** at the chosen confidence (default 95 %): for ``k`` of ``n``,
``(p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n)``, ``z`` the two-sided normal quantile.
It keeps its coverage near the nominal one at the ``p`` near 0 and 1 a study of a good machine
gives, where the normal interval collapses to a point.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from statistics import NormalDist
from typing import Any, Dict, List, Optional, Sequence, Tuple

# Figures a study ranks its worst samples by: column prefix → True when larger is worse.
WORST_BY = {
    "max_real_": True, "s_max_": True, "gain_margin_db_": False, "phase_margin_deg_": False,
    "af_max_": True, "api617_amplitude_m_": True, "runup_peak_m_": True,
    "runup_peak_current_a_": True,
}
# Figures drawn as histograms, with their axis label.
HISTOGRAMS = {
    "s_max_": "|S|max (controller input, ISO 14839-3)",
    "gain_margin_db_": "gain margin [dB]",
    "phase_margin_deg_": "phase margin [deg]",
    "runup_peak_m_": "peak run-up amplitude [m]",
    "runup_peak_current_a_": "peak run-up current [A]",
    "max_real_": "largest real part of the closed-loop poles [1/s]",
}


def wilson(k: int, n: int, confidence: float = 0.95) -> Tuple[float, float, float]:
    """``(p̂, low, high)``: the Wilson score interval of ``k`` successes in ``n`` (module doc)."""
    if n <= 0:
        return (math.nan, 0.0, 1.0)
    z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    # The bounds at k = 0 and k = n are 0 and 1 exactly (the formula gives them to round-off).
    lo = 0.0 if k == 0 else max(0.0, mid - half)
    hi = 1.0 if k == n else min(1.0, mid + half)
    return (p, lo, hi)


def _plain(v: Any) -> Any:
    """A JSON value (numpy scalars to Python, NaN to None)."""
    if hasattr(v, "item"):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def marks_in_view(marks: Sequence[float], lo: float, hi: float, log: bool = False
                  ) -> Tuple[List[float], List[float]]:
    """The reference lines of a histogram whose bins span ``lo``-``hi``, split into those drawn
    (within one span of the bins on either side: the axis at most triples, the bars keep a
    third of it or more) and those beyond, named in the legend instead. ``log``: spans measured
    in decades."""
    f = (lambda u: math.log10(u)) if log else (lambda u: u)
    a, b = f(lo), f(hi)
    span = b - a if b > a else max(abs(a), 1.0)
    shown, beyond = [], []
    for m in marks:
        inside = (m > 0 or not log) and a - span <= f(m) <= b + span
        (shown if inside else beyond).append(m)
    return shown, beyond


@dataclass
class SweepResult:
    """The study: ``table`` (pandas DataFrame, one row per sample), how it was made, and its
    summary (:meth:`summary`), files (:meth:`save`)."""
    table: Any
    rotor: str
    varied: List[Any]
    seed: int
    analyses: List[str]
    controllers: List[str]
    speeds_hz: List[float]
    wall_s: float
    notes: List[str] = field(default_factory=list)

    @classmethod
    def build(cls, rotor, varied, draws, rows, **how) -> "SweepResult":
        import pandas as pd

        records = []
        for i, d in enumerate(draws):
            rec: Dict[str, Any] = {"sample": i}
            for v, (_, x) in zip(varied, d):
                rec[v.label] = x
            figures = dict(rows.get(i, {"error": "the sample did not run"}))
            err = figures.pop("error", None)
            rec.update(figures)
            rec["error"] = err
            records.append(rec)
        table = pd.DataFrame.from_records(records)
        cols = [c for c in table.columns if c != "error"] + ["error"]
        return cls(table=table[cols], rotor=rotor, varied=list(varied), **how)

    def _note(self, text: str):
        if text not in self.notes:
            self.notes.append(text)

    def verdicts(self) -> List[str]:
        """The boolean verdict columns."""
        out = []
        for c in self.table.columns:
            vals = [v for v in self.table[c] if v is not None and v == v]
            if c != "sample" and vals and all(isinstance(v, bool) or type(v).__name__ == "bool_"
                                              for v in vals):
                out.append(c)
        return out

    def probabilities(self, confidence: float = 0.95) -> Dict[str, Dict[str, Any]]:
        """Per boolean verdict: ``p`` (of True), ``ci_low``, ``ci_high`` (Wilson), ``n``
        (samples with the verdict), ``true``, ``missing``; and ``failed`` (the samples with an
        error)."""
        out = {}
        n_all = len(self.table)
        for c in self.verdicts():
            vals = [bool(v) for v in self.table[c] if v is not None and v == v]
            k = sum(vals)
            p, lo, hi = wilson(k, len(vals), confidence)
            out[c] = {"p": _plain(p), "ci_low": lo, "ci_high": hi, "n": len(vals), "true": k,
                      "missing": n_all - len(vals)}
        k = int(self.table["error"].notna().sum())
        p, lo, hi = wilson(k, n_all, confidence)
        out["failed"] = {"p": p, "ci_low": lo, "ci_high": hi, "n": n_all, "true": k, "missing": 0}
        return out

    def worst(self, count: int = 5) -> List[Dict[str, Any]]:
        """Per ranked figure (``WORST_BY``) present: the ``count`` worst samples, each with its
        drawn values."""
        drawn = [v.label for v in self.varied]
        out = []
        for c in self.table.columns:
            larger = next((w for p, w in WORST_BY.items() if c.startswith(p)), None)
            if larger is None:
                continue
            col = self.table[c].astype(float)
            ok = self.table[col.notna()]
            if ok.empty:
                continue
            ranked = ok.assign(_v=col[col.notna()]).sort_values("_v", ascending=not larger,
                                                                 kind="stable").head(count)
            out.append({"by": c, "larger_is_worse": larger, "samples": [
                {"sample": int(r["sample"]), c: _plain(r["_v"]),
                 "values": {d: _plain(r[d]) for d in drawn}} for _, r in ranked.iterrows()]})
        return out

    def summary(self, confidence: float = 0.95) -> Dict[str, Any]:
        """What ``summary.json`` holds."""
        return {
            "rotor": self.rotor, "samples": len(self.table), "seed": self.seed,
            "analyses": self.analyses, "controllers": self.controllers,
            "speeds_hz": self.speeds_hz,
            "varied": [{"path": v.path, "label": v.label, "nominal": _plain(v.nominal),
                        "distribution": repr(v.dist)} for v in self.varied],
            "confidence": confidence, "interval": "Wilson score",
            "probabilities": self.probabilities(confidence),
            "worst": self.worst(), "wall_s": self.wall_s, "notes": self.notes,
        }

    def histogram_columns(self) -> List[Tuple[str, str]]:
        out = []
        for c in self.table.columns:
            label = next((t for p, t in HISTOGRAMS.items() if c.startswith(p)), None)
            if label and self.table[c].astype(float).notna().any():
                out.append((c, label))
        return out

    def figures(self, out: Path) -> List[Path]:
        """Histograms (PNG and SVG) of the figures of ``HISTOGRAMS`` present; none (and a note)
        without matplotlib."""
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            self._note("matplotlib is not installed: no figures (pip install matplotlib)")
            return []
        written = []
        for c, label in self.histogram_columns():
            fig = self._histogram(plt, c, label)
            for ext in ("png", "svg"):
                p = out / f"hist_{c}.{ext}"
                fig.savefig(p)
                written.append(p)
            plt.close(fig)
        return written

    def _histogram(self, plt, c: str, label: str):
        """One histogram in the report's colours, the samples whose loop is unstable (from the
        same controller's ``stable_*``, when the study has it) stacked in orange; |S|max with
        the ISO 14839-3 zone limits, the largest real part with 0. The axis spans the samples:
        a limit far outside them (:func:`marks_in_view`) is named in the legend instead of
        drawn, since drawing it would squeeze every bar into a sliver narrower than its edge."""
        import numpy as np

        t = self.table
        v = t[c].astype(float)
        ctl = c.rsplit("_", 1)[-1]
        stable = t.get(f"stable_{ctl}")
        ok = v.notna()
        groups, colours, names = [v[ok]], ["#0072b2"], [None]
        if stable is not None:
            s = stable.fillna(True).astype(bool)
            groups = [v[ok & s], v[ok & ~s]]
            colours = ["#0072b2", "#d55e00"]
            names = [f"stable ({ctl}): {len(groups[0])}", f"unstable ({ctl}): {len(groups[1])}"]
        n = int(ok.sum())
        x = v[ok]
        log = c.startswith("s_max_") and x.min() > 0 and x.max() > 10 * x.min()
        nb = min(40, max(5, int(math.sqrt(n))))
        bins = (np.geomspace(x.min(), x.max(), nb + 1) if log
                else np.histogram_bin_edges(x, bins=nb))
        fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
        ax.hist(groups, bins=bins, color=colours, label=names, stacked=True, edgecolor="white",
                linewidth=0.5)
        if log:
            from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter
            ax.set_xscale("log")
            ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 3.0, 5.0)))
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(NullFormatter())
        marks = {"s_max_": ([3.0, 4.0, 5.0], "ISO 14839-3 zone limits"),
                 "max_real_": ([0.0], "stability limit")}
        xs, text = next((m for p, m in marks.items() if c.startswith(p)), ([], None))
        shown, beyond = marks_in_view(xs, bins[0], bins[-1], log)
        for k, xv in enumerate(shown):
            ax.axvline(xv, color="#444444", linewidth=0.8, linestyle="--",
                       label=f"{text} {', '.join(f'{m:g}' for m in shown)}" if k == 0 else None)
        if beyond:
            side = " ".join(f"{m:g} ({'below' if m < bins[0] else 'above'} every sample)"
                            for m in beyond)
            ax.plot([], [], " ", label=f"{text} off the axis: {side}")
        same = " (all equal)" if x.min() == x.max() else ""
        ax.set_xlabel(f"{label}: {c}")
        ax.set_ylabel("samples")
        ax.set_title(f"{Path(self.rotor).name}: {c} over {n} samples{same}", fontsize=10)
        ax.grid(True, color="#dddddd", linewidth=0.6)
        ax.set_axisbelow(True)
        if stable is not None or xs:
            ax.legend(fontsize=8, frameon=True, framealpha=0.85, edgecolor="none")
        fig.tight_layout()
        return fig

    def save(self, out, confidence: float = 0.95) -> List[Path]:
        """Writes ``samples.csv`` (and ``samples.parquet`` with pyarrow), the figures and
        ``summary.json`` into the directory ``out`` (created); the paths written."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        written = [out / "samples.csv"]
        self.table.to_csv(written[0], index=False)
        try:
            import pyarrow  # noqa: F401
            self.table.to_parquet(out / "samples.parquet", index=False)
            written.append(out / "samples.parquet")
        except ImportError:
            self._note("pyarrow is not installed: samples.csv only")
        written += self.figures(out)
        s = out / "summary.json"
        s.write_text(json.dumps(self.summary(confidence), indent=2, allow_nan=False))
        return written + [s]
