"""Figure 4 in simulation: does the discriminator's realism f predict what physics does?

For each task, one random sample of the prior and the planner's pose are moved into place and
settled (judge.py); Pearson's r between the distance moved and f, for the samples and for the
planned poses (the paper drops outliers moved 0.5 m or more, and so do we).  Ours beside it: the
planned poses' f as Table 1's judge scores them, bootstrap intervals of each r, Spearman's rank
correlation.

How often a stable pose is found is counted three ways: over the scenes where the planner was
confident in its pose (its re-scored f above eps_f: our reading of the paper's 95% and 90%, "we
only test scenes where the planner was initially confident that it could find a solution"), over
those where it found a pose at all, and over every scene.  For each planned pose that moved, the
ground truth at the pose says why (judge.why_moved): the camera saw the query short, or the pose
was set into another object, into the kitchen, or past the counter's edge.
"""

import json

import numpy as np
from scipy.stats import pearsonr, spearmanr

from ..planning import Problem, find_placement, make_context, parts, score
from ..planning.settings import DEFAULT_PRESET, PlannerSettings
from ..world import seeds
from .judge import judged, settle_plan, teleport_and_settle, why_moved
from .setup import EvalSetup, failed_lines, job_models
from .stats import pearson_interval


def seen_short(task) -> float:
    """How far (m) above the query's lowest point its cloud ends: the part the camera did not see."""
    cloud = task.obs.points[task.obs.labels == task.query]
    return float(cloud[:, 2].min() - task.world.object_vertices(task.query)[:, 2].min())


def fig4_task(setup: EvalSetup, item) -> dict:
    """A job: one scene's points, {log key: row}: a random prior sample and the planned pose, each
    moved and settled."""
    s, seed = item
    rel, disc = job_models(setup)
    full = parts.preset(DEFAULT_PRESET, rel, disc, setup.hide)
    task = setup.task(seed)
    problem = Problem.of(task)
    ctx = make_context(problem, seed=s)
    delta = full.sampler.sample(ctx, 1)  # one random prior sample
    _, f, _, _, _ = score(ctx, full, delta, task.obs.camera)
    o = teleport_and_settle(
        task.world, task.query, problem.terms, delta[0].numpy(), ctx.o_j.numpy(), ctx.query.mean(0).numpy()
    )
    row = {"sample": [o.moved, float(f[0])], "planned": None, "stable": False, "goal_holds": False}
    res = find_placement(Problem.of(task, check_support=setup.support), full, seed=s)
    if res.found:
        o = settle_plan(task, res)
        row.update(
            planned=[o.moved, res.realism],
            stable=bool(o.stable),
            goal_holds=bool(o.goal_holds),
            judged=float(judged(task, res.delta, rel, disc, setup.hide)[0][0]),  # ours: f from fresh draws
            why=None if o.stable else why_moved(o, seen_short(task)),  # ours: what physics did not keep
        )
    return {seed: row}


def fig4(setup: EvalSetup, scenes: int = 100) -> dict:
    """Realism f against the distance moved after placement, for random prior samples and for the
    planned poses, on `scenes` tasks; writes fig4.png and fig4_points.json."""
    log = setup.log("fig4")  # a stopped run resumes
    order = [seeds.eval_task(setup.seed, s, seeds.FIG4_TASKS) for s in range(scenes)]
    jobs = {f"fig4 task {s} (seed {seed})": (s, seed) for s, seed in enumerate(order) if seed not in log}
    failed = setup.run(fig4_task, jobs, log, "fig4 scenes", scenes)
    eps_f = PlannerSettings().eps_f  # full_lf100's
    samples, planned, judged_f, outcomes = [], [], [], []
    for seed in filter(lambda seed: seed in log, order):  # a task whose job failed is left out
        row = log[seed]
        samples.append(tuple(row["sample"]))
        if row["planned"] is not None:
            planned.append(tuple(row["planned"]))
            judged_f.append(row["judged"])
            confident = row["planned"][1] > eps_f
            outcomes.append((confident, row["stable"], row["stable"] and row["goal_holds"], row["why"]))
    S, Pl = np.array(samples), np.array(planned).reshape(-1, 2)
    with open(setup.path("fig4_points.json"), "w") as fh:  # every point, outliers included
        json.dump(
            {
                "columns": ["moved_m", "realism"],
                "samples": S.tolist(),
                "planned": Pl.tolist(),
                "planned_judged_realism": judged_f,
            },
            fh,
        )
    n = len(samples)
    out = {
        "scenes": n,
        "failed_jobs": failed,
        "support": setup.support,
        **correlations(S, Pl, np.array(judged_f)),
        "planned_n": len(planned),
        **stable_counts(outcomes, n),
        "paper": {
            "r_samples": -0.147,
            "p_samples": 0.161,
            "r_planned": -0.278,
            "p_planned": 0.006,
            "stable_of_confident": 0.95,
            "stable_and_predicates_of_confident": 0.90,
        },
    }
    out["plot"] = plot_fig4(S[S[:, 0] < 0.5], Pl[Pl[:, 0] < 0.5], out, setup.path("fig4.png"))
    return out


