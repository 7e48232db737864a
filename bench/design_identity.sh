#!/bin/sh
# `design --json --quiet` of the four rotors by BEFORE and AFTER (two ambrotor binaries),
# each pair compared by bench/json_diff.py (every number, string and list of both trees).
#     sh bench/design_identity.sh BEFORE_BIN AFTER_BIN OUT_DIR
set -u
before=$1; after=$2; out=$3
mkdir -p "$out"
status=0
for r in examples/seed_rotor.toml examples/compressor.toml examples/ufu_amb_rig.toml \
         tests/suite/reference/long_shaft.toml; do
    b=$(basename "$r" .toml)
    [ -s "$out/${b}_before.json" ] || "$before" --quiet design "$r" --json > "$out/${b}_before.json"
    "$after" --quiet design "$r" --json > "$out/${b}_after.json"
    python3 "$(dirname "$0")/json_diff.py" "$out/${b}_before.json" "$out/${b}_after.json" || status=1
done
exit $status
