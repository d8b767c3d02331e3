#!/usr/bin/env bash
# Runs examples/peak_efforts.py against a real release server (its own port and data dir),
# the way an ergonomics tool calls the service: the example recording to POST /effort/batch as
# CSV. Fails if the script fails or prints no peak for every muscle.
#
#   scripts/run-example.sh [path/to/elbow-effort]
set -euo pipefail
cd "$(dirname "$0")/.."

BIN="${1:-target/release/elbow-effort}"
# shellcheck source=scripts/lib-server.sh
source scripts/lib-server.sh
start_server "$BIN"

output="$(python3 examples/peak_efforts.py --url "$BASE_URL" examples/lifting_frames.csv)"
echo "$output"
# 200 frames × the four flexors, and a peak line per flexor.
grep -q '^200 frames, 800 efforts from dataset ' <<<"$output"
for muscle in long_biceps short_biceps brachialis brachioradialis; do
    grep -q "^$muscle " <<<"$output"
done
