"""Table 1 and Figure 4 in simulation.

Scenes: random kitchens with held-out objects on the counter or in the open top drawer,
a random query/anchor pair and a random goal from in_front_of, behind, left_of, right_of.
A plan is executed by moving the query to the planned pose in MuJoCo and running 500
physics steps; the ground-truth rules then judge the goal ("successful", as the issue counts it;
the paper's full model is successful in 84 scenes but stable in 71, so it does not ask for
stability), and the centre's motion stability.  Ours: "successful_and_stable" asks for both;
"successful_and_realistic" asks for "found realistic" too, which is how the paper seems to count
(in each of its ablation rows, successful equals found realistic).
With --support the planner also asks for pick and place's support check (support.py, ours):
what the camera saw must hold the placed object up and leave room for it.
"""
import dataclasses
import json
import os
import sys
from dataclasses import dataclass

import numpy as np
import torch

from . import config as C
from . import objects, parts, predicates as P, sensing, world as W
from .placement import teleport_and_settle
from .planner import Problem, find_placement

GOALS = ("in_front_of", "behind", "left_of", "right_of")


@dataclass
class EvalScene:
    world: object
    obs: object
    query: int
    anchor: int
    goal: tuple
    seed: int

    @property
    def problem(self):
        return Problem(self.obs.points, self.obs.labels, self.query, self.anchor, self.goal, self.obs.camera)


def reachable_goals(anchor_centroid):
    """The directions whose target spot (GOAL_SPOT from the anchor's centroid) lies on the counter
    and within the arm's reach, as an operator watching the scene would only ask for those."""
    out = []
    for name, step in zip(GOALS, ((-1, 0), (1, 0), (0, 1), (0, -1))):
        x, y = anchor_centroid[0] + C.GOAL_SPOT * step[0], anchor_centroid[1] + C.GOAL_SPOT * step[1]
        on_counter = C.COUNTER_X[0] < x < C.COUNTER_X[1] and C.COUNTER_Y[0] < y < C.COUNTER_Y[1]
        if on_counter and np.hypot(x, y) < C.REACH:
            out.append(name)
    return tuple(out) or GOALS


def eval_scene(seed, big_box=False, query_name=None, drawer_open=None, reachable=False):
    """A held-out-object kitchen scene with a query, an anchor and a goal (same seed, same scene).
    With query_name, that object is the query (Table 3) and the drawer is closed unless asked.
    With reachable, the goal is drawn only among the directions the arm can reach (Table 3)."""
    rng = np.random.default_rng([seed, 77])
    n = int(rng.integers(C.MIN_OBJECTS, C.MAX_OBJECTS + 1))
    names = tuple(rng.choice(objects.HELD_OUT, n, replace=False))
    if query_name:
        others = [x for x in objects.HELD_OUT if x != query_name]
        names = (query_name,) + tuple(rng.choice(others, min(n, 4) - 1, replace=False))
        drawer_open = False if drawer_open is None else drawer_open
    world = W.random_world(10_000 + seed, held_out=names, big_box=big_box, n_objects=len(names),
                           drawer_open=drawer_open)
    with sensing.Sensor(world) as s:
        obs = s.observe(noise=True, rng=np.random.default_rng([seed, 1]))
    pairs = P.visible_pairs(obs.labels, world.n_objects)
    gt = P.ground_truth(world, pairs)
    supports = {j for (i, j), row in zip(pairs, gt) if row[P.INDEX["above"]]}
    carried = {i for (i, j), row in zip(pairs, gt) if row[P.INDEX["above"]]}
    cands = [(i, j) for i, j in pairs if i not in supports and j not in carried]
    if not cands:
        cands = pairs
    if not cands:
        raise RuntimeError(f"eval scene {seed}: fewer than two visible objects")
    if query_name:
        cands = [(i, j) for i, j in cands if world.spec.objects[i - 1].name == query_name] or \
            [(i, j) for i, j in pairs if world.spec.objects[i - 1].name == query_name]
        if not cands:
            raise RuntimeError(f"eval scene {seed}: the {query_name} is not visible")
    i, j = cands[rng.integers(len(cands))]
    goals = reachable_goals(obs.points[obs.labels == j].mean(0)) if reachable else GOALS
    goal = (goals[rng.integers(len(goals))],)
    return EvalScene(world, obs, int(i), int(j), goal, seed)


