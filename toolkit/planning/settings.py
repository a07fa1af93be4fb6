"""The planner's settings: one small dataclass that presets and lessons pass around.

    find_placement(problem, preset, seed)                                   # the preset's settings
    find_placement(problem, preset, seed, dataclasses.replace(preset.settings, iters=1))

A plan is a function of the problem, the parts, these settings and the seed: it stops after
`max_draws` rounds of rejection sampling, counted over all its iterations, never on the clock.  `time_limit` is a
separate safety stop, off by default; when it fires, the result says so.  The presets' names
(Table 1's rows and ours) are here too, so the command line lists them without loading a model.
"""

from dataclasses import dataclass

from .. import config as C

# The presets by name, each with the note that goes into the command line's help; parts.preset
# builds each from its parts.
PRESET_NOTES = {  # Table 1's rows
    "full_lf100": "the paper's full model, lambda_f 100",
    "full_lf1": "",
    "no_discriminator": "",
    "mean_only": "",
    "mdn_prior": "",
}
EXTRA_PRESET_NOTES = {  # ours
    "uniform": "no prior",
    "uniform_no_discriminator": "",
    "rules": "the rule baseline as p_rho",
}
PRESETS = tuple(PRESET_NOTES)
EXTRA_PRESETS = tuple(EXTRA_PRESET_NOTES)
DEFAULT_PRESET = "full_lf100"  # the paper's full model: what plans when no preset is named
ALL_PRESETS = PRESETS + EXTRA_PRESETS


def check_preset(name: str) -> str:
    """`name`, where it is a preset's; else a ValueError listing them (the one place names are checked)."""
    if name not in ALL_PRESETS:
        raise ValueError(f"unknown preset {name!r}; choose from {', '.join(ALL_PRESETS)}")
    return name


def _listed(names):
    notes = PRESET_NOTES | EXTRA_PRESET_NOTES
    return ", ".join(f"{n} ({notes[n]})" if notes[n] else n for n in names)


PRESET_HELP = f"{_listed(PRESETS)} (Table 1's rows); ours: {_listed(EXTRA_PRESETS)}"


@dataclass(frozen=True)
class PlannerSettings:
    batch: int = 100  # paper: B = 100 candidates a round
    n_elite: int = 10  # our choice: N_elite
    iters: int = 3  # our choice: CEM iterations
    eps_f: float = C.EPS_F  # Eq. 3's realism threshold
    eps_rho: float = C.EPS_RHO  # Eq. 4's predicate threshold
    lambda_f: float = 100.0  # Eq. 1's weight of realism (the paper's Table 1 uses 0, 1 and 100; presets set it)
    lambda_rho: float = 1.0  # our choice: Eq. 1's weight of the predicates
    max_draws: int = 20  # our choice: rounds of rejection sampling, over all iterations, before a plan stops
    rescore_draws: int = 8  # our choice: the N_elite best are scored again in 8 fresh contexts, best mean wins
    time_limit: float | None = None  # a safety stop in seconds (None: none); the plan then depends on the clock

    def __post_init__(self):
        for name in ("batch", "n_elite", "iters", "max_draws", "rescore_draws"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ValueError(f"PlannerSettings.{name} must be a positive whole number, not {getattr(self, name)!r}")
        if self.time_limit is not None and not self.time_limit > 0:
            raise ValueError(f"PlannerSettings.time_limit must be positive seconds or None, not {self.time_limit!r}")
