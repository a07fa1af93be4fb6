"""The package's layout: chapters import only the chapters before them, and lessons only what they teach.

    world <- models <- planning <- robot <- language <- eval <- exercises <- cli;   the viewer observes world .. robot;
    the lesson runner (toolkit/lesson.py) uses the viewer; the classroom (toolkit/classroom/) uses
    every chapter but eval and cli

Read from the import statements themselves (ast), so a new import that breaks the order fails here.
"""

import ast
import pathlib

import pytest

ROOT = pathlib.Path(__file__).parent.parent
PKG = ROOT / "toolkit"
ORDER = ["world", "models", "planning", "robot", "language", "eval", "exercises", "cli"]
ALLOWED = {c: set(ORDER[: i + 1]) for i, c in enumerate(ORDER)}  # a chapter imports itself and those before
ALLOWED["viewer"] = {"world", "models", "planning", "robot", "viewer"}  # the viewer observes; only cli imports it
ALLOWED["lesson"] = {"world", "viewer", "lesson", "exercises"}  # the lesson runner: the viewer, the page, its exercises
ALLOWED["classroom"] = {"world", "models", "planning", "robot", "language", "viewer", "classroom"}  # the class's page
ALLOWED["cli"] |= {"viewer", "lesson", "classroom"}
SHARED = {
    None,
    "config",
    "sizes",
    "options",
    "trust",
    "exports",
    "fanout",
    "dask_address",
    "__version__",
    "__init__",
    "__main__",
}  # the top: shared by all
SOURCES = sorted(PKG.rglob("*.py"))


def _resolve(package: list, module: str, level: int) -> str:
    """A relative import's dotted name, from the importing file's package."""
    return ".".join(package[: len(package) - level + 1] + ([module] if module else [])) if level else module


def _exported(node, package: list) -> list:
    """The modules an `exports(__name__, {module: names})` table names (toolkit/exports.py), dotted."""
    if not (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "exports" and len(node.args) == 2):
        return []
    out = []
    for key, names in zip(node.args[1].keys, node.args[1].values):
        module = key.value  # "ik": the package's own module; "..world.transform": its parent's
        dotted = _resolve(package, module.lstrip("."), max(1, len(module) - len(module.lstrip("."))))
        out += [f"{dotted}.{n.value}" for n in names.elts]
    return out


def imports(path: pathlib.Path, module_level: bool = False) -> list:
    """The toolkit names a file imports, dotted ("toolkit.world.scene", "toolkit.config"), relative ones
    resolved, with the names a chapter's `exports` table loads; module_level: only the imports run
    when the module loads (not those inside functions, nor the exports' lazy ones)."""
    package = list(path.relative_to(ROOT).with_suffix("").parts[:-1])
    tree = ast.parse(path.read_text())
    out = []
    for node in tree.body if module_level else ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names if a.name.startswith("toolkit")]
        elif isinstance(node, ast.ImportFrom):
            mod = _resolve(package, node.module or "", node.level)
            if mod.startswith("toolkit"):
                out += [f"{mod}.{a.name}" for a in node.names]  # a name or a submodule of mod
        else:
            out += _exported(node, package)
    return out


def chapter(dotted: str):
    parts = dotted.split(".")
    return parts[1].removesuffix(".py") if len(parts) > 1 else None


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PKG)))
def test_chapters_import_only_earlier_chapters(path):
    here = path.relative_to(PKG).parts[0].removesuffix(".py")
    for m in imports(path):
        there = chapter(m)
        if here in SHARED - {"__main__"}:
            assert there in SHARED, f"{path.relative_to(ROOT)}, shared by every chapter, imports {m}"
        elif here != "__main__" and there not in SHARED:
            assert there in ALLOWED[here], f"{path.relative_to(ROOT)} (chapter {here}) imports {m} (chapter {there})"


def test_no_import_cycle_between_modules():
    """Imports between the toolkit's modules form no cycle: neither those run when a module loads, nor
    those inside functions or in a chapter's exports table (a cycle made lazy is still a cycle)."""
    names = {".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p for p in SOURCES}

    def module(dotted):  # "toolkit.world.scene.SceneSpec" -> "toolkit.world.scene"
        while dotted and dotted not in names:
            dotted = dotted.rpartition(".")[0]
        return dotted

    graph = {n: {module(m) for m in imports(p)} - {n, "toolkit", ""} for n, p in names.items()}
    graph = {n: {d for d in deps if not n.startswith(d + ".")} for n, deps in graph.items()}  # a package's own __init__
    done, stack = set(), []

    def visit(n):
        assert n not in stack, "import cycle: " + " -> ".join(stack[stack.index(n) :] + [n])
        if n not in done:
            stack.append(n)
            for d in sorted(graph[n]):
                visit(d)
            stack.pop()
            done.add(n)

    for n in sorted(graph):
        visit(n)


LESSON_CHAPTERS = {  # what each lesson teaches, and so may import (the viewer draws every lesson)
    "01": {"world"},
    "02": {"world"},
    "03": {"world"},
    "04": {"world", "models"},
    "05": {"world", "models"},
    "06": {"world", "models", "planning"},
    "07": {"world", "models", "planning"},
    "08": {"world", "models", "planning", "eval"},
    "09": {"world", "models", "planning", "eval"},
    "10": {"world", "models", "planning", "robot"},
    "11": {"world", "models", "planning", "robot"},
    "12": {"world", "models", "planning", "robot", "language", "eval"},
}


@pytest.mark.parametrize("path", sorted((ROOT / "lessons").glob("[0-9][0-9]_*.py")), ids=lambda p: p.name)
def test_lessons_import_only_the_chapters_they_teach(path):
    allowed = LESSON_CHAPTERS[path.name[:2]] | {"viewer", "lesson"} | SHARED
    for m in imports(path):
        assert chapter(m) in allowed, f"{path.name} imports {m}"
