"""MkDocs hooks of the documentation site (``mkdocs.yml``): the generated pages, the API part of
the nav, and the docstrings' Sphinx roles as links.

Generated pages:

* ``index.md``: the README, its links into ``docs/`` made relative to the site;
* ``changelog.md``: the CHANGELOG;
* ``env.md``: the env manual, the docstring of ``LibrationEnv`` (what ``help()`` shows), on one
  page: description, action, observation table, reward, episode end, arguments, version history;
* ``cli.md``: the ``libration`` command, every subcommand's ``--help`` as argparse prints it;
* ``api/<module>.md``: one page per module of ``gym_libration``, found on disk (nothing is
  listed by hand), rendered from the docstrings by mkdocstrings; the page of a subcommand's
  module (``gym_libration.cli.x``) ends with that subcommand's ``--help``.

:class:`SphinxRoles` is a griffe extension (``mkdocs.yml``: the python handler's
``extensions``): the docstrings keep the Sphinx roles that ``help()`` and Sphinx read
(``:func:`x```, ``:mod:``, ``:class:``, ``:data:``, ``:meth:``), and on the site each becomes an
autorefs link to the object's entry (or the page of its module where the object has no entry of
its own, a private helper), or plain code where it names nothing of the package (an ``agents``
module, the standard library). A reStructuredText simple table becomes a Markdown table, and
an attribute documented by a ``#:`` comment gets that comment as its docstring, so it has an
entry too.
"""

from __future__ import annotations

import contextlib
import inspect
import os
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent
PACKAGE = "gym_libration"
#: A Sphinx role naming a Python object: ``:func:`gym_libration.x.f``` (``~`` shows the last part).
ROLE = re.compile(r":(?:py:)?(?:mod|func|class|meth|attr|data|obj|exc|const):`(~?)([^`]+)`")
#: A role left raw in a built HTML page (Markdown renders the backticks as ``<code>``).
RAW_ROLE = re.compile(r":(?:py:)?(?:mod|func|class|meth|attr|data|obj|exc|const):(?:<code>|`)")
#: README link targets → site pages.
LINKS = [(re.compile(r"\]\(docs/"), "]("), (re.compile(r"\]\(CHANGELOG\.md\)"), "](changelog.md)")]
#: An attribute's value longer than this [characters] is not shown in its heading.
LONG_VALUE = 80
#: The pages the site generates (``on_files``), which ``docs/*.md`` may link.
GENERATED = ("index.md", "changelog.md", "env.md", "cli.md", "api/")
#: The API part of the nav: one section per layer (``test_layout.LAYERS``).
API_SECTIONS = [("Physics core", ""), ("Environments", "envs"), ("The paper's analyses", "analysis"),
                ("Benchmark", "benchmark"), ("Command line", "cli")]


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
    """Sphinx roles naming full paths as mkdocs-autorefs cross-references (a reference to
    nothing fails the strict build)."""
    return ROLE.sub(lambda m: f"[`{m.group(2).rsplit('.', 1)[-1] if m.group(1) else m.group(2)}`]"
                              f"[{m.group(2)}]", text)


def _env_manual() -> str:
    from gym_libration.envs.libration import LibrationEnv

    return ("# Libration-v0: the environment's manual\n\n"
            "The docstring of [`LibrationEnv`][gym_libration.envs.libration.LibrationEnv]: "
            "`help(gym_libration.envs.libration.LibrationEnv)` shows the same text.\n\n"
            + _autorefs(inspect.cleandoc(LibrationEnv.__doc__)) + "\n")


def cli_help() -> dict[str, tuple[str, str]]:
    """``{module: (command, --help text)}`` of every ``libration`` subcommand, in
    ``COMMANDS`` order, as argparse prints them at 100 columns."""
    import argparse

    from gym_libration.cli import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        parser = build_parser()
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        out = {"gym_libration.cli": ("libration", parser.format_help())}
        for name, p in sub.choices.items():
            out[p.get_default("_run").__module__] = (f"libration {name}", p.format_help())
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old
    return out


def _help_block(command: str, text: str, level: str = "##") -> str:
    return f"{level} `{command} --help`\n\n```text\n{text.rstrip()}\n```\n"


