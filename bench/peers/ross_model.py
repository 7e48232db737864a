"""Build a ROSS rotor from an ambrotor rotor file (ROSS public API only) and pick its lateral modes."""
from __future__ import annotations

import math

import numpy as np

from common import ModelError

# Lateral DOF inside a node. ROSS 3.x: 6 per node (x, y, z, alpha, beta, theta);
# older ROSS (2.x, untested here): 4 per node (x, y, alpha, beta).
LATERAL_LOCAL = {6: (0, 1, 3, 4), 4: (0, 1, 2, 3)}


def import_ross():
    import ross as rs  # noqa: F401  (slow: 6-8 s; never inside a timer)
    return rs


def build(rs, rotor, very_soft_k=None):
    flags = rotor["flags"]
    mats = {}

    def material(m):
        if m["name"] not in mats:
            mats[m["name"]] = rs.Material(name=f"bench_{m['name']}", rho=m["rho"], E=m["E"], G_s=m["G"])
        return mats[m["name"]]

    shaft = [
        rs.ShaftElement(
            L=e["L"], idl=e["id"], odl=e["od"], material=material(e["mat"]),
            shear_effects=flags["shear"], rotary_inertia=flags["rotary_inertia"],
            gyroscopic=flags["gyroscopic"], shear_method_calc="cowper",
        )
        for e in rotor["elements"]
    ]
    disks = [rs.DiskElement(n=d["node"], m=d["mass"], Id=d["id"], Ip=d["ip"]) for d in rotor["disks"]]
    if not flags["gyroscopic"] and disks:
        raise ModelError("ROSS disks are always gyroscopic; gyroscopic=false is not reproducible in ROSS")
    bearings = [
        rs.BearingElement(
            n=b["node"], kxx=b["kxx"], kyy=b["kyy"], kxy=b["kxy"], kyx=b["kyx"],
            cxx=b["cxx"], cyy=b["cyy"], cxy=b["cxy"], cyx=b["cyx"],
        )
        for b in rotor["bearings"]
    ]
    if not bearings and very_soft_k:
        last = len(rotor["nodes"]) - 1
        bearings = [rs.BearingElement(n=n, kxx=very_soft_k, kyy=very_soft_k, cxx=0.0, cyy=0.0) for n in (0, last)]
    r = rs.Rotor(shaft, disks, bearings)
    if int(r.number_dof) not in LATERAL_LOCAL:
        raise ModelError(f"unexpected ROSS DOF per node: {r.number_dof}")
    return r


def lateral_mask(ndof, number_dof):
    number_dof = int(number_dof)
    mask = np.zeros(ndof, dtype=bool)
    for n in range(ndof // number_dof):
        for k in LATERAL_LOCAL[number_dof]:
            mask[number_dof * n + k] = True
    return mask


def clear_cache(method):
    """ROSS memoises run_modal / _run_freq_response per rotor (methodtools.lru_cache)."""
    if hasattr(method, "cache_clear"):
        method.cache_clear()


def lateral_frequencies_hz(evalues, evectors, ndof, k, min_freq_hz, number_dof=6):
    """The k lowest damped natural frequencies (Hz) of lateral modes, from ROSS eigenpairs.

    Keeps eigenvalues with positive imaginary part, drops axial/torsional modes (less than half
    of the eigenvector's displacement norm on x, y, alpha, beta) and those below min_freq_hz."""
    mask = lateral_mask(ndof, number_dof)
    out = []
    for lam, v in zip(evalues, evectors.T):
        wd = lam.imag
        if wd <= 0:
            continue
        d = np.abs(v[:ndof]) ** 2
        tot = d.sum()
        if tot == 0 or d[mask].sum() / tot < 0.5:
            continue
        f = wd / (2 * math.pi)
        if f >= min_freq_hz:
            out.append(f)
    out.sort()
    if len(out) < k:
        raise ModelError(f"ROSS gave only {len(out)} lateral modes above {min_freq_hz} Hz, need {k}: raise --extra")
    return out[:k]


def dense_lateral_hz(rotor, speed_rad, k, min_freq_hz):
    """Reference: every eigenvalue of ROSS's full state matrix (scipy.linalg.eig via sparse=False)."""
    modal = rotor.run_modal(speed=speed_rad, sparse=False)
    return lateral_frequencies_hz(modal.evalues, modal.evectors, rotor.ndof, k, min_freq_hz, rotor.number_dof)


def versions():
    import importlib.metadata as md
    import platform
    v = {"python": platform.python_version()}
    for pkg in ("ross-rotordynamics", "numpy", "scipy"):
        try:
            v[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return v


def pick_method(method, model):
    """auto: ROSS's default ARPACK path, except for a rotor without bearings.

    With no bearings (free-free) ROSS 3.1.0's ARPACK call (shift-invert at sigma = 1 rad/s)
    does not converge -- the state matrix has defective zero eigenvalues (lateral rigid
    modes, and in ROSS's 6-DOF nodes also the axial and torsional rigid modes, which soft
    lateral bearings cannot remove). ROSS then catches ArpackNoConvergence and falls back to
    scipy.linalg.eig, after about 13 s per speed on shaft30. The fastest correct ROSS path is
    then run_modal(sparse=False), which is the same dense eig without the failed ARPACK run."""
    if method != "auto":
        return method
    return "arpack" if model["bearings"] else "dense"


def run_modal(rotor, speed_rad, num_modes, method):
    if method == "dense":
        return rotor.run_modal(speed=speed_rad, num_modes=num_modes, sparse=False)
    return rotor.run_modal(speed=speed_rad, num_modes=num_modes)


METHOD_TEXT = {
    "arpack": "ARPACK shift-invert (scipy eigs, sigma=1 rad/s), ROSS default",
    "dense": "run_modal(sparse=False): scipy.linalg.eig of the full state matrix",
}


def add_ross_args(p):
    p.add_argument("--modes", type=int, default=8, help="K lowest lateral modes")
    p.add_argument("--min-freq-hz", type=float, default=1.0, help="drop modes below this (rigid modes)")
    p.add_argument("--extra", type=int, default=0,
                   help="extra modes asked of ROSS (axial/torsional ones are dropped afterwards)")
    p.add_argument("--method", choices=["auto", "arpack", "dense"], default="auto")
    p.add_argument("--soft-k", type=float, default=None,
                   help="rotor without bearings: add soft end bearings (N/m); not needed with ROSS 3.1.0")
