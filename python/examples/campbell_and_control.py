#!/usr/bin/env python3
"""The paper's rotor from Python: Campbell diagram with matplotlib, and a check of the PID
levitation controller in python-control (closed-loop poles of the AMB plant at rest).

    pip install ./python matplotlib control
    python python/examples/campbell_and_control.py [ROTOR.toml] [--out campbell.png]
"""
import argparse
from pathlib import Path

import control
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ambrotor as ab  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rotor", nargs="?", default=ROOT / "examples" / "seed_rotor.toml")
    p.add_argument("--out", default="campbell.png")
    a = p.parse_args()
    rotor = ab.Rotor.from_file(a.rotor)
    print(rotor)

    # Campbell diagram, 0-400 Hz spin, 101 speeds.
    camp = rotor.campbell(np.linspace(0.0, 400.0, 101), count=4)
    fig, ax = plt.subplots(figsize=(7, 5))
    for label, whirl, f in zip(camp.branch_labels, camp.whirl, camp.frequency_hz):
        ax.plot(camp.speeds_hz, f, "-" if whirl == "forward" else "--", label=label)
    ax.plot(camp.speeds_hz, camp.speeds_hz, "k:", label="1x")
    for c in camp.critical_speeds:
        ax.plot(c.speed_hz, c.speed_hz, "ko")
    ax.set(xlabel="spin speed [Hz]", ylabel="natural frequency [Hz]", ylim=(0, 1500),
           title=f"Campbell diagram of {rotor.info().name} (free-free rotor)")
    ax.legend(ncol=2, fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.savefig(a.out, dpi=120)
    print(f"{a.out}: {len(camp.branches)} branches; critical speeds "
          + ", ".join(f"{c.speed_hz:.1f} Hz ({c.branch})" for c in camp.critical_speeds))

    # PID check in python-control: the AMB plant (currents in, sensors out) at rest, each axis
    # closed by the decentralised lead-lag PID of eq. 27 with the gains ambrotor's design tuned.
    design = rotor.design(np.linspace(0.0, 400.0, 9))
    plant = rotor.statespace(0.0, amb=True).to_control()
    s = control.tf("s")
    a1, a2, t1, t2, ti = 5.77511299392671, 3.22442479388603, 8e-3, 8e-3, 0.1
    sensors = list(plant.output_labels)
    inputs = list(plant.input_labels)
    currents = [i for i in inputs if i.startswith("i_")]
    amb_z = {b["name"]: b["z"] for b in rotor.info().ambs}
    sensor_z = {b["name"]: b["z"] for b in rotor.info().sensors}
    pids, pick = [], np.zeros((len(currents), len(sensors)))
    for k, cur in enumerate(currents):
        _, amb, d = cur.split("_")
        near = min(sensor_z, key=lambda n: abs(sensor_z[n] - amb_z[amb]))
        pick[k, sensors.index(f"{near}_{d}")] = 1.0
        gain = design.gains[list(amb_z).index(amb)]
        pids.append(gain * ((a1 * t1 * s + 1) / (t1 * s + 1) * (a2 * t2 * s + 1) / (t2 * s + 1)
                            + 1 / (ti * s)))
        print(f"axis {cur}: sensor {near}_{d}, K = {gain:.1f} A/m")
    # Sensors -> (pick the axis' sensor) -> PID per axis -> currents; u = -C y.
    ctrl = control.series(control.ss([], [], [], pick), control.append(*[control.ss(p) for p in pids]))
    cols = [inputs.index(c) for c in currents]
    plant_i = control.ss(plant.A, plant.B[:, cols], plant.C, plant.D[:, cols])
    loop = control.feedback(plant_i, ctrl, sign=-1)
    poles = loop.poles()
    print(f"closed loop at rest (python-control): {len(poles)} poles, largest real part "
          f"{poles.real.max():.3g} 1/s -> {'stable' if poles.real.max() < 0 else 'UNSTABLE'}")
    print(f"ambrotor's own design (with its sensor filter): stable at every speed: {bool(design.stable_pid.all())}")


if __name__ == "__main__":
    main()
