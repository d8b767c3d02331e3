"""Calls the service through the client openapi-python-client generated from its OpenAPI
document (scripts/generated-client.sh makes the package and runs this), and checks each answer
against a plain HTTP request for the same thing: the generated functions, arguments and models
must carry the API exactly, not just run.

    PYTHONPATH=target/generated-client python3 scripts/generated_client.py http://127.0.0.1:PORT

Each check is one function marked @check; to cover another operation, add one. Exits non-zero
on the first wrong answer.
"""

import json
import sys
import urllib.error
import urllib.parse
import urllib.request

import httpx

from elbow_effort_client import Client
from elbow_effort_client.api.effort import get_capacity, get_effort, get_limits, post_effort_batch
from elbow_effort_client.api.jobs import get_job, get_result, get_vtu, post_solve, post_sweeps
from elbow_effort_client.api.operations import openapi_yaml
from elbow_effort_client.models import (
    BatchBody,
    BatchEffort,
    BatchGroupEfforts,
    BatchPoint,
    BatchPointError,
    Direction,
    Effort,
    EffortGroup,
    JobWithResult,
    Method,
    MuscleName,
    Problem,
    Sharing,
    SolveBody,
    SweepBody,
)

CHECKS = []
# The paper's worked example (§4): long biceps at 119° holding 235 N at the wrist.
PAPER_LONG_BICEPS_N = 477.0


def check(function):
    """Registers a check: a function of (client, base_url) that raises on a wrong answer."""
    CHECKS.append(function)
    return function


def plain(base_url, path, params=None, accept=None):
    """(status, body bytes) of a GET without the generated client."""
    url = base_url + path
    if params:
        url += "?" + urllib.parse.urlencode(params)
    request = urllib.request.Request(url, headers={"Accept": accept} if accept else {})
    try:
        with urllib.request.urlopen(request, timeout=60) as reply:
            return reply.status, reply.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def plain_json(base_url, path, params=None):
    status, body = plain(base_url, path, params)
    return status, json.loads(body)


def expect(condition, message):
    if not condition:
        raise AssertionError(message)


@check
def effort_of_one_muscle(client, base_url):
    """The paper's worked example (long biceps, 119°, 235 N): one argument per parameter."""
    reply = get_effort.sync_detailed(
        client=client,
        muscle=MuscleName("long_biceps"),
        angle=119.0,
        load=235.0,
        dataset="paper",
    )
    expect(reply.status_code == 200, f"status {reply.status_code}: {reply.content!r}")
    expect(isinstance(reply.parsed, Effort), f"parsed as {type(reply.parsed).__name__}")
    status, direct = plain_json(
        base_url, "/effort", {"muscle": "long_biceps", "angle": 119, "load": 235, "dataset": "paper"}
    )
    expect(status == 200, f"plain GET: {status}")
    expect(reply.parsed.effort_n == direct["effort_n"], f"{reply.parsed.effort_n} != {direct['effort_n']}")
    expect(reply.parsed.to_dict() == direct, f"the model does not round-trip:\n{reply.parsed.to_dict()}\n{direct}")
    # The paper's §4 gives 477 N; the service's own test holds its fit to that within 3 %.
    expect(abs(reply.parsed.effort_n - PAPER_LONG_BICEPS_N) / PAPER_LONG_BICEPS_N < 0.03, "far from the paper")
    return f"effort_n {reply.parsed.effort_n:.1f} N (the paper: {PAPER_LONG_BICEPS_N:.0f} N)"


@check
def effort_of_a_group_by_mass(client, base_url):
    """A group answers one effort per member; `mass_kg` instead of `load`; the surface method."""
    reply = get_effort.sync_detailed(
        client=client, muscle=MuscleName("extensors"), angle=90.0, mass_kg=5.0, method=Method("surface")
    )
    params = {"muscle": "extensors", "angle": 90, "mass_kg": 5, "method": "surface"}
    expect(isinstance(reply.parsed, EffortGroup), f"parsed as {type(reply.parsed).__name__}")
    status, direct = plain_json(base_url, "/effort", params)
    expect(status == 200, f"plain GET: {status}")
    expect(reply.parsed.to_dict() == direct, "the group does not round-trip")
    return f"{len(reply.parsed.results)} extensors"


