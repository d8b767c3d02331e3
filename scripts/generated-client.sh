#!/usr/bin/env bash
# A generated client, as an ergonomics tool's developer would make one: openapi-python-client
# (pinned, from PyPI) generates a Python package from the OpenAPI document a live release server
# serves, and scripts/generated_client.py calls the API through that package and checks every
# answer against a plain HTTP request for the same thing. Fails on any generator warning (an
# operation or response it had to leave out) but the one stated below, and on any wrong answer.
#
#   scripts/generated-client.sh [path/to/elbow-effort]
#
# The binary defaults to target/release/elbow-effort; this script never builds. The package is
# written to target/generated-client/ (rebuilt on every run).
set -euo pipefail
cd "$(dirname "$0")/.."

BIN="${1:-target/release/elbow-effort}"
# Pinned: the generator's output (class names, argument types) is what the checks call.
GENERATOR_VERSION="0.29.1"
OUT="target/generated-client"

installed="$(python3 -c 'import importlib.metadata as m; print(m.version("openapi-python-client"))' 2>/dev/null || true)"
if [[ "$installed" != "$GENERATOR_VERSION" ]]; then
    python3 -m pip install --quiet --disable-pip-version-check "openapi-python-client==${GENERATOR_VERSION}"
fi

# shellcheck source=scripts/lib-server.sh
source scripts/lib-server.sh
# One worker and the default job limits: the checks submit one small solve and wait for it.
start_server "$BIN" --workers 1

rm -rf "$OUT"
mkdir -p "$OUT"
# No post-generation hooks: they only format the output, with whichever `ruff` is first on PATH
# (a missing one is a warning).
printf 'post_hooks: []\n' >"$OUT/config.yaml"
python3 -m openapi_python_client generate \
    --url "$BASE_URL/openapi.yaml" \
    --meta none \
    --config "$OUT/config.yaml" \
    --output-path "$OUT/elbow_effort_client" | tee "$OUT/generator.log"

# Every left-out operation, schema or response is a failure, but one: the generator has no
# request body for `text/csv`, so POST /effort/batch gets only its JSON body (CSV in is for curl
# and the `batch` command; the CSV answer, a text type, is generated). Exactly that warning may
# appear, and nothing else.
warnings="$(grep -c '^WARNING' "$OUT/generator.log" || true)"
if [[ "$warnings" -gt 1 ]] || { [[ "$warnings" -eq 1 ]] && ! grep -A2 '^WARNING parsing POST /effort/batch within effort' "$OUT/generator.log" | grep -q '^Unsupported content type text/csv$'; }; then
    echo "generated-client: the generator left something out (see above)" >&2
    exit 1
fi

PYTHONPATH="$PWD/$OUT" python3 scripts/generated_client.py "$BASE_URL"
