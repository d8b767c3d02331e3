#!/usr/bin/env bash
# HTTP load benchmark: throughput and p50/p99 latency of /effort (one muscle, and muscle=all)
# against /healthz as the floor, with wrk on loopback against a release build, bounded in time.
# A benchmark, not a test: .ci/run does not call it. Results go to docs/PERFORMANCE.md by hand.
#
#   scripts/bench-http.sh
#
# Environment: BENCH_BIN (reuse this binary instead of `cargo build --release --locked`),
# BENCH_ROUNDS (default 4) × BENCH_DURATION (default 3s) per endpoint after one BENCH_WARMUP
# (default 2s) each, BENCH_THREADS (wrk, default 2), BENCH_CONNECTIONS (default 64).
#
# The rounds are interleaved — healthz, one, all, healthz, one, all, … — because on a shared
# machine the background load changes within seconds: each endpoint then sees the same mix of
# quiet and busy moments, and the summary takes medians over the rounds, and the ratio to
# /healthz within each round. The server's CPU time per request is the steadiest figure.
set -euo pipefail
cd "$(dirname "$0")/.."

DURATION="${BENCH_DURATION:-3s}"
WARMUP="${BENCH_WARMUP:-2s}"
THREADS="${BENCH_THREADS:-2}"
CONNECTIONS="${BENCH_CONNECTIONS:-64}"
ROUNDS="${BENCH_ROUNDS:-4}"

if ! command -v wrk >/dev/null; then
    apt-get install -y -qq wrk >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq wrk; }
fi

if [[ -n "${BENCH_BIN:-}" ]]; then
    BIN="$BENCH_BIN"
else
    cargo build --release --locked
    BIN=target/release/elbow-effort
fi

# The service as deployed: default log filter and format, whatever this shell has set.
unset RUST_LOG
# shellcheck source=scripts/lib-server.sh
source scripts/lib-server.sh
start_server "$BIN"

ENDPOINTS=(
    "healthz|/healthz"
    "effort one|/effort?muscle=long_biceps&angle=119&load=235&dataset=paper"
    "effort all|/effort?muscle=all&angle=119&load=235&dataset=paper"
)

# Every endpoint must answer 200 before it is timed (a fast 4xx would be a meaningless number).
for entry in "${ENDPOINTS[@]}"; do
    path="${entry#*|}"
    code="$(curl -s -o /dev/null -w '%{http_code}' "$BASE_URL$path")"
    [[ "$code" == "200" ]] || { echo "error: $path answered $code" >&2; exit 1; }
done

# utime + stime of the server process, in clock ticks.
CLK_TCK="$(getconf CLK_TCK)"
server_cpu_ticks() {
    # The command name may hold spaces; the fields after its closing parenthesis do not.
    sed 's/.*) //' "/proc/$SERVER_PID/stat" | awk '{ print $12 + $13 }'
}

# wrk prints latencies as 812.00us, 1.23ms or 1.05s; this turns them into milliseconds.
to_ms() {
    awk -v v="$1" 'BEGIN {
        if (v ~ /us$/) { sub(/us$/, "", v); printf "%.3f", v / 1000 }
        else if (v ~ /ms$/) { sub(/ms$/, "", v); printf "%.3f", v }
        else if (v ~ /s$/) { sub(/s$/, "", v); printf "%.3f", v * 1000 }
        else { printf "%s", v } }'
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "wrk: $THREADS threads, $CONNECTIONS connections, $ROUNDS rounds of $DURATION per endpoint after a $WARMUP warm-up"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

for entry in "${ENDPOINTS[@]}"; do
    wrk -t "$THREADS" -c "$CONNECTIONS" -d "$WARMUP" "$BASE_URL${entry#*|}" >/dev/null
done

RESULTS="$SERVER_DIR/results.tsv"
: >"$RESULTS"
for round in $(seq "$ROUNDS"); do
    for entry in "${ENDPOINTS[@]}"; do
        name="${entry%%|*}"
        url="$BASE_URL${entry#*|}"
        cpu_before="$(server_cpu_ticks)"
        out="$(wrk -t "$THREADS" -c "$CONNECTIONS" -d "$DURATION" --latency "$url")"
        cpu_after="$(server_cpu_ticks)"
        rps="$(awk '/^Requests\/sec:/ {print $2}' <<<"$out")"
        requests="$(awk '/requests in/ {print $1}' <<<"$out")"
        # The server's own CPU time per request: unlike throughput, it hardly depends on what
        # else the machine is running, so it is the figure to compare changes by.
        cpu_us="$(awk -v t="$((cpu_after - cpu_before))" -v hz="$CLK_TCK" -v n="$requests" \
            'BEGIN { printf "%.1f", t / hz * 1e6 / n }')"
        p50="$(to_ms "$(awk '$1 == "50%" {print $2}' <<<"$out")")"
        p99="$(to_ms "$(awk '$1 == "99%" {print $2}' <<<"$out")")"
        bad="$(awk '/Non-2xx or 3xx responses:/ {print $NF}' <<<"$out")"
        errors="$(awk '/Socket errors:/ {print}' <<<"$out")"
        if [[ -n "$bad" || -n "$errors" ]]; then
            echo "error: $name: ${bad:-0} non-2xx responses; ${errors:-no socket errors}" >&2
            echo "$out" >&2
            exit 1
        fi
        printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$round" "$name" "$rps" "$p50" "$p99" "$cpu_us" >>"$RESULTS"
    done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo

# Every round, then the summary: per endpoint the median over the rounds of each figure, and the
# median of its per-round throughput ratio to /healthz. Markdown, ready for docs/PERFORMANCE.md.
awk -F'\t' '
    BEGIN {
        print "| round | endpoint | requests/s | p50 ms | p99 ms | server CPU µs/request | of /healthz |"
        print "|---|---|---|---|---|---|---|"
    }
    {
        if ($2 == "healthz") floor[$1] = $3
        ratio = floor[$1] > 0 ? sprintf("%.0f%%", 100 * $3 / floor[$1]) : "-"
        printf "| %s | %s | %.0f | %.3f | %.3f | %.1f | %s |\n", $1, $2, $3, $4, $5, $6, ratio
    }' "$RESULTS"
echo
awk -F'\t' '
    function median(list,    n, a, i, j, t) {
        n = split(list, a, " ")
        for (i = 2; i <= n; i++) for (j = i; j > 1 && a[j - 1] + 0 > a[j] + 0; j--) {
            t = a[j]; a[j] = a[j - 1]; a[j - 1] = t
        }
        return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
    }
    {
        if (!($2 in seen)) { seen[$2] = 1; order[++count] = $2 }
        if ($2 == "healthz") floor[$1] = $3
        rps[$2] = rps[$2] " " $3; p50[$2] = p50[$2] " " $4
        p99[$2] = p99[$2] " " $5; cpu[$2] = cpu[$2] " " $6
        if (floor[$1] > 0) ratio[$2] = ratio[$2] " " $3 / floor[$1]
    }
    END {
        print "| endpoint (median of rounds) | requests/s | p50 ms | p99 ms | server CPU µs/request | of /healthz |"
        print "|---|---|---|---|---|---|"
        for (i = 1; i <= count; i++) {
            e = order[i]
            printf "| %s | %.0f | %.3f | %.3f | %.1f | %.0f%% |\n", e, median(rps[e]), median(p50[e]),
                median(p99[e]), median(cpu[e]), 100 * median(ratio[e])
        }
    }' "$RESULTS"
