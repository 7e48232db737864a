"""Free-free lateral natural frequencies of the UFU AMB test rig by ROSS (reference values for
tests/suite/ufu_amb_rig.rs).

Run with ROSS 3.1.0 (Python >= 3.13):  python ufu_free_free_ross.py
The rotor is ROSS's own `rotor_example_amb_complex_controllers(ambs=False)` (shaft, laminations,
disks, no bearings), rebuilt with the same shaft elements minus their proportional damping
(alpha, beta) so that the eigenvalues are the undamped natural frequencies. Lateral modes are
told from axial/torsional ones by the share of the eigenvector in the x, y, tilt DOF.
"""

import numpy as np
import warnings

warnings.filterwarnings("ignore")
# ROSS's rotor without the shaft damping, as ufu_sensitivity_ross.py builds it (same folder).
from ufu_sensitivity_ross import rotor

print("mass_kg", rotor.m)
modal = rotor.run_modal(speed=0, num_modes=60)
ev = modal.evectors
ndof = rotor.number_dof
lateral = []
for k, wn in enumerate(modal.wn):
    v = np.abs(ev[: rotor.ndof, k]) ** 2
    per_node = v.reshape(-1, ndof)
    share = per_node[:, [0, 1, 3, 4]].sum() / per_node.sum()
    if share > 0.99 and wn > 1.0:
        lateral.append(wn / (2 * np.pi))
print("dof_per_node", ndof)
print("run_modal_lateral_hz", " ".join(f"{f:.6f}" for f in lateral))

# The undamped generalized eigenproblem K v = w^2 M v of ROSS's own matrices at rest.
import scipy.linalg as sl

w2, vec = sl.eigh(rotor.K(0), rotor.M(0))
lat = []
for k, val in enumerate(w2):
    v = np.abs(vec[:, k]) ** 2
    per_node = v.reshape(-1, ndof)
    share = per_node[:, [0, 1, 3, 4]].sum() / per_node.sum()
    if share > 0.99 and val > 1.0:
        lat.append(np.sqrt(val) / (2 * np.pi))
print("eigh_lateral_hz", " ".join(f"{f:.6f}" for f in lat[:16]))
