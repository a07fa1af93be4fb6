"""The classroom's queue: at most `slots` actions at once, the rest in the order asked, each waiting
one told its place, a cancelled wait leaving the line; and the candidate example commands."""

import threading
import time

import pytest

from toolkit.classroom.example import RELATIONS, candidates
from toolkit.classroom.room import STUDENT_ID, Queue
from toolkit.language import Perceived


def test_the_queue_runs_at_most_its_slots_in_the_order_asked():
    q, running, most, order = Queue(2), [0], [0], []
    lock = threading.Lock()
    release = threading.Event()

    def action(k):
        with q.turn(k):
            with lock:
                running[0] += 1
                most[0] = max(most[0], running[0])
                order.append(k)
            release.wait(5)
            with lock:
                running[0] -= 1

    threads = []
    for k in range(5):
        threads.append(threading.Thread(target=action, args=(k,)))
        threads[-1].start()
        time.sleep(0.05)  # asked one after another
    time.sleep(0.2)
    assert order == [0, 1] and [q.place(k) for k in range(5)] == [None, None, 1, 2, 3]
    release.set()
    for t in threads:
        t.join(5)
    assert order == [0, 1, 2, 3, 4] and most[0] == 2 and q.most_waiting == 3 and q.running == 0


def test_a_cancelled_wait_leaves_the_line():
    q, stop, held = Queue(1), threading.Event(), threading.Event()
    done = threading.Event()

    def holder():
        with q.turn("first"):
            held.set()
            done.wait(5)

    threading.Thread(target=holder).start()
    held.wait(5)
    caught = []

    def waiter():
        try:
            with q.turn("second", stop):
                caught.append("ran")
        except InterruptedError:
            caught.append("cancelled")

    t = threading.Thread(target=waiter)
    t.start()
    time.sleep(0.2)
    assert q.place("second") == 1
    stop.set()
    t.join(5)
    done.set()
    assert caught == ["cancelled"] and q.place("second") is None


@pytest.mark.parametrize("good", ["AbCdEf12", "x" * 64, "student-001"])
def test_student_ids_look_like_tokens(good):
    assert STUDENT_ID.fullmatch(good)


@pytest.mark.parametrize("bad", ["", "short", "x" * 65, "a b c d e f g", "../../etc/pw", "<script>x"])
def test_other_student_ids_are_refused(bad):
    assert not STUDENT_ID.fullmatch(bad)


def test_the_example_candidates_move_every_object_once_and_try_every_pair_before_any_twice():
    seen = [Perceived(k, "box", c, f"{c} box", 0.9, (0.5, 0.5, 0.5), 0.1, 0.0) for k, c in enumerate("abc", 1)]
    got = list(candidates(seen))
    texts = [t for _, t in got]
    assert len(got) == 6 * len(RELATIONS) and len(set(texts)) == len(texts)
    assert {q.name for q, _ in got[:3]} == {"a box", "b box", "c box"}  # every object moved once first
    firsts = [" ".join(t.split()[2:4]) + "|" + t.split()[-2] for t in texts[:6]]
    assert len(set(firsts)) == 6  # six ordered pairs first
    assert all(t.startswith(f"put the {q.name} ") for q, t in got)
    assert {t.split(" the ")[1].split(" box ")[1] for t in texts[:6]} >= {"left of", "right of", "in front of"}


def test_bench_refuses_more_students_than_a_classroom_keeps(capsys):
    from toolkit.classroom.room import MAX_STUDENTS
    from toolkit.cli import main

    assert main(["bench", "classroom", "--students", str(MAX_STUDENTS + 1)]) == 2
    assert f"at most {MAX_STUDENTS} sessions" in capsys.readouterr().err


def test_background_work_waits_for_the_students_and_leaves_them_a_slot():
    q, order, gate = Queue(2), [], threading.Event()

    def work(who, background):
        with q.turn(who, background=background):
            order.append(who)
            gate.wait(5)

    bg = [threading.Thread(target=work, args=(f"check{k}", True)) for k in range(2)]
    for t in bg:
        t.start()
    time.sleep(0.2)
    assert order == ["check0"]  # one slot at most for background work
    student = threading.Thread(target=work, args=("student", False))
    student.start()
    time.sleep(0.2)
    assert order == ["check0", "student"]  # the student took the free slot, before check1
    gate.set()
    for t in [*bg, student]:
        t.join(5)
    assert order == ["check0", "student", "check1"] and q.running == 0 and q.running_later == 0


def test_the_live_pose_names_the_geoms_the_view_drew_and_leaves_the_simulation_alone():
    import numpy as np

    from toolkit.classroom.live import live_pose, moving_geoms
    from toolkit.viewer import Viewer
    from toolkit.world.tasks import make_task

    world = make_task(0).world
    v = Viewer(live=False)
    v.world(world)
    paths = [p for _, p in moving_geoms(world)]
    assert paths and {p.removeprefix("/meshcat/") for p in paths} <= set(v.layers)
    assert any("/robot/" in p for p in paths) and any("/objects/" in p for p in paths)
    before = world.data.qpos.copy()
    q = before.copy()
    q[world.arm_qpos[0]] += 0.5  # the first joint turned: the links past it move
    pose = live_pose(world, q)
    assert np.array_equal(world.data.qpos, before)
    at = {p: np.array(pose[p]).reshape(4, 4).T[:3, 3] for _, p in moving_geoms(world)}  # column-major in
    still = [np.allclose(at[p], world.data.geom_xpos[g], atol=1e-4) for g, p in moving_geoms(world)]
    robot = ["/robot/" in p for _, p in moving_geoms(world)]
    assert all(s for s, r in zip(still, robot) if not r)  # the objects stay where they are
    assert not all(s for s, r in zip(still, robot) if r)  # the links past the first joint move
