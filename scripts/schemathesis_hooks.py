"""schemathesis hooks (loaded by scripts/schemathesis.toml): the client rules of this API that no
OpenAPI document can state, applied to the requests the fuzzer means to be valid.

Alternative query parameters: `angle` or `flexion_deg`, `load` or `mass_kg`, `max_effort` or
`max_utilization` — exactly one of each pair where the operation needs one (400 otherwise). Each
is its own optional parameter in the document, so that generated clients get one argument per
parameter, and the fuzzer draws each independently: most "valid" requests broke a pair and were
refused, which says nothing about the values. Here a valid request keeps the first of a pair
drawn together, and gets a documented example for a pair it left out. Requests meant to be
invalid are left as drawn, and tests/http/{contract,limits}.rs check the pairs' refusals.

`sharing` and `without`: `without` leaves muscles out of the two criteria computed from the
model's geometry (`rigid`, `static_optimization`) and is refused with `fe` (422), with an unknown
muscle name (404), and those criteria are refused on the `paper` dataset, which has no geometry
(422). Drawn independently, most valid-looking requests broke one of these. Here a valid request
that draws `without` gets a muscle list the API accepts and a geometric criterion, and one with
a geometric criterion does not ask for `paper`; tests/http/limits.rs checks the refusals.

An `Idempotency-Key` names one request: the same key with the same body replays the job, and
the same key with another body is refused with 422 (the IETF idempotency-key draft). The fuzzer
draws keys from a few values and sends each with many bodies, so nearly every valid job request
after the first was refused for its key, which says nothing about the body; its warnings then
blamed the schema ("mostly rejected generated data"). Here a valid request's key is made its own:
the drawn key plus a digest of the operation and body. The same body keeps the same key, so
replays are still exercised; keys the fuzzer means to be invalid are left as drawn.
"""

import hashlib
import json

import schemathesis
from schemathesis.generation import GenerationMode

HEADER = "Idempotency-Key"
# The header's documented pattern allows 1–255 visible ASCII characters.
MAX_KEY_LENGTH = 255
DIGEST_CHARS = 16


def request_digest(case):
    """A digest of what makes two job requests different: the operation and the body."""
    body = case.body if isinstance(case.body, (dict, list, str, int, float, bool, type(None))) else repr(case.body)
    text = json.dumps([case.operation.label, body], sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:DIGEST_CHARS]


def is_positive(case):
    meta = getattr(case, "meta", None)
    return meta is not None and meta.generation.mode == GenerationMode.POSITIVE


# Per operation: its alternative pairs, and for a pair it needs, the value given when neither is.
ALTERNATIVES = {
    "GET /effort": [("angle", "flexion_deg", 119.0), ("load", "mass_kg", 235.0)],
    "GET /plots/curves.svg": [("angle", "flexion_deg", None), ("load", "mass_kg", 150.0)],
    "GET /limits": [("load", "mass_kg", 150.0), ("max_effort", "max_utilization", 200.0)],
    "GET /capacity": [("angle", "flexion_deg", 94.0), ("max_effort", "max_utilization", None)],
}


def one_of_each_pair(case):
    pairs = ALTERNATIVES.get(case.operation.label)
    if not pairs or not isinstance(case.query, dict):
        return
    for first, second, default in pairs:
        if first in case.query and second in case.query:
            del case.query[second]
        elif first not in case.query and second not in case.query and default is not None:
            case.query[first] = default


# The muscle lists a valid `without` may name (one muscle of each group, or none).
WITHOUT_LISTS = ["brachioradialis", "lateral_triceps", ""]
GEOMETRIC_SHARING = ("rigid", "static_optimization")


def sharing_rules(case):
    if not isinstance(case.query, dict) or "sharing" not in case.query and "without" not in case.query:
        return
    if "without" in case.query:
        drawn = str(case.query["without"])
        case.query["without"] = WITHOUT_LISTS[len(drawn) % len(WITHOUT_LISTS)]
        if case.query.get("sharing") not in GEOMETRIC_SHARING:
            case.query["sharing"] = GEOMETRIC_SHARING[len(drawn) % 2]
    if case.query.get("sharing") in GEOMETRIC_SHARING and case.query.get("dataset") == "paper":
        del case.query["dataset"]


@schemathesis.hook
def before_call(context, case, kwargs):
    if is_positive(case):
        one_of_each_pair(case)
        sharing_rules(case)
    headers = case.headers
    key = headers.get(HEADER) if headers else None
    if not isinstance(key, str) or not is_positive(case):
        return
    suffix = "-" + request_digest(case)
    headers[HEADER] = key[: MAX_KEY_LENGTH - len(suffix)] + suffix
