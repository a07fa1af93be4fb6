"""Commands as instructors and students type them to the robot, each with the parse it must give
or the message it must answer with.  The scene: what the camera of a classroom scene names."""

import pytest

from toolkit.language import CommandError, Perceived, parse

MUG, BOTTLE, BOX, CAN, TALL, SHORT, BOWL = range(1, 8)


def classroom_scene():
    rows = [
        (MUG, "mug", "red", "red mug", 0.09, 0.2),
        (BOTTLE, "bottle", "yellow", "yellow bottle", 0.2, -0.1),
        (BOX, "box", "blue", "blue box", 0.15, 0.1),
        (CAN, "can", "green", "green can", 0.12, 0.0),
        (TALL, "box", "white", "tall white box", 0.25, -0.2),
        (SHORT, "box", "white", "short white box", 0.1, 0.3),
        (BOWL, "bowl", "orange", "orange bowl", 0.06, -0.3),
    ]
    return [Perceived(k, c, col, name, 0.9, (0.5, 0.5, 0.5), h, y) for k, c, col, name, h, y in rows]


def one(query, *terms):
    return [(query, [(tuple(g.split("+")), a) for g, a in terms])]


UNDERSTOOD = [
    ("put the red mug left of the blue box", one(MUG, ("left_of", BOX))),
    ("Can you put the yellow bottle in front of the blue box?", one(BOTTLE, ("in_front_of", BOX))),
    ("Could you place the mug to the right of the can, please?", one(MUG, ("right_of", CAN))),
    ("Put the yellow bottle next to the blue box, please", one(BOTTLE, ("near", BOX))),
    ("Move the yellow bottle so it is behind the blue box", one(BOTTLE, ("behind", BOX))),
    ("move the bottle so that it's behind the box that is blue", one(BOTTLE, ("behind", BOX))),
    ("Stack the yellow bottle on the blue box", one(BOTTLE, ("above", BOX))),
    ("stack the can on top of the tall white box", one(CAN, ("above", TALL))),
    ("Place the yellow bottle in front of and near the blue box", one(BOTTLE, ("in_front_of+near", BOX))),
    ("put the bottle in front of the blue box and close to it", one(BOTTLE, ("in_front_of+near", BOX))),
    ("could the robot put the mug behind the green can", one(MUG, ("behind", CAN))),
    ("I'd like the red mug on the left of the blue box", one(MUG, ("left_of", BOX))),
    ("I'd like you to move the can closer to the bowl", one(CAN, ("near", BOWL))),
    ("I want the mug to be right of the bottle", one(MUG, ("right_of", BOTTLE))),
    ("i would like the bowl in front of the mug", one(BOWL, ("in_front_of", MUG))),
    ("please put the mug down next to the bowl", one(MUG, ("near", BOWL))),
    ("Put the mug down beside the can.", one(MUG, ("near", CAN))),
    ("move the mug a bit to the right of the blue box", one(MUG, ("right_of", BOX))),
    ("shift the can a little to the left of the bottle", one(CAN, ("left_of", BOTTLE))),
    ("slide the bowl slightly behind the can", one(BOWL, ("behind", CAN))),
    ("put the mug right next to the can", one(MUG, ("near", CAN))),
    ("put the mug just behind the box which is blue", one(MUG, ("behind", BOX))),
    ("Take the red mug and put it to the left of the blue box", one(MUG, ("left_of", BOX))),
    ("grab the can and place it on the blue box", one(CAN, ("above", BOX))),
    ("pick up the bowl and set it down behind the bottle", one(BOWL, ("behind", BOTTLE))),
    ("Pick up the green can, put it near the bowl", one(CAN, ("near", BOWL))),
    ("put the yellow one behind the mug", one(BOTTLE, ("behind", MUG))),
    ("put the bottle behind the mug", one(BOTTLE, ("behind", MUG))),
    ("Put the cup behind the bottle", one(MUG, ("behind", BOTTLE))),
    ("put a mug near a can", one(MUG, ("near", CAN))),
    ("put the mug near the tall box", one(MUG, ("near", TALL))),
    ("put the short white box in front of the tall white box", one(SHORT, ("in_front_of", TALL))),
    ("put the short box on the tall box", one(SHORT, ("above", TALL))),
    ("set the bowl alongside the bottle", one(BOWL, ("near", BOTTLE))),
    ("put the can nearer to the mug", one(CAN, ("near", MUG))),
    ("put the can up against the blue box", one(CAN, ("touching", BOX))),
    ("move the can so it touches the blue box", one(CAN, ("touching", BOX))),
    ("put the mug under the bowl", one(MUG, ("below", BOWL))),
    ("put the can to the right side of the bowl", one(CAN, ("right_of", BOWL))),
    ("place the mug on the right-hand side of the bottle", one(MUG, ("right_of", BOTTLE))),
    ("put the mug at the back of the blue box", one(MUG, ("behind", BOX))),
    ("PUT THE MUG LEFT OF THE BLUE BOX!", one(MUG, ("left_of", BOX))),
    ("put the  red   mug left of the blue box", one(MUG, ("left_of", BOX))),
    ("put the mugs near the can", one(MUG, ("near", CAN))),
    ("place the bowl in front of the blue box and near the can", [(BOWL, [(("in_front_of",), BOX), (("near",), CAN)])]),
    ("put the mug behind the blue box and touching it", one(MUG, ("behind+touching", BOX))),
    (
        "put the mug near the can, then move the bowl behind it",
        [(MUG, [(("near",), CAN)]), (BOWL, [(("behind",), MUG)])],
    ),
    (
        "Put the mug left of the blue box. Then put the can in front of it.",
        [(MUG, [(("left_of",), BOX)]), (CAN, [(("in_front_of",), MUG)])],
    ),
    (
        "put the mug near the bowl and then move it behind the bottle",
        [(MUG, [(("near",), BOWL)]), (MUG, [(("behind",), BOTTLE)])],
    ),
    (
        "put the mug left of the box that is blue and put the can near it",
        [(MUG, [(("left_of",), BOX)]), (CAN, [(("near",), MUG)])],
    ),
    (
        "put the mug left of the blue box and put the can near it",
        [(MUG, [(("left_of",), BOX)]), (CAN, [(("near",), MUG)])],
    ),
    ("ok robot, now put the can behind the bowl, thanks", one(CAN, ("behind", BOWL))),
    ("hey robot could you please move the bottle next to the bowl", one(BOTTLE, ("near", BOWL))),
    ("let's put the bowl near the mug", one(BOWL, ("near", MUG))),
    ("the mug goes left of the blue box", one(MUG, ("left_of", BOX))),
    ("the bowl should be behind the bottle", one(BOWL, ("behind", BOTTLE))),
    ("mug left of blue box", one(MUG, ("left_of", BOX))),
    ("red mug → right of bottle", one(MUG, ("right_of", BOTTLE))),
    ("put the mug to the left of the blue box, then put the bowl to the right of the blue box", [
        (MUG, [(("left_of",), BOX)]), (BOWL, [(("right_of",), BOX)])]),
]  # fmt: skip

