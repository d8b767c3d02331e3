#!/usr/bin/env bash
# API fuzzing: runs schemathesis against a live release server, from the OpenAPI document the
# server itself serves (the same text as the committed openapi.yaml, which a test checks), with
# every check on. Generic over the document: routes added to it are fuzzed with no change here.
#
#   scripts/schemathesis.sh [path/to/elbow-effort [extra serve flags…]]
#
# Extra flags go to `serve`: `--database-url postgres://…` fuzzes a server on the shared
# PostgreSQL job store instead of its own SQLite file (.ci/run does both).
# The binary defaults to target/release/elbow-effort, the one `cargo test --release --locked`
# leaves behind; this script never builds, so CI compiles once. Exits non-zero on any failure.
# For a local investigation: SCHEMATHESIS_SEED, SCHEMATHESIS_MAX_EXAMPLES, and
# SCHEMATHESIS_EXTRA (more `st run` flags, e.g. --continue-on-failure).
set -euo pipefail
cd "$(dirname "$0")/.."

BIN="${1:-target/release/elbow-effort}"
shift || true
# Pinned: a new schemathesis release brings new checks, which should arrive in a commit of
# ours, not by surprise in CI.
SCHEMATHESIS_VERSION="4.32.5"
SEED="${SCHEMATHESIS_SEED:-20260101}"
# Per operation and phase. 300 keeps the whole run near half a minute on 2 cores; 1000 (two
# minutes) passed with other seeds too when this was set.
MAX_EXAMPLES="${SCHEMATHESIS_MAX_EXAMPLES:-300}"
read -r -a EXTRA <<<"${SCHEMATHESIS_EXTRA:-}"

installed="$(python3 -c 'import importlib.metadata as m; print(m.version("schemathesis"))' 2>/dev/null || true)"
if [[ "$installed" != "$SCHEMATHESIS_VERSION" ]]; then
    python3 -m pip install --quiet --disable-pip-version-check "schemathesis==${SCHEMATHESIS_VERSION}"
fi
# Through the module, not the `st` script, which may not be on PATH where pip put it.
st() { python3 -m schemathesis.cli "$@"; }
st --version

# shellcheck source=scripts/lib-server.sh
source scripts/lib-server.sh
# The job routes run real FE work: one worker, a short queue and a short time limit keep every
# request the fuzzer sends (including `?wait=`) bounded, while the 202, 503-queue-full and
# failed-by-time-limit paths all get exercised.
# With an API key, as the document declares for the job routes: the fuzzer presents it, and
# schemathesis's ignored_auth check sees the routes refuse requests without it.
API_KEY="schemathesis-$RANDOM$RANDOM"
export ELBOW_EFFORT_API_KEYS="$API_KEY"
start_server "$BIN" --workers 1 --queue-capacity 2 --job-time-limit-secs 3 "$@"
unset ELBOW_EFFORT_API_KEYS

# Every check runs: schemathesis.toml enables all of them (see there why not `--checks all`).
# --request-timeout 70: `?wait=` may hold a job POST for up to 60 s by contract.
# --generation-database none: no example database carried over from earlier runs, so a run
# depends on the seed alone. Reports go to the server's temp dir, not the work tree.
st --config-file scripts/schemathesis.toml run "$BASE_URL/openapi.yaml" \
    --url "$BASE_URL" \
    --seed "$SEED" \
    --max-examples "$MAX_EXAMPLES" \
    --workers 1 \
    --wait-for-schema 30 \
    --request-timeout 70 \
    --generation-database none \
    --report-dir "$SERVER_DIR/report" \
    --no-color \
    --header "Authorization: Bearer $API_KEY" \
    "${EXTRA[@]}"
