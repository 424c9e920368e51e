#!/usr/bin/env bash
# End-to-end test of the map page: installs what it needs, builds and starts
# satrack on 127.0.0.1:${SATRACK_PORT:-18181}, runs e2e.mjs, stops the server.
# Run from anywhere, e.g. `bash tests/browser/run.sh` from the repository root.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
PORT="${SATRACK_PORT:-18181}"
BIND="127.0.0.1:$PORT"
export SATRACK_URL="http://$BIND"
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
ARTIFACTS="$ROOT/tests/artifacts"
mkdir -p "$ARTIFACTS"

# (a) the browser: Debian's chromium
if [ ! -x "$CHROMIUM" ]; then
  if [ "$CHROMIUM" != /usr/bin/chromium ]; then
    echo "run.sh: CHROMIUM=$CHROMIUM is not an executable" >&2
    exit 2
  fi
  echo "run.sh: installing chromium with apt-get" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends chromium
fi

# (b) the test's one dependency, from the lock file
if [ ! -d "$HERE/node_modules/playwright-core" ]; then
  echo "run.sh: npm ci in tests/browser" >&2
  (cd "$HERE" && npm ci --no-audit --no-fund)
fi

# (c) build and start the service
(cd "$ROOT" && cargo build --bin satrack)
BIN="$ROOT/target/debug/satrack"

healthy() {
  node -e "fetch(process.argv[1]).then((r) => process.exit(r.ok ? 0 : 1), () => process.exit(1))" "$SATRACK_URL/healthz"
}

if healthy; then
  echo "run.sh: something already answers on $BIND; stop it or set SATRACK_PORT" >&2
  exit 2
fi

LOG="$ARTIFACTS/satrack.log"
"$BIN" --bind "$BIND" >"$LOG" 2>&1 &
SERVER_PID=$!
stop_server() {
  if kill -0 "$SERVER_PID" 2>/dev/null; then
    kill "$SERVER_PID" 2>/dev/null || true
    wait "$SERVER_PID" 2>/dev/null || true
  fi
}
trap stop_server EXIT INT TERM

for _ in $(seq 1 100); do
  if healthy; then break; fi
  if ! kill -0 "$SERVER_PID" 2>/dev/null; then
    echo "run.sh: satrack exited before it answered /healthz; its log:" >&2
    tail -n 40 "$LOG" >&2 || true
    exit 2
  fi
  sleep 0.2
done
if ! healthy; then
  echo "run.sh: satrack did not answer $SATRACK_URL/healthz within 20 s" >&2
  exit 2
fi

# (d) the test
set +e
node "$HERE/e2e.mjs"
CODE=$?
set -e

# (e) the trap stops the server
exit "$CODE"
