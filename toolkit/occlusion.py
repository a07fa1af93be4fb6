"""What the camera would no longer see once the query is placed somewhere else (ours).

T(Z, x_i (+) delta) of Eq. 2 removes the query's old points and adds the moved ones; the rest
of the scene stays as it was seen.  So at the new spot the scene still holds the counter points
that the placed object would hide from the camera: the patch under it and its shadow behind it.
No real scene has those, and the discriminator (trained on shifted clouds, which have them too)
learned to reject moved objects by them.  Measured ad hoc (session 12, objects standing on the
counter in 120 held-out scenes, f averaged over 4 draws): moved flat by 5-20 cm onto free counter,
f is 0.48 with those points and 0.76 without (0.85 where they stand); against the same objects
raised 3 cm, sunk 2 cm or pushed onto a neighbour, the AUC goes from 0.87, 0.83, 0.61 to
0.98, 0.97, 0.81.

hidden_by() finds those points for a batch of placements: scene points that project onto a
pixel the placed cloud covers and lie more than OCCLUSION_MARGIN behind it.  Points inside the
placed cloud's box (above its bottom band) are kept: an object sunk into the counter or pushed
into a neighbour shows there, and that is what f should see.
"""
import torch

from . import config as C


def _pixels(camera, pts):
    """(..., 3) world points -> coarse pixel index (...,) (-1 outside the image) and depth (...,)."""
    p = (pts - torch.as_tensor(camera.pos, dtype=pts.dtype)) @ torch.as_tensor(camera.R, dtype=pts.dtype)
    z = -p[..., 2]
    zs = z.clamp(min=1e-3)
    u = camera.K[0, 0] * p[..., 0] / zs + camera.K[0, 2]
    v = -camera.K[1, 1] * p[..., 1] / zs + camera.K[1, 2]
    s = C.OCCLUSION_PIXEL
    w, h = -(-camera.width // s), -(-camera.height // s)
    iu, iv = torch.div(u, s, rounding_mode="floor").long(), torch.div(v, s, rounding_mode="floor").long()
    ok = (z > 0.05) & (iu >= 0) & (iu < w) & (iv >= 0) & (iv < h)
    return torch.where(ok, iv * w + iu, torch.full_like(iu, -1)), z, (w, h)


def hidden_by(camera, placed, scene):
    """placed (B, N, 3) clouds, scene (S, 3) -> (B, S) bool: the scene points each placed cloud hides."""
    B, N, _ = placed.shape
    idx, z, (w, h) = _pixels(camera, placed)                         # (B, N)
    r = C.OCCLUSION_SPLAT
    depth = torch.full((B, (h + 2 * r) * (w + 2 * r)), float("inf"))   # a border of r pixels for the splats
    row, col = torch.div(idx, w, rounding_mode="floor") + r, idx % w + r
    for dv in range(-r, r + 1):                                      # splat each point on (2r+1)^2 coarse pixels
        for du in range(-r, r + 1):
            flat = (row + dv) * (w + 2 * r) + col + du
            flat = torch.where(idx >= 0, flat, torch.zeros_like(flat))
            zz = torch.where(idx >= 0, z, torch.full_like(z, float("inf")))
            depth.scatter_reduce_(1, flat, zz, reduce="amin")
    sidx, sz, _ = _pixels(camera, scene)                             # (S,)
    srow, scol = torch.div(sidx, w, rounding_mode="floor") + r, sidx % w + r
    front = depth[:, torch.where(sidx >= 0, srow * (w + 2 * r) + scol, torch.zeros_like(sidx))]   # (B, S)
    behind = (sidx >= 0) & (sz > front + C.OCCLUSION_MARGIN)
    lo, hi = placed.amin(1), placed.amax(1)                          # (B, 3): the placed cloud's box
    inside = ((scene[None, :, :2] >= lo[:, None, :2]) & (scene[None, :, :2] <= hi[:, None, :2])).all(-1) \
        & (scene[None, :, 2] > lo[:, None, 2] + C.OCCLUSION_BOTTOM) & (scene[None, :, 2] <= hi[:, None, 2])
    return behind & ~inside
