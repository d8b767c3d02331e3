#!/usr/bin/env python3
"""Jobs per minute of 1…N worker replicas on one PostgreSQL job store.

    scripts/bench-replicas.py BIN REPLICAS JOBS [H_MM]

Needs ELBOW_EFFORT_TEST_DATABASE_URL (scripts/pg-cluster.sh start). Creates a fresh database,
starts REPLICAS `serve --workers 1 --database-url …` processes on free ports with their own data
dirs, submits JOBS FE solves (distinct angles, mesh size H_MM, default 8) to the first replica,
and reports the wall time from the first submit to the last success.
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import urllib.request
import uuid


def call(url, body=None):
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(url, data=data, headers={"content-type": "application/json"})
    with urllib.request.urlopen(request, timeout=70) as response:
        return json.load(response)


def start(binary, url, data_dir):
    log = open(os.path.join(data_dir, "server.log"), "w+")
    process = subprocess.Popen(
        [binary, "serve", "--port", "0", "--data-dir", data_dir, "--workers", "1",
         "--database-url", url, "--queue-capacity", "1000"],
        stderr=log, stdout=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline:
        log.seek(0)
        found = re.search(r"listening on (http://127\.0\.0\.1:\d+)", log.read())
        if found:
            base = found.group(1)
            try:
                urllib.request.urlopen(base + "/readyz", timeout=5)
                return process, base
            except Exception:
                pass
        time.sleep(0.2)
    process.kill()
    sys.exit(f"replica on {data_dir} never became ready")


def main():
    binary, replicas, jobs = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    h_mm = float(sys.argv[4]) if len(sys.argv) > 4 else 8.0
    server = os.environ["ELBOW_EFFORT_TEST_DATABASE_URL"]
    name = "bench_" + uuid.uuid4().hex
    subprocess.run(["scripts/pg-cluster.sh", "createdb", name], check=True, stdout=subprocess.DEVNULL)
    url = server.rsplit("/", 1)[0] + "/" + name
    dirs = [tempfile.mkdtemp(prefix="bench-replica-") for _ in range(replicas)]
    started = [start(binary, url, d) for d in dirs]
    try:
        first = started[0][1]
        t0 = time.time()
        ids = [call(first + "/solve", {"angle": 44 + (i % 121), "load": 150, "h": h_mm,
                                       "direction": "down"})["id"] for i in range(jobs)]
        for job_id in ids:
            while True:
                job = call(f"{first}/jobs/{job_id}?wait=30")
                if job["state"] == "succeeded":
                    break
                if job["state"] in ("failed", "cancelled"):
                    sys.exit(f"job {job_id} {job['state']}: {job.get('error')}")
        elapsed = time.time() - t0
        print(f"replicas={replicas} jobs={jobs} h_mm={h_mm} wall_s={elapsed:.1f} "
              f"jobs_per_min={60 * jobs / elapsed:.1f}")
    finally:
        for process, _ in started:
            process.terminate()
            process.wait(timeout=30)


main()
