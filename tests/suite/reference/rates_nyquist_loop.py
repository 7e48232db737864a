"""The independent full-FE sampled loop of asbuilt_sampled_loop.py (numpy Timoshenko FE, the law
by Tustin, plant and chain by exact ZOH; no code of ambrotor) of a rotor file run at another
sample rate, with its poles up to that rate's Nyquist frequency (reference values for
tests/suite/rates_sample_rate.rs).

The rotor file is a copy of an example with only `sample_rate_hz` changed (named as the
example, so that asbuilt_sampled_loop.py takes the design's tuned lead-lag gains). Written:
- `sample_time_s`, `speeds_hz`, and per speed the poles `ln z / T` (upper half plane) below
  1.9 kHz, as asbuilt_sampled_loop.py writes them (`poles`), its least damped pole at the top
  speed (`least_damped_at_top`);
- `nyquist_poles`: at rest, the poles between 1.9 kHz and 0.98 x the Nyquist frequency, the
  folds of the plant poles above the Nyquist frequency left out as that script leaves them out;
- `plane_modes_hz`: the free-free plane modes of the FE rotor below the Nyquist frequency.

Run:  sed 's/^sample_rate_hz = .*/sample_rate_hz = 40000.0/' examples/seed_rotor.toml \\
          > target/rates_40k/seed_rotor.toml
      python3 rates_nyquist_loop.py target/rates_40k/seed_rotor.toml \\
          > ../../fixtures/rates_seed_40k_sampled.json
"""

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import asbuilt_sampled_loop as fe  # noqa: E402  (reads the rotor file named in sys.argv[1])

T = fe.T
NYQUIST_HZ = 0.5 / T
LOW_HZ = fe.CUTOFF_HZ


def upper(lam, plant_poles, lo_hz, hi_hz):
    return [(float(l.real), float(l.imag)) for l in lam
            if l.imag >= 0 and 2 * np.pi * lo_hz <= abs(l) < 2 * np.pi * hi_hz
            and abs(l) > 1e-6 and not fe.aliased(l, plant_poles)]


if __name__ == "__main__":
    poles, nyquist_poles, least = [], None, None
    for s in fe.SPEEDS_HZ:
        loop, plant_poles = fe.sampled_loop(s)
        z = np.linalg.eigvals(loop)
        lam = np.log(z.astype(complex)) / T
        poles.append(upper(lam, plant_poles, 0.0, LOW_HZ))
        if s == 0.0:
            nyquist_poles = upper(lam, plant_poles, LOW_HZ, 0.98 * NYQUIST_HZ)
        if s == fe.SPEEDS_HZ[-1]:
            k = int(np.argmax(np.where(np.abs(lam) > 1e-6, np.abs(z), 0.0)))
            l = lam[k]
            least = {"speed_hz": s, "radius": float(abs(z[k])),
                     "frequency_hz": float(abs(l.imag) / (2 * np.pi)),
                     "damping_ratio": float(-l.real / abs(l))}
    modes_hz = [float(v) for v in fe.w / (2 * np.pi) if v < NYQUIST_HZ]
    print(json.dumps({
        "rotor": str(fe.FILE.name),
        "sample_time_s": T,
        "gains_a_per_m": fe.GAINS,
        "cutoff_hz": LOW_HZ,
        "nyquist_hz": NYQUIST_HZ,
        "speeds_hz": fe.SPEEDS_HZ,
        "fe_nodes": fe.nn,
        "poles": poles,
        "least_damped_at_top": least,
        "nyquist_poles": nyquist_poles,
        "plane_modes_hz": modes_hz,
    }, indent=1))