@check
def effort_by_static_optimization_without_a_muscle(client, base_url):
    """The sharing criterion and `without` as generated arguments; the answer names both and
    carries each muscle's activation."""
    reply = get_effort.sync_detailed(
        client=client,
        muscle=MuscleName("flexors"),
        angle=94.0,
        load=150.0,
        sharing=Sharing("static_optimization"),
        without="brachioradialis",
    )
    params = {"muscle": "flexors", "angle": 94, "load": 150, "sharing": "static_optimization",
              "without": "brachioradialis"}
    expect(isinstance(reply.parsed, EffortGroup), f"parsed as {type(reply.parsed).__name__}")
    status, direct = plain_json(base_url, "/effort", params)
    expect(status == 200, f"plain GET: {status}")
    expect(reply.parsed.to_dict() == direct, "the group does not round-trip")
    members = reply.parsed.results
    expect(len(members) == 3, f"{len(members)} flexors without the brachioradialis")
    expect(all(e.activation == e.effort_n / e.fmax_n for e in members), "activation is F/Fmax")
    return ", ".join(f"{e.muscle.value} {e.activation:.2f}" for e in members)


@check
def effort_refused_as_a_problem(client, base_url):
    """A server-enforced rule (the dataset's angle range) comes back as a typed problem."""
    reply = get_effort.sync_detailed(
        client=client, muscle=MuscleName("long_biceps"), angle=20.0, load=50.0, dataset="paper"
    )
    expect(reply.status_code == 422, f"status {reply.status_code}")
    expect(isinstance(reply.parsed, Problem), f"parsed as {type(reply.parsed).__name__}")
    expect(reply.parsed.parameter == "angle", f"parameter {reply.parsed.parameter}")
    status, direct = plain_json(
        base_url, "/effort", {"muscle": "long_biceps", "angle": 20, "load": 50, "dataset": "paper"}
    )
    expect(status == 422 and reply.parsed.to_dict() == direct, f"plain GET: {status} {direct}")
    return reply.parsed.title


@check
def batch_answers_each_point_as_effort_does(client, base_url):
    """A whole task in one call: one muscle, a group by flexion and mass, and a bad point, each
    answered as the single /effort question would be; the bad point alone gets a problem."""
    body = BatchBody(
        dataset="paper",
        points=[
            BatchPoint(muscle=MuscleName("long_biceps"), angle=119.0, load=235.0, id="f1"),
            BatchPoint(muscle=MuscleName("extensors"), flexion_deg=61.0, mass_kg=24.0, id="f2"),
            BatchPoint(muscle=MuscleName("long_biceps"), angle=20.0, load=50.0, id="f3"),
        ],
    )
    reply = post_effort_batch.sync_detailed(client=client, body=body)
    expect(reply.status_code == 200, f"status {reply.status_code}: {reply.content!r}")
    one, group, bad = reply.parsed.results
    expect(isinstance(one, BatchEffort), f"first parsed as {type(one).__name__}")
    expect(isinstance(group, BatchGroupEfforts), f"second parsed as {type(group).__name__}")
    expect(isinstance(bad, BatchPointError), f"third parsed as {type(bad).__name__}")

    status, direct = plain_json(
        base_url, "/effort", {"muscle": "long_biceps", "angle": 119, "load": 235, "dataset": "paper"}
    )
    answered = one.to_dict()
    expect(status == 200 and answered.pop("id") == "f1", f"plain GET: {status}; id")
    expect(answered == direct, f"point 1 differs from /effort:\n{answered}\n{direct}")
    params = {"muscle": "extensors", "flexion_deg": 61, "mass_kg": 24, "dataset": "paper"}
    status, direct = plain_json(base_url, "/effort", params)
    expect(status == 200, f"plain GET: {status}")
    expect([e.to_dict() for e in group.results] == direct["results"], "point 2 differs from /effort")
    status, direct = plain_json(
        base_url, "/effort", {"muscle": "long_biceps", "angle": 20, "load": 50, "dataset": "paper"}
    )
    expect(status == 422 and bad.error.status == 422, f"point 3: {bad.error.status}, plain {status}")
    expect(bad.error.detail == direct["detail"], f"{bad.error.detail} != {direct['detail']}")
    return f"3 points: {one.effort_n:.1f} N, {len(group.results)} extensors, one {bad.error.status}"


