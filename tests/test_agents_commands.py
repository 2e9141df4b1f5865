"""Every ``python -m agents...`` command of README.md and docs/ runs: its module is found under
its 0.5.0 name and parses the options the page gives it (``--help``: the commands themselves
train for minutes to hours); the 0.4.0 module names fail naming the new one."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
COMMAND = re.compile(r"python -m (agents(?:\.\w+)+)((?:[ \t]+(?:\\\n)?[^\s`|;&)]+)*)")


def _commands() -> dict[str, set[str]]:
    """Module → the ``--options`` the pages give it."""
    out: dict[str, set[str]] = {}
    for page in PAGES:
        for module, rest in COMMAND.findall(page.read_text()):
            out.setdefault(module, set()).update(re.findall(r"(?<!\S)(--[a-z][\w-]*)", rest))
    return out


COMMANDS = _commands()


def test_the_pages_name_the_pipelines_commands():
    assert {"agents.cloning.train", "agents.cloning.ship", "agents.zoo.ship",
            "agents.distillation.distill", "agents.distillation.finetune",
            "agents.baselines.tune"} <= set(COMMANDS)


@pytest.mark.parametrize("module", sorted(COMMANDS))
def test_a_documented_command_runs_and_knows_its_options(module):
    r = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
                       text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0 and "usage:" in r.stdout, r.stderr[-2000:]
    unknown = sorted(o for o in COMMANDS[module] if o not in r.stdout)
    assert not unknown, f"python -m {module}: the docs give {unknown}, its --help has none"


@pytest.mark.parametrize("old, new", [("agents.train", "agents.cloning.train"),
                                      ("agents.distill", "agents.distillation.distill"),
                                      ("agents.scratch", "agents.zoo.ship")])
def test_the_0_4_module_names_fail_naming_the_new_one(old, new):
    r = subprocess.run([sys.executable, "-m", old, "--help"], capture_output=True, text=True,
                       cwd=ROOT, timeout=300)
    assert r.returncode != 0 and f"import {new} instead" in r.stderr, r.stderr[-2000:]
    assert old not in COMMANDS


def _moved() -> dict[str, str]:
    import agents

    return agents.MOVED


@pytest.mark.parametrize("old", sorted(_moved()))
def test_every_0_4_module_path_fails_naming_its_new_home(old):
    import importlib

    new = _moved()[old]
    assert importlib.import_module(new).__name__ == new
    assert not (ROOT / (old.replace(".", "/") + ".py")).exists()  # no stub left behind
    with pytest.raises(ModuleNotFoundError, match=rf"'{re.escape(old)}': it moved in 0\.5\.0; "
                                                  rf"import {re.escape(new)} instead"):
        importlib.import_module(old)
