"""The ``libration`` command line: thin wrappers that parse, call the library and print.

Each subcommand lives in its own module of this package with two functions,
``add_parser(subparsers)`` and ``run(args) -> int``; :data:`COMMANDS` lists them.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from ..inputs import parse_once

#: Subcommand modules, in the order ``--help`` shows them.
COMMANDS = ["simulate", "stability_map", "periodic", "evaluate", "demo", "optimal", "bounds"]


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` with each option's default, ``(default: X)``, unless the help already says
    it, there is none (``None``), or the option is a flag."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (action.default is None or action.default is argparse.SUPPRESS
                or isinstance(action.default, bool) or "default" in text
                or not action.option_strings):
            return text
        return super()._get_help_string(action)


def json_safe(obj):
    """``obj`` with every non-finite float (NaN, ±inf, numpy's too) replaced by ``None`` and
    numpy scalars and arrays made plain Python, so that it encodes as strict JSON."""
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def dumps_json(obj, **kwargs) -> str:
    """Strict JSON (``allow_nan=False``) of :func:`json_safe` ``(obj)``: what every command
    prints or writes as JSON (a non-finite number becomes ``null``)."""
    import json

    return json.dumps(json_safe(obj), allow_nan=False, **kwargs)


def _nearest_dir(path) -> str:
    """The nearest existing ancestor of ``path`` (``path`` itself excluded)."""
    parent = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    return parent


def output_file(path, option: str, suffix: str | None = None, formats=None,
                reads: dict[str, str] | None = None) -> str:
    """Check an output file path before any work starts; return the path that will be written.

    CliError, naming ``option``, when the path is empty, an existing directory, its directory is
    missing, is a file, or is not writable, or the file exists and is not writable, or it is a
    file the command reads (``reads``: option → path, e.g. ``{"--scenarios": FILE}``; writing
    it would replace the input). ``suffix`` (e.g. ``".npz"``) is appended when the path has no
    suffix, as the writer would do (and the returned path says so); ``formats`` limits the
    suffixes allowed (a figure's formats).
    """
    p = os.fspath(path)
    if not p.strip():  # "" would write nothing, or into the current directory
        raise CliError(f"{option} {p!r} is empty; give a file name")
    if os.path.isdir(p):
        raise CliError(f"{option} {p!r} is a directory; give a file name (e.g. "
                       f"{os.path.join(p, 'out' + (suffix or ''))!r})")
    if suffix and not os.path.splitext(p)[1]:
        p += suffix
        if os.path.isdir(p):
            raise CliError(f"{option} {p!r} is a directory; give a file name")
    ext = os.path.splitext(p)[1].lower().lstrip(".")
    if formats is not None and ext not in formats:
        raise CliError(f"{option} {p!r}: unknown file format {ext!r}; allowed suffixes: "
                       f"{', '.join('.' + f for f in sorted(formats))}")
    parent = os.path.dirname(os.path.abspath(p))
    if not os.path.exists(parent):
        raise CliError(f"{option} {p!r}: directory {parent!r} does not exist")
    if not os.path.isdir(parent):
        raise CliError(f"{option} {p!r}: {_nearest_dir(p)!r} is a file, not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise CliError(f"{option} {p!r}: directory {parent!r} is not writable")
    if os.path.exists(p) and not os.access(p, os.W_OK):
        raise CliError(f"{option} {p!r}: the file exists and is not writable")
    for other, q in (reads or {}).items():
        if os.path.exists(q) and os.path.exists(p) and os.path.samefile(p, q):
            raise CliError(f"{option} {p!r} is the {other} file the command reads; writing it "
                           f"would replace that input: give another file name")
    return p


def output_dir(path, option: str) -> str:
    """Check an output directory before any work starts (it may not exist yet: it is created
    with its parents); CliError, naming ``option``, when it is empty (``"."`` is the current
    directory), it or an ancestor is a file or the
    nearest existing ancestor is not writable."""
    p = os.fspath(path)
    if not p.strip():  # "" would be the current directory
        raise CliError(f"{option} {p!r} is empty; give a directory (\".\" for the current one)")
    if os.path.exists(p):
        if not os.path.isdir(p):
            raise CliError(f"{option} {p!r} is an existing file; a directory is wanted")
        if not os.access(p, os.W_OK | os.X_OK):
            raise CliError(f"{option} {p!r}: directory is not writable")
        return p
    anc = _nearest_dir(p)
    if not os.path.isdir(anc):
        raise CliError(f"{option} {p!r}: {anc!r} is a file, not a directory")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise CliError(f"{option} {p!r}: directory {anc!r} is not writable")
    return p


def figure_formats() -> set[str]:
    """File suffixes matplotlib can write (``savefig``)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return set(FigureCanvasBase.get_supported_filetypes())


def report_written(paths, to_stderr: bool = False) -> None:
    """Print ``wrote PATH`` for every file written (on stderr when stdout carries JSON)."""
    for p in paths:
        print(f"wrote {p}", file=sys.stderr if to_stderr else sys.stdout)


def build_parser() -> argparse.ArgumentParser:
    """The ``libration`` argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="libration",
        description="Librations of gravity-oriented satellites in elliptic orbits through "
                    "atmosphere (Modi & Shrivastava): simulation, analyses, Gymnasium env, agents.")
    from gym_libration import __version__
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        mod = importlib.import_module(f"gym_libration.cli.{name}")
        p = mod.add_parser(sub)
        p.formatter_class = HelpFormatter  # every --help shows the defaults
        for action in p._actions:  # options without a help text still show their default
            if (not action.help and action.option_strings and action.default is not None
                    and not isinstance(action.default, bool)):
                action.help = "(default: %(default)s)"
        p.set_defaults(_run=mod.run)
    return parser


#: The errors a command reports as a user error (one line, exit status 2): the project's
#: validation errors (``ValueError`` naming the field and its allowed range, the file errors).
#: Anything else, ``TypeError`` included, is a bug and keeps its traceback.
USER_ERRORS = (CliError, ValueError, FileNotFoundError, IsADirectoryError, NotADirectoryError,
               PermissionError, FileExistsError)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``libration`` console script."""
    from gym_libration.envs.vector import passive_openmp_wait

    passive_openmp_wait()  # before numba's first parallel region (the vector env's)
    parser = build_parser()
    args = parse_once(parser, argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except USER_ERRORS as exc:
        print(f"libration {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
