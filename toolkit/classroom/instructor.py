"""The instructor's view of the room: a row per student, and a demo moment sent to every student.

    rows(room)                         # [{student, scene, last_command, plan, executed, waited_s, ...}]
    demo(room, seed, setting, objects, command)   # every student: this scene, this command typed and planned

The instructor's page (viewer/instructor_page.py) has its own token, printed beside the students'
URL; a student's token does not open it, and it shows no student's page.
"""

import time

from .worlds import Scene


def row(session) -> dict:
    """One student as the instructor's page shows them."""
    st = session.state
    with st.lock:
        scene, timing = st.scene, dict(st.last_timing)
        plan = {None: "-", True: "found", False: "not found"}[st.plan_found]
        out = {
            "student": st.label,
            "scene": scene.words(),
            "last_command": st.last_command,
            "plan": plan,
            "executed": st.executed,
            "running": st.running or "",
            "waited_s": timing.get("waited_s"),
            "first_iteration_s": timing.get("first_iteration_s"),
            "idle_s": round(time.monotonic() - st.active, 1),
        }
    out["queue_place"] = session.room.queue.place(session)
    return out


def rows(room) -> list:
    with room.lock:
        sessions = list(room.sessions.values())
    return [row(s) for s in sessions]


def demo(room, seed: int, setting: str, objects: str, command: str) -> int:
    """Send every student scene `seed` (in `setting`, of `objects`) with `command` typed and planned;
    returns how many students it reached."""
    scene = Scene(seed, setting, objects, room.user)
    with room.lock:
        sessions = list(room.sessions.values())
    for s in sessions:
        s.demo(scene, command)
    return len(sessions)
