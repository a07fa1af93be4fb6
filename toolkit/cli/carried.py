"""A command carried out by the Panda and drawn, for `demo` and `plan --execute`: each step sensed,
planned (again with fresh draws where the arm can reach none of it), picked, placed and judged
by physics (robot.arrangement), its page ending where the objects settled."""

import os


def carried_out(task, command, names, models, page: str, title: str, say, live=False, port=7000, step=False):
    """(the SequenceOutcome, the page's path): the command's steps carried out on task's world, each
    plan, execution and outcome drawn as it comes, the last step the end state."""
    from ..language import steps_of
    from ..language.outcome import outcome_words
    from ..planning import preset
    from ..planning.settings import DEFAULT_PRESET
    from ..robot import IK
    from ..robot.arrangement import run_sequence
    from ..viewer import Viewer, save, save_png, show_execution, show_plan, show_sensed
    from ..viewer.drawing import moves_of, show_end_state
    from ..world.predicates import outcome_text
    from ..world.sensing import Sensor

    n = len(command.steps)
    with Viewer(live=live, port=port, step=step, title=title) as v:
        v.look_at()
        v.world(task.world, names=names)
        first = command.steps[0]
        v.task(names, first.query, first.terms[0][1], first.terms[0][0])

        def drawn_plan(k, problem, plan, tries):  # each plan, before the arm tries it
            if tries == 0:
                if n > 1:
                    v.step(f"step {k + 1} of {n}: {command.steps[k].sentence(names)}")
                show_sensed(v, problem, name=f"pipeline/cloud{k + 1}")
            else:
                say(f"plan {tries} gave the arm nothing to execute: planning again with fresh draws")
            show_plan(
                v, problem, plan, name=f"pipeline/plan{k + 1}" + (f"_{tries + 1}" if tries else ""), world=task.world
            )

        def drawn_step(k, s):  # each step, once the arm is done
            if s.execution is not None:
                show_execution(v, task.world, s.execution)
            settled = "" if s.execution is None else "; " + outcome_text(s.execution.goal_holds, s.execution.moved)
            v.step(f"step {k + 1}: planned {s.planned}, grasped {s.grasped}, placed {s.placed} ({s.reason}){settled}")

        full = preset(DEFAULT_PRESET, *models)
        out = run_sequence(
            task.world, steps_of(command), full, IK(), task.seed, task.obs, on_plan=drawn_plan, on_step=drawn_step
        )
        show_end_state(v, task.world, moves_of(out), outcome_words(out, names))  # where it settled, beside the plan
        with Sensor(task.world) as camera:  # the start page's picture: the kitchen as the arm left it
            save_png(os.path.join(os.path.dirname(page), "thumbnail.png"), camera.observe(rgb=True).rgb)
        return out, save(v.recording(), page, doc=title)


def step_json(step, names: dict) -> dict:
    """One step's outcome: planned, grasped, placed, moved (cm), the placement executed (delta), why,
    the objects by name."""
    ex = step.execution
    moved = None if ex is None or ex.moved != ex.moved else round(100 * float(ex.moved), 1)
    delta = None if ex is None or ex.delta is None else [round(float(v), 4) for v in ex.delta]
    return {
        "query": names[step.query],
        "terms": [[list(g), names[a]] for g, a in step.terms],
        "planned": step.planned,
        "grasped": step.grasped,
        "placed": step.placed,
        "goal_holds": bool(ex.goal_holds) if ex is not None else False,
        "moved_cm": moved,
        "delta": delta,
        "reason": step.reason,
        "plans": step.plans,
    }
