"""The package layout: physics, suites and envs below the analyses and the benchmark, no import
upward or in a circle, subpackages lazy, the paths moved in 0.5.0 answered with their new place."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import gym_libration

PKG = Path(gym_libration.__file__).parent
#: The layers from the physics up: the top-level modules (the package's ``__init__``
#: included), then the subpackages. A module imports only its own layer and those below,
#: anywhere in the file: at module level, inside a function or under ``TYPE_CHECKING``
#: (``randomize="suite"`` and ``score_suite`` read :mod:`gym_libration.suites`, below the envs).
LAYERS = ("", "suites", "envs", "analysis", "benchmark", "cli")
MODULES = sorted(p.relative_to(PKG).as_posix() for p in PKG.rglob("*.py")
                 if "__pycache__" not in p.parts)


def _layer(name: str) -> int | None:
    """Layer of the module ``name`` (None outside the package)."""
    parts = name.split(".")
    if parts[0] != "gym_libration":
        return None
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else 0


def _module_name(mod: str) -> str:
    """``envs/config.py`` -> ``gym_libration.envs.config`` (a package: its ``__init__``)."""
    return ".".join(["gym_libration", *mod.removesuffix(".py").split("/")]).removesuffix(
        ".__init__")


def _imports(path: Path, package: str, module_level: bool = False) -> set[str]:
    """Absolute names of the modules (and names) a file imports: every ``import`` statement
    in it, or only those at module level."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in (tree.body if module_level else ast.walk(tree)):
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


def _package(mod: str) -> str:
    return ".".join(["gym_libration", *mod.split("/")[:-1]])


@pytest.mark.parametrize("mod", MODULES)
def test_no_module_imports_a_higher_layer_anywhere(mod):
    """Every module, ``gym_libration/__init__.py`` included (no exemption), every import
    statement (inside functions and under ``TYPE_CHECKING`` too)."""
    own = _layer(_package(mod))
    up = {m for m in _imports(PKG / mod, _package(mod))
          if _layer(m) is not None and _layer(m) > own}
    assert not up, f"{mod} (layer {LAYERS[own] or 'top'}) imports {up}"


def test_the_import_graph_has_no_circle():
    """The modules' import graph (every import statement, a package standing for its
    ``__init__``; a module's own parent packages, which Python imports first anyway, are no
    edge) has no cycle: a depth-first search finds no back edge."""
    names = {_module_name(m): m for m in MODULES}
    graph = {}
    for name, mod in names.items():
        own_package = name if mod.endswith("__init__.py") else name.rpartition(".")[0]
        graph[name] = {m for m in _imports(PKG / mod, own_package or _package(mod))
                       if m in names and m != name and not name.startswith(m + ".")}
    state: dict[str, int] = {}  # 1: on the stack, 2: done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            assert state.get(nxt) != 1, f"import circle: {' -> '.join(path + [node, nxt])}"
            if nxt not in state:
                visit(nxt, path + [node])
        state[node] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [])
    assert graph["gym_libration.envs.config"] >= {"gym_libration.suites.scenarios"}  # read


def test_a_planted_upward_import_and_circle_are_found(tmp_path):
    """The checks above can fail: an import inside a function from a lower layer up, and a
    ``TYPE_CHECKING`` import that closes a circle, are both seen."""
    f = tmp_path / "m.py"
    f.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                 "    from .policies import Policy\n"
                 "def f():\n    from ..benchmark.evaluation import evaluate\n")
    found = _imports(f, "gym_libration.envs")
    assert "gym_libration.envs.policies" in found
    assert _layer("gym_libration.benchmark.evaluation") > _layer("gym_libration.envs")
    assert "gym_libration.benchmark.evaluation" in found
    assert "gym_libration.benchmark.evaluation" not in _imports(f, "gym_libration.envs",
                                                                module_level=True)


def test_the_layers_cover_the_package():
    lower = {m.removesuffix(".py") for m in MODULES if _layer(
        ".".join(["gym_libration", *m.removesuffix(".py").split("/")])) <= LAYERS.index("envs")}
    assert {"__init__", "params", "metrics", "checks", "defaults", "envs/config",
            "envs/vector", "suites/scenarios", "suites/score"} <= lower
    assert "benchmark/evaluation" not in lower and "analysis/claims" not in lower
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


#: The module paths 0.5.0 moved (issue 32), with where they live now.
MOVED_0_5 = {"gym_libration.benchmark.scenarios": "gym_libration.suites.scenarios",
             "gym_libration.benchmark.bounds": "gym_libration.suites.bounds",
             "gym_libration.benchmark.suite_score": "gym_libration.suites.score",
             "gym_libration.benchmark.metrics": "gym_libration.metrics"}


@pytest.mark.parametrize("old", sorted(MOVED_0_5))
def test_the_paths_moved_in_0_5_fail_naming_the_new_module(old):
    new = MOVED_0_5[old]
    assert importlib.import_module(new).__name__ == new  # the new module exists
    assert not (PKG.parent / (old.replace(".", "/") + ".py")).exists()  # no shim file
    with pytest.raises(ModuleNotFoundError, match=old.replace(".", r"\.") + r"'.*moved in "
                       r"0\.5\.0.*import " + new.replace(".", r"\.") + " instead"):
        importlib.import_module(old)


def test_the_flat_paths_of_0_2_are_gone_without_an_answer():
    """Answered with their new place in 0.4.0; 0.5.0 drops that compatibility."""
    from gym_libration._moved import MOVED

    assert not any(m.count(".") == 1 for m in MOVED)
    with pytest.raises(ModuleNotFoundError, match=r"^No module named 'gym_libration\.stability'$"):
        importlib.import_module("gym_libration.stability")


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
            "names = ('gym_libration.suites.scenarios', 'gym_libration.analysis.butenin')\n"
            "print([n in sys.modules for n in names])\n"
            "g.suites.scenarios.load_scenarios, g.analysis.butenin\n"
            "print([n in sys.modules for n in names])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["[False, False]", "[True, True]"]
    assert gym_libration.suites.scenarios.__name__ == "gym_libration.suites.scenarios"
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
