"""The documentation runs: every ``python`` and ``bash``/``sh`` code block of README.md and
docs/*.md is executed, and every inline ``help(...)`` call, so that the docs cannot rot.

Convention: an HTML comment ``<!-- slow -->`` (or ``<!-- slow: why -->``) on the line before a
block's opening fence marks a block too long for the test suite (training, ``make demo``, a
cold optimal cache); it is skipped, with its location in the reason. Blocks without a language
(program output) are not run.

Each block runs in a fresh subprocess in a temporary directory that links the repository's
``agents``, ``scripts`` and ``docs`` folders (relative paths of the docs work, and files the
block writes land in the temporary directory), with the virtual environment's ``bin`` first on
``PATH`` (so ``libration`` is the installed console script) and matplotlib's Agg backend.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LANGS = {"python": "python", "py": "python", "bash": "bash", "sh": "bash", "shell": "bash"}
FENCE = re.compile(r"^```(\w*)\s*$")
SLOW = re.compile(r"^\s*<!--\s*slow\b.*-->\s*$")
HELP = re.compile(r"`help\(([\w.]+)\)`")
LINKED = ("agents", "scripts", "docs")


def extract_blocks(text: str) -> list[tuple[int, str, str, bool]]:
    """``(line, language, code, slow)`` of every fenced block (line of the opening fence)."""
    out = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        start, lang = i, m.group(1).lower()
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        k = start - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        slow = k >= 0 and bool(SLOW.match(lines[k]))
        out.append((start + 1, lang, "\n".join(lines[start + 1:j]) + "\n", slow))
        i = j + 1
    return out


def _cases():
    cases = []
    for doc in DOCS:
        for line, lang, code, slow in extract_blocks(doc.read_text()):
            if lang not in LANGS:
                continue
            marks = [pytest.mark.skip(reason=f"marked <!-- slow --> at {doc.name}:{line}")
                     ] if slow else []
            cases.append(pytest.param(LANGS[lang], code, id=f"{doc.name}:{line}", marks=marks))
    return cases


def _helps():
    return [pytest.param(target, id=f"{doc.name}:help({target})") for doc in DOCS
            for target in HELP.findall(doc.read_text())]


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    for name in LINKED:
        (cwd / name).symlink_to(ROOT / name, target_is_directory=True)
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_the_extractor_sees_languages_and_slow_markers():
    text = "a\n<!-- slow -->\n```bash\nmake demo\n```\n\n```python\nx = 1\n```\n```\nout\n```\n"
    assert extract_blocks(text) == [(3, "bash", "make demo\n", True), (7, "python", "x = 1\n", False),
                                    (10, "", "out\n", False)]
    assert any(c.values[0] == "python" for c in _cases())  # the README has runnable blocks


def _tracked_files() -> dict[Path, int]:
    """Modification times of the files in the folders a block sees through its links."""
    return {f: f.stat().st_mtime_ns for d in LINKED for f in (ROOT / d).rglob("*")
            if f.is_file() and "__pycache__" not in f.parts}


@pytest.mark.parametrize("lang,code", _cases())
def test_doc_block_runs(lang, code, tmp_path):
    """Each block exits 0 and, run as documented, rewrites no file of the repository (no
    command writes a tracked file unless given an explicit output path)."""
    argv = ([sys.executable, "-c", code] if lang == "python"
            else ["bash", "-euo", "pipefail", "-c", code])
    before = _tracked_files()
    r = _run(argv, tmp_path)
    assert r.returncode == 0, f"exit {r.returncode}\n--- code\n{code}--- stderr\n{r.stderr[-3000:]}"
    changed = sorted(str(f.relative_to(ROOT)) for f, t in _tracked_files().items()
                     if before.get(f) != t)
    assert not changed, f"the block rewrote {changed}"


@pytest.mark.parametrize("target", _helps())
def test_inline_help_calls_work_after_importing_the_package(target, tmp_path):
    """``help(X)`` as the docs write it works after ``import gym_libration`` and shows X's own
    documentation: every line of its docstring (0.3.0 only looked for X's name)."""
    code = (f"import inspect, json, pydoc, gym_libration\nobj = {target}\n"
            f"print(json.dumps([pydoc.render_doc(obj, renderer=pydoc.plaintext), "
            f"inspect.getdoc(obj) or '']))")
    r = _run([sys.executable, "-c", code], tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    import json

    text, doc = json.loads(r.stdout)
    lines = [ln.strip() for ln in doc.splitlines() if ln.strip()]
    assert len(lines) >= 3, f"{target} has next to no docstring"
    flat = " ".join(text.split())
    assert all(" ".join(ln.split()) in flat for ln in lines), target
