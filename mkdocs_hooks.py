"""MkDocs hooks of the documentation site (``mkdocs.yml``): the generated pages.

* ``index.md``: the README, its links into ``docs/`` made relative to the site;
* ``changelog.md``: the CHANGELOG;
* ``env.md``: the env manual, the docstring of ``LibrationEnv`` (what ``help()`` shows), on one
  page: description, action, observation table, reward, episode end, arguments, version history;
* ``api/<module>.md``: one page per module of ``gym_libration``, found on disk (nothing is
  listed by hand), rendered from the docstrings by mkdocstrings.
"""

from __future__ import annotations

import inspect
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent
PACKAGE = "gym_libration"
#: A Sphinx role naming a Python object: ``:func:`gym_libration.x.f``` (``~`` shows the last part).
ROLE = re.compile(r":(?:mod|func|class|meth|attr|data|obj):`(~?)([\w.]+)`")
#: README link targets → site pages.
LINKS = [(re.compile(r"\]\(docs/"), "]("), (re.compile(r"\]\(CHANGELOG\.md\)"), "](changelog.md)")]


def modules() -> list[str]:
    """Every public module of the package (``gym_libration.x.y``), from the source tree."""
    out = []
    for f in sorted((ROOT / PACKAGE).rglob("*.py")):
        rel = f.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or "__pycache__" in parts:
            continue
        out.append(".".join(parts))
    return out


def _readme() -> str:
    text = (ROOT / "README.md").read_text()
    for pattern, repl in LINKS:
        text = pattern.sub(repl, text)
    return text


def _autorefs(text: str) -> str:
    """Sphinx roles as mkdocs-autorefs cross-references (a reference to nothing fails the
    strict build)."""
    return ROLE.sub(lambda m: f"[`{m.group(2).rsplit('.', 1)[-1] if m.group(1) else m.group(2)}`]"
                              f"[{m.group(2)}]", text)


def _env_manual() -> str:
    from gym_libration.envs.libration import LibrationEnv

    return ("# Libration-v0: the environment's manual\n\n"
            "The docstring of [`LibrationEnv`][gym_libration.envs.libration.LibrationEnv]: "
            "`help(gym_libration.envs.libration.LibrationEnv)` shows the same text.\n\n"
            + _autorefs(inspect.cleandoc(LibrationEnv.__doc__)) + "\n")


def on_files(files: Files, config) -> Files:
    """Add the generated pages."""
    pages = {
        "index.md": _readme(),
        "changelog.md": (ROOT / "CHANGELOG.md").read_text(),
        "env.md": _env_manual(),
    }
    mods = modules()
    pages["api/index.md"] = "# API reference\n\nGenerated from the docstrings, one page per module.\n\n" + \
        "\n".join(f"- [`{m}`]({m}.md)" for m in mods) + "\n"
    for m in mods:
        pages[f"api/{m}.md"] = f"# `{m}`\n\n::: {m}\n"
    for uri, content in pages.items():
        files.append(File.generated(config, uri, content=content))
    return files
