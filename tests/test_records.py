"""Shipped records are portable: no file under ``agents/trained/`` or ``docs/`` names a machine's
folders (a temporary run folder, a checkout's absolute path), and the runs record their
command lines that way (``agents.common.records``)."""

import re
from pathlib import Path

import pytest

from agents.common.records import REPO, portable_args, portable_path

#: An absolute POSIX path of two parts or more (after a quote, a space, ``=``, ``:`` as in
#: ``sb3:/...``; a URL's ``//host/...`` is not one), or a Windows drive path.
ABSOLUTE = re.compile(r"(?<![\w.\-/~$}])/(?:[A-Za-z_][\w.\-]*/)+[\w.\-]*|\b[A-Za-z]:\\")
#: The documentation's placeholder for a user's own folder.
PLACEHOLDER = "/path/to/"
#: Binary files (models, pickles, images, videos) hold no path a reader sees.
BINARY = {".zip", ".pkl", ".png", ".mp4", ".gif", ".npz", ".pth", ".jpg"}
SHIPPED = sorted(p for root in ("agents/trained", "docs") for p in (REPO / root).rglob("*")
                 if p.is_file() and p.suffix not in BINARY)


def test_the_pattern_finds_machine_paths_and_leaves_urls_and_relative_paths():
    found = ABSOLUTE.findall('model: /tmp/distill/run1/ppo\n"spec": "sb3:/work/main/a/m.zip" '
                             'see https://github.com/x/y and agents/trained/ppo, C:\\Users')
    assert found == ["/tmp/distill/run1/ppo", "/work/main/a/m.zip", "C:\\"]


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.relative_to(REPO).as_posix())
def test_no_shipped_record_holds_an_absolute_path(path):
    text = path.read_text(encoding="utf-8", errors="replace")
    hits = [m for m in ABSOLUTE.findall(text) if not m.startswith(PLACEHOLDER)]
    assert not hits, f"{path.relative_to(REPO)} holds machine paths {sorted(set(hits))[:5]}"


def test_a_run_records_paths_relative_to_the_repository_or_by_their_run_folder(tmp_path):
    args = {"config": REPO / "agents" / "hyperparams" / "finetune.yml",
            "model": tmp_path / "distill" / "run1" / "ppo", "out": Path("runs/ft"),
            "suite": "validation", "seed": 3, "bounds": str(tmp_path / "b.json")}
    rec = portable_args(args)
    assert rec == {"config": "agents/hyperparams/finetune.yml", "model": "run1/ppo",
                   "out": "runs/ft", "suite": "validation", "seed": 3,
                   "bounds": f"{tmp_path.name}/b.json"}
    assert not any(ABSOLUTE.search(str(v)) for v in rec.values())
    assert portable_path("/b.json") == "b.json"
