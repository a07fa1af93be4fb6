"""Commands in words, parsed offline with a small grammar (no language model).

    command = parse("put the red mug left of the yellow box, then move the can near it", seen)
    command.steps  ->  [Step(query, [(goal, anchor), ...]), ...]

    command  := step ( "then" | ", then" | "and then" | ";" | "after that" ) step ...
    step     := [verb] object relation object ( ["and" | ","] relation object ) ...
    verb     := put | place | move | set | stand | bring | position | arrange
    object   := [the | a | an] word ...   or "it" (the previous step's object)
    relation := a phrase of RELATIONS: "to the left of", "next to", "on top of", ...

Words of an object name its colour, its category (or a synonym: "cup" for mug, "tin" for can)
and, where two objects share a name, "tall", "short", "left", "middle" or "right" (names.py).
Directions are as the robot sees the scene: left is its left, "in front of" is nearer to it.
An unknown word, an object that is not there, or a phrase that fits several objects raises a
CommandError whose message lists the objects in the scene.
"""

import re
from dataclasses import dataclass, field

from .names import COLOURS, TELL_APART

RELATIONS = {
    "left_of": ("left of", "to the left of", "on the left of", "on the left side of", "at the left of"),
    "right_of": ("right of", "to the right of", "on the right of", "on the right side of", "at the right of"),
    "in_front_of": ("in front of", "before", "ahead of"),
    "behind": ("behind", "in back of", "at the back of", "back of"),
    "near": ("near", "near to", "next to", "close to", "beside", "by", "nearby"),
    "above": ("on top of", "on", "onto", "above", "over", "upon"),
    "below": ("under", "below", "beneath", "underneath"),
    "touching": ("touching", "against", "up against"),
}
CATEGORY_WORDS = {
    "mug": ("mug", "cup", "pitcher", "jug"),
    "bowl": ("bowl", "dish"),
    "bottle": ("bottle", "flask"),
    "box": ("box", "carton", "package", "packet", "pack"),
    "can": ("can", "tin"),
    "cylinder": ("cylinder", "jar", "tube", "canister"),
}
COLOUR_SYNONYMS = {"gray": "grey", "violet": "purple", "cyan": "teal", "turquoise": "teal"}
VERBS = ("put", "place", "move", "set", "stand", "bring", "position", "arrange", "please")
ARTICLES = ("the", "a", "an", "one", "object", "thing")
STEP_BREAK = re.compile(r"\s*(?:,\s*)?(?:and\s+)?\bthen\b\s*|\s*;\s*|\s*(?:,\s*)?(?:and\s+)?after that\s*")
MAX_CHARS = 500  # our choice: a command longer than this is refused (a class types sentences, not essays)
MAX_STEPS = 5  # our choice: steps planned for one command (each plans for about a second)
_PHRASES = sorted(((tuple(p.split()), pred) for pred, ps in RELATIONS.items() for p in ps), key=lambda x: -len(x[0]))
_CATEGORY = {w: c for c, ws in CATEGORY_WORDS.items() for w in ws}


class CommandError(ValueError):
    """A command that cannot be carried out as worded; the message says why and what is there."""


@dataclass
class Step:
    query: int
    terms: list  # [(goal tuple, anchor id), ...], one term per anchor
    text: str  # the words of this step

    def describe(self, names: dict) -> str:
        """(query, [(predicate, anchor), ...]) with the perceived names, e.g.
        (red mug, [(left_of, yellow box)])."""
        terms = ", ".join(f"({'+'.join(g)}, {names[a]})" for g, a in self.terms)
        return f"({names[self.query]}, [{terms}])"


@dataclass
class Command:
    text: str
    steps: list = field(default_factory=list)

    def describe(self, names: dict) -> str:
        return "\n".join(f"step {n}: {s.describe(names)}" for n, s in enumerate(self.steps, start=1))


def listing(seen) -> str:
    return "The objects here are: " + ", ".join(p.name for p in seen) + "."


def _tokens(text):
    text = re.sub(r"[^\w,' ]", " ", text.lower().replace("-", " ").replace("_", " "))
    return re.sub(r"\s*,\s*", " , ", text).split()


