"""scripts/time_term.py: the reward's time term is the damping metric's time for a law that
settles onto the reference motion, and charges a law that settles onto a periodic motion of
its own until its periodic test can pass."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

import time_term  # noqa: E402

from gym_libration.benchmark.evaluation import as_policy  # noqa: E402
from gym_libration.suites.scenarios import load_scenarios, scenario_class  # noqa: E402


@pytest.fixture(scope="module")
def few():
    """Four eccentric and two circular validation scenarios."""
    every = load_scenarios("validation")
    ecc = [s for s in every if scenario_class(s) == "eccentric"][:4]
    circ = [s for s in every if scenario_class(s) == "circular"][:2]
    return ecc + circ


def test_the_time_term_is_the_damping_time_on_the_reference_and_late_off_it(few):
    track = time_term.time_term_row(as_policy("tuned-tracking-pd"), few)
    pd = time_term.time_term_row(as_policy("tuned-pd"), few)
    for row in (track, pd):
        assert row["eccentric"]["n"] == 4 and row["circular"]["n"] == 2
    # the tracking PD settles onto the reference motion: counted as the metric counts
    for cls in ("eccentric", "circular"):
        assert track[cls]["late_fraction"] == 0.0
        assert track[cls]["reward_time"] == pytest.approx(track[cls]["damping_time"], abs=0.05)
    # the PD settles onto a periodic motion of its own in an elliptic orbit: charged late,
    # by most of an orbit; in a circular orbit its end is the equilibrium, the reference
    assert pd["eccentric"]["late_fraction"] == 1.0
    assert pd["eccentric"]["reward_time"] > pd["eccentric"]["damping_time"] + 0.5
    assert pd["circular"]["late_fraction"] == 0.0


def test_time_term_script_prints_json_and_refuses_a_bad_spec(capsys):
    assert time_term.main(["tuned-pd", "--suite", "standard", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["late_orbits"] == time_term.LATE
    assert set(out["policies"]["tuned-pd"]) == {"circular", "eccentric", "offset", "hard"}
    with pytest.raises(SystemExit):
        time_term.main(["nosuch"])
    assert "unknown policy 'nosuch'" in capsys.readouterr().err
