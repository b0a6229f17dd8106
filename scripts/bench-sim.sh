#!/usr/bin/env bash
# Simulation speed and memory of the built-in scenarios (BENCHMARKS.md, "Simulation speed and
# memory"): each run 5 times in a release build; the median real-time factor that
# `soma simulate` prints (simulated seconds per second of computing, results files included),
# and the peak resident memory from /usr/bin/time. Also the 40 s self-rotation, for memory.
set -euo pipefail
command -v /usr/bin/time >/dev/null || { echo "needs /usr/bin/time (Debian package time)" >&2; exit 1; }
cd "$(dirname "$0")/.."
cargo build -q --release -p soma-cli
bin=target/release/soma
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "machine load: $(uptime | sed 's/.*load average/load average/')"
printf '| scenario | duration | integrator | steps | evaluations | median real-time factor | peak memory |\n|---|---|---|---|---|---|---|\n'
run() {
  local name=$1 duration=$2
  local factors=() line="" mem=""
  for _ in 1 2 3 4 5; do
    line=$("$bin" simulate "$name" --duration "$duration" --out "$out/$name" --quiet | grep '^completed')
    factors+=("$(echo "$line" | sed -E 's/.*\(([0-9.]+)x real time\).*/\1/')")
  done
  mem=$( { /usr/bin/time -f '%M' "$bin" simulate "$name" --duration "$duration" --out "$out/$name" --quiet >/dev/null; } 2>&1 | tail -1)
  local median
  median=$(printf '%s\n' "${factors[@]}" | sort -g | sed -n 3p)
  local steps evals integ
  steps=$(echo "$line" | sed -E 's/completed: ([0-9]+) steps.*/\1/')
  evals=$(echo "$line" | sed -E 's/.* ([0-9]+) evaluations.*/\1/')
  integ=$(grep '^integrator:' "$out/$name/summary.txt" | sed -E 's/integrator: +//; s/ \(.*\)//')
  printf '| `%s` | %s s | %s | %s | %s | %sx | %.1f MB |\n' "$name" "$duration" "$integ" "$steps" "$evals" "$median" "$(awk -v k="$mem" 'BEGIN { print k / 1024 }')"
}
run fall 3
run self-rotation 4
run self-rotation 40
run lift 3
run drop 1.5
