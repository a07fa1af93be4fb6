"""Chapter 3, planning: Algorithm 1, the CEM search for a placement delta that is realistic
(the discriminator f) and satisfies the goal (the relation predictor p_rho), sampled from the prior pi.

    settings     PlannerSettings: B, N_elite, iterations, thresholds, lambdas, draws
    parts        the swappable parts (samplers, realism scorers, predicate scorers) and Table 1's presets
    problem      Problem (what Algorithm 1 takes) and PlanResult (what it returns, every iteration kept)
    planner      Algorithm 1: find_placement(problem, preset, seed) -> PlanResult
    seen_scene   what the camera saw holding a placement up (the support check pick and place asks for)

The rigid motion x_i (+) delta and Eq. 2's T are world.transform's `place` and `transform_scene`.
"""

from ..exports import exports

__all__, __getattr__ = exports(
    __name__,
    {
        "..world.transform": ("motion", "place", "transform_scene"),
        "parts": ("Preset", "preset"),
        "planner": ("find_placement", "make_context", "score"),
        "problem": ("PlanResult", "Problem"),
        "settings": ("ALL_PRESETS", "DEFAULT_PRESET", "PRESETS", "PlannerSettings", "check_preset"),
    },
)
