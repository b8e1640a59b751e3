#!/usr/bin/env bash
# Generates the independent generator's 29 campaigns (about 10 s each, 440 MB) into OUT,
# diagnoses each with the release build of qualityrail (two at a time) and prints the table.
# Usage: scripts/independent-rig/run.sh [OUT [GENERATOR [ARGS...]]]
#   (default target/independent-rig and gen.py beside this script; e.g.
#    scripts/independent-rig/run.sh target/rig2 scripts/independent-rig-2/gen.py --seeds 1 1
#    for the second generator's 22 campaigns of seed 1)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/target/independent-rig}"
gen="${2:-$here/gen.py}"
gen_args=("${@:3}")
python="$root/.venv/bin/python"
[ -x "$python" ] || { echo "run: no $python — run the README's set-up command first (it makes the .venv)" >&2; exit 1; }
mkdir -p "$out"
"$python" "$gen" --out "$out" "${gen_args[@]}" --nshard 2 --shard 0 &
"$python" "$gen" --out "$out" "${gen_args[@]}" --nshard 2 --shard 1
wait
(cd "$root" && cargo build --release -q -p qualityrail-cli)
bin="$root/target/release/qualityrail"
cd "$out"
ls ./*.csv | sed 's|^\./||; s/\.csv$//' | xargs -P 2 -I{} sh -c "/usr/bin/time -f '%e' -o {}.time '$bin' diagnose --data {}.csv --json {}.diag.json > {}.diag.out 2>&1"
"$python" "$here/summary.py" "$out"
