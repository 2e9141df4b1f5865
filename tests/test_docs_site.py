"""The documentation site (``make docs``: MkDocs + mkdocstrings, strict) builds from the README,
docs/*.md and the docstrings; its nav is by task; the env manual is one page; every module has a
generated API page, whose Sphinx roles are links (no raw role on any page); the CLI pages show
each subcommand's generated ``--help``; a reference to an object that does not exist fails the
build."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from mkdocs_hooks import RAW_ROLE, modules, on_post_page  # noqa: E402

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
    assert "0.4.0 (2026-12-20)" in (site / "changelog" / "index.html").read_text()


def _table_rows(page: str, after: str = "") -> list[list[str]]:
    """The cells (text, tags stripped) of the first HTML table of ``page`` after ``after``."""
    import html
    import re

    page = page[page.index(after):] if after else page
    table = page[page.index("<table"):page.index("</table>")]
    return [[html.unescape(re.sub(r"<[^>]+>", "", c)).strip()
             for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", row, re.S)]
            for row in re.findall(r"<tr[^>]*>(.*?)</tr>", table, re.S)]


def _indices(cell: str) -> list[int]:
    """``"3"`` → [3]; ``"14–17"`` → [14, 15, 16, 17]."""
    lo, _, hi = cell.replace("-", "–").partition("–")
    return list(range(int(lo), int(hi or lo) + 1))


def test_env_manual_is_one_page(site):
    """The manual's observation table and the observation module's table (its API page) list
    every index of gym_libration.observation once, in order, and the module's table names each
    index's constant."""
    from gym_libration import observation as ob

    env = (site / "env" / "index.html").read_text()
    for section in ("Action Space", "Observation Space", "Reward", "Episode End",
                    "Version History"):
        assert section in env, section
    rows = _table_rows(env)[1:]
    assert [i for r in rows for i in _indices(r[0])] == list(range(ob.OBS_DIM)) == \
        list(range(len(ob.NAMES)))
    api = (site / "api" / "gym_libration.observation" / "index.html").read_text()
    rows = _table_rows(api, "doc-contents")
    assert rows[0][:2] == ["index", "name"]
    assert [i for r in rows[1:] for i in _indices(r[0])] == list(range(ob.OBS_DIM))
    for r in rows[1:]:
        names = [n for n in dir(ob) if n.isupper() and n.startswith(r[1].rstrip("*"))
                 and isinstance(getattr(ob, n), int) and n not in ("OBS_DIM",)]
        assert sorted(getattr(ob, n) for n in names if r[1].endswith("*") or n == r[1]) == \
            _indices(r[0]), r
    assert 'href="../api/gym_libration.observation/' in env  # roles became cross-references


#: The nav's top level, by task (issue 27), in order.
NAV = ["Home", "Getting started", "The environment", "Evaluate and compare", "Train agents",
       "The paper", "Performance", "Results", "API reference", "Changelog"]


def test_nav_is_by_task_with_words_for_titles(site):
    import yaml

    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    assert [next(iter(e)) for e in nav] == NAV
    home = (site / "index.html").read_text()
    primary = home[home.index('md-nav--primary'):]
    assert [t for t in NAV if t in primary] == NAV
    positions = [primary.index(f"{t}\n") if f"{t}\n" in primary else primary.index(t) for t in NAV]
    assert positions == sorted(positions)
    for page in sorted((ROOT / "docs").glob("*.md")):  # every page of docs/ is in the nav
        assert page.name in (ROOT / "mkdocs.yml").read_text(), page.name
    for mod in modules():  # and every API page, by layer
        assert f'href="api/{mod}/"' in home, mod


def test_no_raw_sphinx_role_on_any_page(site):
    """The docstrings' roles (``:func:`x```, 370 of them) are links or code on the site: none
    is left raw, on any page (the build's on_post_page hook fails on one too)."""
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 70
    for page in pages:
        m = RAW_ROLE.search(page.read_text())
        assert m is None, f"{page.relative_to(site)}: {page.read_text()[m.start():m.end() + 60]}"
    bounds = (site / "api" / "gym_libration.suites.bounds" / "index.html").read_text()
    assert 'href="../gym_libration.benchmark.optimal.solver/#gym_libration.benchmark.optimal.' \
           'solver.minimum_time"' in bounds  # a full path
    opt = (site / "api" / "gym_libration.benchmark.optimal" / "index.html").read_text()
    assert "#gym_libration.benchmark.optimal.shooting.lm_solve" in opt  # a relative one


def test_the_build_fails_on_a_raw_role():
    class Page:
        class file:  # noqa: N801
            src_uri = "x.md"

    assert on_post_page("<p>plain</p>", Page, None) == "<p>plain</p>"
    with pytest.raises(ValueError, match="raw Sphinx role"):
        on_post_page("<p>see :func:<code>gym_libration.simulate</code></p>", Page, None)


def test_cli_pages_show_each_subcommands_generated_help(site, monkeypatch):
    """Each ``gym_libration.cli.x`` API page and the CLI page end with ``libration x --help``,
    exactly as argparse prints it (at 100 columns), so no help text is written by hand."""
    import argparse
    import html
    import re

    from gym_libration.cli import COMMANDS, build_parser

    monkeypatch.setenv("COLUMNS", "100")
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))

    def text(page: Path) -> str:
        return " ".join(html.unescape(re.sub(r"<[^>]+>", "", page.read_text())).split())

    cli = text(site / "cli" / "index.html")
    assert " ".join(parser.format_help().split()) in cli
    assert list(sub.choices) == [c.replace("_", "-") for c in COMMANDS]
    for name, p in sub.choices.items():
        mod = p.get_default("_run").__module__
        help_text = " ".join(p.format_help().split())
        assert help_text in text(site / "api" / mod / "index.html"), name
        assert help_text in cli, name
        assert f"libration {name} --help" in cli


def test_api_reference_is_generated_for_every_module(site):
    mods = modules()
    assert "gym_libration.envs.threads" in mods and "gym_libration.suites.bounds" in mods
    for m in mods:
        page = site / "api" / m / "index.html"
        assert page.is_file(), m
    bounds = (site / "api" / "gym_libration.suites.bounds" / "index.html").read_text()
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
