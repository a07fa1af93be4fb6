"""Does what the camera saw hold a placed object up, and leave room for it?  A geometric check.

The discriminator f judges realism from point clouds, and it can pass poses a student sees at a
glance are wrong: a box hanging in the air beside the large box at the height of its top, a can
half over the counter's edge, a pitcher pushed into a lying carton.  For execution (pick and
place) the planner also asks each candidate to pass this check (`Problem.check_support`, our
addition to Algorithm 1; Table 1 and Figure 4 plan without it).

From the segmented cloud, the query's points removed, a height map keeps the highest scene point
in each CELL x CELL square.  Under the query's old place the camera saw the query, not the
surface, so those cells get the height it stood at (`standing_height`).  The object is stood for
by its footprint (`footprint`: a grid filling the convex hull of its cloud's xy, at its seen
bottom) and a ring EDGE wide around it.  Each footprint point looks up the height h below it,
relative to the placed bottom b:
- b - BELOW <= h <= b + TOL: support (the planner's height is not sharp: a placement a few cm up
  is set down by execution, `on_surface`);  h > b + TOL: a hit (something stands inside it);
- otherwise nothing was seen in that cell, and the spot BELOW under b is looked at from the
  camera: if the camera saw past it (the nearest depth seen along that ray is FREE farther), it
  is free space, a drop.  If something taller than b hid it (the counter behind a tall object
  is hidden from the camera), it is unknown, and allowed.  If what hid it is no taller than b
  (the support's own edge in front of a spot past it), or was the query itself (which will have
  left: an object may stand in its shadow), it is doubtful, and not allowed.
A placement is held up (`held_up`) when at most a share HITS of its points are hits, at least MIN_SUPPORT of them
are supported, at most OVERHANG of them (and of the ring's: the object shifts by about 1 cm in the
hand) hang over a drop or are doubtful, and its centre (of its
box: the top is seen whole, the cloud's mean leans toward the camera) lies inside the box around
the supported and unknown points, shrunk by MARGIN: the centre of mass must not hang over a drop
or the edge of what was seen.
"""

from dataclasses import dataclass

import numpy as np
import torch

from .. import config as C

SUPPORT_CELL = 0.01  # our choice: height-map cells of 1 cm
SUPPORT_XY = ((-0.3, -1.0), (1.3, 1.0))  # our choice: the height map covers this xy square (m), the kitchen in view
SUPPORT_TOL = (
    0.03  # our choice: a surface up to 3 cm above the placed bottom still holds it (a sunk pose); higher is a hit
)
SUPPORT_BELOW = 0.04  # our choice: ... and one up to 4 cm below it (a floating pose, which execution sets down)
SUPPORT_HITS = (
    0.05  # our choice: at most 5% of the placed cloud's points may stand over something higher (noise, contact)
)
SUPPORT_MIN = 0.15  # our choice: at least 15% of its points over a surface at its bottom's height
SUPPORT_OVERHANG = (
    0.1  # our choice: at most 10% of them (and of the ring around them) over a drop, or a spot only the query hid
)
MAX_HIDDEN = 0.20  # our choice: a neighbour hides at most 20 cm of an object's foot (17.5 cm of a juice carton
# behind the large pitcher seen in Table 3)
LAYER_SHARE = 0.5  # our choice: the surface is the highest 5 mm layer holding half as many points as the densest
STAND_RING = 0.05  # our choice: the counter's points within 5 cm around an object give the height it stands at
SUPPORT_EDGE = 0.015  # our choice: no drop within 1.5 cm of the object's outline (it shifts ~1 cm in the hand)
FOOT_STEP = 0.005  # our choice: footprint points on a 5 mm grid
SUPPORT_POINTS = 160  # our choice: at most 160 footprint points (and as many in the ring around it)
SUPPORT_MARGIN = 0.01  # our choice: its centre at least 1 cm inside the supported (or hidden) part of its footprint
SUPPORT_WINDOW = 5  # our choice: ... seen within 5 x 5 pixels (2.5 cm at 1.2 m; the sensor drops pixels at edges)
SUPPORT_FREE = 0.02  # our choice: the camera "saw past" a spot when the nearest depth at its pixel is 2 cm farther


