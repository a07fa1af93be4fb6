"""The classroom's work as jobs: plain functions of what they are given, run in the server's
thread or on a Dask worker alike (fanout.JobService), answering with what the session keeps.

    scene_job(arg, channel)     a kitchen made from its recipe, sensed, its objects named, its page
    plan_job(arg, channel)      a command parsed and planned; the first iteration's page sent as it ends
    execute_job(arg, channel)   the Panda carries the command out, its newest frame sent as it moves;
                                the scene sensed again, each object under its old name; the page
                                opening at the end state
    example_job(arg, channel)   an example command checked on a copy of the scene (example.py)

`arg` is a dict: the scene's recipe (worlds.Scene) and state ("physics"), the view the student's
robot saw ("obs", without its images), the names ("seen"), the command's text, the parts, the
seed and the checkpoints.  A job asked to stop (channel.stopped()) ends at its next CEM iteration
or simulated frame and answers {"stopped": where}.
"""

import numpy as np

from ..language import name_segments, parse, plan_steps, problem_for, steps_of
from ..language.identity import keep_names, unseen
from ..language.names import segment_colours
from ..language.outcome import outcome_words
from ..language.plans import ARM
from ..planning import preset
from ..robot.arrangement import run_sequence
from ..viewer.recording import framing
from ..world import seeds
from ..world.sensing import Observation, Sensor
from . import pages, worlds
from .example import check_example
from .live import Cancelled, LiveFrames


def slim(obs) -> Observation:
    """The view without its images: what planning and execution read (points, labels, camera)."""
    return Observation(None, None, None, obs.points, obs.labels, obs.parts, obs.camera)


def _name(obs, models) -> list:
    """The objects of a view (it holds the RGB image), named by what the camera saw (names.py)."""
    return name_segments(obs.points, obs.labels, segment_colours(obs), models.rel, models.clf)


def first_view(task, models) -> list:
    """The names of a scene's first view (task.obs), its colours from an RGB render of the same view."""
    with Sensor(task.world) as s:
        colours = segment_colours(s.observe(rgb=True))
    return name_segments(task.obs.points, task.obs.labels, colours, models.rel, models.clf)


def scene_job(arg, channel) -> dict:
    scene = arg["scene"]
    m = worlds.models(arg["checkpoints"])
    with worlds.lent(scene) as (task, _):
        seen = first_view(task, m)
        message = f"{scene.words()}: {pages.listing(seen)}"
        page = pages.scene_page(scene, task.world, task.obs, seen, message)
        return {"obs": slim(task.obs), "seen": seen, "physics": task.first_physics, "page": page, "message": message}


def _parts(arg, m):
    return preset(arg["preset"], m.rel, m.disc(arg["discriminator"]))


def plan_job(arg, channel) -> dict:
    scene, obs, seen = arg["scene"], arg["obs"], arg["seen"]
    m = worlds.models(arg["checkpoints"])
    command, parts = parse(arg["command"], seen), _parts(arg, m)
    with worlds.lent(scene, arg["physics"]) as (task, _):

        def early(step, k, it):  # a stop takes effect here; the first iteration drawn as it ends
            if channel.stopped():
                raise Cancelled(f"stopped while planning step {step + 1}")
            if step == 0 and k == 0:
                problem = problem_for(obs.points, obs.labels, obs.camera, command.steps[0], **ARM)
                channel.send(("page", "plan", pages.iteration_page(task.world, obs, seen, problem, it, "planning")))

        try:
            plans = plan_steps(obs.points, obs.labels, obs.camera, command, parts, arg["seed"], early, arm=True)
        except Cancelled as e:
            return {"stopped": str(e)}
        found = len(plans) == len(command.steps) and all(r.found for _, r in plans)
        why = "" if found else f"; no pose found for step {len(plans)}: {plans[-1][1].reason}"
        message = f"planned with {arg['preset']}: {'every step found' if found else 'not found'}{why}"
        page = pages.plan_page(task.world, obs, seen, command, plans, message)
    first = plans[0][1] if found else None  # what Execute carries out first (run_sequence's own step-0 plan)
    return {
        "found": found,
        "message": message,
        "page": page,
        "camera": _arm_framing(obs, command, plans),
        "first": first,
    }


