"""The paper's values, and the choices that several chapters share.

The paper fixes: near = 5 cm, scene radius r = 0.5 m, batch size B = 100, negatives shifted
2-15 cm, release 2 cm above the placement, 500 settle steps for evaluation, stable = moved less
than 5 cm, the rule baseline's thresholds (section 3.2).  Every other value here is our choice,
and says so.  A choice that only one module makes sits at the top of that module instead; the
planner's own settings are `planning.PlannerSettings`.
"""

THREADS = 2  # our choice: torch's threads in a command (set once, at the command line's entry: cli.main;
# $TOOLKIT_THREADS instead where it is set),
# except where it runs jobs, which keep to fanout.JOB_THREADS so that a plan is the same wherever it runs

# ---------------------------------------------------------------- the kitchen (world, models, robot, eval)
TIMESTEP = 0.002  # our choice: MuJoCo step (s), stable for stacked light objects
COUNTER_TOP_Z = 0.0  # our choice: the counter top is level with the Panda base
COUNTER_X = (0.25, 0.85)  # our choice: counter extent in front of the robot (m)
COUNTER_Y = (-0.6, 0.6)
FLOOR_CUT = -0.3  # our choice: points below this height (the floor, seen past the counter) are not drawn
CAMERA_POS = (-0.05, 0.0, 1.15)  # our choice: above the robot base, looking down at the counter
IMAGE_W, IMAGE_H = 320, 240  # our choice: render size (small, for quick depth renders)
GRIP_SQUEEZE = 0.02  # our choice: closing aims 2 cm past contact, so each finger pushes ~ KP x 2 cm

# ---------------------------------------------------------------- scenes and predicates
MIN_OBJECTS, MAX_OBJECTS = 3, 7  # paper: 3 to 7 objects
LAYOUT = "dense"  # paper: dense clutter, including stacks (world.layouts); "sparse" drops objects apart
LAYOUTS = ("dense", "sparse")  # how objects are dropped: the paper's clutter, or apart (world.layouts)

OBJECT_SETS = ("procedural", "ycb")  # the novel objects of tasks: our trimesh shapes, or YCB scans (world.ycb)
OBJECT_SET = "procedural"  # our choice: the default of generate, train and every eval (the reproduction's) ...
SHOWN_OBJECT_SET = "ycb"  # ... and of what people look at: demo, plan, the lessons and the classroom


def check_object_set(name: str) -> None:
    """A clear error for an object set not in OBJECT_SETS."""
    if name not in OBJECT_SETS:
        raise ValueError(f"unknown object set {name!r}; choose from {', '.join(OBJECT_SETS)}")


def check_layout(layout: str) -> None:
    """A clear error for a layout name not in LAYOUTS."""
    if layout not in LAYOUTS:
        raise ValueError(f"unknown scene layout {layout!r}; choose from {', '.join(LAYOUTS)}")


PREDICATES = (
    "left_of",
    "right_of",
    "in_front_of",
    "behind",
    "above",
    "below",
    "near",
    "touching",
    "centered",
    "aligned",
)
# the predicate that holds of (j, i) wherever each holds of (i, j), in PREDICATES' order
CONVERSE = ("right_of", "left_of", "behind", "in_front_of", "below", "above", "near", "touching", "centered", "aligned")
NEAR_DIST = 0.05  # paper: near is 5 cm
BASE_CENTERED = 0.002  # paper: the rule baseline's centred is 2 mm ...
BASE_TOUCH = 0.0025  # ... touching 2.5 mm ...
BASE_NEAR = 0.05  # ... and near 5 cm
MIN_VISIBLE_POINTS = 40  # our choice: an object is "visible" with at least 40 cloud points

# ---------------------------------------------------------------- model inputs (models, planning)
OBJ_POINTS = 128  # our choice: points per object cloud fed to the encoder
RELATION_DRAWS = 8  # our choice: p_rho on a seen pair is its mean over 8 subsamples of the two clouds (an
# object's cloud holds a median of 234 points on the test scenes) and over both orders of the pair (CONVERSE)
SCENE_POINTS_MODEL = 384  # our choice: points of the 0.5 m region fed to scene encoders
SCENE_RADIUS = 0.5  # paper: r = 0.5 m, the scene region around the anchor
NEG_SHIFT = (0.02, 0.15)  # paper: the discriminator's negatives are moved 2-15 cm
EPS_F = 0.5  # our choice: realism threshold eps_f (Eq. 3), also where evaluations call a pose realistic
AUC_EXAMPLES = 1000  # our choice: held-out placements f's ROC AUC is measured on (Table 2, the model card)
EPS_RHO = 0.8  # our choice: predicate threshold eps_rho (Eq. 4; on 40 validation tasks, eval seed 1: successful
# in 82.5% as with 0.5, 77.5% with 0.65, and a pose found more often than with either)
SCENE_KEEP = 3000  # our choice: scene points used by the models (of the 6000 a dataset stores)

# ---------------------------------------------------------------- outcomes (robot, eval)
EVAL_SETTLE_STEPS = 500  # paper: 500 physics steps
STABLE_DIST = 0.05  # paper: stable when moved < 5 cm
RELEASE = 0.02  # paper: release 2 cm above the predicted pose
USER_DENSITY = 372.0  # kg/m^3 of a user's own mesh (world/user_object.py): the median of the 23 YCB objects'
# mass over their volume (the mesh's where it is closed, else its hull's), from world/ycb.py's masses and the scans
REACH = 0.72  # our choice: pick and place plans placements within 72 cm (xy) of the Panda's base,
# where top-down hand poses are reachable (the Panda reaches 85 cm fully stretched)
