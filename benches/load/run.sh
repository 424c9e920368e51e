#!/usr/bin/env bash
# Bounded loopback load test of the release server.
#
#   benches/load/run.sh
#
# 1. Load: wrk -t2 -c32 for 10 s against POST /v1/ground-track (a 24 h ISS
#    ground track at 120 s). Fails if any request failed or was not 2xx.
# 2. Overload: the server restarted with SATRACK_CONCURRENCY_LIMIT=4 and a 5 s
#    burst from 64 connections. The excess must be shed with 503 + Retry-After,
#    quickly, while the admitted requests still succeed: fails on any other
#    status, any socket error or timeout, no 503 at all, no 2xx at all, a 503
#    without Retry-After, or a 503 p99 over SHED_P99_MAX_MS.
# Then it prints a summary for benches/README.md, with the machine.
#
# All traffic goes to 127.0.0.1 only, and every run is bounded in time (wrk -d,
# under `timeout`). The server is stopped on exit, and must exit 0 on SIGTERM.
#
# Environment (all optional):
#   SATRACK_BIN          binary to test (default target/release/satrack, built
#                        with `cargo build --release --locked` if missing)
#   SATRACK_REBUILD=1    run the cargo build even if the binary exists
#   LOAD_PORT            loopback port (default 18899)
#   LOAD_DURATION        load run, seconds (default 10, at most 120)
#   BURST_DURATION       overload burst, seconds (default 5, at most 60)
#   SHED_P99_MAX_MS      largest acceptable p99 of the 503s (default 100)
#   KEEP_LOGS=1          keep the server logs and wrk output (path printed)
# Needs: wrk built with LuaJIT (Debian's `wrk` package; installed with apt-get
# when missing and running as root), curl.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$ROOT"

HOST=127.0.0.1
PORT="${LOAD_PORT:-18899}"
BASE="http://$HOST:$PORT"
SCRIPT=benches/load/ground_track.lua
BIN="${SATRACK_BIN:-target/release/satrack}"
LOAD_S="${LOAD_DURATION:-10}"
BURST_S="${BURST_DURATION:-5}"
LOAD_S="${LOAD_S%s}"
BURST_S="${BURST_S%s}"
SHED_LIMIT=4
SHED_P99_MAX_MS="${SHED_P99_MAX_MS:-100}"

say() { printf '\n=== %s\n' "$*"; }
fail() {
    printf 'FAIL: %s\n' "$*" >&2
    exit 1
}

# in_range VALUE MIN MAX: VALUE is a whole number from MIN to MAX.
in_range() { [[ "$1" =~ ^[0-9]+$ ]] && (($1 >= $2 && $1 <= $3)); }
in_range "$PORT" 1024 65535 || fail "LOAD_PORT must be 1024-65535"
in_range "$LOAD_S" 1 120 || fail "LOAD_DURATION must be 1-120 s"
in_range "$BURST_S" 1 60 || fail "BURST_DURATION must be 1-60 s"
[[ "$SHED_P99_MAX_MS" =~ ^[0-9]+([.][0-9]+)?$ ]] || fail "SHED_P99_MAX_MS must be a number"

# --- tools -------------------------------------------------------------------

command -v curl >/dev/null 2>&1 || fail "curl is needed"
if ! command -v wrk >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        say "installing wrk (apt-get)"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq wrk >/dev/null
    fi
    command -v wrk >/dev/null 2>&1 || fail "wrk is needed (Debian: apt-get install wrk)"
fi

if [ "${SATRACK_REBUILD:-0}" = 1 ] || [ ! -x "$BIN" ]; then
    say "cargo build --release --locked"
    cargo build --release --locked
fi
[ -x "$BIN" ] || fail "no binary at $BIN"
if [ -z "${SATRACK_BIN:-}" ] && [ -n "$(find src static Cargo.toml Cargo.lock -newer "$BIN" -print -quit 2>/dev/null)" ]; then
    echo "note: sources are newer than $BIN; SATRACK_REBUILD=1 rebuilds it first" >&2
fi

# --- server ------------------------------------------------------------------

work="$(mktemp -d)"
server_pid=""
server_rss_kib=""

