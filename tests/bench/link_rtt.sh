#!/usr/bin/env bash
# Round trip between vigil-controller and vigil-watchdog (heartbeat echo, docs/link.md) beside
# raw Cyclone DDS ping/pong (ddsperf) on the same loopback configuration, in the same run; both
# with DDS Security encrypting, signing, and off (docs/security.md).
# Writes a JSON object {rtt_us, ddsperf_rtt_us, ddsperf_rtt_us_saturated, security, ...} to OUT_JSON.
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

# DDS Security (docs/security.md): the pair runs three times, in one bench run: encrypted (the
# default governance), signed only (governance-sign.p7s), and --insecure.
SEC="${VIGIL_SECURITY_DIR:-$BUILD/security}"
[[ -s "$SEC/governance-sign.p7s" ]] || { log "no development PKI in $SEC (./vigil build makes it)"; exit 1; }
mkdir -p "$TMP/sec-sign"
cp -p "$SEC"/*.pem "$SEC"/*.key "$SEC"/*.p7s "$TMP/sec-sign/"
cp -p "$SEC/governance-sign.p7s" "$TMP/sec-sign/governance.p7s"
mkdir -p "$TMP/sec-encrypt"
cp -p "$SEC"/*.pem "$SEC"/*.key "$SEC"/*.p7s "$TMP/sec-encrypt/"
cp -p "$SEC/governance-encrypt.p7s" "$TMP/sec-encrypt/governance.p7s"

run_pair() {  # MODE DOMAIN SECURITY_ARGS...
  local mode="$1" dom="$2"; shift 2
  log "vigil-controller + vigil-watchdog ($mode), ${SECS} s, domain $dom (built-in loopback config)"
  env -u CYCLONEDDS_URI "$BUILD/bin/vigil-controller" --domain "$dom" --duration "$((SECS + 2))" \
    --report "$TMP/c-$mode.json" "$@" >"$TMP/c-$mode.log" 2>&1 &
  local cpid=$!
  pids+=("$cpid")
  sleep 0.3
  env -u CYCLONEDDS_URI "$BUILD/bin/vigil-watchdog" --domain "$dom" --duration "$SECS" --quiet \
    --report "$TMP/w-$mode.json" "$@" >"$TMP/w-$mode.log" 2>&1 || { log "watchdog ($mode) failed:"; cat "$TMP/w-$mode.log" >&2; }
  wait "$cpid" || { log "controller ($mode) failed:"; cat "$TMP/c-$mode.log" >&2; }
}
run_pair encrypt 91 --security "$TMP/sec-encrypt"
run_pair sign 94 --security "$TMP/sec-sign"
run_pair insecure 95 --insecure

# ddsperf with the same security set-up: a <Security> element in its CYCLONEDDS_URI, identity
# "bench" (permissions: ddsperf's topics only).
PLUGINS="$(dirname "$(find /usr/lib -name libdds_security_auth.so -print -quit 2>/dev/null)")"
secure_config() {  # GOVERNANCE_DIR OUT
  local d="$1" lib="$PLUGINS/libdds_security"
  sed "s|<Domain id=\"any\">|<Domain id=\"any\"><Security>\
<Authentication><Library path=\"${lib}_auth.so\" initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\"/>\
<IdentityCA>file:$d/ca.pem</IdentityCA><IdentityCertificate>file:$d/bench.pem</IdentityCertificate>\
<PrivateKey>file:$d/bench.key</PrivateKey></Authentication>\
<Cryptographic><Library path=\"${lib}_crypto.so\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/></Cryptographic>\
<AccessControl><Library path=\"${lib}_ac.so\" initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/>\
<PermissionsCA>file:$d/ca.pem</PermissionsCA><Governance>file:$d/governance.p7s</Governance>\
<Permissions>file:$d/permissions.p7s</Permissions></AccessControl></Security>|" "$CONFIG" >"$2"
}
secure_config "$TMP/sec-encrypt" "$TMP/dds-encrypt.xml"
secure_config "$TMP/sec-sign" "$TMP/dds-sign.xml"

# ddsperf gets the scheduling our pair runs with (the shipped defaults): pong (the controller's
# side) SCHED_FIFO 79 like the controller's DDS threads, ping (the watchdog's) SCHED_FIFO 70.
# Where chrt is not permitted both sides run with the default scheduler (said in the JSON).
if chrt -f 1 true 2>/dev/null; then
  PONG_SCHED=(chrt -f 79) PING_SCHED=(chrt -f 70) DDSPERF_SCHED="SCHED_FIFO pong 79 / ping 70"
else
  PONG_SCHED=() PING_SCHED=() DDSPERF_SCHED="default scheduler (chrt not permitted)"
fi
run_ddsperf() {  # NAME DOMAIN CONFIG
  log "ddsperf ping 31 Hz / pong ($1), ${SECS} s, domain $2, $DDSPERF_SCHED, CYCLONEDDS_URI=$3"
  CYCLONEDDS_URI="file://$3" "${PONG_SCHED[@]}" ddsperf -i "$2" -D "$((SECS + 3))" pong >"$TMP/pong-$1.txt" 2>&1 &
  pids+=($!)
  sleep 0.5
  CYCLONEDDS_URI="file://$3" "${PING_SCHED[@]}" ddsperf -i "$2" -D "$SECS" ping 31Hz >"$TMP/ping-$1.txt" 2>&1 || true
}
run_ddsperf insecure 92 "$CONFIG"
run_ddsperf encrypt 96 "$TMP/dds-encrypt.xml"
run_ddsperf sign 97 "$TMP/dds-sign.xml"
log "ddsperf ping back-to-back / pong, 3 s, domain 93"
CYCLONEDDS_URI="file://$CONFIG" ddsperf -i 93 -D 5 pong >"$TMP/pong2.txt" 2>&1 &
pids+=($!)
sleep 0.5
CYCLONEDDS_URI="file://$CONFIG" ddsperf -i 93 -D 3 ping >"$TMP/ping2.txt" 2>&1 || true

python3 - "$TMP" "$OUT" "$SECS" "$DDSPERF_SCHED" <<'PY'
import json, os, re, sys
tmp = sys.argv[1]
def load(name):
    try:
        return json.load(open(os.path.join(tmp, name)))
    except (OSError, ValueError):
        return {}
w = load("w-encrypt.json")
c = load("c-encrypt.json")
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
    # p99 over the whole run: at 31 Hz a second's p99 is its maximum, so the worst second's p99
    # is the run's maximum. The k-th largest of the per-second maxima (k = 1 % of the samples,
    # plus one) is k distinct samples, so the run's p99 is at least that: a lower bound for the
    # peer, which can only make our ratio look worse.
    maxima = sorted((r[5] for r in rows), reverse=True)
    k = min(len(maxima), int(0.01 * n) + 1)
    return {"p50": p50, "p99": maxima[k - 1], "p99_worst_second": max(r[4] for r in rows),
            "max": maxima[0], "mean": sum(r[0] * r[6] for r in rows) / n, "count": int(n),
            "method": "ddsperf 1 s summaries: count-weighted median of medians; p99 = a lower "
                      "bound (the k-th largest per-second maximum, k = 1 % of the samples + 1)"}
def mode(m):
    wm, cm = load(f"w-{m}.json"), load(f"c-{m}.json")
    return {"rtt_us": wm.get("rtt_us"), "discovery_ms": wm.get("discovery_ms"),
            "states_received": wm.get("states_received"), "states_lost": wm.get("states_lost"),
            "controller_compute_us": cm.get("compute_us"), "controller_wake_latency_us": cm.get("wake_latency_us"),
            "controller_overruns": cm.get("overruns"),
            "rtt_hops_us": wm.get("rtt_hops_us"),
            "controller_state_handoff_us": cm.get("link", {}).get("state_handoff_us"),
            "controller_state_write_us": cm.get("link", {}).get("state_write_us"),
            "ddsperf_rtt_us": ddsperf(os.path.join(tmp, f"ping-{m}.txt"))}
def versus(r):  # issue 15: p50 and p99 each within 2x of ddsperf, same run and security
    ours, peer = r.get("rtt_us"), r.get("ddsperf_rtt_us")
    if not ours or not peer or not peer["p50"] or not peer["p99"]:
        return None
    q = {k: ours[k] / peer[k] for k in ("p50", "p99")}
    return {"p50": q["p50"], "p99": q["p99"], "target": 2.0, "met": q["p50"] <= 2 and q["p99"] <= 2}
out = {
    "rtt_us": w.get("rtt_us"),
    "ddsperf_rtt_us": ddsperf(os.path.join(tmp, "ping-encrypt.txt")),  # same security as rtt_us
    "ddsperf_rtt_us_saturated": ddsperf(os.path.join(tmp, "ping2.txt")),
    "security": {
        "note": "same run; encrypt = default governance (docs/security.md), sign = governance-sign.p7s, "
                "insecure = --insecure. discovery_ms: watchdog start to its first state / first heartbeat echo",
        "encrypt": mode("encrypt"), "sign": mode("sign"), "insecure": mode("insecure"),
        "ddsperf_scheduling": sys.argv[4],
    },
    "link_bench": {
        "seconds": float(sys.argv[3]),
        "ours": "vigil-watchdog heartbeat -> vigil-controller (listener ring, firmware cycle) -> state echo; controller hold subtracted",
        "ddsperf_rate": "ping at 31 Hz (the heartbeat rate), pong replies from its listener",
        "states_received": w.get("states_received"), "states_lost": w.get("states_lost"),
        "controller_heap_allocations_after_init": c.get("heap_allocations_after_init"),
        "controller_wake_latency_us": c.get("wake_latency_us"),
    },
}
for m in ("encrypt", "sign", "insecure"):
    out["security"][m]["ratio_vs_ddsperf"] = versus(out["security"][m])
json.dump(out, open(sys.argv[2], "w"), indent=2)
for m in ("encrypt", "sign", "insecure"):
    r = out["security"][m]
    if r["rtt_us"]:
        d = r["discovery_ms"] or {}
        cu = r["controller_compute_us"] or {}
        print(f"[bench/link] ours ({m:8s}) rtt us: p50 {r['rtt_us']['p50']:.0f} p99 {r['rtt_us']['p99']:.0f} "
              f"max {r['rtt_us']['max']:.0f} (n={r['rtt_us']['count']}); first state {d.get('first_state')} ms, "
              f"first echo {d.get('first_echo')} ms; controller compute {json.dumps(cu)}", file=sys.stderr)
    if r["ddsperf_rtt_us"]:
        dp = r["ddsperf_rtt_us"]
        print(f"[bench/link] ddsperf ({m:8s}) rtt us: p50 {dp['p50']:.0f} p99 {dp['p99']:.0f} max {dp['max']:.0f}", file=sys.stderr)
    if r["rtt_hops_us"]:
        h = r["rtt_hops_us"]
        print(f"[bench/link] hops    ({m:8s}) p50/p99 us: heartbeat in {h['heartbeat_in']['p50']:.0f}/{h['heartbeat_in']['p99']:.0f}, "
              f"state out {h['state_out']['p50']:.0f}/{h['state_out']['p99']:.0f} (of it the writer hand-off "
              f"{(r['controller_state_handoff_us'] or {}).get('p50', 0):.0f}/{(r['controller_state_handoff_us'] or {}).get('p99', 0):.0f}), "
              f"watchdog wake {h['watchdog_wake']['p50']:.0f}/{h['watchdog_wake']['p99']:.0f}", file=sys.stderr)
    if r["ratio_vs_ddsperf"]:
        q = r["ratio_vs_ddsperf"]
        print(f"[bench/link] ours / ddsperf ({m}): p50 {q['p50']:.1f}x p99 {q['p99']:.1f}x (target 2x: {'met' if q['met'] else 'not met'})", file=sys.stderr)
for k in ("ddsperf_rtt_us", "ddsperf_rtt_us_saturated"):
    d = out[k]
    if d:
        print(f"[bench/link] {k}: p50 {d['p50']:.0f} p99 {d['p99']:.0f} max {d['max']:.0f} (n={d['count']})", file=sys.stderr)
PY
