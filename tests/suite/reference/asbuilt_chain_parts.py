"""Which part of the signal chain makes an exported controller unstable as built: the numpy
full-FE sampled loop of asbuilt_dsp_loop.py (the FE rotor of asbuilt_sampled_loop.py closed with
the difference equations `ambrotor export-controller` writes), once as built and once with each
part of the chain taken out in turn: the delay (whole samples and the fraction of one), the
amplifier's lag, the sensor's lag, all three. Per controller, grid speed and variant it prints
the least damped pole of the whole loop and the least damped one below 500 Hz (s = ln z / T,
frequency and damping ratio; the folds of plant poles above the Nyquist frequency left out, as in
asbuilt_dsp_loop.py). Only the exported numbers come from ambrotor.

Run:  ambrotor export-controller examples/ufu_amb_rig.toml --out /tmp/exp
      python3 asbuilt_chain_parts.py ufu_amb_rig /tmp/exp [speed index ...]
      (KINDS="lqg" and ONLY="as built" restrict the controllers and the variants.)
"""

import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import asbuilt_dsp_loop as dsp  # noqa: E402  (reads the example and the export from argv)

fe = dsp.fe
IDEAL_AMPLIFIER = 2 * np.pi * 1e7  # rad/s: a lag of 16 ns, none at the loop's frequencies
BELOW_HZ = 500.0

base = (fe.delay_samples, fe.delay_fraction, fe.wa, fe.ws)
variants = {
    "as built": base,
    "no delay": (0, 0.0, base[2], base[3]),
    "no amplifier lag": (base[0], base[1], IDEAL_AMPLIFIER, base[3]),
    "no sensor lag": (base[0], base[1], base[2], None),
    "ideal chain": (0, 0.0, IDEAL_AMPLIFIER, None),
}


def least_below(z, t, plant_poles):
    lam = np.log(z.astype(complex)) / t
    low = [k for k in range(len(z))
           if abs(lam[k]) < 2 * np.pi * BELOW_HZ and not fe.aliased(lam[k], plant_poles)]
    l = lam[max(low, key=lambda k: abs(z[k]))]
    return abs(l.imag) / (2 * np.pi), -l.real / abs(l)


grid = json.loads((dsp.EXPORT / "lqg" / "controller.json").read_text())["speeds_hz"]
picks = [int(a) for a in dsp.ARGS[3:]] or [0, len(grid) // 2, len(grid) - 1]
for kind in os.environ.get("KINDS", "pid lqg").split():
    c = json.loads((dsp.EXPORT / kind / "controller.json").read_text())
    for j in picks:
        for name, (d, f, wa, ws) in variants.items():
            if os.environ.get("ONLY", name) != name:
                continue
            fe.delay_samples, fe.delay_fraction, fe.wa, fe.ws = d, f, wa, ws
            m, plant_poles = dsp.loop(c, j, grid[j])
            z = np.linalg.eigvals(m)
            s = dsp.summary(z, fe.T, plant_poles)
            fl, zl = least_below(z, fe.T, plant_poles)
            print(f"{kind:4s} {grid[j]:7.1f} Hz {name:17s} least damped {s['frequency_hz']:8.1f} Hz "
                  f"zeta {s['damping_ratio']:+.4f} rho {s['radius']:.6f} | below {BELOW_HZ:.0f} Hz: "
                  f"{fl:7.2f} Hz zeta {zl:+.4f}")
