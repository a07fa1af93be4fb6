"""Every value the paper does not give lives here, with a comment saying why.

The paper fixes: near = 5 cm, scene radius r = 0.5 m, batch size B = 100,
negatives shifted 2-15 cm, release 2 cm above the placement, 500 settle steps
for evaluation, stable = moved less than 5 cm, baseline thresholds
(centered 2 mm, touching 2.5 mm, near 5 cm).  Everything else is our choice.
"""
import os

QUICK = os.environ.get("TOOLKIT_QUICK", "") not in ("", "0")  # shrink sizes for tests

# ---------------------------------------------------------------- world
TIMESTEP = 0.002            # our choice: MuJoCo step (s), stable for stacked light objects
COUNTER_TOP_Z = 0.0         # our choice: the counter top is level with the Panda base
COUNTER_X = (0.25, 0.85)    # our choice: counter extent in front of the robot (m)
COUNTER_Y = (-0.6, 0.6)
COUNTER_THICK = 0.04
CABINET_HEIGHT = 0.8        # cabinet under the counter
DRAWER_Y = (-0.55, -0.22)   # our choice: top drawer sits to the robot's right
DRAWER_OPEN_X = (0.02, 0.40)  # open drawer pulled toward the robot (x range of its box)
DRAWER_CLOSED_X = (0.27, 0.65)
DRAWER_DEPTH = 0.11         # interior depth of the drawer (m)
DRAWER_TOP_Z = -0.06        # top rim of the drawer, below the counter top
BIG_BOX_SIZE = (0.22, 0.30, 0.20)  # Table 3's "large box" (m), our choice of size
BIG_BOX_XY = (0.62, 0.0)

PANDA_HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)      # standard Franka ready pose
PANDA_OBSERVE = (2.8, 0.3, 0.0, -1.6, 0.0, 1.8, 0.785)        # our choice: arm folded behind the base, out of the camera view
PANDA_KP = (4500, 4500, 3500, 3500, 2000, 2000, 2000)  # our choice: position gains (N m / rad)
PANDA_KV = (450, 450, 350, 350, 200, 200, 200)          # our choice: damping gains
FINGER_KP = 1500.0          # our choice: finger position gain (N / m)
GRIP_SQUEEZE = 0.02         # our choice: closing aims 2 cm past contact, so each finger pushes ~ KP x 2 cm ...
GRIP_FORCE = 35.0           # ... capped at 35 N a finger (Franka Hand: 70 N continuous grasp force)
FINGER_SPEED = 0.05         # our choice: finger speed limit (m/s), as the Franka Hand's
ARMATURE = 0.1              # our choice: joint armature for stable tracking

# ---------------------------------------------------------------- camera
IMAGE_W, IMAGE_H = 320, 240  # our choice: render size (design: 5-20 ms depth renders)
CAMERA_POS = (-0.05, 0.0, 1.15)   # our choice: above the robot base, looking down at the counter
CAMERA_TARGET = (0.47, -0.1, -0.05)
CAMERA_FOVY = 54.0
DEPTH_NOISE_BASE = 0.001    # our choice: sensor model sigma(z) = base + k z^2 (Kinect-like)
DEPTH_NOISE_QUAD = 0.0025
EDGE_DROP_JUMP = 0.02       # our choice: drop pixels whose 3x3 depth range exceeds 2 cm
EDGE_DROP_PROB = 0.5
RANDOM_DROP_PROB = 0.01
MAX_RANGE = 2.5

# ---------------------------------------------------------------- scenes
MIN_OBJECTS, MAX_OBJECTS = 3, 7   # paper: 3 to 7 objects
P_DRAWER_OPEN = 0.5          # our choice: how often the top drawer is open
P_IN_DRAWER = 0.25           # our choice: chance an object goes in an open drawer
P_STACK = 0.2                # our choice: chance an object is stacked on a flat-topped one
P_STACK_CENTERED = 0.5       # our choice: chance a stack is exactly centred
SETTLE_MAX_STEPS = 1500      # our choice: settle for up to 3 s
SETTLE_VEL = 0.005           # our choice: settled when all objects move slower than 5 mm/s
PLACE_REGION_X = (0.32, 0.78)  # our choice: where objects are dropped on the counter
PLACE_REGION_Y = (-0.45, 0.45)

# ---------------------------------------------------------------- predicates (ground truth)
PREDICATES = ("left_of", "right_of", "in_front_of", "behind", "above",
              "below", "near", "touching", "centered", "aligned")
