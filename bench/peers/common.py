"""Shared helpers for the peer scripts: the ambrotor TOML rotor file, the mesh rule,
the JSON protocol and the timing loop. No peer library is imported here."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import tomllib

# Nodes closer than this (m) are merged into one.
NODE_TOL = 1e-9


class ModelError(Exception):
    pass


def protect_stdout():
    """Route fd 1 to stderr and return a file object on the real stdout.

    Some peer packages (ROSS pulls in CoolProp/ccp) print banners on stdout at import
    time; the protocol wants exactly one JSON object there."""
    real = os.fdopen(os.dup(1), "w")
    sys.stdout.flush()
    os.dup2(2, 1)
    return real


def material_table(doc):
    mats = {}
    for m in doc.get("material", []):
        name = m["name"]
        rho = float(m["density"])
        E = float(m["youngs_modulus"])
        if "shear_modulus" in m:
            G = float(m["shear_modulus"])
        elif "poisson_ratio" in m:
            G = E / (2.0 * (1.0 + float(m["poisson_ratio"])))
        else:
            raise ModelError(f"material {name}: give poisson_ratio or shear_modulus")
        mats[name] = {"name": name, "rho": rho, "E": E, "G": G, "nu": E / (2.0 * G) - 1.0}
    return mats


def disk_from_geometry(mat, width, od, id_):
    """Thin-disk formulas (the same as ROSS's DiskElement.from_geometry)."""
    m = mat["rho"] * math.pi * width * (od**2 - id_**2) / 4.0
    ip = m * (od**2 + id_**2) / 8.0
    idiam = ip / 2.0 + m * width**2 / 12.0
    return m, ip, idiam


def load_rotor(path):
    """Parse an ambrotor rotor file and apply the mesh rule.

    Returns a dict with: name, model flags, nodes (z, m), elements (z0, z1, od, id, material),
    disks (node, z, mass, ip, id), bearings (node, z, coefficients)."""
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    mats = material_table(doc)
    flags = {"shear": True, "rotary_inertia": True, "gyroscopic": True}
    flags.update({k: bool(v) for k, v in doc.get("model", {}).items()})

    sections = []
    z = 0.0
    cand = [0.0]
    for s in doc.get("shaft", []):
        L = float(s["length"])
        n = int(s.get("elements", 1))
        od = float(s["outer_diameter"])
        id_ = float(s.get("inner_diameter", 0.0))
        if s["material"] not in mats:
            raise ModelError(f"unknown material {s['material']}")
        sections.append({"z0": z, "z1": z + L, "od": od, "id": id_, "mat": mats[s["material"]]})
        for k in range(1, n + 1):
            cand.append(z + L * k / n)
        z += L
    if not sections:
        raise ModelError("no [[shaft]] section")
    length = z

    disks = []
    for d in doc.get("disk", []):
        dz = float(d["z"])
        if "mass" in d:
            m, ip, idiam = float(d["mass"]), float(d["polar_inertia"]), float(d["diametral_inertia"])
        else:
            m, ip, idiam = disk_from_geometry(
                mats[d["material"]], float(d["width"]), float(d["outer_diameter"]),
                float(d.get("inner_diameter", 0.0)))
        disks.append({"name": d.get("name", f"disk{len(disks)}"), "z": dz, "mass": m, "ip": ip, "id": idiam})
        cand.append(dz)
    bearings = []
    for b in doc.get("bearing", []):
        coef = {}
        for k in ("kxx", "kyy", "kxy", "kyx", "cxx", "cyy", "cxy", "cyx"):
            coef[k] = float(b.get(k, 0.0))
        bearings.append({"name": b.get("name", f"brg{len(bearings)}"), "z": float(b["z"]), **coef})
        cand.append(float(b["z"]))
    for item in disks + bearings:
        if item["z"] < -NODE_TOL or item["z"] > length + NODE_TOL:
            raise ModelError(f"{item['name']} at z={item['z']} is off the shaft [0, {length}]")

    nodes = []
    for c in sorted(cand):
        if not nodes or c - nodes[-1] > NODE_TOL:
            nodes.append(c)
    elements = []
    for z0, z1 in zip(nodes[:-1], nodes[1:]):
        mid = 0.5 * (z0 + z1)
        sec = next(s for s in sections if s["z0"] - NODE_TOL <= mid <= s["z1"] + NODE_TOL)
        elements.append({"z0": z0, "z1": z1, "L": z1 - z0, "od": sec["od"], "id": sec["id"], "mat": sec["mat"]})

    def node_of(zz):
        i = min(range(len(nodes)), key=lambda j: abs(nodes[j] - zz))
        return i

    for item in disks + bearings:
        item["node"] = node_of(item["z"])
    return {
        "name": doc.get("rotor", {}).get("name", os.path.splitext(os.path.basename(path))[0]),
        "flags": flags, "nodes": nodes, "elements": elements, "disks": disks,
        "bearings": bearings, "length": length,
    }


def node_at(rotor, z):
    i = min(range(len(rotor["nodes"])), key=lambda j: abs(rotor["nodes"][j] - z))
    if abs(rotor["nodes"][i] - z) > 1e-6:
        raise ModelError(f"no node at z={z} (nearest {rotor['nodes'][i]})")
    return i


def linspace(a, b, n):
    if n == 1:
        return [float(a)]
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def base_parser(desc):
    p = argparse.ArgumentParser(description=desc)
    p.add_argument("--model", required=True, help="rotor TOML file (or JSON for care cases)")
    p.add_argument("--repeat", type=int, default=5, help="timed runs after one untimed warm-up")
    p.add_argument("--serve", action="store_true",
                   help="after the warm-up, print a ready line, then run once per 'run' line on stdin "
                        "and print one JSON object per line; stop at EOF or 'quit'")
    return p


def emit(out, obj):
    out.write(json.dumps(obj, separators=(",", ":")) + "\n")
    out.flush()


def drive(out, args, header, run_once, make_result, warmup_info=None, after_warmup=None):
    """Warm up (untimed), then time run_once() args.repeat times (or serve).

    run_once() returns the raw output of the timed call; make_result(raw) turns it into the
    protocol's result dict, outside the timer. after_warmup() (untimed) may compute references."""
    t0 = time.perf_counter()
    raw = run_once()
    warm = time.perf_counter() - t0
    info = dict(warmup_info or {})
    info["warmup_first_call_s"] = warm
    if after_warmup is not None:
        t0 = time.perf_counter()
        after_warmup()
        info["reference_s"] = time.perf_counter() - t0
    base = dict(header)
    base["excluded"] = "import, first call"
    base["info"] = info
    if not args.serve:
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            raw = run_once()
            times.append(time.perf_counter() - t0)
        emit(out, {**base, "times_s": times, "result": make_result(raw)})
        return
    emit(out, {**base, "ready": True, "times_s": [], "result": {}})
    for line in sys.stdin:
        cmd = line.strip()
        if cmd in ("quit", "exit"):
            break
        if not cmd:
            continue
        n = 1
        if cmd.startswith("run"):
            parts = cmd.split()
            if len(parts) > 1:
                n = int(parts[1])
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            raw = run_once()
            times.append(time.perf_counter() - t0)
        emit(out, {**base, "times_s": times, "result": make_result(raw)})