def _arm_framing(obs, command, plans) -> tuple:
    """A camera on the arm and what it moves: the Panda's base, each query and where it is planned."""
    pts = [np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.9]])]
    for step, (_, result) in zip(command.steps, plans):
        pts.append(obs.points[obs.labels == step.query])
        if result.found:
            pts.append(result.placed)
    return framing(np.concatenate(pts))


def _moved(out) -> dict:
    """{query: the centroid where its step put it}, for the steps that lifted their object."""
    return {
        s.query: tuple(np.asarray(s.plan.o_j) + np.asarray(s.execution.delta)[:3])
        for s in out.steps
        if s.execution is not None and s.grasped and s.execution.delta is not None
    }


def sense_again(world, arg, models, page_no: int, moved: dict) -> tuple:
    """(view, names, remembered): the scene as the arm left it, each object under its old name."""
    rng = seeds.rng("view after an action", arg["scene"].seed, page_no)
    with Sensor(world) as s:
        obs = s.observe(rgb=True, noise=True, rng=rng)
    seen = keep_names(arg["seen"], _name(obs, models), moved, arg.get("remembered", ()))
    return slim(obs), seen, unseen(arg["seen"], arg.get("remembered", ()), seen)


def execute_job(arg, channel) -> dict:
    obs, seen = arg["obs"], arg["seen"]
    m = worlds.models(arg["checkpoints"])
    command, parts = parse(arg["command"], seen), _parts(arg, m)
    names = {p.segment: p.name for p in seen}
    with worlds.lent(arg["scene"], arg["physics"]) as (task, ik):
        world, live = task.world, LiveFrames(task.world, channel)

        def starting(k):
            channel.send(("progress", f"step {k + 1} of {len(command.steps)}: sensing and planning"))

        try:
            out = run_sequence(
                world,
                steps_of(command),
                parts,
                ik,
                arg["seed"],
                obs,
                on_frame=live,
                on_start=starting,
                first_plan=arg["first"],
            )
        except Cancelled as e:
            world.data.ctrl[:7] = world.data.qpos[world.arm_qpos]  # the arm holds where it stopped
            new_obs, new_seen, remembered = sense_again(world, arg, m, arg["page_no"], {})
            page = pages.stopped_page(world, new_obs, new_seen, live.frames, str(e))
            return _after(world, new_obs, new_seen, remembered, page, stopped=str(e))
        words = outcome_words(out, names)
        outcome = {"words": words, "every_goal_holds_at_end": out.success, "steps": len(out.steps)}
        channel.send(("outcome", outcome))  # known now: the panel says it while the end state is drawn
        new_obs, new_seen, remembered = sense_again(world, arg, m, arg["page_no"], _moved(out))
        page = pages.execution_page(world, new_obs, new_seen, command, out, words, "\n\n".join(words))
        return {**_after(world, new_obs, new_seen, remembered, page), "outcome": outcome}


def _after(world, obs, seen, remembered, page, stopped=None) -> dict:
    physics = worlds.physics_of(world)
    return {"obs": obs, "seen": seen, "remembered": remembered, "physics": physics, "page": page, "stopped": stopped}


def example_job(arg, channel) -> dict:
    """The example's check: {"command", "checked", "why"} (example.Example's fields). Without a view
    and names (a scene no student has opened yet), the scene's first view, named as scene_job names it."""
    m = worlds.models(arg["checkpoints"])
    obs, seen = arg.get("obs"), arg.get("seen")
    if seen is None:
        with worlds.lent(arg["scene"]) as (task, _):
            obs, seen = slim(task.obs), first_view(task, m)
    found = check_example(arg["scene"], arg.get("physics"), obs, seen, m, arg["seed"], channel.stopped)
    return {"command": found.command, "checked": found.checked, "why": found.why}