REFUSED = [
    ("put them near the can", "names more than one object"),
    ("put both boxes left of the mug", "names more than one object"),
    ("put the mug on the table", "Everything stands on the table"),
    ("put the can next to the counter", "Everything stands on the counter"),
    ("put the box near the mug", "'the box' fits 3 objects"),
    ("put the white box near the mug", "'the white box' fits 2 objects (tall white box, short white box)"),
    ("put the boxes near the can", "fits 3 objects"),
    ("put the purple mug near the can", "No object here is 'the purple mug'"),
    ("put the cookie box near the mug", "I do not know the word 'cookie'"),
    ("put the mug somewhere", "No relation in"),
    ("put the mug in front of", "'in front of' of what?"),
    ("put it near the can", "'it' has nothing to refer to"),
    ("put the mug near the mug", "relative to itself"),
    ("put the mug left of the box and the can near the bowl", "to move two objects, put 'then'"),
    ("can you?", "No relation in"),
    ("please", "No relation in"),
    ("put the tin next to the jar", "No object here is 'the jar'"),
    ("put the yellow thing on the green can, then put them behind the bowl", "names more than one object"),
    ("", "The command is empty"),
]


def terms(command):
    return [(s.query, s.terms) for s in command.steps]


def test_the_tables_are_as_long_as_a_class_types():
    assert len(UNDERSTOOD) + len(REFUSED) >= 60


@pytest.mark.parametrize("text, expected", UNDERSTOOD)
def test_understood(text, expected):
    assert terms(parse(text, classroom_scene())) == expected


@pytest.mark.parametrize("text, message", REFUSED)
def test_refused_with_a_message(text, message):
    with pytest.raises(CommandError) as e:
        parse(text, classroom_scene())
    assert message in str(e.value)
