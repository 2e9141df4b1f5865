"""The package layout: physics and envs below the analyses and the benchmark, subpackages lazy,
the flat paths of 0.2.0 gone."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import gym_libration

PKG = Path(gym_libration.__file__).parent
#: The layers from the physics up: the top-level modules (the package's ``__init__``
#: included), then the subpackages. A module imports only its own layer and those below at
#: module level (later imports, inside functions, may reach up: ``randomize="suite"``).
LAYERS = ("", "envs", "analysis", "benchmark", "cli")
MODULES = sorted(p.relative_to(PKG).as_posix() for p in PKG.rglob("*.py")
                 if "__pycache__" not in p.parts)


def _layer(name: str) -> int | None:
    """Layer of the module ``name`` (None outside the package)."""
    parts = name.split(".")
    if parts[0] != "gym_libration":
        return None
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else 0


def _module_level_imports(path: Path, package: str) -> set[str]:
    """Absolute names of the modules a file imports at module level (not inside functions)."""
    out = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[:len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module
            out.add(name)
            out.update(f"{name}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


@pytest.mark.parametrize("mod", MODULES)
def test_no_module_imports_a_higher_layer_at_module_level(mod):
    """Every module, ``gym_libration/__init__.py`` included (no exemption)."""
    package = ".".join(["gym_libration", *mod.split("/")[:-1]])
    own = _layer(package)
    up = {m for m in _module_level_imports(PKG / mod, package)
          if _layer(m) is not None and _layer(m) > own}
    assert not up, f"{mod} (layer {LAYERS[own] or 'top'}) imports {up} at module level"


def test_the_layers_cover_the_package():
    lower = {m.removesuffix(".py") for m in MODULES if _layer(
        ".".join(["gym_libration", *m.removesuffix(".py").split("/")])) <= 1}
    assert {"__init__", "params", "metrics", "checks", "defaults", "envs/config",
            "envs/vector"} <= lower
    assert "benchmark/metrics" not in lower and "analysis/claims" not in lower
    assert {m.split("/")[0] for m in MODULES if "/" in m} == set(LAYERS[1:])


def test_import_gym_libration_loads_no_benchmark_or_analysis():
    code = ("import sys, gym_libration as g; "
            "print(sorted(m for m in sys.modules if m.startswith(('gym_libration.benchmark', "
            "'gym_libration.analysis', 'gym_libration.cli')))); "
            "from gym_libration.benchmark.laws import PDController; "
            "print(g.PDController is PDController, 'PDController' in dir(g))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split("\n")
    assert out[0] == "[]" and out[1] == "True True"


#: The flat module paths of 0.2.0, removed in 0.4.0 (deprecated in 0.3.0).
REMOVED = [f"gym_libration.{m}" for m in (
    "butenin", "stability", "periodic", "linear", "claims", "figures", "scenarios",
    "evaluation", "comparison", "bounds", "optimal", "residual")] + ["gym_libration.envs.defaults"]
# (``gym_libration.metrics`` is a module again since 0.4.0: the damping metrics' home)


@pytest.mark.parametrize("old", REMOVED)
def test_the_flat_paths_of_0_2_are_gone(old):
    """Gone, with an ImportError naming the new module (0.4.0's first cut: a bare
    ModuleNotFoundError)."""
    from gym_libration._moved import MOVED

    new = MOVED[old]
    assert importlib.import_module(new).__name__ == new  # the new module exists
    with pytest.raises(ModuleNotFoundError, match=old.replace(".", r"\.") + r"'.*removed in "
                       r"0\.4\.0.*import " + new.replace(".", r"\.") + " instead"):
        importlib.import_module(old)


def test_the_legacy_import_hook_is_gone():
    """The CHANGELOG said it was removed in 0.4.0; the file was still there."""
    assert not (PKG / "_legacy.py").exists()
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("gym_libration._legacy")


def test_subpackages_load_their_modules_on_attribute_access():
    """In a fresh interpreter: ``import gym_libration`` leaves the analyses and the metric
    unloaded; the first attribute access loads them (0.3.0's check, ``damping_time is not
    None``, passed as well with eager imports)."""
    code = ("import sys, gym_libration as g\n"
            "names = ('gym_libration.benchmark.metrics', 'gym_libration.analysis.butenin')\n"
            "print([n in sys.modules for n in names])\n"
            "g.benchmark.metrics.damping_time, g.analysis.butenin\n"
            "print([n in sys.modules for n in names])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["[False, False]", "[True, True]"]
    assert gym_libration.benchmark.metrics.damping_time is gym_libration.metrics.damping_time
    assert gym_libration.analysis.butenin.__name__ == "gym_libration.analysis.butenin"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        gym_libration.benchmark.nope  # noqa: B018


def test_agents_import_nothing_from_the_command_line_layer():
    """``agents/`` calls the library, never ``gym_libration.cli`` (0.4.0's distillation took the
    parallel solves from ``cli.bounds``; they live in ``gym_libration.benchmark.solves``)."""
    root = PKG.parent / "agents"
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([node.module or ""] if isinstance(node, ast.ImportFrom)
                     else [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            assert not any(n == "gym_libration.cli" or n.startswith("gym_libration.cli.")
                           for n in names), f"{path.name}:{node.lineno} imports {names}"
