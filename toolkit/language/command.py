"""Commands in words, parsed offline with a small grammar (no language model).

    command = parse("put the red mug left of the yellow box, then move the can near it", seen)
    command.steps  ->  [Step(query, [(goal, anchor), ...]), ...]

    command  := step ( "then" | ", then" | "and then" | ";" | "after that" | ". " | "and" verb ) step ...
    step     := [request] [verb] object relation [object] ( ["and" | ","] relation [object] ) ...
    request  := "can you" | "could the robot" | "I'd like" | "please" | ...   (grammar.REQUESTS)
    verb     := put | place | move | stack | "pick up" | "take X and put it" | ...   (grammar.VERBS)
    object   := [the | a | an] word ...   or "it"
    relation := a phrase of RELATIONS: "to the left of", "next to", "closer to", "on top of", ...

Fillers ("please", "so that it is", "a bit", "down") are dropped wherever they stand.  A relation
with no object of its own shares the next one's: "in front of and near the blue box".  "It" is the
step's latest anchor ("near the box and touching it"), else the previous step's object.

Words of an object name its colour, its category (or a synonym: "cup" for mug, "tin" for can)
and, where two objects share a name, "tall", "short", "left", "middle" or "right" (names.py).
Directions are as the robot sees the scene: left is its left, "in front of" is nearer to it.
An unknown word, an object that is not there, or a phrase that fits several objects raises a
CommandError whose message lists the objects in the scene.
"""

import re
from dataclasses import dataclass, field

from .grammar import (
    ARTICLES,
    CATEGORY,
    COLOUR_SYNONYMS,
    FILLERS,
    PHRASES,
    PLURAL_PRONOUNS,
    PRONOUNS,
    RELATIONS,
    REQUESTS,
    SURFACES,
    VERB_WORDS,
    VERBS,
)
from .names import COLOURS, TELL_APART

STEP_BREAK = re.compile(r"\s*(?:,\s*)?(?:and\s+)?\bthen\b\s*|\s*;\s*|\s*(?:,\s*)?(?:and\s+)?after that\s*|\.\s+")
AND_VERB = re.compile(rf"\s*,?\s*\band\s+(?=(?:{'|'.join(VERBS)})\b)")
MAX_CHARS = 500  # our choice: a command longer than this is refused (a class types sentences, not essays)
MAX_STEPS = 5  # our choice: steps planned for one command (each plans for about a second)


SAID = {p: words[0] for p, words in RELATIONS.items()} | {  # a predicate in words (Step.sentence)
    "above": "on top of",
    "centered": "centred on",
    "aligned": "aligned with",
}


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

    def sentence(self, names: dict) -> str:
        """The step as the robot understood it, in words: "move the red box on top of the tall blue
        cylinder", "move the mug in front of and near the box and left of the can"."""
        terms = [" and ".join(SAID[p] for p in g) + f" the {names[a]}" for g, a in self.terms]
        return f"move the {names[self.query]} " + " and ".join(terms)


@dataclass
class Command:
    text: str
    steps: list = field(default_factory=list)

    def describe(self, names: dict) -> str:
        return "\n".join(f"step {n}: {s.describe(names)}" for n, s in enumerate(self.steps, start=1))

    def sentences(self, names: dict) -> list:
        """Each step in words (Step.sentence)."""
        return [s.sentence(names) for s in self.steps]


def listing(seen) -> str:
    return "The objects here are: " + ", ".join(p.name for p in seen) + "."


def _tokens(text):
    text = text.lower().replace("-", " ").replace("_", " ").replace("\u2019", "'")
    text = re.sub(r"[^\w,' ]", " ", text)
    return re.sub(r"\s*,\s*", " , ", text).split()


def _drop(tokens, phrases):
    """tokens without any of the phrases (lists of words), wherever they stand, longest first."""
    phrases = sorted(phrases, key=len, reverse=True)
    out, i = [], 0
    while i < len(tokens):
        hit = next((p for p in phrases if tokens[i : i + len(p)] == p), None)
        i += len(hit) if hit else 1
        if not hit:
            out.append(tokens[i - 1])
    return out


def _lead(tokens):
    """tokens without the request words, verbs and commas that open a step ("can you put ...")."""
    opening = sorted(list(REQUESTS) + [v.split() for v in VERBS] + [[","]], key=len, reverse=True)
    while True:
        hit = next((p for p in opening if tokens[: len(p)] == p), None)
        if not hit:
            return tokens
        tokens = tokens[len(hit) :]


def clean(text: str) -> list:
    """The words of a step that name objects and relations: requests, fillers and verbs dropped."""
    return _lead(_drop(_lead(_tokens(text)), FILLERS))


def _relations(tokens):
    """[(start, end, predicate)] of the relation phrases in tokens, left to right, longest first."""
    out, i = [], 0
    while i < len(tokens):
        for words, pred in PHRASES:
            if tuple(tokens[i : i + len(words)]) == words:
                out.append((i, i + len(words), pred))
                i += len(words)
                break
        else:
            i += 1
    return out


def _trim(words):
    """An object's words without commas, a joining "and" at the end, and "right" as in "right next to"."""
    words = [w for w in words if w != ","]
    for _ in range(2):
        if words and words[-1] == "and":
            words = words[:-1]
        if words and words[-1] == "right" and (len(words) == 1 or words[-2] not in ARTICLES):
            words = words[:-1]
    return words


