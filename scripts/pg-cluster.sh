#!/usr/bin/env bash
# A throwaway PostgreSQL cluster for the tests and for schemathesis: Debian's server binaries
# (package `postgresql`, /usr/lib/postgresql/<version>/bin), initdb into a fresh temporary
# directory, trust authentication on loopback only, a free port. Nothing outside the directory
# is touched, so it never meets a system cluster.
#
#   eval "$(scripts/pg-cluster.sh start)"   # exports ELBOW_EFFORT_TEST_DATABASE_URL, PG_CLUSTER_DIR
#   scripts/pg-cluster.sh createdb NAME     # prints the URL of a new, empty database NAME
#   scripts/pg-cluster.sh pause DIR | resume DIR   # stop / start the server, same port and data
#   scripts/pg-cluster.sh stop "$PG_CLUSTER_DIR"
#
# PostgreSQL refuses to run as root, so as root the cluster belongs to the `postgres` user
# (created by the package) and every server command runs through `runuser`.
# ELBOW_EFFORT_PG_BIN overrides the binaries' directory. Fails (non-zero) if it cannot start.
set -euo pipefail

pg_bin() {
    if [[ -n "${ELBOW_EFFORT_PG_BIN:-}" ]]; then
        echo "$ELBOW_EFFORT_PG_BIN"
        return
    fi
    local newest
    newest="$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1)"
    if [[ -z "$newest" || ! -x "$newest/initdb" ]]; then
        echo "pg-cluster: no PostgreSQL server binaries under /usr/lib/postgresql (apt-get install postgresql)" >&2
        exit 1
    fi
    echo "$newest"
}

as_owner() {
    if [[ "$(id -u)" -eq 0 ]]; then
        runuser -u postgres -- "$@"
    else
        "$@"
    fi
}

free_port() {
    python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

start() {
    local bin dir port
    bin="$(pg_bin)"
    dir="$(mktemp -d "${TMPDIR:-/tmp}/elbow-pg.XXXXXX")"
    if [[ "$(id -u)" -eq 0 ]]; then
        chown postgres: "$dir"
    fi
    as_owner "$bin/initdb" -D "$dir/data" -U elbow -A trust --no-sync -E UTF8 >"$dir/initdb.log" 2>&1 || {
        cat "$dir/initdb.log" >&2
        exit 1
    }
    port="$(free_port)"
    echo "$port" >"$dir/port"
    resume "$dir"
    echo "export PG_CLUSTER_DIR='$dir'"
    echo "export ELBOW_EFFORT_PG_BIN='$bin'"
    echo "export ELBOW_EFFORT_TEST_DATABASE_URL='postgres://elbow@127.0.0.1:$port/postgres'"
}

resume() {
    local dir="$1" bin port
    bin="$(pg_bin)"
    port="$(cat "$dir/port")"
    # fsync off: a test cluster never needs to survive a power cut, and it keeps CI quick.
    as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 \
        -o "-p $port -k $dir -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=300" \
        start >&2 || {
        cat "$dir/server.log" >&2
        exit 1
    }
}

pause() {
    as_owner "$(pg_bin)/pg_ctl" -D "$1/data" -m fast -w stop >&2
}

createdb() {
    local name="$1" url="${ELBOW_EFFORT_TEST_DATABASE_URL:?start the cluster first}"
    "$(pg_bin)/psql" -q -v ON_ERROR_STOP=1 "$url" -c "CREATE DATABASE $name" >&2
    echo "${url%/*}/$name"
}

stop() {
    local dir="$1" bin
    bin="$(pg_bin)"
    if [[ -d "$dir/data" ]]; then
        as_owner "$bin/pg_ctl" -D "$dir/data" -m fast -w stop >&2 || true
    fi
    rm -rf "$dir"
}

case "${1:-}" in
start) start ;;
createdb) createdb "${2:?a database name}" ;;
pause) pause "${2:?the cluster directory}" ;;
resume) resume "${2:?the cluster directory}" ;;
stop) stop "${2:?the cluster directory}" ;;
*)
    echo "usage: $0 start | createdb NAME | stop DIR" >&2
    exit 2
    ;;
esac
