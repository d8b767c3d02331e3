#!/usr/bin/env bash
# Validates the deployment example without a Docker engine:
#   1. deploy/compose.yaml against the Compose Specification JSON schema (the copy vendored in
#      check-jsonschema, from PyPI, in a virtual environment under target/);
#   2. what the schema cannot see: every nginx upstream is a compose service, every replica probes
#      /readyz with the image's own `healthcheck`, and its stop_grace_period exceeds its
#      ELBOW_EFFORT_SHUTDOWN_GRACE_SECS (else Docker's SIGKILL cuts the shutdown short);
#   3. deploy/nginx.conf with Debian's `nginx -t`, on a copy whose upstream host names (compose
#      services, unknown here) are replaced by 127.0.0.1, since nginx resolves them at load.
# Installs what it lacks (pip into target/deploy-venv; apt-get nginx-light) and exits non-zero on
# any invalid file.
#
#   scripts/check-deploy.sh [COMPOSE_FILE [NGINX_CONF]]
set -euo pipefail
cd "$(dirname "$0")/.."
COMPOSE_FILE="${1:-deploy/compose.yaml}"
NGINX_CONF="${2:-deploy/nginx.conf}"

VENV=target/deploy-venv
if [[ ! -x "$VENV/bin/check-jsonschema" ]]; then
    python3 -m venv "$VENV"
    "$VENV/bin/python3" -m pip install --quiet --disable-pip-version-check "check-jsonschema==0.40.0"
fi
if ! command -v nginx >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq nginx-light >/dev/null
fi

echo "-- $COMPOSE_FILE against the Compose Specification schema"
"$VENV/bin/check-jsonschema" --builtin-schema vendor.compose-spec "$COMPOSE_FILE"

echo "-- $COMPOSE_FILE and $NGINX_CONF agree"
# ruamel.yaml comes with check-jsonschema; it resolves the `<<:` merge of the shared definition.
"$VENV/bin/python3" - "$COMPOSE_FILE" "$NGINX_CONF" <<'PY'
import re, sys
from ruamel.yaml import YAML

compose_path, nginx_path = sys.argv[1], sys.argv[2]
services = YAML(typ="safe").load(open(compose_path))["services"]
upstreams = re.findall(r"^\s*server\s+([\w.-]+):(\d+)", open(nginx_path).read(), re.M)
problems = []
if len(upstreams) < 2:
    problems.append(f"{nginx_path}: {len(upstreams)} upstream server(s), the example has two replicas")

def seconds(text):
    """Compose durations as used here: '25s', '1m30s'."""
    parts = re.fullmatch(r"(?:(\d+)m)?(?:(\d+)s)?", str(text))
    if not parts or not any(parts.groups()):
        raise ValueError(f"unsupported duration {text!r}")
    return int(parts[1] or 0) * 60 + int(parts[2] or 0)

for host, port in upstreams:
    service = services.get(host)
    if service is None:
        problems.append(f"upstream {host}:{port} is not a service of {compose_path}")
        continue
    env = service.get("environment", {})
    test = service.get("healthcheck", {}).get("test", [])
    if "healthcheck" not in test or not any(str(t).endswith("/readyz") for t in test):
        problems.append(f"{host}: healthcheck {test} does not probe /readyz with `elbow-effort healthcheck`")
    if str(env.get("ELBOW_EFFORT_PORT", "8080")) != port:
        problems.append(f"{host}: listens on {env.get('ELBOW_EFFORT_PORT')}, nginx sends to {port}")
    if env.get("ELBOW_EFFORT_BIND") != "0.0.0.0":
        problems.append(f"{host}: ELBOW_EFFORT_BIND must be 0.0.0.0 to be reached from nginx")
    if not str(env.get("ELBOW_EFFORT_DATABASE_URL", "")).startswith("postgres://"):
        problems.append(f"{host}: no PostgreSQL ELBOW_EFFORT_DATABASE_URL: replicas would not share jobs")
    grace = int(env.get("ELBOW_EFFORT_SHUTDOWN_GRACE_SECS", 20))  # the service's default
    stop = seconds(service.get("stop_grace_period", "10s"))  # Docker's default
    if stop <= grace:
        problems.append(f"{host}: stop_grace_period {stop} s does not exceed the shutdown grace {grace} s")
for problem in problems:
    print(problem, file=sys.stderr)
if problems:
    sys.exit(1)
print(f"ok -- {len(upstreams)} upstreams, each a replica probing /readyz with a stop grace above its shutdown grace")
PY

echo "-- $NGINX_CONF with nginx -t (upstream hosts as 127.0.0.1)"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
sed -E 's/^(\s*server\s+)[A-Za-z][A-Za-z0-9.-]*:/\1127.0.0.1:/' "$NGINX_CONF" >"$WORK/nginx.conf"
# -e: the error log before the file is read; -p: a prefix nginx may write to without root.
nginx -t -q -e stderr -p "$WORK" -c "$WORK/nginx.conf"
echo "ok -- nginx $(nginx -v 2>&1 | sed 's/.*nginx\///') accepts it"
