#!/usr/bin/env bash
# Runs every Google Benchmark binary named bench_* (all of <build>/bin, or those named on the
# command line), writes each JSON to <build>/bench/, and merges them into OUT_JSON.
#   usage: tests/bench/run.sh BUILD_DIR OUT_JSON [bench_name_or_path ...]
#   env:   VIGIL_BENCH_QUICK=1   fewer configurations/iterations (smoke run, not the figures)
#          VIGIL_BENCH_FILTER=RE passed to --benchmark_filter
set -euo pipefail

BUILD="${1:?usage: run.sh BUILD_DIR OUT_JSON [bench ...]}"
OUT="${2:?usage: run.sh BUILD_DIR OUT_JSON [bench ...]}"
shift 2
BENCH_DIR="$BUILD/bench"
mkdir -p "$BENCH_DIR"
log() { printf '[bench] %s\n' "$*" >&2; }

bins=()
if (($# > 0)); then
  for b in "$@"; do
    [[ "$b" == */* ]] || b="$BUILD/bin/$b"
    bins+=("$b")
  done
else
  for b in "$BUILD"/bin/bench_*; do
    [[ -x "$b" && -f "$b" ]] && bins+=("$b")
  done
fi
if ((${#bins[@]} == 0)); then
  log "no bench_* binaries in $BUILD/bin (configure with -DVIGIL_BUILD_BENCH=ON and build)"
  exit 1
fi
merge="$BUILD/bin/vigil-bench-merge"
[[ -x "$merge" ]] || { log "missing $merge (build target vigil-bench-merge)"; exit 1; }

args=(--benchmark_counters_tabular=true)
[[ -n "${VIGIL_BENCH_FILTER:-}" ]] && args+=("--benchmark_filter=${VIGIL_BENCH_FILTER}")
jsons=()
for b in "${bins[@]}"; do
  [[ -x "$b" ]] || { log "not an executable: $b"; exit 1; }
  name="$(basename "$b")"
  log "running $name${VIGIL_BENCH_QUICK:+ (quick mode)}"
  "$b" "${args[@]}" --benchmark_out="$BENCH_DIR/$name.json" --benchmark_out_format=json
  jsons+=("$BENCH_DIR/$name.json")
done
"$merge" "$OUT" "${jsons[@]}"
# Link round trip (the two processes beside ddsperf, docs/link.md): adds rtt_us, ddsperf_rtt_us.
link_sh="$(dirname "${BASH_SOURCE[0]}")/link_rtt.sh"
if [[ -x "$link_sh" && -x "$BUILD/bin/vigil-watchdog" && -x "$BUILD/bin/vigil-controller" ]]; then
  "$link_sh" "$BUILD" "$BENCH_DIR/link_rtt.json" "${VIGIL_BENCH_QUICK:+3}"
  python3 -c 'import json,sys; o=json.load(open(sys.argv[1])); o.update(json.load(open(sys.argv[2]))); json.dump(o,open(sys.argv[1],"w"),indent=2)' \
    "$OUT" "$BENCH_DIR/link_rtt.json"
fi
log "wrote $OUT"
