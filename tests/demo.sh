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

# ---- Two processes over DDS (docs/link.md): controller + watchdog, a short injected outage ----
# The injected outage needs the harness build of the watchdog (link impairment, docs/link.md).
WD="$BUILD/bin/vigil-watchdog-impaired"
[[ -x "$WD" ]] || { echo "demo: $WD not built (./vigil build)" >&2; exit 1; }
DOMAIN="${VIGIL_DEMO_DOMAIN:-90}"
echo
echo "== vigil-controller + vigil-watchdog over Cyclone DDS (loopback only, domain $DOMAIN)"
echo "   default program, 9 s; the watchdog's link drops everything from 3.0 s to 3.6 s"
pids=()
trap 'for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done; rm -rf "$OUT"' EXIT
env -u CYCLONEDDS_URI "$BIN" --domain "$DOMAIN" --duration 9 --rt-priority 0 \
  --report "$OUT/c.json" --trace "$OUT/c.csv" >"$OUT/c.log" 2>&1 &
pids+=($!)
sleep 0.3
env -u CYCLONEDDS_URI "$WD" --domain "$DOMAIN" --duration 10 --link-outage 3.0:0.6 \
  --report "$OUT/w.json" --status-interval 1 2>"$OUT/w.log" &
pids+=($!)
# The live viewer beside them (docs/tools/vigil-view.md): read-only, on 127.0.0.1.
VIEW="$BUILD/bin/vigil-view"
PORT="${VIGIL_DEMO_PORT:-8031}"
if [[ -x "$VIEW" ]]; then
  env -u CYCLONEDDS_URI "$VIEW" --domain "$DOMAIN" --port "$PORT" --duration 11 >"$OUT/v.out" 2>"$OUT/v.log" &
  pids+=($!)
  for _ in $(seq 50); do grep -q "serving" "$OUT/v.out" 2>/dev/null && break; sleep 0.1; done
  if grep -q "serving" "$OUT/v.out"; then
    echo "   viewer: $(sed -n 's/^vigil-view: serving //p' "$OUT/v.out") (open it in a browser while the demo runs)"
  else
    echo "   viewer: did not start:"; cat "$OUT/v.log"
  fi
fi
wait "${pids[0]}" || { echo "demo: vigil-controller failed:"; cat "$OUT/c.log"; exit 1; }
kill -TERM "${pids[1]}" 2>/dev/null || true
wait "${pids[1]}" || true
python3 - "$OUT/c.json" "$OUT/c.csv" "$OUT/w.json" <<'PY'
import csv, json, sys
c = json.load(open(sys.argv[1])); w = json.load(open(sys.argv[3]))
rows = list(csv.DictReader(open(sys.argv[2])))
t = lambda r: float(r['time_s'])
age = c['heartbeat_age_ms']
print(f"   link: {c.get('link', {}).get('dds_config', '?')}")
sec = c.get('link', {}).get('security', {})
print(f"   DDS Security: {sec.get('mode', '?')}" + (f" (role {sec.get('role')}, {sec.get('dir')}; docs/security.md)" if sec.get('mode') == 'secure' else f" -- {sec.get('warning', '')}"))
if w.get('discovery_ms'):
    print(f"   discovery: first state {w['discovery_ms']['first_state']:.0f} ms after the watchdog's start")
print(f"   heartbeats: {w['heartbeats_sent']} sent, {c['heartbeats_received']} received; age p50 {age['p50']:.0f} ms, p99 {age['p99']:.0f} ms, max {age['max']:.0f} ms")
print(f"   states: {w['states_received']} received by the watchdog, {w['states_lost']} lost")
print(f"   round trip: p50 {w['rtt_us']['p50']:.0f} us, p99 {w['rtt_us']['p99']:.0f} us, max {w['rtt_us']['max']:.0f} us ({w['rtt_us']['count']} echoes)")
first_ok = next((i for i, r in enumerate(rows) if r['supervision'] == 'ok'), None)
events, prev = [], None
for r in rows[first_ok or 0:]:
    s = r['supervision']
    if s != prev:
        events.append((t(r), s, float(r['monitor_eff_pct']), float(r['heartbeat_age_ms'])))
    prev = s
for ts, s, eff, a in events:
    what = {'ok': 'heartbeats on time', 'late': 'heartbeat late: slowing down', 'lost': 'heartbeat lost: controlled stop'}.get(s, s)
    print(f"   {ts:6.2f} s  {what:34s} (monitor speed {eff:5.1f} %, heartbeat age {a:5.0f} ms)")
lost = next((i for i, r in enumerate(rows) if r['supervision'] == 'lost'), None)
if lost is not None:
    still = next((t(r) for r in rows[lost:] if r['moving'] == '0'), None)
    back = next((i for i in range(lost, len(rows)) if rows[i]['supervision'] == 'ok'), None)
    full = next((t(rows[i]) for i in range(back, len(rows)) if float(rows[i]['heartbeat_scale']) > 0.999), None) if back else None
    moving = next((t(rows[i]) for i in range(back, len(rows)) if rows[i]['moving'] == '1'), None) if back else None
    print(f"   stop: {c['stop_reason']}, last heartbeat to standstill {c['heartbeat_loss_to_standstill_ms']:.0f} ms" + (f" (standstill at {still:.2f} s)" if still else ""))
    if back is not None:
        print(f"   recovery: heartbeats back at {t(rows[back]):.2f} s, moving again at {moving:.2f} s, full speed at {full:.2f} s" if moving and full else f"   recovery: heartbeats back at {t(rows[back]):.2f} s")
print(f"   degradations {c['degradations']}, program {c['instructions_done']}/{c['program_instructions']} instructions, heap allocations after init {c['heap_allocations_after_init']}")
PY
