"""Training (models/train.py, models/batches.py, models/head.py) on a tiny dataset, and checkpoints."""

import os

import numpy as np
import pytest
import torch

from toolkit import config as C
from toolkit.models import Discriminator, RelationPrior, checkpoint, train
from toolkit.models import batches as X
from toolkit.world import dataset
from toolkit.world import predicates as P
from toolkit.world.kitchen import BIG_BOX_SIZE, BIG_BOX_XY

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    dataset.generate(str(out), 4, seed=3, progress=False)
    return [X.to_scene(r) for r in dataset.load(str(out))]


@pytest.mark.parametrize("name", ["relation", "discriminator"])
def test_training_step_reduces_loss(tiny_data, name):
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(0)
    batch = next(train._batches(name, tiny_data, gen))
    if name == "discriminator":
        batch = tuple(t[:16] for t in batch)  # a small batch f can fit quickly
    model = RelationPrior() if name == "relation" else Discriminator()
    opt = torch.optim.Adam(model.parameters(), lr=2e-3 if name == "relation" else 3e-3)
    pw = train._pos_weight(tiny_data)
    losses = []
    steps, factor = (30, 0.9) if name == "relation" else (60, 0.9)
    for _ in range(steps):
        loss, _ = (
            train.relation_loss(model, batch, pw) if name == "relation" else train.discriminator_loss(model, batch)
        )
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    assert min(losses[-5:]) < factor * losses[0]


def test_checkpoint_round_trip_and_bad_files(tmp_path):
    m = Discriminator()
    p = str(tmp_path / "d.pt")
    checkpoint.save(p, m, {"hello": 1})
    m2, meta = checkpoint.load(p, Discriminator())
    assert meta == {"hello": 1}
    assert all(torch.equal(a, b) for a, b in zip(m.state_dict().values(), m2.state_dict().values()))
    with pytest.raises(FileNotFoundError, match="not found"):
        checkpoint.load(str(tmp_path / "missing.pt"), Discriminator())
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint at all")
    with pytest.raises(ValueError, match="corrupt"):
        checkpoint.load(str(bad), Discriminator())
    old = tmp_path / "old.pt"
    torch.save({"format": 0, "state_dict": {}}, old)
    with pytest.raises(ValueError, match="format"):
        checkpoint.load(str(old), Discriminator())
    with pytest.raises(ValueError, match="does not fit"):
        checkpoint.load(p, RelationPrior())


def test_resumed_training_counts_the_earlier_seconds(tmp_path):
    dataset.generate(str(tmp_path / "data"), 3, seed=4, progress=False)
    s = train.TrainSettings(steps=3, seed=0)
    first = checkpoint.read(train.train("discriminator", str(tmp_path / "data"), str(tmp_path / "ck"), None, s))
    again = checkpoint.read(train.train("discriminator", str(tmp_path / "data"), str(tmp_path / "ck"), None, s))["meta"]
    first = first["meta"]["train_seconds"]  # the second run resumes at step 3 of 3
    assert again["steps"] == 3 and again["train_seconds"] >= first > 0


def test_moved_pairs_are_labelled_from_the_moved_hull(tiny_data):
    """moved_truth: a 6 cm cube moved 20 cm to the left of (+y) and then behind (+x) an anchor cube,
    on its level, is left_of and then behind it; moved_batch gives model-frame clouds and masks near
    and touching."""
    cube = torch.tensor([[x, y, z] for x in (0, 0.06) for y in (0, 0.06) for z in (0, 0.06)], dtype=torch.float32)
    anchor = cube + torch.tensor([0.5, 0.0, 0.0])
    oi = cube.mean(0)
    R = torch.eye(3)
    t_left = anchor.mean(0) + torch.tensor([0.0, 0.2, 0.0])
    t_behind = anchor.mean(0) + torch.tensor([0.2, 0.0, 0.0])
    left = X.moved_truth(cube, anchor, oi, R, t_left)
    behind = X.moved_truth(cube, anchor, oi, R, t_behind)
    assert left[P.INDEX["left_of"]] and not left[P.INDEX["behind"]]
    assert behind[P.INDEX["behind"]] and not behind[P.INDEX["left_of"]]
    assert all(sc.hulls is not None for sc in tiny_data)
    idx = X.pair_index(tiny_data)[:8]
    xi, xj, rho, mask = X.moved_batch(tiny_data, idx, torch.Generator().manual_seed(0))
    assert xi.shape == (8, C.OBJ_POINTS, 3) and rho.shape == (8, len(P.PREDICATES))
    assert mask[0, P.INDEX["near"]] == 0 and mask[0, P.INDEX["left_of"]] == 1
    assert (xi.mean(1)[:, :2].norm(dim=1) <= X.MOVED_RADIUS + 1e-4).all()  # within reach of the anchor


