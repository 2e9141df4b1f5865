"""The documentation site (``make docs``: MkDocs + mkdocstrings, strict) builds from the README,
docs/*.md and the docstrings; the env manual is one page; every module has a generated API
page; a reference to an object that does not exist fails the build."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from mkdocs_hooks import modules  # noqa: E402

sys.path.pop(0)


def _build(config: Path, site: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT),
                                                                      os.environ.get("PYTHONPATH")])),
           "NO_MKDOCS_2_WARNING": "1"}
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config),
                           "-d", str(site)], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=600)


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    r = _build(ROOT / "mkdocs.yml", out)
    assert r.returncode == 0, r.stderr[-3000:]
    return out


def test_site_has_the_readme_docs_and_changelog(site):
    home = (site / "index.html").read_text()
    assert "Two commands on a fresh machine" in home
    assert 'href="RESULTS/"' in home or 'href="RESULTS/index.html"' in home  # docs/ links fixed
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert (site / page.stem / "index.html").is_file(), page.name
    assert "0.4.0 (unreleased)" in (site / "changelog" / "index.html").read_text()


def test_env_manual_is_one_page(site):
    from gym_libration.observation import OBS_DIM

    env = (site / "env" / "index.html").read_text()
    for section in ("Action Space", "Observation Space", "Reward", "Episode End",
                    "Version History"):
        assert section in env, section
    table = env[env.index("<table"):env.index("</table>")]
    assert table.count("<tr") == 1 + 15  # header + rows 0..13 and the 14–17 block
    assert "14–17" in table and OBS_DIM == 18
    assert 'href="../api/gym_libration.observation/' in env  # roles became cross-references


def test_api_reference_is_generated_for_every_module(site):
    mods = modules()
    assert "gym_libration.envs.threads" in mods and "gym_libration.benchmark.bounds" in mods
    for m in mods:
        page = site / "api" / m / "index.html"
        assert page.is_file(), m
    bounds = (site / "api" / "gym_libration.benchmark.bounds" / "index.html").read_text()
    assert "beats_best_known" in bounds and "fraction of the best known time" in bounds


def test_a_broken_reference_fails_the_strict_build(tmp_path):
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "broken.md").write_text("See [`nothing`][gym_libration.no_such_module].\n")
    cfg = (ROOT / "mkdocs.yml").read_text().replace("docs_dir: docs", f"docs_dir: {docs}")
    cfg = cfg.replace("  - mkdocs_hooks.py", f"  - {ROOT / 'mkdocs_hooks.py'}")
    cfg = cfg.replace("paths: [.]", f"paths: [{ROOT}]")
    (tmp_path / "mkdocs.yml").write_text(cfg)
    r = _build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert r.returncode != 0
    assert "gym_libration.no_such_module" in r.stderr