def open_log(a, what):
    """The run's log, <out>/<what>.log.jsonl (runlog.py): rows already done are kept and skipped,
    unless --no-resume or the settings, the toolkit's code or the model files have changed."""
    from .evaluate import model_paths
    from .runlog import RunLog, fingerprint
    settings = {"what": what, "seed": a.seed, "support": bool(getattr(a, "support", False)), "quick": C.QUICK,
                "hide": C.HIDE_OCCLUDED,
                "fingerprint": fingerprint(model_paths(a.checkpoints, getattr(a, "discriminator", None)))}
    log = RunLog(os.path.join(a.out, f"{what}.log.jsonl"), settings, resume=not getattr(a, "no_resume", False))
    if log.resumed:
        print(f"resuming: {log.resumed} rows already in {log.path} (--no-resume to start afresh)", file=sys.stderr)
    return log


def judged(scene, delta, rel_model, disc):
    """f and the goal probability of a planned delta as the evaluations judge them: means over
    JUDGE_DRAWS fresh contexts (subsamples and region draws with seeds the planner never used)."""
    from .planner import rescore
    delta = torch.as_tensor(delta, dtype=torch.float32)[None]
    seeds = [scene.seed * 31 + 100_003 + k for k in range(C.JUDGE_DRAWS)]    # not the planner's seeds
    _, f, gp, _ = rescore(scene.problem, parts.preset("full_lf100", rel_model, disc), delta, seeds)
    return f, gp


def judge(scene, result, rel_model, disc):
    """The four columns of Table 1 for one plan."""
    if not result.found:
        return {"found_predicates": False, "found_realistic": False, "successful": False, "stable": False,
                "successful_and_stable": False, "successful_and_realistic": False, "moved": None, "realism": None}
    f, gp = judged(scene, result.delta, rel_model, disc)
    out = teleport_and_settle(scene.world, scene.query, scene.anchor, scene.goal, result.delta, result.o_j,
                              result.query_centroid)
    realistic = bool(f[0] > C.EPS_F)
    return {"found_predicates": bool(gp[0] > C.EPS_RHO), "found_realistic": realistic,
            "successful": out.goal_holds, "stable": out.stable, "successful_and_stable": out.goal_holds and out.stable,
            "successful_and_realistic": out.goal_holds and realistic, "moved": out.moved,
            "realism": float(f[0])}


def table1(a):
    from tqdm import tqdm
    from .evaluate import load_models
    torch.set_num_threads(2)
    n = a.scenes or (5 if C.QUICK else 100)
    rel, disc = load_models(a.checkpoints, getattr(a, "discriminator", None))
    names = a.preset.split(",") if a.preset else list(parts.PRESETS)     # the paper's rows unless asked
    support = bool(getattr(a, "support", False))                          # --support: ours, not the paper's planner
    rows = {p: [] for p in names}
    times = {p: [] for p in names}
    log = open_log(a, "table1")                                           # a stopped run resumes
    for s in tqdm(range(n), desc="table1 scenes", file=sys.stderr):
        seed = a.seed * 100_000 + s
        scene = None
        for p in names:
            key = f"{seed}/{p}"
            if key not in log:
                if scene is None:
                    scene = eval_scene(seed)
                    problem = dataclasses.replace(scene.problem, support=support)
                res = find_placement(problem, parts.preset(p, rel, disc), seed=s, budget=C.EVAL_BUDGET)
                log.add(key, {**judge(scene, res, rel, disc), "seconds": res.seconds})
            row = dict(log[key])
            times[p].append(row.pop("seconds"))
            rows[p].append(row)
    keys = ("found_predicates", "found_realistic", "successful", "stable")     # the paper's four columns
    # ours: success with stability too, and success with "found realistic" too (the paper's Table 1
    # has successful = found realistic in every ablation row, so it seems to count only realistic plans)
    extra = ("successful_and_stable", "successful_and_realistic")
    out = {"scenes": n, "support": support,
           "variants": {p: {k: float(np.mean([r[k] for r in rows[p]])) for k in keys + extra}
                                     for p in names},
           "plan_seconds_median": {p: float(np.median(times[p])) for p in names},
           "paper": {p: dict(zip(keys, [v / 100 for v in parts.PAPER_T1[p]])) for p in names if p in parts.PAPER_T1}}
    os.makedirs(a.out, exist_ok=True)
    out["plot"] = plot_table1(out, keys, os.path.join(a.out, "table1.png"))
    json.dump({**out, "rows": rows}, open(os.path.join(a.out, "table1.json"), "w"), indent=1)
    if a.json:
        print(json.dumps(out))
        return
    print(f"Table 1 on {n} scenes (ours [paper], % of scenes)")
    print(f"{'variant':18s}" + "".join(f"{k:>26s}" for k in keys + extra))
    for p in names:
        ref = [f"{v:>3d}" for v in parts.PAPER_T1[p]] if p in parts.PAPER_T1 else ["  -"] * 4
        print(f"{p:18s}" + "".join(f"{100 * out['variants'][p][k]:>19.0f} [{ref[i]}]" for i, k in enumerate(keys))
              + "".join(f"{100 * out['variants'][p][k]:>26.0f}" for k in extra))
    if any(p not in parts.PAPER_T1 for p in names):
        print("(rows without paper figures are ours, e.g. uniform: a uniform sampler in place of the prior)")
    print(f"bar chart: {out['plot']}")


