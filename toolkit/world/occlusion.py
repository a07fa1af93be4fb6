"""What the camera would no longer see once the query is placed somewhere else (ours).

T(Z, x_i (+) delta) of Eq. 2 removes the query's old points and adds the moved ones; the rest
of the scene stays as it was seen.  So at the new spot the scene still holds the counter points
that the placed object would hide from the camera: the patch under it and its shadow behind it.
No real scene has those, and the discriminator (trained on shifted clouds, which have them too)
learned to reject moved objects by them: an object moved flat onto free counter scores much
lower with those points than without them (lesson 07 maps f both ways).

hidden_by() finds those points for a batch of placements: scene points that project onto a
pixel the placed cloud covers and lie more than OCCLUSION_MARGIN behind it.  Points inside the
placed cloud's box (above its bottom band) are kept: an object sunk into the counter or pushed
into a neighbour shows there, and that is what f should see.
"""

import torch

OCCLUSION_PIXEL = 2  # our choice: what it hides is judged on 2 x 2-pixel cells of the 320 x 240 image ...
OCCLUSION_SPLAT = 1  # ... each of the query's points covering the cells within 1 of its own (3 x 3) ...
OCCLUSION_MARGIN = 0.01  # ... a scene point is hidden 1 cm or more behind the placed cloud ...
OCCLUSION_BOTTOM = 0.01  # ... unless it lies inside the cloud's box, 1 cm or more above its bottom (a collision)


def _pixels(camera, pts):
    """(..., 3) world points -> coarse pixel row and column (...,), depth, and whether in the image."""
    u, v, z = camera.project(pts)
    s = OCCLUSION_PIXEL
    w, h = -(-camera.width // s), -(-camera.height // s)
    col, row = torch.div(u, s, rounding_mode="floor").long(), torch.div(v, s, rounding_mode="floor").long()
    ok = (z > 0.05) & (col >= 0) & (col < w) & (row >= 0) & (row < h)
    return row, col, z, ok


def hidden_by(camera, placed, scene):
    """placed (B, N, 3) clouds, scene (S, 3) -> (B, S) bool: the scene points each placed cloud hides."""
    B, N, _ = placed.shape
    row, col, z, ok = _pixels(camera, placed)  # (B, N)
    hidden = torch.zeros(B, scene.shape[0], dtype=torch.bool)
    if not ok.any():
        return hidden
    r = OCCLUSION_SPLAT
    r0, c0 = int(row[ok].min()) - r, int(col[ok].min()) - r  # the window the placed clouds cover
    hh, ww = int(row[ok].max()) + r + 1 - r0, int(col[ok].max()) + r + 1 - c0
    depth = torch.full((B, hh * ww), float("inf"))
    z = torch.where(ok, z, torch.full_like(z, float("inf")))
    for dv in range(-r, r + 1):  # splat each point on (2r+1)^2 coarse pixels
        for du in range(-r, r + 1):
            flat = torch.where(ok, (row + dv - r0) * ww + col + du - c0, torch.zeros_like(row))
            depth.scatter_reduce_(1, flat, z, reduce="amin")
    srow, scol, sz, sok = _pixels(camera, scene)  # (S,)
    sok &= (srow >= r0) & (srow < r0 + hh) & (scol >= c0) & (scol < c0 + ww)
    front = depth[:, torch.where(sok, (srow - r0) * ww + scol - c0, torch.zeros_like(srow))]  # (B, S)
    behind = sok & (sz > front + OCCLUSION_MARGIN)
    lo, hi = placed.amin(1), placed.amax(1)  # (B, 3): the placed cloud's box
    inside = (
        ((scene[None, :, :2] >= lo[:, None, :2]) & (scene[None, :, :2] <= hi[:, None, :2])).all(-1)
        & (scene[None, :, 2] > lo[:, None, 2] + OCCLUSION_BOTTOM)
        & (scene[None, :, 2] <= hi[:, None, 2])
    )
    return behind & ~inside