def test_edge_negatives_carry_the_centre_just_past_the_support_edge(tiny_data):
    """edge_shift: a 6 cm cube on the counter is moved horizontally until its centre is 0.5-4 cm
    past the counter's edge or inside the large box's footprint; a cube on a stack gets none; the
    discriminator batch uses the edge shift for the negatives flagged so."""
    cube = torch.tensor([[x, y, z] for x in (0, 0.06) for y in (0, 0.06) for z in (0, 0.06)], dtype=torch.float32)
    on_counter = cube + torch.tensor([C.COUNTER_X[1] - 0.1, 0.3, C.COUNTER_TOP_Z])
    sc = X.Scene(
        torch.zeros(1, 3),
        torch.zeros(1, dtype=torch.long),
        {1: on_counter},
        np.zeros((0, 2), int),
        np.zeros((0, 10), bool),
        hulls={1: on_counter},
        big_box=True,
    )
    gen = torch.Generator().manual_seed(0)
    (bx, by), (sx, sy, _) = BIG_BOX_XY, BIG_BOX_SIZE
    for _ in range(50):
        s = X.edge_shift(sc, 1, gen)
        assert s is not None and s[2] == 0 and 0 < s[:2].norm() <= X.EDGE_MAX
        x, y = (on_counter.mean(0)[:2] + s[:2]).tolist()
        past = [C.COUNTER_X[0] - x, x - C.COUNTER_X[1], C.COUNTER_Y[0] - y, y - C.COUNTER_Y[1]]
        in_box = [x - (bx - sx / 2), (bx + sx / 2) - x, y - (by - sy / 2), (by + sy / 2) - y]
        lo, hi = X.EDGE_PAST[0] - 1e-5, X.EDGE_PAST[1] + 1e-5
        crossed = [e for e in past if e > 0] if max(past) > 0 else ([min(in_box)] if min(in_box) > 0 else [])
        assert crossed and any(lo <= e <= hi for e in crossed) and all(e >= lo for e in crossed), (x, y)
    stacked = X.Scene(
        sc.points,
        sc.labels,
        {1: cube + torch.tensor([0.5, 0.0, 0.1])},
        sc.pairs,
        sc.predicates,
        hulls={1: cube + torch.tensor([0.5, 0.0, 0.1])},
    )
    assert X.support_under(stacked, 1) is None and X.edge_shift(stacked, 1, gen) is None
    sc = tiny_data[0]
    k = next(k for k in sc.objects if X.support_under(sc, k) is not None)
    neg = torch.ones(4, dtype=torch.bool)
    q, reg = X.discriminator_batch([sc], [(0, k)] * 4, torch.Generator().manual_seed(1), neg, edge=neg)
    assert q.shape == (4, C.OBJ_POINTS, 3) and reg.shape == (4, C.SCENE_POINTS_MODEL, 3)


def test_discriminator_examples_with_hide_leave_out_what_the_object_would_hide(tiny_data):
    """discriminator_batch(hide=True) shows f each example as the planner does: the region holds none
    of the scene points its (shifted) object would hide from the camera, and a shifted object hides
    some. The scenes carry the camera they were seen from."""
    from toolkit.models.networks import resample
    from toolkit.world.occlusion import hidden_by

    sc = next(s for s in tiny_data if s.camera is not None)
    k = max(sc.objects, key=lambda k: len(sc.objects[k]))
    rest = sc.points[sc.labels != k]
    hid_any = 0
    for neg in (False, True):
        gen = torch.Generator().manual_seed(5)
        q, reg = X.discriminator_batch([sc], [(0, k)], gen, torch.tensor([neg]), hide=True)
        gen = torch.Generator().manual_seed(5)  # the same draws, to rebuild the placed cloud
        x = resample(sc.objects[k], C.OBJ_POINTS, gen)
        if neg:
            u = torch.randn(3, generator=gen)
            lo, hi = C.NEG_SHIFT
            x = x + u / u.norm() * (lo + (hi - lo) * torch.rand(1, generator=gen))
        c = x.mean(0)
        assert torch.allclose(q[0], x - c)
        hidden = rest[hidden_by(sc.camera, x[None], rest)[0]] - c
        hid_any += len(hidden)
        if len(hidden):
            assert torch.cdist(reg[0], hidden).min() > 1e-6  # none of them is in the region
    assert hid_any > 0


