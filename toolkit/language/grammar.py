"""The words the command parser knows, as people type them to a robot.

Every list is our choice (the paper gives goals, not words).  command.py reads them:

    REQUESTS   words that open a request and carry no placement: "can you", "I'd like you to"
    FILLERS    words dropped wherever they stand: "please", "so that it is", "a bit", "down"
    VERBS      verbs of placement at a step's start: "put", "stack", "pick up", "take"
    RELATIONS  the phrases of each predicate, e.g. "closer to" for near, "on top of" for above
    CATEGORIES the words of each category the classifier names, with their plurals
"""

RELATIONS = {
    "left_of": (
        "left of", "to the left of", "on the left of", "on the left side of", "to the left side of",
        "at the left of", "on the left hand side of", "left side of", "to left of",
    ),
    "right_of": (
        "right of", "to the right of", "on the right of", "on the right side of", "to the right side of",
        "at the right of", "on the right hand side of", "right side of", "to right of",
    ),
    "in_front_of": ("in front of", "before", "ahead of", "in the front of", "at the front of", "front of"),
    "behind": ("behind", "in back of", "at the back of", "back of", "to the back of", "at the rear of"),
    "near": (
        "near", "near to", "next to", "close to", "closer to", "nearer to", "nearer", "beside", "by",
        "nearby", "alongside", "adjacent to", "by the side of", "close by", "right by", "right beside",
    ),
    "above": ("on top of", "on", "onto", "on to", "above", "over", "upon", "atop", "on the top of"),
    "below": ("under", "below", "beneath", "underneath"),
    "touching": ("touching", "against", "up against", "touches", "in contact with"),
}  # fmt: skip
REQUESTS = tuple(
    p.split()
    for p in (
        "can you", "could you", "would you", "will you", "can the robot", "could the robot",
        "would the robot", "robot", "hey robot", "please", "kindly", "now", "ok", "okay",
        "first", "finally", "also", "and", "go ahead and", "let's", "lets", "try to", "i'd like you to",
        "i would like you to", "i'd like to", "i would like to", "i'd like", "i would like",
        "i want you to", "i want to", "i want", "i need you to", "i need", "you should", "you can",
    )
)  # fmt: skip
FILLERS = tuple(
    p.split()
    for p in (
        "please", "thanks", "thank you", "for me", "if you can", "if possible", "so that it is",
        "so that it's", "so that it sits", "so that it ends up", "so that it stands", "so it is",
        "so it's", "so it sits", "so it ends up", "so it stands", "so that", "so it", "to be", "to go",
        "to sit", "to stand", "to end up", "ends up", "it's", "is", "a little bit", "a bit", "a little",
        "slightly", "just", "directly", "somewhat", "down", "that is", "which is", "that's", "goes",
        "should go", "should be", "needs to go", "needs to be", "sits", "belongs",
    )
)  # fmt: skip
VERBS = (
    "put", "place", "move", "set", "stand", "bring", "position", "arrange", "stack", "take", "grab",
    "pick up", "lift", "drop", "lay", "slide", "shift", "get", "carry", "relocate", "leave",
)  # fmt: skip
VERB_WORDS = {v.split()[0] for v in VERBS}
PRONOUNS = ("it",)  # an object named before: see command.resolve
PLURAL_PRONOUNS = ("them", "they", "both", "all", "everything", "each")
SURFACES = ("table", "counter", "countertop", "shelf", "floor", "kitchen", "surface")
ARTICLES = ("the", "a", "an", "one", "object", "thing", "item", "this")
CATEGORY_WORDS = {
    "mug": ("mug", "cup", "pitcher", "jug"),
    "bowl": ("bowl", "dish"),
    "bottle": ("bottle", "flask"),
    "box": ("box", "carton", "package", "packet", "pack"),
    "can": ("can", "tin"),
    "cylinder": ("cylinder", "jar", "tube", "canister"),
}
COLOUR_SYNONYMS = {"gray": "grey", "violet": "purple", "cyan": "teal", "turquoise": "teal"}


def plural(word: str) -> str:
    """box -> boxes, mug -> mugs (the categories' words are regular)."""
    return word + ("es" if word.endswith(("s", "x", "sh", "ch")) else "s")


CATEGORY = {w: c for c, ws in CATEGORY_WORDS.items() for w in ws} | {
    plural(w): c for c, ws in CATEGORY_WORDS.items() for w in ws
}
PHRASES = sorted(((tuple(p.split()), pred) for pred, ps in RELATIONS.items() for p in ps), key=lambda x: -len(x[0]))
