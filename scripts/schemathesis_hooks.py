"""schemathesis hooks (loaded by scripts/schemathesis.toml): the one client rule of this API that
no OpenAPI document can state, applied to the requests the fuzzer means to be valid.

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


@schemathesis.hook
def before_call(context, case, kwargs):
    headers = case.headers
    key = headers.get(HEADER) if headers else None
    if not isinstance(key, str) or not is_positive(case):
        return
    suffix = "-" + request_digest(case)
    headers[HEADER] = key[: MAX_KEY_LENGTH - len(suffix)] + suffix
