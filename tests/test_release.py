"""One version everywhere: pyproject.toml, the installed package (``gym_libration.__version__``),
``libration --version`` and the CHANGELOG's newest entry, which is dated (0.4.0 was released
while pyproject and ``--version`` said 0.3.0 and the CHANGELOG "unreleased")."""

import re
import subprocess
import sys
from pathlib import Path

import tomllib

import gym_libration

ROOT = Path(__file__).resolve().parents[1]


def test_one_version_everywhere_and_a_dated_changelog_entry():
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert re.fullmatch(r"\d+\.\d+\.\d+", version)
    assert gym_libration.__version__ == version, "reinstall: pip install -e ."
    out = subprocess.run([sys.executable, "-m", "gym_libration.cli", "--version"],
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out == f"libration {version}"
    heading = next(line for line in (ROOT / "CHANGELOG.md").read_text().splitlines()
                   if line.startswith("## "))
    m = re.fullmatch(r"## (\S+) \((\d{4}-\d{2}-\d{2})\)", heading)
    assert m, f"the newest CHANGELOG entry must be '## VERSION (YYYY-MM-DD)', got {heading!r}"
    assert m.group(1) == version


def test_the_rl_zoo3_output_folder_is_ignored():
    """The README's rl_zoo3 commands write ``logs/``; 0.4.0's first cut did not ignore it."""
    import shutil

    import pytest

    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    r = subprocess.run(["git", "check-ignore", "-q", "logs/ppo/Libration-v0_1/model.zip"],
                       cwd=ROOT)
    assert r.returncode == 0, "logs/ is not in .gitignore"
