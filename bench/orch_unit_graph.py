"""Which crates the steps of .ci/run compile, and which of them more than once: each step's
cargo command asked for its unit graph (`--unit-graph`, read without compiling; stable cargo
with RUSTC_BOOTSTRAP=1), a unit identified as cargo identifies its artifacts (package, target,
profile, mode, features, platform and, recursively, its dependencies' identities), and a step
compiles the units no earlier step built. A package compiled in more than one step is listed
with what differs between its units (features, profile, mode, or only its dependencies).

    python3 bench/orch_unit_graph.py REPO_DIR
"""
import hashlib
import json
import os
import subprocess
import sys

# The compiling steps of .ci/run, in order (clippy runs `cargo check` with clippy-driver on the
# workspace members; the Python step is maturin's `cargo rustc` of the module, its lib target).
STEPS = [
    ("test", ["test", "--release", "--no-run"]),
    ("clippy --workspace --all-targets", ["check", "--workspace", "--all-targets"]),
    ("clippy -p ambrotor-python", ["check", "-p", "ambrotor-python"]),
    ("bench", ["build", "--release", "-p", "ambrotor-bench"]),
    ("python (pip install ./python)",
     ["build", "--release", "-p", "ambrotor-python", "--lib", "--features", "pyo3/extension-module"]),
    ("cli", ["build", "--release", "--bin", "ambrotor"]),
]


def unit_graph(repo, args):
    env = dict(os.environ, RUSTC_BOOTSTRAP="1")
    out = subprocess.run(["cargo", *args, "--unit-graph", "-Z", "unstable-options"], cwd=repo,
                         env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out)["units"]


def identities(units):
    """The identity of every unit: a hash of what tells its artifact apart."""
    ids = [None] * len(units)

    def ident(i):
        if ids[i] is None:
            u = units[i]
            t = u["target"]
            key = json.dumps([u["pkg_id"], t["name"], t["kind"], u["profile"], u["mode"],
                              u["features"], u["platform"],
                              sorted(ident(d["index"]) for d in u["dependencies"])])
            ids[i] = hashlib.sha256(key.encode()).hexdigest()[:16]
        return ids[i]

    for i in range(len(units)):
        ident(i)
    return ids


def name(u):
    """`name@version` of the unit's package (a path package's id names only its version)."""
    path, _, frag = u["pkg_id"].partition("#")
    if "@" in frag:
        return frag
    return f"{path.rstrip('/').split('/')[-1]}@{frag}"


def main(repo):
    built = {}   # identity -> step
    per_pkg = {}  # package -> [(step, unit)]
    for step, args in STEPS:
        units = unit_graph(repo, args)
        ids = identities(units)
        new = []
        for u, i in zip(units, ids):
            if u["mode"] == "run-custom-build":
                continue  # running a build script is not a compilation
            if i not in built:
                built[i] = step
                new.append(u)
                per_pkg.setdefault(name(u), []).append((step, u))
        print(f"== {step}: {len(new)} units compiled (cargo {' '.join(args)})")
    order = [s for s, _ in STEPS]
    builds = [s for s, a in STEPS if a[0] != "check"]
    print()
    print("== packages compiled in more than one of the building steps (not clippy's checks)")
    for pkg, rows in sorted(per_pkg.items()):
        steps = sorted({s for s, _ in rows if s in builds}, key=order.index)
        if len(steps) >= 2:
            print(f"{pkg}: " + "; ".join(f"{s} [{','.join(u['features'])}]"
                                          for s, u in rows if s in builds))
    print()
    print("== packages checked by both clippy steps")
    checks = [s for s, a in STEPS if a[0] == "check"]
    both = [p for p, rows in sorted(per_pkg.items())
            if len({s for s, _ in rows if s in checks}) == 2]
    print(" ".join(both))
    print()
    print("== every package compiled in more than one step")
    for pkg, rows in sorted(per_pkg.items()):
        steps = sorted({s for s, _ in rows}, key=order.index)
        if len(steps) < 2:
            continue
        descr = []
        for s, u in rows:
            descr.append(f"{s}: {u['mode']} {u['profile']['name']} "
                         f"{u['target']['kind'][0]} [{','.join(u['features'])}]")
        print(f"{pkg} ({len(steps)} steps)")
        for d in descr:
            print(f"    {d}")


if __name__ == "__main__":
    main(sys.argv[1])
