"""Lesson 10: pick and place with the Panda.

Antipodal grasp candidates on the query's cloud (top, tilted top, side, rim and handle approaches; for
a box, also square to its faces, found from the top face's tightest rectangle) are filtered by the
gripper's opening, the shape under the finger pads, collisions with the scene's points and
placo reachability; placo solves whole-arm IK for pregrasp, grasp, lift,
carry (above everything in view), standoff and release (2 cm above the planned pose), and
for straight TCP lines between them near the scene; ruckig times jerk-limited segments
between the waypoints; MuJoCo's position servos track them, and the coupled fingers squeeze
the object with a limited force and hold it by friction alone.  A grasp is used for a
placement only if the hand (fingers, hand, wrist) clears the scene's points at the standoff and
release poses, the forearm (links 2-6, their meshes' convex hulls) clears them all the way
down and on the way in to the grasp, and the object in the hand clears them on the carry; at
the release the squeeze drops at once and the fingers open.  The planner is asked for
placements within the arm's reach, and held up by what the camera saw (planning/seen_scene.py: a height map
of the cloud and the free space the camera looked through refuse a box floating beside the
large box, a can over the counter's edge, or a pitcher pushed into a neighbour); execution sets
the object's true bottom on the surface seen there (a nearer object may hide its lowest part
from the camera).  Those 1 cm or more from the other objects, and whose goal
holds on the clouds with 1 cm to spare, are tried first
(the object shifts in the hand as the fingers close); if the best is still out of reach (or
the hand or arm would hit the scene there), the next best is used.
"""

# %% setup
import numpy as np
import torch

from toolkit import config as C
from toolkit.lesson import Lesson
from toolkit.models import load_models
from toolkit.planning import DEFAULT_PRESET, Problem, find_placement, parts, place, seen_scene
from toolkit.robot import IK, pick_and_place
from toolkit.robot import grasp as G
from toolkit.robot import hand as H
from toolkit.viewer import framing, show_execution
from toolkit.world.tasks import make_task

QUERY = {"ycb": "005_tomato_soup_can", "procedural": "sauce_bottle"}  # the object picked, by object set


def extra(ap):
    ap.add_argument(
        "--query",
        default=None,
        help="the object to pick and place (default: " + ", ".join(f"{v} with {k}" for k, v in QUERY.items()) + ")",
    )


TRY_THIS = (
    "--query 025_mug",
    "A hollow mug: its top is a rim, so the grasps are rim grasps across the "
    "wall (upright and leaning), one across its handle and side grasps, where the can had top grasps.",
)

with Lesson("10_pick_and_place", __doc__, extra=extra, try_this=TRY_THIS) as L:
    rel, disc = load_models()
    scene = make_task(L.args.seed, query_name=L.args.query or QUERY[L.args.objects], object_set=L.args.objects)
    L.viewer.world(scene.world)
    L.viewer.task(dict(enumerate(scene.names, start=1)), scene.query, scene.anchor, scene.goal)
    L.viewer.mark("a grasp candidate (its gripper boxes' corners)", (0.1, 0.6, 1.0))
    ik = IK()
    prob = Problem.of(scene, reach=C.REACH, check_support=True)  # reachable, held up
    cloud = prob.points[prob.labels == prob.query]

    # %% grasp candidates, drawn as the corners of their gripper boxes (fingers, hand, wrist)
    # Antipodal grasps for a parallel gripper on the query's cloud (robot/grasp.py, robot/rims.py): top grasps at
    # 12 angles and square to a box's faces, the same with the hand leaning 20 or 35 degrees (its
    # wrist then clears a tall neighbour or reaches a far object), side grasps around the direction
    # from the robot, all centred on the top face; on open containers, rim grasps on the circle
    # fitted to the rim and one across a handle. A candidate is kept if its width fits the 8 cm
    # opening, its boxes hold no scene point (the fingers keep 4 mm from them: a neighbour's edge
    # shows only a few points) and placo reaches its pregrasp and grasp.
    cands = G.candidates(cloud, cloud[:, 2].min())
    L.viewer.step(f"{len(cands)} grasp candidates on the query's cloud", framing(cloud, 0.5))
    for k, g in enumerate(cands):
        pts = np.concatenate(
            [np.stack(np.meshgrid(*zip(lo, hi)), -1).reshape(-1, 3) for lo, hi in H.gripper_boxes(g.width)]
        )
        X = g.X_WG  # the grasp pose: the TCP frame G in the world W
        L.viewer.points(f"grasps/{k}", pts @ X[:3, :3].T + X[:3, 3], np.tile([0.1, 0.6, 1.0], (len(pts), 1)), 0.008)

    # %% plan the placement, then the motion, then run it in MuJoCo
    # The planner is asked for placements within reach and held up by the seen scene; pick and
    # place then takes its ranked placements as they are (robot/pick_place.py): the first one whose
    # grasp, carry, standoff, release and way home all clear the scene is executed, the actuators
    # tracking ruckig trajectories between placo waypoints, and physics measures the outcome.
    result = find_placement(prob, parts.preset(DEFAULT_PRESET, rel, disc), seed=L.args.seed)
    if not result.found:
        L.say(f"placement: {result.reason}")
    if result.found:
        ex = pick_and_place(scene.world, prob, result, ik)
        # which of the prior's first samples would the seen scene hold up?  (green: yes, red: no)
        first = result.iterations[0].samples
        moved = [place(f, result.o_j, torch.as_tensor(first), o_i=result.query_centroid) for f in result.footprint]
        held = seen_scene.held_up(result.seen, *moved).numpy()  # the footprint and the ring around it
        centres = result.o_j + first[:, :3]
        L.viewer.step(
            f"support check: {held.sum()} of {len(held)} first samples held up by the seen scene (green)",
            framing(centres),
        )
        L.viewer.mark("a sample the seen scene holds up", (0.1, 0.8, 0.2))
        L.viewer.mark("a sample it refuses", (0.9, 0.1, 0.1))
        L.viewer.points("support/held", centres[held], np.tile([0.1, 0.8, 0.2], (int(held.sum()), 1)), 0.012)
        L.viewer.points("support/refused", centres[~held], np.tile([0.9, 0.1, 0.1], (int((~held).sum()), 1)), 0.012)
        L.say(f"support check: {held.sum()} of {len(held)} first-iteration samples held up and clear of the scene")
        L.say(f"placement: {result.reason}")
        show_execution(L.viewer, scene.world, ex)
        L.say(f"motion: {ex.reason}; grasp {ex.grasp.kind if ex.grasp else None}")
        if ex.delta is not None and not np.allclose(ex.delta, result.delta):
            L.say("  (the best placement was out of reach or blocked for the hand or arm: the next one was used)")
        for name, q in ex.waypoints.items():
            L.say(f"  waypoint {name:9s} q = ({', '.join(f'{v:.2f}' for v in q)})")
        L.figure("grasped", ex.grasped)
        L.figure("placed (goal holds, within 5 cm of the plan)", ex.placed)
