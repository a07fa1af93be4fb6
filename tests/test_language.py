"""Commands in words: the parser on good and bad commands, colour and category names on scenes whose
truth is known, and the parse carried into plans."""

import numpy as np
import pytest

from toolkit.language import CommandError, Perceived, parse
from toolkit.language.names import colour_name, name_segments, world_colours
from toolkit.world.tasks import make_task


def seen_objects():
    rows = [
        (1, "mug", "red", 0.09, 0.2),
        (2, "box", "yellow", 0.21, -0.1),
        (3, "box", "blue", 0.17, 0.1),
        (4, "can", "yellow", 0.13, 0.0),
        (5, "bottle", "green", 0.19, -0.3),
    ]
    return [Perceived(k, c, col, f"{col} {c}", 0.9, (0.5, 0.5, 0.5), h, y) for k, c, col, h, y in rows]


def terms(command):
    return [(s.query, s.terms) for s in command.steps]


def test_one_step_with_synonyms_and_the_robots_directions():
    seen = seen_objects()
    assert terms(parse("put the red mug left of the yellow box", seen)) == [(1, [(("left_of",), 2)])]
    assert terms(parse("Place the cup to the right of the blue box.", seen)) == [(1, [(("right_of",), 3)])]
    assert terms(parse("move the tin on top of the blue carton", seen)) == [(4, [(("above",), 3)])]
    assert terms(parse("set the green bottle next to the mug", seen)) == [(5, [(("near",), 1)])]
    assert terms(parse("put the can in front of the bottle", seen)) == [(4, [(("in_front_of",), 5)])]


def test_two_anchors_and_two_predicates_on_one_anchor():
    seen = seen_objects()
    c = parse("place the bottle in front of the blue box and near the can", seen)
    assert terms(c) == [(5, [(("in_front_of",), 3), (("near",), 4)])]
    c = parse("put the mug behind the yellow box and touching the yellow box", seen)
    assert terms(c) == [(1, [(("behind", "touching"), 2)])]


def test_steps_in_sequence_and_it():
    seen = seen_objects()
    c = parse("move the can behind the blue box, then put the mug to the right of the can", seen)
    assert terms(c) == [(4, [(("behind",), 3)]), (1, [(("right_of",), 4)])]
    c = parse("put the mug near the can; then move it left of the green bottle", seen)
    assert terms(c) == [(1, [(("near",), 4)]), (1, [(("left_of",), 5)])]
    names = {p.segment: p.name for p in seen}
    assert c.describe(names) == "step 1: (red mug, [(near, yellow can)])\nstep 2: (red mug, [(left_of, green bottle)])"


@pytest.mark.parametrize(
    "text, message",
    [
        ("put the cookie box near the mug", "I do not know the word 'cookie'"),
        ("put the purple mug near the can", "No object here is 'the purple mug'"),
        ("put the box left of the mug", "'the box' fits 2 objects (yellow box, blue box)"),
        ("put the mug somewhere", "No relation in"),
        ("put the mug near the mug", "cannot be placed relative to itself"),
        ("move it near the can", "'it' has nothing to refer to"),
        ("put the mug left of", "of what?"),
        ("   ", "The command is empty"),
    ],
)
def test_bad_commands_say_what_is_wrong_and_what_is_there(text, message):
    with pytest.raises(CommandError) as e:
        parse(text, seen_objects())
    assert message in str(e.value)
    if "relative to itself" not in message and "No relation" not in message:
        assert "red mug, yellow box, blue box, yellow can, green bottle" in str(e.value) or "fits" in message


def test_colour_words():
    assert colour_name((0.66, 0.1, 0.09)) == "red"
    assert colour_name((0.19, 0.36, 0.73)) == "blue"
    assert colour_name((0.7, 0.63, 0.09)) == "yellow"
    assert colour_name((0.3, 0.64, 0.28)) == "green"
    assert colour_name((0.8, 0.8, 0.79)) == "white"
    assert colour_name((0.4, 0.25, 0.1)) == "brown"
    assert colour_name((0.05, 0.05, 0.05)) == "black"


