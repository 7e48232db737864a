"""Sensitivity at the controller input over 2000 frequencies for the 4 axes of an AMB loop,
python-control (control.feedback + frequency_response) against ambrotor's LoopTransfer, on the
same loop exported by `ambrotor design ROTOR.toml --out DIR` (DIR/loop_at_rest.json), in one run.

    python control_sensitivity.py DIR/loop_at_rest.json AMBROTOR_EXAMPLE_BINARY [POINTS] [REPEAT]

The plant is taken with its amplifier and sensor lags (first order, as ambrotor's
`control::analog_plant` composes them); the chain's delay and sampling are left out on both sides
(python-control's `feedback` has no exact delay). S = (I + P K)^-1 = feedback(I, P K).
Prints the timings, the ratio and the largest relative difference of |S_kk|.
"""

import json
import subprocess
import sys
import time

import control
import numpy as np


def ss(d):
    return control.ss(np.array(d["A"]), np.array(d["B"]), np.array(d["C"]), np.array(d["D"]))


def lag(hz):
    w = 2 * np.pi * hz
    return control.ss([[-w]], [[w]], [[1.0]], [[0.0]])


def main():
    path, binary = sys.argv[1], sys.argv[2]
    points = int(sys.argv[3]) if len(sys.argv) > 3 else 2000
    repeat = int(sys.argv[4]) if len(sys.argv) > 4 else 5
    doc = json.load(open(path))
    hz = np.logspace(0, 4, points)
    w = 2 * np.pi * hz
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        p, k = ss(doc["plant"]), ss(doc["controller"])
        q = p.ninputs
        chains = doc["chains"]
        amp = [lag(c["amplifier_bandwidth_hz"]) if c.get("amplifier_bandwidth_hz") else control.ss([], [], [], [[1.0]]) for c in chains]
        sen = [lag(c["sensor_bandwidth_hz"]) if c.get("sensor_bandwidth_hz") else control.ss([], [], [], [[1.0]]) for c in chains]
        a = amp[0]
        for x in amp[1:]:
            a = control.append(a, x)
        s_ = sen[0]
        for x in sen[1:]:
            s_ = control.append(s_, x)
        g = control.series(a, p, s_)  # sensor ∘ plant ∘ amplifier
        loop = control.series(k, g)  # L = G K
        sens = control.feedback(control.ss([], [], [], np.eye(q)), loop)
        resp = sens.frequency_response(w)
        mag = np.abs(np.asarray(resp.frdata))  # (out, in, freq)
        best = min(best, time.perf_counter() - t)
    ours = json.loads(subprocess.run([binary, path, str(points), str(repeat)], check=True,
                                     capture_output=True, text=True).stdout)
    s_ours = np.array(ours["s_kk"])
    s_peer = np.array([mag[i, i, :] for i in range(q)])
    rel = np.max(np.abs(s_ours / s_peer - 1.0))
    print(json.dumps({
        "points": points, "axes": q, "plant_states": p.nstates, "controller_states": k.nstates,
        "python_control_s": best, "ambrotor_s": ours["time_s"],
        "ratio_python_over_ambrotor": best / ours["time_s"],
        "max_relative_difference": float(rel),
        "python_control": control.__version__, "numpy": np.__version__,
    }, indent=1))


if __name__ == "__main__":
    main()
