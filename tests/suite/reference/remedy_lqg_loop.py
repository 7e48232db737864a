"""Independent check of a PID + LQG remedy (reference values for tests/suite/remedy_lqg.rs): the
flywheel with the low-pass the design's remedy search checks for its PID (flywheel_low_pass.toml,
674.8 Hz, Butterworth), with which PID + LQG designed again is stable on the whole rotor. Its DSP
controllers as `ambrotor export-controller` writes them (the whole design run again on that
file: its LQ gain and Kalman filter made on the law with the low-pass) are closed around the
numpy FE rotor of asbuilt_sampled_loop.py (Timoshenko beam, modal damping, the AMB force law, the
chain held over one sample) as asbuilt_dsp_loop.py steps the C code. Per grid speed of the export,
per controller: the largest |z| of the loop (plant modes above the Nyquist frequency seen aliased
left out, as there) and the least damped pole. The remedy holds when every largest |z| of
PID + LQG is below 1. Only the exported tables come from ambrotor.

Run:  ambrotor export-controller flywheel_low_pass.toml --out /tmp/remedy_exp --quiet
      python3 remedy_lqg_loop.py /tmp/remedy_exp > ../../fixtures/remedy_lqg_flywheel.json
"""

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
TOML = HERE / "flywheel_low_pass.toml"
EXPORT = Path(sys.argv[1])
sys.argv = [sys.argv[0], str(TOML), str(EXPORT)]
sys.path.insert(0, str(HERE))
import asbuilt_dsp_loop as dl  # noqa: E402  (its FE plant is that of the rotor file above)


def main():
    out = {"rotor": f"tests/suite/reference/{TOML.name}", "fe_nodes": dl.fe.nn, "controllers": {}}
    grid = json.loads((EXPORT / "lqg" / "controller.json").read_text())["speeds_hz"]
    for kind in ["pid", "lqg"]:
        c = json.loads((EXPORT / kind / "controller.json").read_text())
        t = 1.0 / c["sample_rate_hz"]
        rows = []
        for j, s in enumerate(grid):
            m, plant_poles = dl.loop(c, j, s)
            rows.append({"speed_hz": s, **dl.summary(np.linalg.eigvals(m), t, plant_poles)})
        out["controllers"][kind] = {
            "sample_rate_hz": c["sample_rate_hz"],
            "largest_radius": max(r["radius"] for r in rows),
            "stable": all(r["radius"] < 1.0 for r in rows),
            "per_speed": rows,
        }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