NEAR_DIST = 0.05            # paper: near is 5 cm
TOUCH_DIST = 0.002          # our choice: touching is a surface gap under 2 mm (exact meshes)
CENTERED_DIST = 0.01        # our choice: centred when centres are within 1 cm in xy
ALIGNED_DIST = 0.01         # our choice: aligned when centres line up within 1 cm along x or y
ALIGNED_RANGE = 0.35        # ... and lie within 35 cm of each other
DIRECTION_RANGE = 0.5       # our choice: directional relations only within 50 cm (xy centre distance)
ABOVE_TOL = 0.01            # our choice: i above j if i's bottom is within 1 cm of j's top or higher, xy overlapping
SAME_LEVEL_TOL = 0.03       # our choice: directional relations need bottoms within 3 cm (same surface)

# ---------------------------------------------------------------- rule baseline (paper section 3.2)
BASE_CENTERED = 0.002       # paper: 2 mm
BASE_TOUCH = 0.0025         # paper: 2.5 mm
BASE_NEAR = 0.05            # paper: 5 cm

# ---------------------------------------------------------------- dataset
SCENE_POINTS = 6000         # our choice: points kept of each scene cloud
SHARD_SCENES = 4 if QUICK else 25  # our choice: scenes per shard file

# ---------------------------------------------------------------- models
OBJ_POINTS = 128            # our choice: points per object cloud fed to the encoder
SCENE_POINTS_MODEL = 384    # our choice: points of the 0.5 m region fed to scene encoders
SCENE_RADIUS = 0.5          # paper: r = 0.5 m
EMBED = 128                 # our choice: embedding size of e(x)
GAP_CAP = 4.0               # our choice: p_rho's gap input (in units of NEAR_DIST) is capped at 4 (20 cm)
MDN_K = 6                   # our choice: number of mixture components
NEG_SHIFT = (0.02, 0.15)    # paper: negatives moved 2-15 cm
EDGE_NEG_SHARE = 0.3        # our choice: with `train discriminator --edge-negatives`, this share of the negatives
                            # is moved past its support's edge instead (checkpoints/discriminator_edge.pt)
EDGE_PAST = (0.005, 0.04)   # ... its centre 0.5-4 cm past the edge (of the counter, the drawer, the large box's top)
EDGE_MAX = 0.4              # ... where an edge lies within 40 cm (32 directions tried; else a paper negative)
EDGE_LEVEL = 0.02           # ... an object stands on a support when its bottom is within 2 cm of its height
HIDE_OCCLUDED = True         # our choice: f's scene hides what a placed query would occlude (occlusion.py);
                             # `eval|plan|bench ... --no-hide` scores the scene as it was seen (the paper's T)
OCCLUSION_PIXEL = 2          # our choice: what it hides is judged on 2 x 2-pixel cells of the 320 x 240 image ...
OCCLUSION_SPLAT = 1          # ... each of the query's points covering the cells within 1 of its own (3 x 3) ...
OCCLUSION_MARGIN = 0.01      # ... a scene point is hidden 1 cm or more behind the placed cloud ...
OCCLUSION_BOTTOM = 0.01      # ... unless it lies inside the cloud's box, 1 cm or more above its bottom (a collision)
# ---------------------------------------------------------------- planner (Algorithm 1)
BATCH = 100                 # paper: B = 100
N_ELITE = 10                # our choice
N_ITERS = 3                 # our choice
EPS_F = 0.5                 # our choice: realism threshold
EPS_RHO = 0.8               # our choice: predicate threshold (0.8 beat 0.5 on 40 validation scenes, eval seed 1)
LAMBDA_RHO = 1.0            # our choice (paper varies lambda_f in {0, 1, 100})
TIME_BUDGET = 2.0 if QUICK else 5.0   # our choice: seconds per plan (shorter in quick mode)
EVAL_BUDGET = None          # our choice: evaluations stop a plan by its draws (MAX_DRAWS), not by the clock,
                            # so their figures do not depend on what else the machine runs
MAX_DRAWS = 20              # our choice: rejection-sampling rounds per iteration
RESCORE_DRAWS = 8           # our choice: the N_elite best are scored again in 8 fresh contexts, best mean wins
JUDGE_DRAWS = 8             # our choice: evaluations judge realism by f's mean over 8 fresh contexts
REACH = 0.72                # our choice: pick and place plans placements within 72 cm (xy) of the Panda's base,
                            # where top-down hand poses are reachable (the Panda reaches 85 cm fully stretched)