@dataclass
class SeenScene:
    top: torch.Tensor  # (nx, ny) highest scene point in each cell, -inf where none was seen
    origin: torch.Tensor  # (2,) xy of cell (0, 0)'s corner
    depth: torch.Tensor  # (H, W) nearest depth seen around each pixel (from the cloud), inf where none
    seen_z: torch.Tensor  # (H, W) the height (world z) of that nearest point, -inf where none
    camera: object  # sensing.Camera
    stand: float = float("nan")  # the height of the surface the query stands on (standing_height)

    @staticmethod
    def from_cloud(points, labels, query, camera, stand=None, lo=SUPPORT_XY[0], hi=SUPPORT_XY[1]):
        """The height map (over the xy square lo..hi) and the per-pixel nearest depth of a segmented
        cloud; stand: the query's standing_height() if already known."""
        pts = torch.as_tensor(np.asarray(points), dtype=torch.float32)
        is_q = torch.as_tensor(np.asarray(labels) == query)
        n = [int(np.ceil((h - l) / SUPPORT_CELL)) for l, h in zip(lo, hi)]
        hw = (camera.height, camera.width)
        seen = SeenScene(
            torch.full(n, float("-inf")),
            torch.tensor(lo, dtype=torch.float32),
            torch.full(hw, float("inf")),
            torch.full(hw, float("-inf")),
            camera,
        )
        rest, q = pts[~is_q], pts[is_q]
        seen._raise(rest, rest[:, 2])
        if len(q):  # the surface it stood on
            stand = standing_height(points, labels, query) if stand is None else stand
            seen._raise(q, torch.full((len(q),), float(stand)))
            seen.stand = float(stand)
        flat, z, ok = seen._pixels(rest)  # each point hides what is behind it; the query will have left,
        flat, z, pz = flat[ok], z[ok], rest[ok, 2]  # so what it hid is not known to be hidden by a taller thing
        seen.depth.view(-1).scatter_reduce_(0, flat, z, reduce="amin")
        nearest = z == seen.depth.view(-1)[flat]
        seen.seen_z.view(-1)[flat[nearest]] = pz[nearest]
        # the sensor drops pixels at depth jumps (sensing.py), just where a tall thing's silhouette
        # hides the counter, so each pixel takes the nearest point within a WINDOW x WINDOW square
        k = SUPPORT_WINDOW
        neg, idx = torch.nn.functional.max_pool2d(-seen.depth[None, None], k, 1, k // 2, return_indices=True)
        seen.depth, seen.seen_z = -neg[0, 0], seen.seen_z.view(-1)[idx[0, 0]]
        return seen

    def _cells(self, pts):
        """Flat height-map cell of each point (..., 3) and whether it lies on the map."""
        ij = torch.floor((pts[..., :2] - self.origin) / SUPPORT_CELL).long()
        nx, ny = self.top.shape
        inside = (ij[..., 0] >= 0) & (ij[..., 0] < nx) & (ij[..., 1] >= 0) & (ij[..., 1] < ny)
        return ij[..., 0].clamp(0, nx - 1) * ny + ij[..., 1].clamp(0, ny - 1), inside

    def _raise(self, pts, z):
        """Each cell's height becomes the highest of its own and the z of the points (N, 3) in it."""
        flat, inside = self._cells(pts)
        self.top.view(-1).scatter_reduce_(0, flat[inside], z[inside], reduce="amax")

    def _pixels(self, pts):
        """Flat pixel index, depth along the view axis and whether it is in the image, of points (..., 3)."""
        cam = self.camera
        u, v, z = cam.project(pts)
        ok = cam.in_image(u, v, z)
        i, j = v.long().clamp(0, cam.height - 1), u.long().clamp(0, cam.width - 1)
        return i * cam.width + j, z, ok

    def below(self, pts):
        """Height seen under each point (..., 3); -inf where nothing was seen or off the map."""
        flat, inside = self._cells(pts)
        h = self.top.reshape(-1)[flat]
        return torch.where(inside, h, torch.full_like(h, float("-inf")))

    def look(self, pts):
        """For points (..., 3): whether the camera saw past each (empty space there), and the height of
        what it saw first along the ray (-inf where no point lies near its pixel or it is outside the image)."""
        flat, z, ok = self._pixels(pts)
        d, hz = self.depth.reshape(-1)[flat], self.seen_z.reshape(-1)[flat]
        return ok & torch.isfinite(d) & (d > z + SUPPORT_FREE), torch.where(ok, hz, torch.full_like(hz, float("-inf")))


def footprint(cloud, grow=SUPPORT_EDGE, step=FOOT_STEP, keep=SUPPORT_POINTS):
    """The object's footprint as points at its seen bottom: a step grid inside the convex hull of its
    cloud's xy (a hollow pitcher's rim and wall outline all of it), and the ring of grid points up to
    `grow` outside it (the object shifts by about 1 cm in the hand; no drop may lie that near).
    At most `keep` of each, evenly strided.  Returns (inner (F, 3), ring (R, 3))."""
    from scipy.spatial import ConvexHull, Delaunay

    cloud = np.asarray(cloud, float)
    xy = cloud[:, :2]
    hull = xy[ConvexHull(xy).vertices]
    a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    disc = np.stack([np.cos(a), np.sin(a)], 1) * grow
    grown = (hull[:, None] + disc[None]).reshape(-1, 2)  # the hull grown by a disc
    lo, hi = grown.min(0), grown.max(0)
    g = np.stack(np.meshgrid(np.arange(lo[0], hi[0] + step, step), np.arange(lo[1], hi[1] + step, step)), -1).reshape(
        -1, 2
    )
    inner = Delaunay(hull).find_simplex(g) >= 0
    ring = (Delaunay(grown).find_simplex(g) >= 0) & ~inner
    out = []
    for m in (inner, ring):
        pts = g[m][:: max(1, int(np.ceil(m.sum() / keep)))]
        out.append(np.c_[pts, np.full(len(pts), cloud[:, 2].min())].astype(np.float32))
    return tuple(out)


def held_up(
    seen,
    moved,
    ring=None,
    tol=SUPPORT_TOL,
    below=SUPPORT_BELOW,
    hits=SUPPORT_HITS,
    min_support=SUPPORT_MIN,
    margin=SUPPORT_MARGIN,
    overhang=SUPPORT_OVERHANG,
):
    """(B,) bool for a batch of placed footprints (B, N, 3; or clouds, whose xy outline the object and
    whose lowest point is its bottom): clear of the seen scene and held up by it.  With `ring`
    (B, R, 3, from footprint()), a drop near the object's outline counts as one under it."""
    b = moved[..., 2].min(1, keepdim=True).values  # (B, 1) each placement's bottom

    def look(pts):  # hit, held up, hidden from the camera
        h = seen.below(pts)
        hit = h > b + tol
        sup = ~hit & (h >= b - below)  # the object may float a little: execution sets it down (on_surface)
        free, first = seen.look(torch.cat([pts[..., :2], (b - below).expand_as(h)[..., None]], -1))
        hidden = ~torch.isfinite(h) & ~free & (first > b + tol)  # nothing seen there: a taller thing hid it
        return hit, sup, hidden

    hit, sup, hidden = look(moved)
    ok_xy = sup | hidden  # held up, or hidden from the camera
    big = torch.tensor(1e3)
    xy = moved[..., :2]
    lo = torch.where(ok_xy[..., None], xy, big).min(1).values + margin
    hi = torch.where(ok_xy[..., None], xy, -big).max(1).values - margin
    c = (xy.min(1).values + xy.max(1).values) / 2  # the box's centre: a view's mean leans toward the camera
    over = ((c >= lo) & (c <= hi)).all(1)
    bad = (~hit & ~ok_xy).float().mean(1)  # the share over a drop, or doubtful
    if ring is not None:  # ... and of the ring around its outline
        r_hit, r_sup, r_hidden = look(ring)
        bad = torch.maximum(bad, (~r_hit & ~r_sup & ~r_hidden).float().mean(1))
    return (hit.float().mean(1) <= hits) & (sup.float().mean(1) >= min_support) & (bad <= overhang) & over


def standing_height(points, labels, query):
    """The height of the surface the query stands on.  A nearer object can hide the query's lowest
    part from the camera, so its seen bottom may lie well above that surface (a juice carton's 5 cm).
    The static scene's points (counter, drawer) around it, no higher than its seen bottom and at most
    MAX_HIDDEN below it (not the floor below the counter's edge), give the surface: the highest of
    the dense thin layers among them.  Where objects' points lie under the query itself, it stands
    on them: its seen bottom."""
    points, labels = np.asarray(points), np.asarray(labels)
    q = points[labels == query]
    b = float(q[:, 2].min())
    lo, hi = q[:, :2].min(0), q[:, :2].max(0)
    inside = np.all((points[:, :2] > lo + 0.01) & (points[:, :2] < hi - 0.01), axis=1)
    if np.any(inside & (labels > 0) & (labels != query) & (points[:, 2] < b - 0.01)):
        return b  # stacked on another object
    around = np.all((points[:, :2] > lo - STAND_RING) & (points[:, :2] < hi + STAND_RING), axis=1)
    z = points[:, 2]
    floor = z[around & (labels == 0) & (z <= b + 0.01) & (z >= b - MAX_HIDDEN)]  # not the floor below
    if len(floor) < C.MIN_VISIBLE_POINTS:
        return b
    # a level surface puts its points in one thin layer (a counter's front face spreads them out); of
    # the dense layers, the highest (the counter, not the open drawer's floor below its edge)
    counts, edges = np.histogram(floor, bins=np.arange(b - MAX_HIDDEN, b + 0.0101, 0.005))
    k = int(np.nonzero(counts >= LAYER_SHARE * counts.max())[0].max())
    return min(b, float(np.median(floor[(floor >= edges[k]) & (floor <= edges[k + 1])])))


def on_surface(seen, delta, foot, o_i, o_j, hidden, tol=SUPPORT_TOL, below=SUPPORT_BELOW):
    """delta (which moves a cloud of centroid o_i whose footprint() is `foot`) with its height
    corrected so that the placed object's bottom (its seen bottom less the `hidden` part the camera
    did not see) rests on the surface seen under it; unchanged if none is."""
    from ..world.transform import place

    placed = place(
        torch.as_tensor(foot),
        torch.as_tensor(o_j, dtype=torch.float32),
        torch.as_tensor(np.asarray(delta)[None], dtype=torch.float32),
        o_i=o_i,
    )
    h = seen.below(placed)[0]
    b = float(placed[0, :, 2].min())
    near = h[(h <= b + tol) & (h >= b - below)]  # the surface under it, as held_up() finds it
    if len(near) == 0:
        return np.asarray(delta)
    out = np.array(delta, dtype=float)
    out[2] += float(near.median()) - (b - hidden)
    return out
