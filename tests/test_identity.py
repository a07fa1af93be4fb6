"""Objects keep their names when the scene is sensed again (toolkit/language/identity.py): matched by
where they are and what they look like, a moved object by where the arm put it; a new object gets a
name of its own; one out of view is remembered.  On a real Execute the matching agrees with the
simulator's own segment ids (which name nothing: they only grade)."""

import dataclasses
import threading

import pytest

from toolkit.language import Perceived, parse
from toolkit.language.identity import keep_names, match, unseen


def _obj(segment, name, centre, rgb, height=0.1, category="box"):
    colour = name.split()[-2]
    return Perceived(segment, category, colour, name, 0.9, rgb, height, centre[1], centre)


RED, BLUE, GREEN = (0.8, 0.1, 0.1), (0.1, 0.2, 0.8), (0.1, 0.7, 0.2)
BEFORE = [
    _obj(1, "left red box", (0.5, 0.2, 0.05), RED),
    _obj(2, "right red box", (0.5, -0.2, 0.05), RED),
    _obj(3, "blue cylinder", (0.6, 0.0, 0.06), BLUE, 0.12, "cylinder"),
]


def _seen_again(moves: dict, rename: dict, segments: dict | None = None) -> list:
    """BEFORE sensed again: some objects moved, each named afresh (as names.py would, e.g. without the
    tell-apart word), under new segment ids where given."""
    out = []
    for p in BEFORE:
        centre = moves.get(p.segment, p.centre)
        name = rename.get(p.segment, p.name)
        out.append(dataclasses.replace(p, segment=(segments or {}).get(p.segment, p.segment), name=name, centre=centre))
    return out


def test_a_moved_object_keeps_its_name_where_the_arm_put_it():
    moved_to = (0.35, -0.3, 0.05)  # the left red box carried past the right one
    after = _seen_again({1: moved_to}, {1: "red box", 2: "red box"}, {1: 7, 2: 8, 3: 9})
    kept = keep_names(BEFORE, after, moved={1: moved_to})
    assert {p.segment: p.name for p in kept} == {7: "left red box", 8: "right red box", 9: "blue cylinder"}
    assert parse("put the left red box behind the blue cylinder", kept).steps[0].query == 7


def test_a_new_object_gets_a_name_told_apart_and_an_unseen_one_is_remembered():
    after = _seen_again({}, {}, {})[1:] + [_obj(4, "blue cylinder", (0.4, 0.3, 0.06), BLUE, 0.05, "cylinder")]
    kept = keep_names(BEFORE, after)
    names = {p.segment: p.name for p in kept}
    assert names[2] == "right red box" and names[3] == "blue cylinder" and names[4] == "short blue cylinder"
    remembered = unseen(BEFORE, [], kept)
    assert [p.name for p in remembered] == ["left red box"]
    back = keep_names(kept, _seen_again({}, {1: "red box"}, {}), remembered=remembered)
    assert {p.segment: p.name for p in back}[1] == "left red box"  # named so again once it is seen
    assert parse("put the blue cylinder near the right red box", back).steps[0].query == 3  # exact name first


def test_objects_too_unlike_are_not_matched():
    far_green = [_obj(5, "green box", (0.3, 0.5, 0.05), GREEN)]
    assert match(BEFORE, far_green) == {}


@pytest.fixture(scope="module")
def executed():
    """A real classroom Execute (its jobs in this process): the names before, and after."""
    from toolkit.classroom import jobs, worlds
    from toolkit.fanout import LocalChannel

    channel = LocalChannel(lambda m: None, threading.Event())
    scene = worlds.Scene(0, "counter", "ycb")
    made = jobs.scene_job({"scene": scene, "checkpoints": None}, channel)
    seen = made["seen"]
    arg = {"scene": scene, "physics": made["physics"], "obs": made["obs"], "seen": seen, "remembered": [], "seed": 0}
    command = f"put the {seen[0].name} left of the {seen[1].name}"
    arg.update(checkpoints=None, command=command, preset="full_lf100", discriminator="discriminator.pt", page_no=1)
    planned = jobs.plan_job(arg, channel)
    assert planned["found"], planned["message"]
    return seen, jobs.execute_job({**arg, "first": planned["first"]}, channel)


def test_after_a_real_execute_every_name_still_names_the_object_it_named(executed):
    before, out = executed
    assert out["stopped"] is None and out["outcome"]["every_goal_holds_at_end"], out["outcome"]
    was = {p.name: p.segment for p in before}
    now = {p.name: p.segment for p in out["seen"]}
    assert now == {n: s for n, s in was.items() if n in now} and len(now) >= len(was) - 1
    assert out["page"].count("where it ended") >= 1