def stable_counts(outcomes, scenes) -> dict:
    """outcomes: (confident, stable, stable and the goal holds, why it moved or None) for each scene
    with a planned pose. The shares of stable poses (and of those meeting the goal too) among the
    confident scenes, among every planned one, and among all `scenes`; and how many of the poses
    that moved did so for each reason (judge.why_moved), of all and of the confident ones."""
    share = lambda rows, k: sum(r[k] for r in rows) / len(rows) if rows else float("nan")  # noqa: E731
    tally = lambda rows: {w: sum(r[3] == w for r in rows) for w in sorted({r[3] for r in rows})}  # noqa: E731
    confident = [r for r in outcomes if r[0]]
    return {
        "confident_n": len(confident),
        "stable_of_confident": share(confident, 1),  # our reading of the paper's count
        "stable_and_predicates_of_confident": share(confident, 2),
        "stable_of_planned": share(outcomes, 1),
        "stable_and_predicates_of_planned": share(outcomes, 2),
        "stable_found": sum(r[1] for r in outcomes) / scenes,  # over every scene
        "stable_and_predicates": sum(r[2] for r in outcomes) / scenes,
        "why_moved": tally([r for r in outcomes if not r[1]]),
        "why_moved_confident": tally([r for r in confident if not r[1]]),
    }


def _pearson(x, y):
    return pearsonr(x, y) if len(x) > 2 and y.std() > 0 else (float("nan"), float("nan"))


def correlations(S, Pl, J) -> dict:
    """Pearson's r (and p) of distance moved against f for the samples S (n, 2) and the planned poses
    Pl (m, 2), after dropping outliers moved 0.5 m or more as the paper does; ours beside them: r with
    the judged f J (m,), bootstrap intervals of each r, Spearman's rank correlation."""
    fell = int(np.sum(Pl[:, 0] >= 0.5))
    J = J[Pl[:, 0] < 0.5]
    S, Pl = S[S[:, 0] < 0.5], Pl[Pl[:, 0] < 0.5]
    rs, ps = _pearson(S[:, 0], S[:, 1])
    rp, pp = _pearson(Pl[:, 0], Pl[:, 1])
    # ours: the planned poses' f as the judge of Table 1 scores them (fresh draws), not the planner's own
    # re-scored f, which is the best of the candidates and so biased upward
    rj, pj = _pearson(Pl[:, 0], J)
    # ours: Spearman's rank correlation too; Pearson's r on these is led by the few poses that moved
    # centimetres, among many that moved millimetres
    ranks = {
        k: float(spearmanr(X[:, 0], X[:, 1])[0]) if len(X) > 2 and X[:, 1].std() > 0 else float("nan")
        for k, X in (("samples", S), ("planned", Pl))
    }
    return {
        "r_samples": float(rs),
        "p_samples": float(ps),
        "r_planned": float(rp),
        "p_planned": float(pp),
        "spearman_samples": ranks["samples"],
        "spearman_planned": ranks["planned"],
        "fell": fell,
        "r_planned_judged": float(rj),
        "p_planned_judged": float(pj),
        # ours: 95% bootstrap intervals of each r over the scenes; on 100 scenes r is a noisy figure
        "ci_samples": pearson_interval(S[:, 0], S[:, 1]),
        "ci_planned": pearson_interval(Pl[:, 0], Pl[:, 1]),
        "ci_planned_judged": pearson_interval(Pl[:, 0], J),
    }


def plot_fig4(S, Pl, out, png) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter(S[:, 0], S[:, 1], s=12, c="tab:blue", label=f"random prior samples (r={out['r_samples']:.3f})")
    ax.scatter(Pl[:, 0], Pl[:, 1], s=40, c="tab:red", marker="*", label=f"planned (r={out['r_planned']:.3f})")
    ax.set_xlabel("distance moved after placement (m)"), ax.set_ylabel("discriminator score f")
    ax.legend(), ax.grid(alpha=0.3), fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return png


def format_fig4(out: dict) -> str:
    o, n = out, out["scenes"]
    return "\n".join(
        [
            f"Figure 4 on {n} scenes: r_samples {o['r_samples']:.3f} (p {o['p_samples']:.3g}) [paper -0.147, p 0.161]; "
            f"r_planned {o['r_planned']:.3f} (p {o['p_planned']:.3g}) [paper -0.278, p 0.006]",
            "95% bootstrap intervals of r over the scenes: samples {:.3f} to {:.3f}, planned {:.3f} to {:.3f}".format(
                *o["ci_samples"], *o["ci_planned"]
            ),
            f"r_planned with f judged on fresh draws (ours): {o['r_planned_judged']:.3f} "
            f"(p {o['p_planned_judged']:.3g}; "
            "95% interval {:.3f} to {:.3f})".format(*o["ci_planned_judged"]),
            f"Spearman's rank correlation: samples {o['spearman_samples']:.3f}, planned {o['spearman_planned']:.3f}; "
            f"{o['fell']} of {o['planned_n']} planned poses moved 0.5 m or more (left out, as the paper does)",
            f"stable pose (and predicates too): of the {o['confident_n']} scenes where the planner was confident"
            f" (its pose's f > eps_f) {100 * o['stable_of_confident']:.1f}% [95] ("
            f"{100 * o['stable_and_predicates_of_confident']:.1f}% [90]); of the {o['planned_n']} with a pose "
            f"{100 * o['stable_of_planned']:.1f}% ({100 * o['stable_and_predicates_of_planned']:.1f}%); of all "
            f"{n} scenes {100 * o['stable_found']:.0f}% ({100 * o['stable_and_predicates']:.0f}%)",
            "why the planned poses that moved did (ground truth at the pose; where the planner was confident): "
            + ", ".join(f"{k} {v} ({o['why_moved_confident'].get(k, 0)})" for k, v in sorted(o["why_moved"].items())),
            *failed_lines(o),
            f"scatter plot: {o['plot']}",
        ]
    )