@check
def limits_and_capacity_as_plain_answers(client, base_url):
    """The paper's lateral-triceps example (150 N, forearm excluded, 200 N limit) and the
    flexors' capacity at 86° of flexion: the generated functions carry the same answers."""
    limits = get_limits.sync(
        client=client,
        muscle=MuscleName("lateral_triceps"),
        load=150.0,
        include_forearm=False,
        max_effort=200.0,
        dataset="paper",
    )
    params = {
        "muscle": "lateral_triceps",
        "load": 150,
        "include_forearm": "false",
        "max_effort": 200,
        "dataset": "paper",
    }
    status, direct = plain_json(base_url, "/limits", params)
    expect(status == 200 and limits.to_dict() == direct, f"/limits differs: {status} {direct}")
    (lo, hi), = direct["exceeded_deg"]
    # The paper: exceeded over roughly 65°–130°.
    expect(abs(lo - 65) <= 5 and abs(hi - 130) <= 5, f"exceeded {lo:.1f}–{hi:.1f}°")
    capacity = get_capacity.sync(client=client, muscle=MuscleName("flexors"), flexion_deg=86.0)
    status, direct = plain_json(base_url, "/capacity", {"muscle": "flexors", "flexion_deg": 86})
    expect(status == 200 and capacity.to_dict() == direct, f"/capacity differs: {status}")
    return f"exceeded {lo:.1f}–{hi:.1f}°; flexors hold {direct['max_load_n']:.1f} N at 86° flexion"


@check
def solve_and_its_results(client, base_url):
    """A small FE solve (h = 8 mm, one angle, flexors) waited for, then its job, result and field."""
    body = SolveBody(angle=94.0, h=8.0, direction=Direction.DOWN)
    reply = post_solve.sync_detailed(client=client, body=body, wait=60.0)
    expect(reply.status_code == 200, f"status {reply.status_code}: {reply.content!r}")
    job = reply.parsed
    expect(isinstance(job, JobWithResult), f"parsed as {type(job).__name__}")
    expect(job.state.value == "succeeded", f"state {job.state}, error {job.error}")
    status, direct = plain_json(base_url, f"/jobs/{job.id}/result")
    expect(status == 200, f"plain GET result: {status}")
    expect(job.result.to_dict() == direct, "the waited-for result differs from /result")
    rows = direct["rows"]
    expect(len(rows) == 4 and {r["load_case"] for r in rows} == {"flexors"}, f"rows {rows}")

    state = get_job.sync(client=client, id=job.id)
    expect(state.state.value == "succeeded", f"GET /jobs/{{id}}: {state.state}")
    result = get_result.sync(client=client, id=job.id)
    expect(result.to_dict() == direct, "GET /jobs/{id}/result differs")
    field = get_vtu.sync(client=client, id=job.id)
    status, vtu = plain(base_url, f"/jobs/{job.id}/result.vtu")
    expect(status == 200 and isinstance(field, str), f"field {type(field).__name__}, plain {status}")
    expect(field.encode() == vtu and "<VTKFile" in field, "the .vtu differs")
    return f"job {job.id}: {len(rows)} rows, {len(vtu)} bytes of VTU"


@check
def sweep_and_effort_on_its_dataset(client, base_url):
    """A quick sweep (three angles, h = 8 mm) becomes a dataset that /effort then answers from."""
    body = SweepBody(angles=[44.0, 104.0, 164.0], h=8.0)
    job = post_sweeps.sync(client=client, body=body, wait=60.0)
    expect(isinstance(job, JobWithResult), f"parsed as {type(job).__name__}")
    expect(job.state.value == "succeeded", f"state {job.state}, error {job.error}")
    dataset = job.result.to_dict()["dataset"]
    reply = get_effort.sync(
        client=client, muscle=MuscleName("brachialis"), angle=100.0, load=50.0, dataset=dataset
    )
    expect(isinstance(reply, Effort), f"parsed as {type(reply).__name__}")
    params = {"muscle": "brachialis", "angle": 100, "load": 50, "dataset": dataset}
    status, direct = plain_json(base_url, "/effort", params)
    expect(status == 200 and reply.to_dict() == direct, f"plain GET: {status} {direct}")
    expect(direct["dataset"] == dataset, f"answered from {direct['dataset']}")
    return f"dataset {dataset}: brachialis {reply.effort_n:.1f} N"


@check
def the_document_itself(client, base_url):
    """The YAML response is generated too (text), and is the document the client was made from."""
    text = openapi_yaml.sync(client=client)
    status, direct = plain(base_url, "/openapi.yaml")
    expect(status == 200 and text.encode() == direct, "the OpenAPI text differs")
    return f"{len(direct)} bytes"


def main():
    base_url = sys.argv[1].rstrip("/")
    # `?wait=` may hold a job POST for up to 60 s by contract.
    client = Client(base_url=base_url, timeout=httpx.Timeout(90.0), raise_on_unexpected_status=True)
    for function in CHECKS:
        outcome = function(client, base_url)
        print(f"ok   {function.__name__}: {outcome}")
    print(f"generated-client: {len(CHECKS)} passed, 0 failed")


if __name__ == "__main__":
    main()