def _relations(tokens):
    """[(start, end, predicate)] of the relation phrases in tokens, left to right, longest first."""
    out, i = [], 0
    while i < len(tokens):
        for words, pred in _PHRASES:
            if tuple(tokens[i : i + len(words)]) == words:
                out.append((i, i + len(words), pred))
                i += len(words)
                break
        else:
            i += 1
    return out


def resolve(words: list, seen: list, previous: int | None = None) -> int:
    """The segment id that an object phrase names (see the module's docstring)."""
    phrase = " ".join(words)
    words = [w for w in words if w not in ARTICLES]
    if words == ["it"]:
        if previous is None:
            raise CommandError(f"'it' has nothing to refer to in the first step. {listing(seen)}")
        return previous
    if not words:
        raise CommandError(f"Say which object: {phrase!r} names none. {listing(seen)}")
    colours, cats, marks = set(), set(), set()
    for w in words:
        w = COLOUR_SYNONYMS.get(w, w)
        if w in COLOURS:
            colours.add(w)
        elif w in _CATEGORY:
            cats.add(_CATEGORY[w])
        elif w in TELL_APART:
            marks.add(w)
        else:
            raise CommandError(f"I do not know the word {w!r} (in {phrase!r}). {listing(seen)}")
    fits = [p for p in seen if colours <= {p.colour} and cats <= {p.category} and marks <= set(p.name.split())]
    if not fits:
        raise CommandError(f"No object here is {phrase!r}. {listing(seen)}")
    if len(fits) > 1:
        names = ", ".join(p.name for p in fits)
        raise CommandError(f"{phrase!r} fits {len(fits)} objects ({names}); say which, e.g. {fits[0].name!r}.")
    return fits[0].segment


def parse_step(text: str, seen: list, previous: int | None = None) -> Step:
    tokens = _tokens(text)
    while tokens and tokens[0] in VERBS:
        tokens = tokens[1:]
    rels = _relations(tokens)
    if not rels:
        said = ", ".join(f"'{ps[0]}'" for ps in RELATIONS.values())
        raise CommandError(f"No relation in {text.strip()!r}: say where, with one of {said}.")
    query_words = [t for t in tokens[: rels[0][0]] if t != ","]
    if not query_words:
        raise CommandError(f"Say which object to move in {text.strip()!r}. {listing(seen)}")
    query = resolve(query_words, seen, previous)
    terms = {}
    for n, (start, end, pred) in enumerate(rels):
        stop = rels[n + 1][0] if n + 1 < len(rels) else len(tokens)
        words = [t for t in tokens[end:stop] if t != ","]
        if n + 1 < len(rels) and words and words[-1] == "and":
            words = words[:-1]
        if not words:
            raise CommandError(f"{' '.join(tokens[start:end])!r} of what? Name an object after it. {listing(seen)}")
        anchor = resolve(words, seen, previous)
        if anchor == query:
            raise CommandError(f"The object to move cannot be placed relative to itself ({' '.join(words)!r}).")
        terms.setdefault(anchor, [])
        if pred not in terms[anchor]:
            terms[anchor].append(pred)
    return Step(query, [(tuple(g), a) for a, g in terms.items()], text.strip())


def parse(text: str, seen: list) -> Command:
    """Every step of a command, resolved against the perceived objects `seen` (names.perceive)."""
    if not text or not text.strip():
        raise CommandError(f"The command is empty; for example 'put the red mug left of the box'. {listing(seen)}")
    if not seen:
        raise CommandError("The robot sees no objects to name in this scene.")
    if len(text) > MAX_CHARS:
        raise CommandError(f"The command is {len(text)} characters long; at most {MAX_CHARS} are read.")
    parts = [p for p in STEP_BREAK.split(text.lower()) if p.strip(" ,")]
    if not parts:
        raise CommandError(f"The command {text.strip()!r} has no step; say what to put where. {listing(seen)}")
    if len(parts) > MAX_STEPS:
        raise CommandError(f"The command has {len(parts)} steps; at most {MAX_STEPS} steps are planned at once.")
    out, previous = Command(text), None
    for part in parts:
        step = parse_step(part, seen, previous)
        out.steps.append(step)
        previous = step.query
    return out
