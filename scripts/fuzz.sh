#!/usr/bin/env bash
# Fuzzes soma's readers (docs/fuzzing.md): each target of fuzz/src/lib.rs runs under
# libFuzzer (cargo-fuzz, nightly toolchain) for a stated time, one job at a time, with
# -timeout=1 (an input slower than 1 s is a failure) and -rss_limit_mb=2048, from the saved
# corpus fuzz/corpus/<target>/ (seeded from the repository's own files when empty). Prints a
# table: target, executions, crashes (panics, timeouts, out-of-memory: saved by libFuzzer in
# fuzz/artifacts/<target>/), and the slowest input of the corpus as the stable replay test
# times it.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 120 s, every target)
#   FUZZ_RUNS=1000000 scripts/fuzz.sh 0 [TARGET...]     (a number of executions instead)
#   FUZZ_SANITIZER=address scripts/fuzz.sh ...          (default none: the readers are safe
#                                                        Rust; panics are what is looked for)
#   FUZZ_KEEP_GOING=1 scripts/fuzz.sh 600 c3d           (libFuzzer -fork=1 -ignore_crashes=1:
#                                                        save every crash and go on, for a
#                                                        target with a known open crash)
#   scripts/fuzz.sh --cmin [TARGET...]                  (minimise the saved corpora: the
#                                                        fewest files that cover the same edges)
#
# CI never runs this (it needs nightly): `cargo test --workspace` replays the saved corpus and
# regressions on stable (crates/soma/tests/fuzz_replay.rs).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

cmin=0
if [ "${1:-}" = "--cmin" ]; then cmin=1; shift; seconds=0; else seconds="${1:-120}"; shift || true; fi
all=$(sed -n 's/^name = "\(.*\)"$/\1/p' fuzz/Cargo.toml | grep -v '^soma-fuzz$')
targets="${*:-$all}"
sanitizer="${FUZZ_SANITIZER:-none}"

if ! rustup toolchain list | grep -q '^nightly'; then
  echo "fuzz.sh: needs the nightly toolchain (rustup toolchain install nightly)" >&2; exit 2
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "== installing cargo-fuzz"
  cargo install cargo-fuzz --locked
fi

# Seeds: the repository's own files of each kind (used when fuzz/corpus/<target>/ is empty).
seeds() {
  local f=crates/soma-cli/tests/fixtures
  case "$1" in
    model_toml) ls data/models/*.toml examples/models/*.toml $f/*.toml $f/states/zero-inertia-model.toml ;;
    model_json) ls examples/models/*.json $f/*.json ;;
    pose_toml) ls examples/poses/*.toml examples/states/*.toml $f/poses/*.toml $f/states/*.toml ;;
    pose_json) ls examples/poses/*.json examples/states/*.json $f/poses/*.json $f/states/*.json ;;
    scenario) ls data/scenarios/*.toml $f/scenarios/*.toml ;;
    measurements_toml) ls examples/measurements/*.toml ;;
    measurements_text) ;;  # made from examples/measurements/*.toml below
    bvh) ls $f/motion/*.bvh ;;
    storage) ls $f/motion/*.mot ;;
    storage_mapping) ls data/mappings/opensim-full-body.toml $f/motion/map-*.toml ;;
    bvh_mapping) ls data/mappings/cmu-bvh.toml ;;
    c3d) ls crates/soma/tests/fixtures/*.c3d ;;
    *) echo "fuzz.sh: no seeds listed for target $1" >&2; return 1 ;;
  esac
}

seed() {
  local t=$1 dir=fuzz/corpus/$1
  mkdir -p "$dir"
  [ -n "$(ls -A "$dir")" ] && return 0
  echo "== seeding $dir"
  for s in $(seeds "$t"); do cp "$s" "$dir/seed-$(basename "$s")"; done
  if [ "$t" = measurements_text ]; then
    # The yeadon package's `name: value` format, in mm, from soma's example (in cm).
    for m in examples/measurements/*.toml; do
      { echo "# yeadon package measurement file"; echo "measurementconversionfactor: 0.001"
        sed -n 's/^\(L[A-Za-z0-9]*\) = \([0-9.]*\).*/\1 \2/p' "$m" | awk '{ printf "%s: %g\n", $1, $2 * 10 }'
      } > "$dir/seed-$(basename "$m" .toml).txt"
    done
  fi
}

if [ "$cmin" = 1 ]; then
  for t in $targets; do
    echo "== cmin $t"
    (cd fuzz && cargo +nightly fuzz cmin --sanitizer "$sanitizer" --debug-assertions "$t" "corpus/$t" -- -timeout=1 -rss_limit_mb=2048 -use_counters=0 -set_cover_merge=1)
  done
  exit 0
fi

echo "== building the fuzz targets (nightly, sanitizer $sanitizer, debug assertions)"
(cd fuzz && cargo +nightly fuzz build --sanitizer "$sanitizer" --debug-assertions)

table="$(mktemp)"
for t in $targets; do
  seed "$t"
  mkdir -p "fuzz/artifacts/$t"
  before=$(ls "fuzz/artifacts/$t" | grep -cE '^(crash|timeout|oom|leak)-' || true)
  log="fuzz/artifacts/$t.log"
  limit=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit=(-runs="$FUZZ_RUNS")
  [ -n "${FUZZ_KEEP_GOING:-}" ] && limit+=(-fork=1 -ignore_crashes=1)
  what="$seconds s"; [ -n "${FUZZ_RUNS:-}" ] && what="$FUZZ_RUNS runs"
  echo "== fuzzing $t ($what), log $log"
  start=$(date +%s)
  set +e
  (cd fuzz && cargo +nightly fuzz run --sanitizer "$sanitizer" --debug-assertions "$t" "corpus/$t" -- \
     "${limit[@]}" -timeout=1 -rss_limit_mb=2048 -print_final_stats=1) >"$log" 2>&1
  rc=$?
  set -e
  took=$(( $(date +%s) - start ))
  runs=$(sed -n 's/^Done \([0-9]*\) runs.*/\1/p' "$log" | tail -1)
  [ -z "$runs" ] && runs=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\)/\1/p' "$log" | tail -1)
  [ -z "$runs" ] && runs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')  # fork mode, or a crash
  crashes=$(( $(ls "fuzz/artifacts/$t" | grep -cE '^(crash|timeout|oom|leak)-' || true) - before ))
  [ "$rc" != 0 ] && [ "$crashes" = 0 ] && crashes="exit $rc"
  echo "$t ${runs:-?} $took $crashes" >>"$table"
done

echo "== timing the corpus (stable replay test, its slowest input per target)"
timing="$(mktemp)"
cargo test -q -p soma --test fuzz_replay -- --nocapture --test-threads=1 2>&1 | tee "$timing" | grep -E '^(test result|failures)' || true

printf '\n| target | executions | seconds | crashes | corpus files | slowest corpus input |\n|---|---:|---:|---:|---:|---|\n'
while read -r t runs took crashes; do
  slow=$(sed -n "s/^slowest corpus $t: \(.*\)$/\1/p" "$timing" | head -1)
  files=$(ls "fuzz/corpus/$t" | wc -l)
  printf '| %s | %s | %s | %s | %s | %s |\n' "$t" "$runs" "$took" "$crashes" "$files" "${slow:-?}"
done <"$table"
rm -f "$table" "$timing"
