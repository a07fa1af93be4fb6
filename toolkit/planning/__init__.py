"""Chapter 3, planning: Algorithm 1, the CEM search for a placement delta that is realistic
(the discriminator f) and satisfies the goal (the relation predictor p_rho), sampled from the prior pi.

    settings     PlannerSettings: B, N_elite, iterations, thresholds, lambdas, draws
    parts        the swappable parts (samplers, realism scorers, predicate scorers) and Table 1's presets
    planner      Problem -> find_placement -> PlanResult, every iteration kept
    seen_scene   what the camera saw holding a placement up (the support check pick and place asks for)

The rigid motion x_i (+) delta and Eq. 2's T are world.transform's `place` and `transform_scene`.
"""

__all__ = [
    "PRESETS",
    "PlanResult",
    "PlannerSettings",
    "Preset",
    "Problem",
    "find_placement",
    "make_context",
    "motion",
    "place",
    "preset",
    "score",
    "transform_scene",
]


def __getattr__(name):
    """The chapter's names, each module loaded on first use (`python -m toolkit <command> --help`
    then loads no model, simulator or renderer)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from ..world.transform import motion, place, transform_scene  # noqa: F401 (returned below)
    from .parts import PRESETS, Preset, preset  # noqa: F401 (returned below)
    from .planner import PlanResult, Problem, find_placement, make_context, score  # noqa: F401 (returned below)
    from .settings import PlannerSettings  # noqa: F401 (returned below)

    return locals()[name]
