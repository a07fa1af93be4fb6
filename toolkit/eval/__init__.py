"""Chapter 5, evaluation: the paper's results measured in simulation, one module each.

judge        the physics judge: a planned pose teleported, settled, judged by ground truth
setup        EvalSetup: output folder, seed, models, hiding, the run log
runlog       rows written as they come, so a stopped run resumes
table1       the planner's presets (Table 1)
table2       the relation predictor and the discriminator on held-out scenes (Table 2)
table3       pick and place of the held-out objects (Table 3)
fig4         realism f against the distance a placed object moves (Figure 4)
stats        bootstrap intervals
bench*       benchmarks: data generation, PointNet++ speed, plan time
"""

from ..exports import exports

__all__, __getattr__ = exports(
    __name__,
    {
        "judge": ("judge", "teleport_and_settle"),
        "setup": ("EvalSetup",),
    },
)
