"""The README is the door, not the house (issue 27): short, with the two commands, a quickstart,
the standing table and links into the documentation site; the manual lives in docs/."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
#: The two commands for a new user, as they have always read.
TWO_COMMANDS = """```bash
make demo   # creates .venv, installs, evaluates the shipped agents against the baselines, writes results/
make test   # creates .venv, installs, runs the test suite
```"""


def _prose_lines(text: str) -> list[str]:
    out, code = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            code = not code
            continue
        if not code:
            out.append(line)
    return out


def test_readme_is_short_with_no_long_prose_line():
    assert len(README.splitlines()) <= 150
    long = [ln[:60] for ln in _prose_lines(README) if len(ln) > 200]
    assert not long, long


def test_readme_keeps_the_two_commands_and_ci_runs_make_test():
    assert "<!-- slow -->\n" + TWO_COMMANDS in README
    ci = (ROOT / ".ci" / "run").read_text().split()
    assert ci[-4:] == ["make", "lint", "make", "test"]
    assert re.search(r"^test: install\n\t\$\(PY\) -m pytest$", (ROOT / "Makefile").read_text(), re.M)


def test_readme_sections_in_order():
    """What it is, the two commands, a quickstart of at most 10 lines, training, the standing
    table, the links by task."""
    heads = re.findall(r"^## (.+)$", README, re.M)
    assert heads == ["Two commands on a fresh machine", "Quickstart", "Train your own agent",
                     "Where the agents stand", "The manual, by task"]
    quick = README.split("## Quickstart")[1].split("```python\n")[1].split("```")[0]
    assert len(quick.strip().splitlines()) <= 10
    assert "<!-- agents-standing -->" in README.split("## Where the agents stand")[1]
    assert README.index("(docs/agents/demo.png)") < README.index("## Two commands")


def test_readme_links_every_task_page_of_the_site():
    """Each page of the nav's task sections written in docs/ is one link away from the README."""
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]

    def files(entry):
        if isinstance(entry, str):
            yield entry
        elif isinstance(entry, list):
            for e in entry:
                yield from files(e)
        else:
            for v in entry.values():
                yield from files(v)

    written = [f for f in files(nav) if (ROOT / "docs" / f).is_file()]
    assert len(written) >= 12
    linked = set(re.findall(r"\]\(docs/([^)#]+)", README))
    missing = sorted(set(written) - linked - {"REWARD_ALIGNMENT.md"})  # linked from environment.md
    assert not missing, missing