cleanup() {
    if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
        kill -TERM "$server_pid" 2>/dev/null || true
        for _ in $(seq 50); do
            kill -0 "$server_pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL "$server_pid" 2>/dev/null || true
        wait "$server_pid" 2>/dev/null || true
    fi
    if [ "${KEEP_LOGS:-0}" = 1 ]; then
        echo "logs kept in $work" >&2
    else
        rm -rf "$work"
    fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# start_server NAME [VAR=value ...]: the server on $HOST:$PORT, ready on /healthz.
start_server() {
    local name="$1"
    shift
    if curl -s -o /dev/null --max-time 1 "$BASE/healthz"; then
        fail "something already answers on $BASE"
    fi
    env SATRACK_LOG_FORMAT=json "$@" "$BIN" --bind "$HOST:$PORT" >"$work/server-$name.log" 2>&1 &
    server_pid=$!
    for _ in $(seq 100); do
        if ! kill -0 "$server_pid" 2>/dev/null; then
            tail -n 20 "$work/server-$name.log" >&2 || true
            fail "the server exited during start-up"
        fi
        if curl -fsS -o /dev/null --max-time 1 "$BASE/healthz" 2>/dev/null; then
            echo "server $name: pid $server_pid on $BASE ${*:-(defaults)}"
            return 0
        fi
        sleep 0.1
    done
    fail "no 200 from $BASE/healthz within 10 s"
}

# stop_server: SIGTERM, which must drain and exit 0 within 15 s.
stop_server() {
    local rc=0
    server_rss_kib="$(awk '/^VmHWM:/ {print $2}' "/proc/$server_pid/status" 2>/dev/null || true)"
    kill -TERM "$server_pid"
    for _ in $(seq 150); do
        kill -0 "$server_pid" 2>/dev/null || break
        sleep 0.1
    done
    if kill -0 "$server_pid" 2>/dev/null; then
        kill -KILL "$server_pid" 2>/dev/null || true
        wait "$server_pid" 2>/dev/null || true
        server_pid=""
        fail "the server did not exit within 15 s of SIGTERM"
    fi
    wait "$server_pid" || rc=$?
    server_pid=""
    [ "$rc" = 0 ] || fail "the server exited $rc on SIGTERM (expected 0)"
    echo "server stopped on SIGTERM: exit 0, peak RSS ${server_rss_kib:-?} KiB"
}

# The request body, taken from the wrk script so both send the same.
body="$(sed -n 's/^local body = \[\[\(.*\)\]\]$/\1/p' "$SCRIPT")"
[ -n "$body" ] || fail "no body found in $SCRIPT"

check_one_request() {
    local code
    code="$(curl -sS -o "$work/one.json" -w '%{http_code}' --max-time 10 \
        -H 'content-type: application/json' --data-binary "$body" "$BASE/v1/ground-track")"
    [ "$code" = 200 ] || fail "POST /v1/ground-track answered $code: $(head -c 400 "$work/one.json")"
    grep -q '"FeatureCollection"' "$work/one.json" || fail "POST /v1/ground-track: not a FeatureCollection"
}

# run_wrk NAME SECONDS WRK-ARGS...: wrk against $BASE, its RESULT line in $result.
result=""
run_wrk() {
    local name="$1" seconds="$2"
    shift 2
    echo "+ wrk $* -d${seconds}s --latency -s $SCRIPT $BASE"
    timeout --kill-after=5 $((seconds + 30)) \
        wrk "$@" -d"${seconds}s" --latency -s "$SCRIPT" "$BASE" "${WRK_SCRIPT_ARGS[@]}" \
        | tee "$work/wrk-$name.txt" || fail "wrk $name failed"
    result="$(grep '^RESULT ' "$work/wrk-$name.txt" || true)"
    [ -n "$result" ] || fail "wrk $name printed no RESULT line (is wrk built with LuaJIT?)"
}
# field NAME: a value from $result.
field() { sed -E "s/.* $1=([^ ]+).*/\1/" <<<" $result"; }

cpu_model="$( (lscpu 2>/dev/null || true) | sed -n 's/^Model name:[[:space:]]*//p' | head -n 1)"
cores="$(nproc)"
mem="$( (free -g 2>/dev/null || true) | awk '/^Mem:/ {print $2 " GiB"}')"
revision="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
if ! git --no-optional-locks diff --quiet HEAD -- src static Cargo.toml Cargo.lock 2>/dev/null; then
    revision="$revision+local changes"
fi
wrk_version="$( (wrk -v 2>&1 || true) | sed -n 's/^wrk \([^ ]*\).*/\1/p' | head -n 1)"

# --- 1. load -----------------------------------------------------------------

say "load: POST /v1/ground-track, wrk -t2 -c32 for ${LOAD_S} s"
start_server load
check_one_request
WRK_SCRIPT_ARGS=()
run_wrk load "$LOAD_S" -t2 -c32
load_result="$result"
stop_server
load_rss_kib="$server_rss_kib"

(($(field requests) > 0)) || fail "load: no requests completed"
(($(field non2xx) == 0)) || fail "load: $(field non2xx) non-2xx responses"
(($(field socket_errors) == 0)) || fail "load: socket errors or timeouts: connect $(field connect), read $(field read), write $(field write), timeout $(field timeout)"
echo "load: OK, all $(field requests) requests 2xx"

# --- 2. overload -------------------------------------------------------------

# One connection per wrk thread, so the script can time 2xx and 503 apart.
say "overload: SATRACK_CONCURRENCY_LIMIT=$SHED_LIMIT, wrk -t64 -c64 for ${BURST_S} s"
start_server overload SATRACK_CONCURRENCY_LIMIT="$SHED_LIMIT"
WRK_SCRIPT_ARGS=(-- per-status)
run_wrk overload "$BURST_S" -t64 -c64
burst_result="$result"

# Still serving afterwards: health and one compute request.
curl -fsS -o /dev/null --max-time 2 "$BASE/healthz" || fail "overload: /healthz failed after the burst"
check_one_request
stop_server
burst_rss_kib="$server_rss_kib"

shed="$(field shed503)"
admitted="$(field ok)"
other=$(($(field non2xx) - shed))
(($(field socket_errors) == 0)) || fail "overload: socket errors or timeouts: connect $(field connect), read $(field read), write $(field write), timeout $(field timeout)"
((other == 0)) || fail "overload: $other responses neither 2xx nor 503 ($(field other5xx) other 5xx)"
((shed > 0)) || fail "overload: no 503 at all; nothing was shed"
((admitted > 0)) || fail "overload: no 2xx at all; the service collapsed instead of shedding"
(($(field shed503_retry_after) == shed)) || fail "overload: $((shed - $(field shed503_retry_after))) 503s without Retry-After"
awk -v p="$(field shed_p99_ms)" -v max="$SHED_P99_MAX_MS" 'BEGIN { exit !(p + 0 <= max + 0) }' ||
    fail "overload: 503 p99 $(field shed_p99_ms) ms is over $SHED_P99_MAX_MS ms"
echo "overload: OK, $shed shed with 503 + Retry-After, $admitted served, no other errors"

# --- summary -----------------------------------------------------------------

result="$load_result"
l_rps="$(field rps)" l_p50="$(field p50_ms)" l_p90="$(field p90_ms)" l_p99="$(field p99_ms)"
l_req="$(field requests)" l_fail=$(($(field non2xx) + $(field socket_errors)))
result="$burst_result"
b_rps="$(field rps)" b_req="$(field requests)" b_secs="$(field seconds)"
b_ok_rps="$(awk -v n="$admitted" -v s="$b_secs" 'BEGIN { printf "%.1f", n / s }')"
b_shed_rps="$(awk -v n="$shed" -v s="$b_secs" 'BEGIN { printf "%.1f", n / s }')"

say "summary"
cat <<EOF
Load test (\`benches/load/run.sh\`, wrk $wrk_version, client and server on the same machine over
127.0.0.1): $cores × ${cpu_model:-unknown CPU}, ${mem:-? GiB}, satrack $revision. The request is
POST /v1/ground-track, the ISS over 24 h at 120 s (721 samples, about 30 KB of GeoJSON).

| run | requests | requests/s | p50 | p90 | p99 | failures |
|---|---|---|---|---|---|---|
| wrk -t2 -c32 -d${LOAD_S}s, default limit (64) | $l_req | $l_rps | $l_p50 ms | $l_p90 ms | $l_p99 ms | $l_fail |

Overload, \`SATRACK_CONCURRENCY_LIMIT=$SHED_LIMIT\`, wrk -t64 -c64 -d${BURST_S}s: $b_req responses ($b_rps/s), no
socket errors or timeouts, no status but 200 and 503.

| answer | count | per s | p50 | p99 |
|---|---|---|---|---|
| 200 (admitted) | $admitted | $b_ok_rps | $(field ok_p50_ms) ms | $(field ok_p99_ms) ms |
| 503 + Retry-After: 1 (shed) | $shed | $b_shed_rps | $(field shed_p50_ms) ms | $(field shed_p99_ms) ms |

Peak server RSS: ${load_rss_kib:-?} KiB under load, ${burst_rss_kib:-?} KiB in the overload run. Both
servers drained and exited 0 on SIGTERM.
EOF