def test_fine_tune_with_hide_starts_from_the_given_weights(tmp_path):
    """`train discriminator --hide --init CKPT`: starts from CKPT's weights (after one step they are
    still close to them, unlike a fresh model's) and records hide and init in the checkpoint."""
    from toolkit.models import Discriminator

    dataset.generate(str(tmp_path / "data"), 3, seed=4, progress=False)
    init = os.path.join(ROOT, "checkpoints", "discriminator.pt")
    s = train.TrainSettings(steps=1, seed=0, resume=False, hide=True, init=init)
    ck = checkpoint.read(train.train("discriminator", str(tmp_path / "data"), str(tmp_path / "ck"), None, s))
    assert ck["meta"]["hide"] is True and ck["meta"]["init"] == init
    base, _ = checkpoint.load(init, Discriminator())
    fresh = Discriminator().state_dict()
    for name, w in base.state_dict().items():
        if w.dtype.is_floating_point and w.numel() > 100:
            assert (ck["state_dict"][name] - w).abs().max() < 0.05 < (fresh[name] - w).abs().max()


def test_train_head_reads_its_own_scenes_where_given(tmp_path):
    """`train head --head-data B`: the head is fitted on B's scenes, the joint run's on --data."""
    from toolkit.cli import main

    joint_data, head_data, out = (str(tmp_path / n) for n in ("joint", "head", "ck"))
    dataset.generate(joint_data, 2, seed=4, progress=False)
    dataset.generate(head_data, 3, seed=5, progress=False)
    train.train("relation", joint_data, out, None, train.TrainSettings(steps=2, seed=0))
    assert 0 == main(
        [
            "train",
            "head",
            "--data",
            joint_data,
            "--head-data",
            head_data,
            "--out",
            out,
            "--test",
            "none",
            "--steps",
            "5",
            "--threads",
            "1",
        ]
    )
    meta = checkpoint.read(os.path.join(out, "relation.pt"))["meta"]
    assert meta["head"]["data"] == head_data and meta["data"]["dir"] == joint_data


def test_head_stage_keeps_the_encoders_and_fits_p_rho_on_them(tmp_path):
    """`train head`: e, e_Z and pi stay as the joint run left them; p_rho is trained afresh and
    fits its training pairs better than the joint run's p_rho did after its few steps."""
    from toolkit.models import head

    data, out = str(tmp_path / "data"), str(tmp_path / "ck")
    dataset.generate(data, 3, seed=4, progress=False)
    joint = train.train("relation", data, out, None, train.TrainSettings(steps=3, seed=0))
    before = checkpoint.read(joint)["state_dict"]
    path = head.train_head(data, out, steps=300)
    ck = checkpoint.read(path)
    for name, w in ck["state_dict"].items():
        same = torch.equal(w, before[name])
        assert same != name.startswith("p_rho."), name
    meta = ck["meta"]
    assert meta["head"]["steps"] == 300 and meta["head"]["moved"] > 0 and meta["steps"] == 3
    assert meta["head"]["data"] == data
    scenes = X.load_scenes(data)
    index = X.pair_index(scenes)
    gen = torch.Generator().manual_seed(1)
    xi, xj, *_, rho, _ = X.relation_batch(scenes, index, gen)
    new, _ = checkpoint.load(path, RelationPrior())
    model = RelationPrior()
    model.load_state_dict(before)
    with torch.no_grad():
        loss_new = torch.nn.functional.binary_cross_entropy_with_logits(new.relations(xi, xj), rho)
        loss_old = torch.nn.functional.binary_cross_entropy_with_logits(model.eval().relations(xi, xj), rho)
    assert loss_new < 0.7 * loss_old