GOAL_SPOT = 0.15            # our choice: Table 3 asks only for directions whose spot 15 cm from the anchor
                            # is on the counter and within REACH (the paper's operator chose commands by prompt)
EVAL_SETTLE_STEPS = 500     # paper: 500 physics steps
STABLE_DIST = 0.05          # paper: stable when moved < 5 cm
MIN_VISIBLE_POINTS = 40     # our choice: an object is "visible" with at least 40 cloud points

# ---------------------------------------------------------------- grasps (Panda hand geometry from the URDF)
MAX_OPENING = 0.08        # Panda: 2 x 4 cm finger travel
WIDTH_MARGIN = 0.007      # our choice: clearance left on each side of the object ...
MIN_MARGIN = 0.004        # ... or at least this much when the object nearly fills the opening
PREGRASP = 0.10           # our choice: pregrasp 10 cm back along the approach (and the retreat after release) ...
PREGRASPS = (PREGRASP, 0.05)  # ... or 5 cm where 10 cm is out of reach (a top grasp near the edge of reach)
IK_LIMIT_MARGIN = 0.15    # our choice (rad): an IK solution this close to a joint limit is retried from a turned seed
FINGER_PAD = (-0.009, 0.0095)    # Panda finger pad along the approach axis, in the TCP frame (from the URDF's boxes)
FINGER_BACK = -0.045      # where the fingers meet the hand, in the TCP frame
HAND_BOX = ((-0.032, -0.104, -0.129), (0.032, 0.104, -0.037))   # the hand's collision mesh, bounds in the TCP frame
WRIST_BOX = ((-0.044, -0.054, -0.158), (0.044, 0.088, -0.104))  # link7's (fixed to the hand), bounds in the TCP frame
TOP_DEPTHS = (0.015, 0.03, 0.045)  # our choice: pad centre this far below the top for top grasps
SIDE_ANGLES = (-45, -20, 0, 20, 45)  # our choice: side approaches (degrees) around the direction from the robot
MAX_TAPER = 0.004         # our choice: the object may widen by 4 mm at the fingertips ...
FINGERTIP = 0.008         # ... over their last 8 mm
# ---------------------------------------------------------------- pick and place execution
LIFT = 0.10        # our choice: lift at least 10 cm after grasping ...
CARRY_CLEARANCE = 0.05  # ... and carry the object 5 cm above the highest point in view
STANDOFF = 0.10    # issue 6: a standoff 10 cm above the planned placement
RELEASE = 0.02     # paper: release 2 cm above the predicted pose
CHECK_LINKS = ("panda_link2", "panda_link3", "panda_link4", "panda_link5", "panda_link6")  # the arm's links
                   # checked against the scene on the way down to a placement (the gripper has its boxes)
HOME_SAMPLES = 20  # our choice: the joint-space move home is checked against the scene at 20 configurations
ARM_MARGIN = 0.01  # our choice: scene points within 1 cm of an arm link count as a hit
PLACE_CLEAR = 3    # our choice: the hand at the standoff and release poses may hold at most 3 scene points (noise)
FRAME_EVERY = 25   # record a viewer frame every 25 physics steps (20 frames per simulated second)
PLACE_TRIES = 10   # our choice: when the arm cannot reach the best placement (or would hit the scene), try the next best (up to 10)
PLACE_TURNS = (1.5708, -1.5708, 0.7854, -0.7854)  # our choice: where no placement is reachable as planned, try it
                    # turned +-90 and +-45 degrees (the hand turns with the object, so it comes in from another side)
PLACE_MARGIN = 0.01  # our choice: placements 1 cm or more from the other objects' points are tried first
HIDDEN_FAR = 0.013  # our choice: a cloud's box misses up to 1.3 cm of an object's far side (+x, away from the camera)
                    # for 90% of objects (median 3 mm; measured ad hoc on 60 eval scenes, 301 objects)
HIDDEN_SIDE = 0.006  # our choice: ... and up to 6 mm of its side facing away from the camera in y, for 90%
                    # of objects (median 1.8 mm; ad hoc, 60 eval scenes, 317 objects, session 13)
MARGIN_ABOVE = 0.005  # ... counting the points more than 5 mm above the placed object's bottom (not its support)
WALL_ABOVE = 0.04  # our choice: ... and the kitchen's parts (the large box, drawer walls) that rise 4 cm above it
                   # (past the planner's height error, SUPPORT_TOL: the surface it stands on is not a wall)