def test_a_rendered_scene_gets_the_colours_its_objects_have_and_unique_names():
    """The held-out objects' colours and categories are known (world.objects, models.classifier): the
    names read from the rendered image and the clouds match them."""
    truth = {
        "red_mug": "red",
        "juice_carton": "green",
        "macaroni_box": "blue",
        "mustard_bottle": "yellow",
        "sauce_bottle": "red",
        "cookie_box": "yellow",
        "parmesan_can": "yellow",
        "large_pitcher": "blue",
    }
    from toolkit.models.classifier import HELD_OUT_CATEGORY, load_classifier

    rel, clf = load_classifier()
    checked = right = 0
    for seed in range(3):
        task = make_task(seed)
        colours = world_colours(task.world)
        seen = name_segments(task.obs.points, task.obs.labels, colours, rel, clf)
        assert len({p.name for p in seen}) == len(seen)  # every name tells one object
        for p in seen:
            assert p.colour == truth[task.names[p.segment - 1]], (p, task.names[p.segment - 1])
            checked += 1
            right += p.category == HELD_OUT_CATEGORY[task.names[p.segment - 1]]
    assert checked >= 9 and right >= 0.75 * checked  # the shipped classifier's categories, graded by the truth


def test_names_come_from_the_cloud_and_the_image_not_the_simulator():
    """Two segments with equal clouds and colours get names told apart by where they stand."""
    from toolkit.models.classifier import load_classifier

    rel, clf = load_classifier()
    rng = np.random.default_rng(0)
    box = rng.uniform(-0.03, 0.03, (300, 3)) + (0.5, 0.0, 0.05)
    points = np.concatenate([box + (0, 0.15, 0), box - (0, 0.15, 0)]).astype(np.float32)
    labels = np.repeat([1, 2], 300)
    seen = name_segments(points, labels, {1: (0.7, 0.1, 0.1), 2: (0.7, 0.1, 0.1)}, rel, clf)
    assert seen[0].category == seen[1].category
    assert [p.name.split()[0] for p in seen] == ["left", "right"]


def test_plan_command_on_a_live_and_a_saved_scene(tmp_path, capsys):
    """`plan --command` names the objects of task 3, parses and plans; `plan --save` keeps the colours
    naming needs, so the saved scene takes a command too; a scene saved without them is refused clearly."""
    import json

    from toolkit.cli import main
    from toolkit.models.classifier import load_classifier
    from toolkit.world import scene_file

    path = tmp_path / "s.npz"
    assert main(["plan", "--seed", "3", "--save", str(path), "--json", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    saved = scene_file.load(str(path))
    assert saved.colours and set(saved.colours) >= {int(k) for k in np.unique(saved.labels) if k > 0}
    rel, clf = load_classifier()
    seen = name_segments(saved.points, saved.labels, saved.colours, rel, clf)
    cmd = f"put the {seen[0].name} near the {seen[1].name}"
    assert main(["plan", "--scene", str(path), "--command", cmd, "--json", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["parse"] == [f"({seen[0].name}, [(near, {seen[1].name})])"]
    assert out["steps"][0]["query"] == seen[0].segment and out["steps"][0]["terms"] == [[["near"], seen[1].segment]]
    polite = f"Could you put the {seen[0].name} a bit closer to the {seen[1].name}, please?"
    assert main(["plan", "--scene", str(path), "--command", polite, "--json", "--out", str(tmp_path)]) == 0
    assert json.loads(capsys.readouterr().out)["understood"] is True
    assert main(["plan", "--scene", str(path), "--command", "put them on the table", "--json"]) == 2
    refused = capsys.readouterr()
    assert json.loads(refused.out)["understood"] is False and "more than one object" in refused.err
    bare = tmp_path / "bare.npz"
    scene_file.save(str(bare), saved.points, saved.labels, saved.camera, saved.query, saved.anchor, saved.goal)
    assert main(["plan", "--scene", str(bare), "--command", cmd, "--out", str(tmp_path)]) == 2
    assert "keeps no colours" in capsys.readouterr().err
    assert main(["plan", "--seed", "3", "--command", cmd, "--goal", "near", "--out", str(tmp_path)]) == 2
    assert "not both" in capsys.readouterr().err
