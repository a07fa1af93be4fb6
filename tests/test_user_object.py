"""A user's own mesh as the task's query: a small mesh made by trimesh here plans in the query's
place, is picked and placed by the arm whatever its origin, named by its file; each bad mesh (not
there, not a mesh, empty, inside-out, flat, in millimetres, one no grasp of the hand fits) gets its
one line and exit 2 before any work; a folder of meshes is a Table 3, a broken file listed."""

import json

import pytest
import trimesh
from test_cli import in_process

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
        ("mm.stl", trimesh.creation.box((50, 40, 100)), None, "in millimetres? pass --scale 0.001"),
        ("tiny.stl", trimesh.creation.box((0.002, 0.002, 0.004)), None, "in metres? raise --scale"),
        ("inside_out.stl", _inside_out(), None, "inside-out"),
        ("empty.stl", None, "", "holds no triangles"),
        ("notes.obj", None, "hello, this is not a mesh\n", "holds no triangles"),
        ("cup.txt", None, "v 0 0 0\n", "give an .obj, .stl, .ply file"),
        ("flat.obj", None, "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0.05 0.05 0\nf 1 2 3\nf 2 4 3\n", "flat or degenerate"),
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
    from toolkit.classroom.worlds import Scene, make

    path = _write(tmp_path, "cup.stl", trimesh.creation.cylinder(radius=0.03, height=0.1))
    spec = load_user_object(path)
    task = make(Scene(0, "counter", "ycb", spec))
    assert task.world.spec.objects[task.query - 1].name == "cup" and (task.obs.labels == task.query).any()
    wide = _write(tmp_path, "wide.stl", trimesh.creation.box((0.3, 0.3, 0.1)))
    assert main(["classroom", "--object", wide, "--port", "8791"]) == 2  # refused before the server starts
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "30.0 cm wide at its narrowest" in err[0]


@pytest.mark.parametrize("dims, words", [((0.3, 0.3, 0.1), "30.0 cm wide"), ((0.12, 0.10, 0.045), "10.0 cm wide")])
def test_a_mesh_no_grasp_of_the_hand_fits_is_refused_with_its_width(tmp_path, capsys, dims, words):
    path = _write(tmp_path, "sponge.stl", trimesh.creation.box(dims))
    assert main(["plan", "--seed", "0", "--object", path, "--execute", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "take it up to 7.2 cm across" in err[0], err
    assert not (tmp_path / "o").exists()


def _moved(mesh, offset):
    mesh = mesh.copy()
    mesh.apply_translation(offset)
    return mesh


def _executed(path, seed, tmp_path, capsys):
    assert main(["plan", "--seed", str(seed), "--object", path, "--execute", "--json", "--out", str(tmp_path)]) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


CUBE_SEEDS, CYLINDER_SEEDS = (0, 1), (0, 1)  # seeds where each plans (found by running plan --execute)
ORIGINS = {"centre": (0, 0, 0), "base": (0, 0, 0.05), "far": (1.0, -2.0, 3.0)}  # where the cylinder's origin is


@pytest.fixture(scope="module")
def cylinder_origins(tmp_path_factory):
    """plan --execute at CYLINDER_SEEDS[0] of one cylinder, its origin at each of ORIGINS, each file
    named "cylinder" (in a folder of its own): {origin: (the JSON row, the output folder)}.  The files
    are .obj, whose coordinates are decimals: an STL keeps float32, which 3 m off the origin loses
    0.1 micrometre, and the settling of a scene follows such a difference."""
    cylinder = trimesh.creation.cylinder(radius=0.03, height=0.1)  # its origin at its centre
    rows = {}
    for name, offset in ORIGINS.items():
        folder = tmp_path_factory.mktemp(name)
        path = _write(folder, "cylinder.obj", _moved(cylinder, offset))
        args = ("--object", path, "--execute", "--json", "--out", str(folder / "out"))
        r = in_process("plan", "--seed", str(CYLINDER_SEEDS[0]), *args)
        assert r.returncode == 0, r.stderr[-1500:]
        rows[name] = (json.loads(r.stdout.strip().splitlines()[-1]), folder / "out")
    return rows


def test_the_same_mesh_with_its_origin_anywhere_is_placed_and_judged_alike(cylinder_origins):
    """At its base, at its centre or far off: one pose, one verdict (the mesh is recentred to its base)."""
    rows = [row for row, _ in cylinder_origins.values()]
    keys = ("planned", "grasped", "placed", "every_goal_holds", "moved_cm", "delta", "terms", "reason")
    assert all({k: r[k] for k in keys} == {k: rows[0][k] for k in keys} for r in rows), rows
    assert rows[0]["every_goal_holds"] and rows[0]["query"] == "cylinder"


@pytest.mark.parametrize("shape", ["cube", "cylinder"])
def test_a_users_cube_and_cylinder_are_picked_and_placed_by_the_arm(tmp_path, capsys, shape, request):
    """The cylinder's first seed is cylinder_origins' run with its origin at its centre."""
    mesh = trimesh.creation.box((0.05, 0.05, 0.05)) if shape == "cube" else trimesh.creation.cylinder(0.03, 0.1)
    path = _write(tmp_path, f"{shape}.stl", mesh)
    for seed in CUBE_SEEDS if shape == "cube" else CYLINDER_SEEDS:
        if shape == "cylinder" and seed == CYLINDER_SEEDS[0]:
            row, out = request.getfixturevalue("cylinder_origins")["centre"]
        else:
            out = tmp_path / str(seed)
            row = _executed(path, seed, out, capsys)
        assert row["query"] == shape and row["planned"] and row["grasped"] and row["placed"], row
        assert row["every_goal_holds"] and row["moved_cm"] < 5 and (out / "plan.html").exists()


def test_a_folder_of_meshes_is_a_table3_and_a_broken_file_is_listed(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    _write(folder, "padlock.stl", trimesh.creation.box((0.05, 0.04, 0.06)))
    _write(folder, "038_can.stl", trimesh.creation.cylinder(radius=0.03, height=0.1))
    _write(folder, "broken.ply", text="ply\nthis is not a mesh\n")
    out = tmp_path / "eval"
    assert main(["eval", "table3", "--objects", str(folder), "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res["per_object"]["table"]) == {"padlock", "can"} and list(res["left_out"]) == ["broken.ply"]
    assert res["settings"]["table"]["trials"] == 2 and res["settings"]["table_with_box"]["trials"] == 2
