#!/usr/bin/env bash
# ./vigil demo: runs the controller emulator on the reference cell's default program in virtual
# time and prints what happened. (The DDS link work extends this to controller + watchdog.)
#   usage: tests/demo.sh BUILD_DIR
set -euo pipefail
BUILD="${1:-build}"
BIN="$BUILD/bin/vigil-controller"
[[ -x "$BIN" ]] || { echo "demo: $BIN not built (./vigil build)" >&2; exit 1; }
OUT="$(mktemp -d "${TMPDIR:-/tmp}/vigil-demo.XXXXXX")"
trap 'rm -rf "$OUT"' EXIT

echo "== vigil-controller --virtual-time: default program of the reference cell"
"$BIN" --virtual-time --report "$OUT/report.json" --trace "$OUT/trace.csv"
python3 - "$OUT/report.json" "$OUT/trace.csv" <<'PY'
import csv, json, sys
r = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
print(f"   cycles {r['cycles']} ({r['duration_s']:.2f} s controller time, {r['wall_s']:.2f} s wall)")
print(f"   program completed: {r['program_completed']} ({r['instructions_done']}/{r['program_instructions']} instructions)")
print(f"   final mode {r['final_mode']}, stop reason {r['stop_reason']}, heap allocations after init {r['heap_allocations_after_init']}")
print(f"   compute per cycle: p50 {r['compute_us']['p50']:.1f} us, p99 {r['compute_us']['p99']:.1f} us, max {r['compute_us']['max']:.1f} us")
moves, last = [], None
for row in rows:
    key = (row['motion_id'], row['motion_type'])
    if key != last and row['motion_type'] != 'none':
        moves.append((float(row['time_s']), row['motion_type'], row['motion_id']))
    last = key
print(f"   {len(moves)} moves:", ", ".join(f"{t:.1f}s {k} (line {i})" for t, k, i in moves))
top = max(float(x['tool_z_mm']) for x in rows)
print(f"   tool z range {min(float(x['tool_z_mm']) for x in rows):.0f}..{top:.0f} mm, table {float(rows[-1]['q7_deg']):.1f} deg at the end")
PY