def _cli_page(helps: dict[str, tuple[str, str]]) -> str:
    parts = ["# The `libration` command\n",
             "Every subcommand is a thin front end over a documented function of the library "
             "(its module's page in the API reference). The help texts below are generated by "
             "argparse when the site is built.\n"]
    for mod, (command, text) in helps.items():
        parts.append(_help_block(command, text) + f"\nModule: [`{mod}`][{mod}].\n")
    return "\n".join(parts)


def on_config(config):
    """Append the generated API pages to the nav's "API reference" section, by layer."""
    subs = {layer for _, layer in API_SECTIONS if layer}

    def layer_of(mod: str) -> str:
        parts = mod.split(".")
        return parts[1] if len(parts) > 1 and parts[1] in subs else ""

    mods = modules()
    for entry in config["nav"] or []:
        if isinstance(entry, dict) and "API reference" in entry:
            for title, layer in API_SECTIONS:
                prefix = f"{PACKAGE}.{layer}." if layer else f"{PACKAGE}."
                entry["API reference"].append(
                    {title: [{m.removeprefix(prefix): f"api/{m}.md"}
                             for m in mods if layer_of(m) == layer]})
    return config


def on_files(files: Files, config) -> Files:
    """Add the generated pages."""
    helps = cli_help()
    pages = {
        "index.md": _readme(),
        "changelog.md": (ROOT / "CHANGELOG.md").read_text(),
        "env.md": _env_manual(),
        "cli.md": _cli_page(helps),
    }
    mods = modules()
    pages["api/index.md"] = (
        "# API reference\n\nGenerated from the docstrings, one page per module (the package's "
        "layout: [Where things are](../layout.md)).\n\n"
        + "\n".join(f"- [`{m}`]({m}.md)" for m in mods) + "\n")
    for m in mods:
        pages[f"api/{m}.md"] = f"# `{m}`\n\n::: {m}\n"
        if m in helps:
            pages[f"api/{m}.md"] += "\n" + _help_block(*helps[m])
    for uri, content in pages.items():
        files.append(File.generated(config, uri, content=content))
    return files


def on_post_page(output: str, page, config) -> str:
    """A role left raw on any page (a docstring the extension missed, a Markdown page) fails
    the build."""
    m = RAW_ROLE.search(output)
    if m:
        raise ValueError(f"{page.file.src_uri}: raw Sphinx role {output[m.start():m.end() + 40]!r}")
    return output


# --- the griffe extension ------------------------------------------------------------------

try:
    import griffe
except ImportError:  # the docs extra is not installed: the hooks above still import
    griffe = None


#: A border line of a reStructuredText simple table (``=====  =====``).
TABLE_BORDER = re.compile(r"^ *=+( +=+)+ *$")


def _cells(line: str, starts: list[int]) -> list[str]:
    """A simple table's line cut at the column starts (a cell running past its column's end
    moves the cut to the next space, as a reader would)."""
    out, pos = [], 0
    for s in starts[1:] + [None]:
        if s is not None:
            s = max(s, pos)
            while s < len(line) and s > 0 and line[s - 1] != " ":
                s += 1
        out.append(line[pos:s].strip())
        pos = s if s is not None else len(line)
    return out


def rst_tables(text: str) -> str:
    """reStructuredText simple tables (what ``help()`` and Sphinx read) as Markdown tables (what
    mkdocstrings renders); a line whose first cell is blank continues the row above."""
    lines, out, i = text.split("\n"), [], 0
    while i < len(lines):
        if not TABLE_BORDER.match(lines[i]):
            out.append(lines[i])
            i += 1
            continue
        borders = [j for j in range(i, len(lines)) if TABLE_BORDER.match(lines[j])]
        ends = [j for j in borders if j + 1 >= len(lines) or not lines[j + 1].strip()]
        if not ends or ends[0] == i:
            out.append(lines[i])
            i += 1
            continue
        end = ends[0]
        inner = [j for j in borders if i < j < end]
        starts = [m.start() for m in re.finditer(r"=+", lines[i])]
        indent = " " * starts[0]
        header = _cells(lines[i + 1], starts) if inner else [""] * len(starts)
        rows: list[list[str]] = []
        for line in lines[(inner[0] if inner else i) + 1:end]:
            if not line.strip():
                continue
            cells = _cells(line, starts)
            if rows and not cells[0]:
                rows[-1] = [f"{a} {b}".strip() for a, b in zip(rows[-1], cells)]
            else:
                rows.append(cells)
        out.append("")
        for row in [header, ["---"] * len(starts), *rows]:
            out.append(indent + "| " + " | ".join(c.replace("|", "\\|") for c in row) + " |")
        out.append("")
        i = end + 1
    return "\n".join(out)


