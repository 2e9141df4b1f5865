"""The package layout: physics and envs below the analyses and the benchmark, old paths kept."""

import ast
import importlib
import warnings
from pathlib import Path

import pytest

import gym_libration
from gym_libration._legacy import MOVED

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
    top = {p.stem for p in PKG.glob("*.py")} - {"__init__", "_legacy", "_lazy"}
    assert top == {m for m in LOWER if "/" not in m}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_the_flat_paths_of_0_2_import_the_moved_module_with_a_warning(old):
    new = importlib.import_module(MOVED[old])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        import sys
        sys.modules.pop(old, None)
        mod = importlib.import_module(old)
    assert mod is new
    assert any(issubclass(w.category, DeprecationWarning) and MOVED[old] in str(w.message)
               for w in caught)


def test_subpackages_load_their_modules_on_attribute_access():
    assert gym_libration.benchmark.metrics.damping_time is not None
    assert gym_libration.analysis.butenin.__name__ == "gym_libration.analysis.butenin"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        gym_libration.benchmark.nope  # noqa: B018
