"""A user's own mesh as the task's query: a small mesh made by trimesh here plans in the query's
place; each bad mesh (not there, not a mesh, empty, inside-out, in millimetres, too wide for the
fingers) gets its one line and exit 2 before any work."""

import json

import pytest
import trimesh

from toolkit.cli import main
from toolkit.world.tasks import make_task
from toolkit.world.user_object import MeshError, load_user_object, with_query


def _write(tmp_path, name, mesh=None, text=None):
    path = tmp_path / name
    if mesh is not None:
        mesh.export(str(path))
    else:
        path.write_text(text)
    return str(path)


def test_a_small_mesh_plans_in_the_query_place(tmp_path, capsys):
    path = _write(tmp_path, "cup.stl", trimesh.creation.cylinder(radius=0.03, height=0.1))
    spec = load_user_object(path)
    assert spec.name == "cup" and spec.parts and all(p.is_convex for p in spec.parts)
    assert abs(spec.mesh.bounds[0, 2]) < 1e-9 and spec.mass > 0  # base at z = 0
    out = tmp_path / "out"
    assert main(["plan", "--seed", "0", "--object", path, "--json", "--out", str(out)]) == 0
    row = json.loads(capsys.readouterr().out)
    task = with_query(make_task(0, object_set="ycb"), spec)  # what plan planned on (plan shows YCB scans)
    assert (row["query"], row["anchor"], tuple(row["goal"])) == (task.query, task.anchor, task.goal)
    assert task.world.spec.objects[task.query - 1].name == "cup"
    seen = task.obs.points[task.obs.labels == task.query]
    assert len(seen) and abs(seen[:, 2].max() - 0.1) < 0.02  # the camera sees the top of a 10 cm tall object
    assert "delta" in row and (out / "plan.html").exists()


def _inside_out():
    box = trimesh.creation.box((0.05, 0.04, 0.1))
    box.invert()
    return box


@pytest.mark.parametrize(
    "name, mesh, text, message",
    [
        ("wide.stl", trimesh.creation.box((0.3, 0.3, 0.1)), None, "30 cm wide at its narrowest"),
        ("mm.stl", trimesh.creation.box((50, 40, 100)), None, "in millimetres? pass --scale 0.001"),
        ("tiny.stl", trimesh.creation.box((0.002, 0.002, 0.004)), None, "in metres? raise --scale"),
        ("inside_out.stl", _inside_out(), None, "inside-out"),
        ("empty.stl", None, "", "holds no triangles"),
        ("notes.obj", None, "hello, this is not a mesh\n", "holds no triangles"),
        ("cup.txt", None, "v 0 0 0\n", "give an .obj, .stl, .ply file"),
    ],
)
def test_a_bad_mesh_gets_one_line(tmp_path, capsys, name, mesh, text, message):
    path = _write(tmp_path, name, mesh, text)
    with pytest.raises(MeshError, match=message.replace("?", r"\?").replace(".", r"\.")):
        load_user_object(path)
    assert main(["plan", "--seed", "0", "--object", path, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --object ") and message in err[0]
    assert not (tmp_path / "o").exists()  # refused before any work


def test_object_wants_a_task_not_a_saved_scene(tmp_path, capsys):
    path = _write(tmp_path, "cup.stl", trimesh.creation.cylinder(radius=0.03, height=0.1))
    assert main(["plan", "--scene", "scenes/kitchen_seed3.npz", "--object", path]) == 2
    assert "give --seed, not --scene" in capsys.readouterr().err
    assert main(["plan", "--seed", "0", "--object", str(tmp_path / "none.ply")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_the_classroom_puts_the_instructors_object_in_each_scenes_query_place(tmp_path, capsys):
    from toolkit.classroom.example import scene_task

    path = _write(tmp_path, "cup.stl", trimesh.creation.cylinder(radius=0.03, height=0.1))
    spec = load_user_object(path)
    task = scene_task(0, {"object_set": "ycb"}, spec)
    assert task.world.spec.objects[task.query - 1].name == "cup" and (task.obs.labels == task.query).any()
    wide = _write(tmp_path, "wide.stl", trimesh.creation.box((0.3, 0.3, 0.1)))
    assert main(["classroom", "--object", wide, "--port", "8791"]) == 2  # refused before the server starts
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "30 cm wide at its narrowest" in err[0]
