"""What each of the classroom's API calls accepts: every field by type and range, in one place.

    read("scene", b'{"seed": 3}')   # {"seed": 3, "setting": "counter"}
    read("scene", b'{"seed": 1.7}') # ValueError: seed must be a whole number from 0 to 2147483647, not 1.7

A body is a JSON object of at most MAX_BODY bytes; a field not listed is refused, a field left
out takes its default.  A refusal is a ValueError whose message the page shows (a 400).
"""

import json
from dataclasses import dataclass

from .. import config as C
from ..language.command import MAX_CHARS
from ..planning.settings import ALL_PRESETS, DEFAULT_PRESET
from .session import DISCRIMINATORS
from .worlds import SETTINGS

MAX_BODY = 64 * 1024  # our choice: bytes of a request's body (a command is at most MAX_CHARS characters)
MAX_SEED = 2**31 - 1  # seeds 0 .. 2^31 - 1, as on the command line


@dataclass(frozen=True)
class Whole:
    low: int
    high: int
    default: int

    def check(self, name, v):
        if isinstance(v, bool) or not isinstance(v, int) or not self.low <= v <= self.high:
            raise ValueError(f"{name} must be a whole number from {self.low} to {self.high}, not {json.dumps(v)[:40]}")
        return v


@dataclass(frozen=True)
class Text:
    most: int
    default: str = ""

    def check(self, name, v):
        if not isinstance(v, str):
            raise ValueError(f"{name} must be text, not {json.dumps(v)[:40]}")
        if len(v) > self.most:
            raise ValueError(f"{name} is {len(v)} characters long; at most {self.most} are read")
        return v


@dataclass(frozen=True)
class OneOf:
    choices: tuple
    default: str

    def check(self, name, v):
        if not isinstance(v, str) or v not in self.choices:
            raise ValueError(f"unknown {name} {json.dumps(v)[:40]}; choose from {', '.join(self.choices)}")
        return v


FIELDS = {
    "scene": {
        "seed": Whole(0, MAX_SEED, 0),
        "setting": OneOf(tuple(SETTINGS), "counter"),
        "objects": OneOf(C.OBJECT_SETS, C.SHOWN_OBJECT_SET),
    },
    "plan": {
        "command": Text(MAX_CHARS),
        "preset": OneOf(ALL_PRESETS, DEFAULT_PRESET),
        "discriminator": OneOf(DISCRIMINATORS, DISCRIMINATORS[0]),
    },
    "parse": {"command": Text(MAX_CHARS)},
    "demo": {
        "seed": Whole(0, MAX_SEED, 0),
        "setting": OneOf(tuple(SETTINGS), "counter"),
        "objects": OneOf(C.OBJECT_SETS, C.SHOWN_OBJECT_SET),
        "command": Text(MAX_CHARS),
    },
    "execute": {},
    "cancel": {},
}


def read(call: str, body: bytes) -> dict:
    """The fields of `call`'s body, checked, with defaults filled in (see the module's docstring)."""
    if len(body) > MAX_BODY:
        raise ValueError(f"the request's body is {len(body)} bytes; at most {MAX_BODY} are read")
    try:
        given = json.loads(body or b"{}")
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise ValueError("the request's body is not JSON") from None
    if not isinstance(given, dict):
        raise ValueError('the request\'s body must be a JSON object, e.g. {"seed": 3}')
    fields = FIELDS[call]
    unknown = sorted(set(given) - set(fields))
    if unknown:
        allowed = ", ".join(fields) or "none"
        raise ValueError(f"unknown field {unknown[0][:40]!r} for {call}; its fields: {allowed}")
    return {k: f.check(k, given[k]) if k in given else f.default for k, f in fields.items()}
