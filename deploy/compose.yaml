# elbow-effort: a worked example of several replicas on one PostgreSQL job store, behind nginx.
#
#   export POSTGRES_PASSWORD=…        # or put it in deploy/.env (never committed)
#   docker compose -f deploy/compose.yaml up --build -d
#   curl http://localhost:8080/readyz
#
# Two replicas in role `all` (HTTP and job workers in each), not one `api` + one `worker`: with
# two identical replicas either one can die or be stopped and the service still answers every
# route and still runs jobs; a split pair would lose all job running (or all HTTP) with one
# container. Split the roles when the HTTP and FE load need scaling apart (docs/DEPLOY.md).
#
# Checked by scripts/check-deploy.sh against the Compose Specification schema (no Docker engine
# was available to run it); see docs/DEPLOY.md, "The compose example".

name: elbow-effort

# One definition for both replicas; each replica overrides only its data volume.
x-elbow-effort: &elbow-effort
  build:
    context: ..
    dockerfile: Dockerfile
  image: elbow-effort:local
  command: ["serve", "--role", "all"]
  environment:
    ELBOW_EFFORT_BIND: "0.0.0.0"
    ELBOW_EFFORT_PORT: "8080"
    # The password comes from the environment or deploy/.env; compose refuses to start without
    # it rather than connecting with an empty one. URL-encode it if it has reserved characters.
    ELBOW_EFFORT_DATABASE_URL: "postgres://elbow:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}@postgres:5432/elbow"
    ELBOW_EFFORT_JOB_LEASE_SECS: "30"
    # The grace split: 5 s during which /readyz says 503 while the socket still accepts, the
    # rest for in-flight requests and job checkpoints (docs/DEPLOY.md, "Shutdown").
    ELBOW_EFFORT_SHUTDOWN_GRACE_SECS: "20"
    ELBOW_EFFORT_DRAIN_DELAY_SECS: "5"
    ELBOW_EFFORT_LOG_FORMAT: "json"
  # SIGTERM first, SIGKILL after this: 5 s above the 20 s grace, so the process always exits on
  # its own (it records the jobs it hands back 0.5 s before the grace ends).
  stop_signal: SIGTERM
  stop_grace_period: 25s
  # The image is distroless (no shell): the exec form runs the binary's own probe.
  healthcheck:
    test: ["CMD", "/usr/local/bin/elbow-effort", "healthcheck", "--url", "http://127.0.0.1:8080/readyz"]
    interval: 10s
    timeout: 5s
    retries: 3
    start_period: 60s
  depends_on:
    postgres:
      condition: service_healthy
  restart: unless-stopped
  expose:
    - "8080"

services:
  postgres:
    image: postgres:17-bookworm
    environment:
      POSTGRES_USER: elbow
      POSTGRES_DB: elbow
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "elbow", "-d", "elbow"]
      interval: 5s
      timeout: 3s
      retries: 10
      start_period: 10s
    # PostgreSQL's own fast shutdown after SIGINT; it needs a few seconds to checkpoint.
    stop_signal: SIGINT
    stop_grace_period: 30s
    restart: unless-stopped

  # Named replicas (not `deploy.replicas: 2`) so nginx's upstream lists each one by name.
  elbow-a:
    <<: *elbow-effort
    volumes:
      - data-a:/data

  elbow-b:
    <<: *elbow-effort
    volumes:
      - data-b:/data

  nginx:
    image: nginx:1.27-bookworm
    ports:
      - "8080:80"
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    depends_on:
      elbow-a:
        condition: service_started
      elbow-b:
        condition: service_started
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1/nginx-health"]
      interval: 10s
      timeout: 3s
      retries: 3
    restart: unless-stopped

volumes:
  pgdata:
  # Each replica's own data dir (FE segment cache, logs of its runs); the jobs, results and
  # job-made datasets are in PostgreSQL, shared.
  data-a:
  data-b:
