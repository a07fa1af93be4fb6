"""A chapter's public names, each loaded from its module when first used.

    __all__, __getattr__ = exports(__name__, {"ik": ("IK",), "pick_place": ("Execution", "pick_and_place")})

`toolkit.robot.IK` then imports `toolkit.robot.ik` alone, on first access, and no other module of
the chapter: `python -m toolkit <command> --help` so loads no model, simulator or renderer.  The
layout test reads these tables as the imports they are.
"""

import importlib


def exports(package: str, table: dict) -> tuple:
    """(__all__, __getattr__) for `package`, from {module: (name, ...)} of its modules' public names;
    a module is named relative to the package ("ik"), or to its parent ("..world.transform")."""
    where = {name: module for module, names in table.items() for name in names}

    def __getattr__(name):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = where[name]
        return getattr(importlib.import_module(module if module.startswith(".") else "." + module, package), name)

    return sorted(where), __getattr__
