# Sourced by the scripts in this folder: starts a release `elbow-effort serve` on a free loopback
# port with its own temporary data dir, waits until /readyz answers 200, and stops it (and removes
# the data dir) when the calling script exits, whether it succeeds or fails.
#
#   source scripts/lib-server.sh
#   start_server target/release/elbow-effort [extra serve flags…]
#   curl "$BASE_URL/healthz"
#
# Port 0 lets the kernel pick the port, which the server logs; reading it back from the log avoids
# the race of probing for a free port first and binding it later.

SERVER_PID=""
SERVER_DIR=""
BASE_URL=""

stop_server() {
    local status=$?
    if [[ $status -ne 0 && -n "$SERVER_DIR" && -f "$SERVER_DIR/server.log" ]]; then
        echo "-- last lines of the server log (exit status $status):" >&2
        tail -n 40 "$SERVER_DIR/server.log" >&2
    fi
    if [[ -n "$SERVER_PID" ]] && kill -0 "$SERVER_PID" 2>/dev/null; then
        kill -TERM "$SERVER_PID" 2>/dev/null || true
        # Graceful shutdown is quick with nothing in flight; do not hang on a stuck server.
        for _ in $(seq 50); do
            kill -0 "$SERVER_PID" 2>/dev/null || break
            sleep 0.1
        done
        kill -KILL "$SERVER_PID" 2>/dev/null || true
        wait "$SERVER_PID" 2>/dev/null || true
    fi
    SERVER_PID=""
    if [[ -n "$SERVER_DIR" ]]; then
        rm -rf "$SERVER_DIR"
        SERVER_DIR=""
    fi
}

start_server() {
    local bin="$1"
    shift
    if [[ ! -x "$bin" ]]; then
        echo "error: no server binary at $bin" >&2
        return 1
    fi
    SERVER_DIR="$(mktemp -d -t elbow-effort-server.XXXXXX)"
    trap stop_server EXIT
    # The trap above runs on exit; a signal must become an exit for it to run.
    trap 'exit 130' INT
    trap 'exit 143' TERM
    "$bin" serve --bind 127.0.0.1 --port 0 --data-dir "$SERVER_DIR/data" \
        --log-format text "$@" >"$SERVER_DIR/server.log" 2>&1 &
    SERVER_PID=$!
    local address=""
    for _ in $(seq 300); do
        if ! kill -0 "$SERVER_PID" 2>/dev/null; then
            echo "error: the server exited during start-up:" >&2
            cat "$SERVER_DIR/server.log" >&2
            return 1
        fi
        if [[ -z "$address" ]]; then
            address="$(grep -o 'listening on http://127\.0\.0\.1:[0-9]*' "$SERVER_DIR/server.log" \
                | head -n 1 | sed 's|listening on ||')" || true
        fi
        if [[ -n "$address" ]] \
            && [[ "$(curl -s -o /dev/null -w '%{http_code}' "$address/readyz")" == "200" ]]; then
            BASE_URL="$address"
            echo "server ready at $BASE_URL (pid $SERVER_PID, log $SERVER_DIR/server.log)"
            return 0
        fi
        sleep 0.1
    done
    echo "error: the server was not ready within 30 s:" >&2
    cat "$SERVER_DIR/server.log" >&2
    return 1
}
