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

__all__ = ["EvalSetup", "judge", "teleport_and_settle"]


def __getattr__(name):
    """The chapter's names, each module loaded on first use (`python -m toolkit <command> --help`
    then loads no model, simulator or renderer)."""
    if name not in __all__:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from .judge import judge, teleport_and_settle  # noqa: F401 (returned below)
    from .setup import EvalSetup  # noqa: F401 (returned below)

    return locals()[name]
