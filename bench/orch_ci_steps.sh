#!/usr/bin/env bash
# The compilation steps of .ci/run, one by one, in a fresh clone with its own target directory:
# per step the crates cargo compiles (`Compiling`/`Checking` lines of `-v`, build scripts run
# excluded) and the CPU seconds (user + system of the step and its children, /usr/bin/time).
# The test step builds the tests without running them (`--no-run`), and the Python step
# installs the module into VENV (a venv with pip; `--no-deps`: only the module is built).
#
#   bench/orch_ci_steps.sh SOURCE_REPO CLONE_DIR VENV [PATCH] > steps.txt
#
# PATCH (optional): a `git diff` applied to the clone's work tree before the first step.
set -euo pipefail
src=$1 dir=$2 venv=$3 patch=${4:-}
rm -rf "$dir"
git clone -q "$src" "$dir"
cd "$dir"
if [[ -n "$patch" ]]; then
    git apply "$patch"
fi
export CARGO_TARGET_DIR="$dir/target"
step() {
    local name=$1; shift
    local log="$dir/step-$name.log"
    /usr/bin/time -f "%U %S %e" -o "$dir/time-$name" "$@" >"$log" 2>&1
    read -r u s e <"$dir/time-$name"
    local crates
    crates=$(grep -E '^\s+(Compiling|Checking) ' "$log" | awk '{print $1 ":" $2 "-" $3}' | sort)
    printf '== %s: %d crates, cpu %.0f s (user %s + sys %s), wall %s s\n' "$name" \
        "$(printf '%s\n' "$crates" | grep -c . || true)" "$(echo "$u + $s" | bc)" "$u" "$s" "$e"
    printf '%s\n' "$crates" | sed 's/^/   /'
}
step test cargo test --release --no-run -v
step clippy-workspace cargo clippy --workspace --all-targets -v -- -D warnings
step clippy-python cargo clippy -p ambrotor-python -v -- -D warnings
step bench cargo build --release -p ambrotor-bench -v
step python "$venv/bin/python" -m pip install -v --no-deps --force-reinstall ./python
step cli cargo build --release --bin ambrotor -v