CONTACT_PREDICATES = ("touching", "above", "below", "centered")  # goals whose placements may touch the anchor
HEIGHT_STEP = 0.05  # our choice: where the carry height is out of reach, try 5 cm lower each time
LIFT_MIN = 0.05     # our choice: far from the base, where the arm cannot lift 10 cm straight up, lift 5 cm
CARRY_MARGIN = 0.005  # our choice: the carried object keeps 5 mm from the scene's points (a few allowed, PLACE_CLEAR) ...
ABOVE_SUPPORT = 0.02  # ... counting those more than 2 cm above its support (also for the move from home to the pregrasp)
LINE_STEP = 0.025  # our choice: straight-line moves are IK-solved every 2.5 cm
CLOSE_TIME = 1.5   # our choice: seconds to close (fingers move at FINGER_SPEED, then the force builds)
# ---------------------------------------------------------------- dataset and training
OBJ_CLOUD_MAX = 512   # our choice: points kept of each object's own cloud
SCENE_KEEP = 3000   # our choice: scene points used by the models (of the 6000 stored)
MESH_SECTIONS = 24  # our choice: facets around a solid of revolution
TRAIN_STEPS = {"relation": 6000, "discriminator": 24000}   # our choice: the shipped runs (37 + 70 min at 1 thread each here)
FINETUNE_STEPS = 6000       # our choice: `train ... --init CKPT` runs this many steps from CKPT's weights (same schedule)
TRAIN_BATCH = 64        # our choice
TRAIN_LR = 1e-3         # our choice (AdamW, cosine decay)
CLOSE_PAIR_DIST = 0.25  # our choice: pairs whose centroids are within 25 cm (18% of pairs, every near one) ...
CLOSE_PAIR_SHARE = 0.5  # ... make half of each relation batch (the prior's NLL is importance-weighted back)
MOVED_PAIRS = 16        # our choice: beside each relation batch, 16 pairs with the query's cloud moved elsewhere
                        # as the planner moves it (x_i (+) delta), labelled from the moved hull by the rules
MOVED_RADIUS = 0.35     # ... delta's horizontal distance from the anchor's centroid, uniform in 0-35 cm
MOVED_DZ = 0.015        # ... its height: bottoms on the same level, give or take N(0, 1.5 cm)
MOVED_WEIGHT = 0.5      # ... and their BCE counts half as much as the natural pairs' (near and touching masked)
TRAJ_SCALE = (0.35, 0.2, 0.02)   # our choice: fraction of the velocity, acceleration and jerk limits
# ---------------------------------------------------------------- support check (support.py; pick and place only)
SUPPORT_CELL = 0.01      # our choice: height-map cells of 1 cm
SUPPORT_XY = ((-0.3, -1.0), (1.3, 1.0))   # our choice: the height map covers this xy square (m), the kitchen in view
SUPPORT_TOL = 0.03       # our choice: a surface up to 3 cm above the placed bottom still holds it (a sunk pose); higher is a hit
SUPPORT_BELOW = 0.04     # our choice: ... and one up to 4 cm below it (a floating pose, which execution sets down)
SUPPORT_HITS = 0.05      # our choice: at most 5% of the placed cloud's points may stand over something higher (noise, contact)
SUPPORT_MIN = 0.15       # our choice: at least 15% of its points over a surface at its bottom's height
SUPPORT_OVERHANG = 0.1   # our choice: at most 10% of them (and of the ring around them) over a drop, or a spot only the query hid
MAX_HIDDEN = 0.12        # our choice: a neighbour hides at most 12 cm of an object's foot (5 cm seen on cartons)
STAND_RING = 0.05        # our choice: the counter's points within 5 cm around an object give the height it stands at
SUPPORT_EDGE = 0.015     # our choice: no drop within 1.5 cm of the object's outline (it shifts ~1 cm in the hand)
FOOT_STEP = 0.005        # our choice: footprint points on a 5 mm grid
SUPPORT_POINTS = 160     # our choice: at most 160 footprint points (and as many in the ring around it)
SUPPORT_MARGIN = 0.01    # our choice: its centre at least 1 cm inside the supported (or hidden) part of its footprint
SUPPORT_WINDOW = 5        # our choice: ... seen within 5 x 5 pixels (2.5 cm at 1.2 m; the sensor drops pixels at edges)
SUPPORT_FREE = 0.02      # our choice: the camera "saw past" a spot when the nearest depth at its pixel is 2 cm farther