def _query_words(words):
    """The object to move: the words before the first relation, cut at "and put it" ("take X and put it ...")."""
    for j in range(len(words) - 1):
        if words[j] in ("and", ",") and words[j + 1] in VERB_WORDS:
            return _trim(words[:j])
    return _trim(words)


def _check_words(words, phrase, seen):
    if any(w in PLURAL_PRONOUNS for w in words):
        raise CommandError(
            f"{phrase!r} names more than one object; the robot moves one object at a time: name it, "
            f"e.g. 'the {seen[0].name}'."
        )
    if any(w in SURFACES for w in words):
        raise CommandError(
            f"Everything stands on the {next(w for w in words if w in SURFACES)}; place the object relative "
            f"to another object, e.g. 'left of the {seen[0].name}'. {listing(seen)}"
        )
    if "and" in words:
        raise CommandError(f"I read {phrase!r} as one object; to move two objects, put 'then' between the steps.")


def resolve(words: list, seen: list, previous: int | None = None) -> int:
    """The segment id that an object phrase names (see the module's docstring)."""
    phrase = " ".join(words)
    words = [w for w in words if w not in ARTICLES]
    _check_words(words, phrase, seen)
    if len(words) == 1 and words[0] in PRONOUNS:
        if previous is None:
            raise CommandError(f"'it' has nothing to refer to in the first step. {listing(seen)}")
        return previous
    if not words:
        raise CommandError(f"Say which object: {phrase!r} names none. {listing(seen)}")
    colours, cats, marks, own = set(), set(), set(), set()
    names_own = {w for p in seen if p.category not in CATEGORY.values() for w in p.name.split()}  # "the padlock"
    for w in words:
        w = COLOUR_SYNONYMS.get(w, w)
        if w in COLOURS:
            colours.add(w)
        elif w in CATEGORY:
            cats.add(CATEGORY[w])
        elif w in TELL_APART:
            marks.add(w)
        elif w in names_own:
            own.add(w)
        else:
            raise CommandError(f"I do not know the word {w!r} (in {phrase!r}). {listing(seen)}")
    fits = [p for p in seen if colours <= {p.colour} and cats <= {p.category} and (marks | own) <= set(p.name.split())]
    if not fits:
        raise CommandError(f"No object here is {phrase!r}. {listing(seen)}")
    said = colours | cats | marks | own  # the phrase's words, synonyms as the names have them
    exact = [p for p in fits if set(p.name.split()) == said]
    fits = exact if len(exact) == 1 else fits  # "the red box" beside "the left red box" (identity.py)
    if len(fits) > 1:
        names = ", ".join(p.name for p in fits)
        raise CommandError(f"{phrase!r} fits {len(fits)} objects ({names}); say which, e.g. {fits[0].name!r}.")
    return fits[0].segment


def _terms(tokens, rels, seen, query, previous):
    """{anchor: [predicate, ...]} in the order named; relations with no object of their own
    ("in front of and near the box") share the next one's, and "it" is this step's latest anchor."""
    terms, waiting, latest = {}, [], None
    for n, (start, end, pred) in enumerate(rels):
        stop = rels[n + 1][0] if n + 1 < len(rels) else len(tokens)
        words = _trim(tokens[end:stop])
        waiting.append(pred)
        if not words and n + 1 < len(rels):
            continue
        if not words:
            raise CommandError(f"{' '.join(tokens[start:end])!r} of what? Name an object after it. {listing(seen)}")
        anchor = resolve(words, seen, previous if latest is None else latest)
        if anchor == query:
            raise CommandError(f"The object to move cannot be placed relative to itself ({' '.join(words)!r}).")
        terms.setdefault(anchor, [])
        terms[anchor] += [p for p in waiting if p not in terms[anchor]]
        waiting, latest = [], anchor
    return terms


def parse_step(text: str, seen: list, previous: int | None = None) -> Step:
    tokens = clean(text)
    rels = _relations(tokens)
    if not rels:
        said = ", ".join(f"'{ps[0]}'" for ps in RELATIONS.values())
        raise CommandError(f"No relation in {text.strip()!r}: say where, with one of {said}.")
    query_words = _query_words(tokens[: rels[0][0]])
    if not query_words:
        raise CommandError(f"Say which object to move in {text.strip()!r}. {listing(seen)}")
    query = resolve(query_words, seen, previous)
    terms = _terms(tokens, rels, seen, query, previous)
    return Step(query, [(tuple(g), a) for a, g in terms.items()], text.strip())


def _steps(text):
    """The command's steps: split at "then", ";" and ". ", and at "and put ..." after a step that
    has its relation (so "take the mug and put it left of the box" stays one step)."""
    out = []
    for part in STEP_BREAK.split(text):
        for piece in AND_VERB.split(part):
            if out and not _relations(clean(out[-1])):
                out[-1] = f"{out[-1]} and {piece}"
            elif piece.strip(" ,."):
                out.append(piece)
    return [p for p in out if p.strip(" ,.")]


def parse(text: str, seen: list) -> Command:
    """Every step of a command, resolved against the perceived objects `seen` (names.perceive)."""
    if not text or not text.strip():
        raise CommandError(f"The command is empty; for example 'put the red mug left of the box'. {listing(seen)}")
    if not seen:
        raise CommandError("The robot sees no objects to name in this scene.")
    if len(text) > MAX_CHARS:
        raise CommandError(f"The command is {len(text)} characters long; at most {MAX_CHARS} are read.")
    parts = _steps(text.lower())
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
