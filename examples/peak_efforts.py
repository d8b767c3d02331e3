#!/usr/bin/env python3
"""Peak muscle efforts over a recorded task, the way an ergonomics tool would ask for them.

Reads a CSV of recorded frames (columns ``time_s``, ``flexion_deg`` and ``mass_kg``: the elbow
flexion in degrees, 0 = extended as OpenSim's ``r_elbow_flex``, and the mass held in the hand),
sends every frame to ``POST /effort/batch`` as one CSV request (one point per frame, for a
muscle group), and prints each muscle's peak effort and the frames where a muscle works above a
share of its maximal isometric force. Standard library only.

A mass held in the hand pulls the wrist down, which the flexors hold (the service's loads are
downward for flexors and upward for extensors), so the group is ``flexors`` unless ``--muscle``
says otherwise.

    python3 examples/peak_efforts.py --url http://127.0.0.1:8080 examples/lifting_frames.csv
    python3 examples/peak_efforts.py --write-example examples/lifting_frames.csv

Exits 1 when the service refuses the request or answers any frame with an error.

The example recording (``--write-example``) is a synthetic lift of a 5 kg box, 200 frames at
100 Hz (t = i / 100 s, i = 0…199): the elbow flexes from 20° to 130° and back,
``flexion_deg = 20 + 110 · (1 − cos(2π t / 2 s)) / 2``, and the box is held from frame 20 to
frame 179 (``mass_kg = 5``, else 0).
"""

import argparse
import csv
import io
import json
import math
import sys
import urllib.error
import urllib.request

FRAMES = 200
RATE_HZ = 100.0


def example_frames():
    """The synthetic lift of the module docstring, as (time_s, flexion_deg, mass_kg) rows."""
    rows = []
    for i in range(FRAMES):
        t = i / RATE_HZ
        flexion = 20.0 + 110.0 * (1.0 - math.cos(2.0 * math.pi * t / 2.0)) / 2.0
        mass = 5.0 if 20 <= i < 180 else 0.0
        rows.append((round(t, 2), round(flexion, 3), mass))
    return rows


def write_example(path):
    with open(path, "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["time_s", "flexion_deg", "mass_kg"])
        out.writerows(example_frames())


def read_frames(path):
    with open(path, newline="") as f:
        return [
            (row["time_s"], float(row["flexion_deg"]), float(row["mass_kg"]))
            for row in csv.DictReader(f)
        ]


def batch_request(frames, muscle):
    """The /effort/batch CSV body: one point per frame, its time as the point's id."""
    body = io.StringIO()
    out = csv.writer(body, lineterminator="\n")
    out.writerow(["id", "muscle", "flexion_deg", "mass_kg"])
    for time_s, flexion, mass in frames:
        out.writerow([time_s, muscle, flexion, mass])
    return body.getvalue().encode()


def post_batch(url, body, dataset):
    query = f"?dataset={dataset}" if dataset else ""
    request = urllib.request.Request(
        f"{url.rstrip('/')}/effort/batch{query}",
        data=body,
        method="POST",
        headers={"Content-Type": "text/csv", "Accept": "text/csv"},
    )
    try:
        with urllib.request.urlopen(request, timeout=60) as response:
            return response.read().decode()
    except urllib.error.HTTPError as err:
        problem = err.read().decode(errors="replace")
        sys.exit(f"error: the service answered {err.code}: {problem}")


def runs(frame_ids, index_of):
    """Consecutive frames as (first id, last id) spans."""
    spans = []
    for frame in frame_ids:
        if spans and index_of[frame] == index_of[spans[-1][1]] + 1:
            spans[-1][1] = frame
        else:
            spans.append([frame, frame])
    return spans


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("frames", nargs="?", help="CSV with time_s, flexion_deg, mass_kg")
    parser.add_argument("--url", default="http://127.0.0.1:8080")
    parser.add_argument("--dataset", help="dataset id (default: the service's best)")
    parser.add_argument("--muscle", default="flexors", help="muscle or group (default: flexors)")
    parser.add_argument(
        "--max-utilization",
        type=float,
        default=0.3,
        help="share of Fmax above which a frame is reported (default: 0.3)",
    )
    parser.add_argument("--write-example", metavar="PATH", help="write the example recording")
    args = parser.parse_args()
    if args.write_example:
        write_example(args.write_example)
        return 0
    if not args.frames:
        parser.error("give a frames CSV (or --write-example PATH)")

    frames = read_frames(args.frames)
    answer = post_batch(args.url, batch_request(frames, args.muscle), args.dataset)
    rows = list(csv.DictReader(io.StringIO(answer)))
    errors = [r for r in rows if r["error"]]
    for r in errors:
        print(f"frame {r['id']}: {r['error']}", file=sys.stderr)
    if errors or not rows:
        return 1

    flexion_at = {time_s: flexion for time_s, flexion, _ in frames}
    index_of = {time_s: i for i, (time_s, _, _) in enumerate(frames)}
    peaks = {}
    over = {}
    for r in rows:
        effort, utilization = float(r["effort_n"]), float(r["utilization"])
        muscle = r["muscle"]
        if muscle not in peaks or effort > peaks[muscle][0]:
            peaks[muscle] = (effort, utilization, r["id"])
        if utilization > args.max_utilization:
            over.setdefault(muscle, []).append(r["id"])

    dataset = rows[0]["dataset"]
    print(f"{len(frames)} frames, {len(rows)} efforts from dataset {dataset}")
    print(f"{'muscle':<16} {'peak N':>8} {'of Fmax':>8} {'at t s':>7} {'flexion':>8}")
    for muscle, (effort, utilization, frame) in sorted(peaks.items(), key=lambda p: -p[1][0]):
        print(
            f"{muscle:<16} {effort:>8.1f} {100 * utilization:>7.1f}% {frame:>7} "
            f"{flexion_at[frame]:>7.1f}°"
        )
    limit = f"{100 * args.max_utilization:.0f}% of Fmax"
    if not over:
        print(f"no frame above {limit}")
    for muscle, frames_over in over.items():
        spans = ", ".join(f"{a}–{b} s" for a, b in runs(frames_over, index_of))
        print(f"{muscle}: {len(frames_over)} frames above {limit}, t = {spans}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
