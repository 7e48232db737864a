"""ROSS-like ``.plot()`` of the result objects, with matplotlib (an optional dependency: the
package imports without it, and a plot asks for it by name).

Each function draws one result on a matplotlib ``Axes`` (a new figure when ``ax`` is None) and
returns the axes, so a user can add to it, restyle it or save it. What is drawn is the result's
own arrays, unchanged: a Campbell branch is ``frequency_hz[b]`` against ``speeds_hz``.
"""
from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np


def pyplot():
    """``matplotlib.pyplot``, or an ImportError that says how to get it."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError(
            "ambrotor's .plot() needs matplotlib, an optional dependency: "
            "pip install matplotlib (or pip install 'ambrotor[examples]')"
        ) from e
    return plt


def _axes(ax: Optional[Any]):
    if ax is not None:
        return ax
    _, ax = pyplot().subplots()
    return ax


def campbell(c, ax: Optional[Any] = None):
    """Each branch against spin speed (forward solid, backward dashed), the 1x line and the
    critical speeds (its crossings) as points."""
    ax = _axes(ax)
    for b, (label, whirl) in enumerate(zip(c.branch_labels, c.whirl)):
        ax.plot(c.speeds_hz, c.frequency_hz[b], "--" if whirl == "backward" else "-",
                label=label)
    s = np.asarray(c.speeds_hz)
    ax.plot(s, s, ":", color="black", label="1x")
    crit = c.critical_speeds_hz
    ax.plot(crit, crit, "o", color="black", linestyle="none", label="critical speeds")
    ax.set_xlabel("spin speed [Hz]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.legend(fontsize="small")
    return ax


def modes(m, ax: Optional[Any] = None):
    """The x-translation of each mode along the rotor: the complex shape turned so that its
    largest entry is real and positive, its real part scaled to a largest value of 1."""
    ax = _axes(ax)
    for k, mode in enumerate(m.modes):
        x = np.asarray(mode.x, dtype=complex)
        big = x[np.argmax(np.abs(x))] if x.size else 1.0
        u = np.real(x * np.exp(-1j * np.angle(big)))
        peak = np.max(np.abs(u)) if u.size else 0.0
        ax.plot(m.nodes_z_m, u / peak if peak > 0 else u,
                label=f"{k + 1}: {mode.frequency_hz:.1f} Hz {mode.whirl}")
    ax.set_xlabel("z [m]")
    ax.set_ylabel("x translation (normalised)")
    ax.set_title(f"modes at {m.speed_hz:g} Hz")
    ax.legend(fontsize="small")
    return ax


def frf(f, ax: Optional[Tuple[Any, Any]] = None):
    """Magnitude (log-log, m/N) and unwrapped phase (degrees) against frequency; ``ax`` a pair of
    axes, or None for a new figure of two."""
    if ax is None:
        _, ax = pyplot().subplots(2, 1, sharex=True)
    mag, ph = ax
    mag.loglog(f.frequency_hz, f.magnitude)
    mag.set_ylabel(f"|{f.output} / {f.input}| [m/N]")
    ph.semilogx(f.frequency_hz, f.phase_deg)
    ph.set_ylabel("phase [deg]")
    ph.set_xlabel("frequency [Hz]")
    mag.set_title(f"receptance at {f.speed_hz:g} Hz spin")
    return ax


def design(d, ax: Optional[Any] = None):
    """The largest real part of the closed-loop poles against spin speed, PID alone and PID + LQ
    on the design model, the stability limit (0) dashed, and the speeds the LQ is designed for marked."""
    ax = _axes(ax)
    ax.plot(d.speeds_hz, d.max_real_pid, "-", label="PID")
    ax.plot(d.speeds_hz, d.max_real_lq, "-", label="PID + LQ")
    ax.axhline(0.0, linestyle="--", color="black", label="stability limit")
    for s in d.lq_target_speeds_hz:
        ax.axvline(s, linestyle=":", color="grey")
    ax.set_xlabel("spin speed [Hz]")
    ax.set_ylabel("largest Re s [1/s]")
    ax.legend(fontsize="small")
    return ax