def plot_table1(out, keys, png):
    """Table 1 as grouped bars: a group per column, a bar per preset (ours solid, the paper's as a
    black tick on it)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = list(out["variants"])
    fig, ax = plt.subplots(figsize=(8, 3.6))
    w = 0.8 / len(names)
    for i, p in enumerate(names):
        xs = np.arange(len(keys)) + (i - (len(names) - 1) / 2) * w
        ax.bar(xs, [100 * out["variants"][p][k] for k in keys], w, label=p, color=f"C{i}")
        if p in parts.PAPER_T1:
            ax.scatter(xs, parts.PAPER_T1[p], marker="_", s=180, c="k", zorder=3,
                       label="paper" if i == 0 else None)
    ax.set_xticks(np.arange(len(keys)), [k.replace("_", " ") for k in keys])
    ax.set_ylabel(f"% of {out['scenes']} scenes"), ax.set_ylim(0, 105), ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=len(names) + 1, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return png


def fig4(a):
    from scipy.stats import pearsonr, spearmanr
    from tqdm import tqdm
    from .evaluate import load_models
    from .metrics import pearson_interval
    torch.set_num_threads(2)
    n = a.scenes or (5 if C.QUICK else 100)
    rel, disc = load_models(a.checkpoints, getattr(a, "discriminator", None))
    full = parts.preset("full_lf100", rel, disc)
    support = bool(getattr(a, "support", False))                          # --support: ours, not the paper's planner
    samples, planned, judged_f = [], [], []
    found_stable = found_both = 0
    from .planner import make_context, score
    log = open_log(a, "fig4")                                             # a stopped run resumes
    for s in tqdm(range(n), desc="fig4 scenes", file=sys.stderr):
        seed = a.seed * 100_000 + 50_000 + s
        if seed not in log:
            scene = eval_scene(seed)
            ctx = make_context(scene.problem, seed=s)
            delta = full.sampler.sample(ctx, 1)                      # one random prior sample
            _, f, _, _, _ = score(ctx, full, delta, scene.obs.camera)
            o = teleport_and_settle(scene.world, scene.query, scene.anchor, scene.goal, delta[0].numpy(),
                                    ctx.o_j.numpy(), ctx.query.mean(0).numpy())
            row = {"sample": [o.moved, float(f[0])], "planned": None, "stable": False, "goal_holds": False}
            res = find_placement(dataclasses.replace(scene.problem, support=support), full, seed=s,
                                 budget=C.EVAL_BUDGET)
            if res.found:
                o = teleport_and_settle(scene.world, scene.query, scene.anchor, scene.goal, res.delta, res.o_j,
                                        res.query_centroid)
                row.update(planned=[o.moved, res.realism], stable=bool(o.stable), goal_holds=bool(o.goal_holds),
                           judged=float(judged(scene, res.delta, rel, disc)[0][0]))   # ours: f from fresh draws
            log.add(seed, row)
        row = log[seed]
        samples.append(tuple(row["sample"]))
        if row["planned"] is not None:
            planned.append(tuple(row["planned"]))
            judged_f.append(row["judged"])
            found_stable += row["stable"]
            found_both += row["stable"] and row["goal_holds"]
    S, Pl = np.array(samples), np.array(planned).reshape(-1, 2)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "fig4_points.json"), "w") as fh:       # every point, outliers included
        json.dump({"columns": ["moved_m", "realism"], "samples": S.tolist(), "planned": Pl.tolist(),
                   "planned_judged_realism": judged_f}, fh)
    fell = int(np.sum(Pl[:, 0] >= 0.5))
    J = np.array(judged_f)[Pl[:, 0] < 0.5]
    S, Pl = S[S[:, 0] < 0.5], Pl[Pl[:, 0] < 0.5]          # the paper drops outliers moved >= 0.5 m
    rs, ps = pearsonr(S[:, 0], S[:, 1]) if len(S) > 2 and S[:, 1].std() > 0 else (float("nan"), float("nan"))
    rp, pp = pearsonr(Pl[:, 0], Pl[:, 1]) if len(Pl) > 2 and Pl[:, 1].std() > 0 else (float("nan"), float("nan"))
    # ours: the planned poses' f as the judge of Table 1 scores them (fresh draws), not the planner's own
    # re-scored f, which is the best of the candidates and so biased upward
    rj, pj = pearsonr(Pl[:, 0], J) if len(Pl) > 2 and J.std() > 0 else (float("nan"), float("nan"))
    # ours: 95% bootstrap intervals of each r over the scenes; on 100 scenes r is a noisy figure
    ci = {"samples": pearson_interval(S[:, 0], S[:, 1]), "planned": pearson_interval(Pl[:, 0], Pl[:, 1]),
          "planned_judged": pearson_interval(Pl[:, 0], J)}
    # ours: Spearman's rank correlation too; Pearson's r on these is led by the few poses that moved
    # centimetres, among hundreds that moved millimetres
    ranks = {k: float(spearmanr(X[:, 0], X[:, 1])[0]) if len(X) > 2 and X[:, 1].std() > 0 else float("nan")
             for k, X in (("samples", S), ("planned", Pl))}
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter(S[:, 0], S[:, 1], s=12, c="tab:blue", label=f"random prior samples (r={rs:.3f})")
    ax.scatter(Pl[:, 0], Pl[:, 1], s=40, c="tab:red", marker="*", label=f"planned (r={rp:.3f})")
    ax.set_xlabel("distance moved after placement (m)"), ax.set_ylabel("discriminator score f")
    ax.legend(), ax.grid(alpha=0.3), fig.tight_layout()
    png = os.path.join(a.out, "fig4.png")
    fig.savefig(png, dpi=100)
    plt.close(fig)
    out = {"scenes": n, "support": support, "r_samples": float(rs), "p_samples": float(ps), "r_planned": float(rp), "p_planned": float(pp),
           "stable_found": found_stable / n, "stable_and_predicates": found_both / n, "plot": png,
           "spearman_samples": ranks["samples"], "spearman_planned": ranks["planned"],
           "fell": fell, "planned_n": len(planned), "r_planned_judged": float(rj), "p_planned_judged": float(pj),
           "ci_samples": ci["samples"], "ci_planned": ci["planned"], "ci_planned_judged": ci["planned_judged"],
           "paper": {"r_samples": -0.147, "p_samples": 0.161, "r_planned": -0.278, "p_planned": 0.006,
                     "stable_found": 0.95, "stable_and_predicates": 0.90}}
    if a.json:
        print(json.dumps(out))
        return
    print(f"Figure 4 on {n} scenes: r_samples {rs:.3f} (p {ps:.3g}) [paper -0.147, p 0.161]; "
          f"r_planned {rp:.3f} (p {pp:.3g}) [paper -0.278, p 0.006]")
    print("95% bootstrap intervals of r over the scenes: samples {:.3f} to {:.3f}, planned {:.3f} to {:.3f}".format(
        *ci["samples"], *ci["planned"]))
    print(f"r_planned with f judged on fresh draws (ours): {rj:.3f} (p {pj:.3g}; "
          "95% interval {:.3f} to {:.3f})".format(*ci["planned_judged"]))
    print(f"Spearman's rank correlation: samples {ranks['samples']:.3f}, planned {ranks['planned']:.3f}; "
          f"{out['fell']} of {len(planned)} planned poses moved 0.5 m or more (left out, as the paper does)")
    print(f"stable pose found in {100 * found_stable / n:.0f}% [95], and predicates too in {100 * found_both / n:.0f}% [90]")
    print(f"scatter plot: {png}")


PAPER_T3 = {"table": {"plan": 0.95, "grasp": 0.75, "placement": 1.00},
            "table_with_box": {"plan": 0.75, "grasp": 0.56, "placement": 0.60}}


def _metres(x):
    """A distance for the JSON: rounded to 0.1 mm; None where there is none (inf: no other object, no
    directional goal; nan: not placed)."""
    return round(float(x), 4) if np.isfinite(x) else None


def _rates(rows):
    grasped = [r for r in rows if r[2]]
    return {"plan": float(np.mean([r[1] for r in rows])), "grasp": float(np.mean([r[2] for r in rows])),
            "placement": float(np.mean([r[3] for r in grasped])) if grasped else float("nan"), "trials": len(rows),
            "grasped": len(grasped), "placed": int(sum(r[3] for r in rows))}


def _trial(seed, box, name, set_seed, rel, disc, ik, run):
    """One Table 3 trial: (object, planned, grasped, placed, reason, set, seed, placement detail)."""
    try:
        scene = eval_scene(seed, big_box=box, query_name=name, reachable=True)
    except RuntimeError as e:
        return (name, False, False, False, str(e), set_seed, seed, {})
    o = run(scene, rel, disc, ik, seed=seed, budget=C.EVAL_BUDGET)
    ex = o.execution
    detail = {} if ex is None or ex.rank < 0 else {     # the placement executed, for tracing failures
        "rank": ex.rank, "turn_deg": round(float(np.degrees(ex.turn)), 1),
        "clearance_m": _metres(ex.clearance), "slack_m": _metres(ex.slack),
        "moved_m": _metres(ex.moved)}
    return (name, bool(o.planned), bool(o.grasped), bool(o.placed), o.reason, set_seed, seed, detail)


def table3(a):
    """Table 3 in simulation: each held-out object as the query, three trials, two settings; with
    --sets K, K trial sets (seeds seed .. seed+K-1), each reported and all pooled."""
    from tqdm import tqdm
    from .evaluate import load_models
    from .ik import IK
    from .pipeline import run
    torch.set_num_threads(2)
    rel, disc = load_models(a.checkpoints, getattr(a, "discriminator", None))
    ik = IK()
    trials = 1 if C.QUICK else 3
    names = objects.HELD_OUT[:2] if C.QUICK else objects.HELD_OUT
    seeds = list(range(a.seed, a.seed + max(1, getattr(a, "sets", 1))))
    out = {"settings": {}, "per_object": {}, "failures": {}, "seeds": seeds, "per_seed": {}, "runs": {}}
    log = open_log(a, "table3")                                           # a stopped run resumes
    for setting, box in (("table", False), ("table_with_box", True)):
        rows = []
        for set_seed in seeds:
            for name in tqdm(names, desc=f"table3 {setting} seed {set_seed}", file=sys.stderr):
                for t in range(trials):
                    seed = set_seed * 100_000 + 70_000 + 100 * objects.HELD_OUT.index(name) + t + (50 if box else 0)
                    if seed not in log:
                        log.add(seed, _trial(seed, box, name, set_seed, rel, disc, ik, run))
                    rows.append(tuple(log[seed]))
        out["settings"][setting] = _rates(rows)
        for set_seed in seeds:
            out["per_seed"].setdefault(str(set_seed), {})[setting] = _rates([r for r in rows if r[5] == set_seed])
        out["per_object"][setting] = {n: [list(r[1:4]) for r in rows if r[0] == n] for n in names}
        out["runs"][setting] = [dict(zip(("object", "planned", "grasped", "placed", "reason", "set", "seed", "placement"), r))
                                for r in rows]            # every trial, with the scene seed to rerun it
        reasons = {}
        for r in rows:
            if not r[3]:
                reasons[r[4]] = reasons.get(r[4], 0) + 1
        out["failures"][setting] = reasons
    out["paper"] = PAPER_T3
    os.makedirs(a.out, exist_ok=True)
    json.dump(out, open(os.path.join(a.out, "table3.json"), "w"), indent=1)
    if a.json:
        print(json.dumps(out))
        return
    print("Table 3 in simulation (ours [paper]); placement is conditioned on a successful grasp")
    if len(seeds) > 1:
        for set_seed, per in out["per_seed"].items():
            print(f"  seed {set_seed}: " + ";  ".join(f"{k} {100 * v['plan']:.1f} / {100 * v['grasp']:.1f} / "
                                                    f"{100 * v['placement']:.1f}" for k, v in per.items()))
        print(f"  pooled over seeds {seeds[0]}-{seeds[-1]}:")
    for setting, v in out["settings"].items():
        ref = PAPER_T3[setting]
        print(f"  {setting:15s} plan {100 * v['plan']:5.1f}% [{100 * ref['plan']:.0f}]  grasp {100 * v['grasp']:5.1f}% "
              f"[{100 * ref['grasp']:.0f}]  placement {100 * v['placement']:5.1f}% [{100 * ref['placement']:.0f}]"
              f"  ({v['trials']} trials)")
        print(f"    failures: {out['failures'][setting]}")
