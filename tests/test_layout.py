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
#: The layers below analysis/ and benchmark/.
LOWER = ["checks", "params", "orbit", "dynamics", "trig", "integrators", "propagate", "control",
         "reference", "observation", "defaults", "render", "envs/config", "envs/step",
         "envs/libration", "envs/vector", "envs/sb3", "envs/circular"]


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


@pytest.mark.parametrize("mod", LOWER)
def test_physics_and_envs_do_not_import_the_analyses_or_the_benchmark(mod):
    path = PKG / f"{mod}.py"
    package = "gym_libration" + ("." + mod.rpartition("/")[0].replace("/", ".") if "/" in mod
                                 else "")
    up = {m for m in _module_level_imports(path, package)
          if m.startswith(("gym_libration.analysis", "gym_libration.benchmark"))}
    assert not up, f"{mod} imports {up} at module level"


def test_the_lower_layers_list_every_top_level_module():
    top = {p.stem for p in PKG.glob("*.py")} - {"__init__", "_lazy"}
    assert top == {m for m in LOWER if "/" not in m}


#: The flat module paths of 0.2.0, removed in 0.4.0 (deprecated in 0.3.0).
REMOVED = [f"gym_libration.{m}" for m in (
    "butenin", "stability", "periodic", "linear", "claims", "figures", "scenarios", "metrics",
    "evaluation", "comparison", "bounds", "optimal", "residual")] + ["gym_libration.envs.defaults"]


@pytest.mark.parametrize("old", REMOVED)
def test_the_flat_paths_of_0_2_are_gone(old):
    with pytest.raises(ModuleNotFoundError, match=old.replace(".", r"\.")):
        importlib.import_module(old)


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
    assert gym_libration.analysis.butenin.__name__ == "gym_libration.analysis.butenin"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        gym_libration.benchmark.nope  # noqa: B018