def _public(obj) -> bool:
    return not any(part.startswith("_") for part in obj.path.split("."))


def _rendered(obj) -> bool:
    """Whether mkdocstrings gives ``obj`` an entry of its own (``mkdocs.yml``: private names
    filtered out, objects without a docstring not shown)."""
    if not obj.path.startswith(PACKAGE) or not _public(obj):
        return False
    if obj.is_module:
        return True
    if obj.parent is None or not _rendered(obj.parent):
        return False
    if obj.docstring is not None:
        return True
    return obj.is_class and any(not m.is_alias and _rendered(m) for m in obj.members.values())


def _lookup(collection, path: str):
    """The object at ``path`` (an alias followed to its target), or None."""
    try:
        obj = collection[path]
        return obj.final_target if obj.is_alias else obj
    except Exception:  # noqa: BLE001 (KeyError, AliasResolutionError, CyclicAliasError, ...)
        return None


def _walk(obj):
    yield obj
    for m in list(obj.members.values()):
        if not m.is_alias:
            yield from _walk(m)


if griffe is not None:

    class SphinxRoles(griffe.Extension):
        """Sphinx roles → autorefs links, simple tables → Markdown tables, ``#:`` comments →
        attribute docstrings."""

        def on_package(self, *, pkg, loader, **kwargs) -> None:
            if pkg.path != PACKAGE:
                return
            objs = list(_walk(pkg))
            for obj in objs:
                if obj.is_attribute and obj.docstring is None:
                    self._comment_docstring(obj, loader)
                if obj.is_attribute and len(str(obj.value or "")) > LONG_VALUE:
                    obj.value = None  # a table or a long tuple: the name heads the entry alone
            by_name: dict[str, list] = {}
            for obj in objs:
                if _rendered(obj):
                    by_name.setdefault(obj.name, []).append(obj)
            for obj in objs:
                if obj.docstring is not None and "==" in obj.docstring.value:
                    obj.docstring.value = rst_tables(obj.docstring.value)
                if obj.docstring is not None and ":" in obj.docstring.value:
                    obj.docstring.value = ROLE.sub(
                        lambda m, o=obj: self._link(m, o, loader.modules_collection, by_name),
                        obj.docstring.value)

        @staticmethod
        def _comment_docstring(obj, loader) -> None:
            """The ``#:`` comment lines right above an attribute, as its docstring."""
            if not obj.lineno:
                return
            with contextlib.suppress(Exception):
                lines = obj.module.lines
                i, block = obj.lineno - 2, []
                while i >= 0 and lines[i].strip().startswith("#:"):
                    block.insert(0, lines[i].strip()[2:].strip())
                    i -= 1
                if block:
                    obj.docstring = griffe.Docstring(
                        "\n".join(block), lineno=i + 2, parent=obj,
                        parser=loader.docstring_parser, parser_options=loader.docstring_options)

        @staticmethod
        def _link(m, obj, collection, by_name) -> str:
            short, target = m.group(1), "".join(m.group(2).split())  # a target broken over lines
            text = target.lstrip(".")
            if short:
                text = text.rsplit(".", 1)[-1]
            mod = obj if obj.is_module else obj.module
            if target.startswith("."):
                rel = target.lstrip(".")
                candidates = [f"{mod.path}.{rel}"]
                if mod.parent is not None:
                    candidates.append(f"{mod.parent.path}.{rel}")
            else:
                candidates, scope = [target], obj
                while scope is not None:
                    candidates.append(f"{scope.path}.{target}")
                    scope = scope.parent
            found = next((f for f in (_lookup(collection, c) for c in candidates) if f is not None),
                         None)
            if found is None:  # a bare name defined once in the package
                last = target.lstrip(".").rsplit(".", 1)[-1]
                hits = [o for o in by_name.get(last, []) if o.path.endswith(target.lstrip("."))]
                found = hits[0] if len(hits) == 1 else None
            while found is not None and not _rendered(found):
                found = found.parent  # a private helper: its module's page
            if found is None:
                return f"`{text}`"
            return f"[`{text}`][{found.path}]"
