#!/usr/bin/env bash
# Round trip between vigil-controller and vigil-watchdog (heartbeat echo, docs/link.md) beside
# raw Cyclone DDS ping/pong (ddsperf) on the same loopback configuration, in the same run.
# Writes a JSON object {rtt_us, ddsperf_rtt_us, ddsperf_rtt_us_saturated, ...} to OUT_JSON.
#   usage: tests/bench/link_rtt.sh BUILD_DIR OUT_JSON [SECONDS]
set -euo pipefail
BUILD="${1:?usage: link_rtt.sh BUILD_DIR OUT_JSON [SECONDS]}"
OUT="${2:?usage: link_rtt.sh BUILD_DIR OUT_JSON [SECONDS]}"
SECS="${3:-10}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
CONFIG="$ROOT/common/wire/cyclonedds-loopback.xml"
TMP="$(mktemp -d "${TMPDIR:-/tmp}/vigil-linkbench.XXXXXX")"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done; rm -rf "$TMP"; }
trap cleanup EXIT
log() { printf '[bench/link] %s\n' "$*" >&2; }
command -v ddsperf >/dev/null || { log "ddsperf missing (Debian package cyclonedds-tools)"; exit 1; }

log "vigil-controller + vigil-watchdog, ${SECS} s, domain 91 (built-in loopback config)"
env -u CYCLONEDDS_URI "$BUILD/bin/vigil-controller" --domain 91 --duration "$((SECS + 2))" --rt-priority 0 \
  --report "$TMP/c.json" >"$TMP/c.log" 2>&1 &
pids+=($!)
sleep 0.3
env -u CYCLONEDDS_URI "$BUILD/bin/vigil-watchdog" --domain 91 --duration "$SECS" --quiet --report "$TMP/w.json" \
  >"$TMP/w.log" 2>&1
wait "${pids[0]}" || true

log "ddsperf ping 31 Hz / pong, ${SECS} s, domain 92, CYCLONEDDS_URI=$CONFIG"
export CYCLONEDDS_URI="file://$CONFIG"
ddsperf -i 92 -D "$((SECS + 3))" pong >"$TMP/pong.txt" 2>&1 &
pids+=($!)
sleep 0.5
ddsperf -i 92 -D "$SECS" ping 31Hz >"$TMP/ping.txt" 2>&1 || true
log "ddsperf ping back-to-back / pong, 3 s, domain 93"
ddsperf -i 93 -D 5 pong >"$TMP/pong2.txt" 2>&1 &
pids+=($!)
sleep 0.5
ddsperf -i 93 -D 3 ping >"$TMP/ping2.txt" 2>&1 || true
unset CYCLONEDDS_URI

python3 - "$TMP/w.json" "$TMP/c.json" "$TMP/ping.txt" "$TMP/ping2.txt" "$OUT" "$SECS" <<'PY'
import json, re, sys
w = json.load(open(sys.argv[1]))
c = json.load(open(sys.argv[2]))
def ddsperf(path):
    # ddsperf prints one summary per second: "... 50% Xus 90% Yus 99% Zus max Mus cnt N".
    rows = []
    for line in open(path):
        m = re.search(r"mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us max ([\d.]+)us cnt (\d+)", line)
        if m:
            rows.append([float(x) for x in m.groups()])
    if not rows:
        return None
    n = sum(r[6] for r in rows)
    med = sorted(rows, key=lambda r: r[2])
    acc, p50 = 0, med[-1][2]
    for r in med:  # count-weighted median of the per-second medians
        acc += r[6]
        if acc >= n / 2:
            p50 = r[2]
            break
    return {"p50": p50, "p99": max(r[4] for r in rows), "max": max(r[5] for r in rows),
            "mean": sum(r[0] * r[6] for r in rows) / n, "count": int(n),
            "method": "ddsperf 1 s summaries: count-weighted median of medians, worst p99, max"}
out = {
    "rtt_us": w["rtt_us"],
    "ddsperf_rtt_us": ddsperf(sys.argv[3]),
    "ddsperf_rtt_us_saturated": ddsperf(sys.argv[4]),
    "link_bench": {
        "seconds": float(sys.argv[6]),
        "ours": "vigil-watchdog heartbeat -> vigil-controller (listener ring, firmware cycle) -> state echo; controller hold subtracted",
        "ddsperf_rate": "ping at 31 Hz (the heartbeat rate), pong replies from its listener",
        "states_received": w["states_received"], "states_lost": w["states_lost"],
        "controller_heap_allocations_after_init": c.get("heap_allocations_after_init"),
        "controller_wake_latency_us": c.get("wake_latency_us"),
    },
}
json.dump(out, open(sys.argv[5], "w"), indent=2)
print(f"[bench/link] ours  rtt us: p50 {out['rtt_us']['p50']:.0f} p99 {out['rtt_us']['p99']:.0f} max {out['rtt_us']['max']:.0f} (n={out['rtt_us']['count']})", file=sys.stderr)
for k in ("ddsperf_rtt_us", "ddsperf_rtt_us_saturated"):
    d = out[k]
    if d:
        print(f"[bench/link] {k}: p50 {d['p50']:.0f} p99 {d['p99']:.0f} max {d['max']:.0f} (n={d['count']})", file=sys.stderr)
PY
