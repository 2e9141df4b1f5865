"""Every command: strict JSON on stdout, output paths checked before any work, the paths
written reported, one rule for the evaluation horizon, names in messages."""

import json
import math

import numpy as np
import pytest

from gym_libration.cli import CliError, dumps_json, main, output_dir, output_file
from gym_libration.suites.scenarios import Scenario, dump_scenarios

ONE = [Scenario(name="easy", e=0.0, dpsi0=1.0, dphi0=-1.0, orbits=2)]


def _strict(text):
    return json.loads(text, parse_constant=lambda c: pytest.fail(f"invalid JSON token {c}"))


def test_dumps_json_is_strict_and_nulls_non_finite():
    import numpy as np

    text = dumps_json({"a": math.nan, "b": [np.float64(np.inf), 1.5], "c": np.int64(3),
                       "d": np.array([1.0, np.nan]), "e": np.bool_(True)})
    assert _strict(text) == {"a": None, "b": [None, 1.5], "c": 3, "d": [1.0, None], "e": True}


def test_output_helpers(tmp_path):
    with pytest.raises(CliError, match="is a directory"):
        output_file(tmp_path, "--x")
    with pytest.raises(CliError, match="does not exist"):
        output_file(tmp_path / "a" / "b.png", "--x")
    (tmp_path / "f").write_text("")
    with pytest.raises(CliError, match="is a file, not a directory"):
        output_file(tmp_path / "f" / "b.png", "--x")
    with pytest.raises(CliError, match="is an existing file; a directory is wanted"):
        output_dir(tmp_path / "f", "--out")
    with pytest.raises(CliError, match="is a file, not a directory"):
        output_dir(tmp_path / "f" / "sub", "--out")
    assert output_file(tmp_path / "m", "--x", suffix=".npz") == str(tmp_path / "m.npz")
    assert output_dir(tmp_path / "new" / "deeper", "--out") == str(tmp_path / "new" / "deeper")


def test_unwritable_directory_is_refused(tmp_path):
    import os

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):  # running as root: permissions do not apply
            pytest.skip("permissions are not enforced for this user")
        with pytest.raises(CliError, match="is not writable"):
            output_file(ro / "x.png", "--plot")
    finally:
        ro.chmod(0o700)


def test_evaluate_plot_path_checked_before_work_and_reported(tmp_path, capsys):
    f = tmp_path / "s.json"
    dump_scenarios(ONE, f)
    assert main(["evaluate", "--policy", "none", "--scenarios", str(f), "--plot",
                 str(tmp_path)]) == 2
    assert "--plot" in capsys.readouterr().err
    assert main(["evaluate", "--policy", "none", "--scenarios", str(f), "--no-progress",
                 "--json", "--plot", str(tmp_path / "r")]) == 0
    cap = capsys.readouterr()
    res = _strict(cap.out)
    assert res["policy"] == "none"
    assert f"wrote {tmp_path / 'r.png'}" in cap.err and (tmp_path / "r.png").is_file()


@pytest.mark.parametrize("horizon", ["1", "2.5", "0", "1001"])
def test_evaluate_horizon_follows_the_scenario_files_rule(horizon, capsys):
    assert main(["evaluate", "--policy", "none", "--scenarios", "standard", "--horizon",
                 horizon]) == 2
    err = capsys.readouterr().err
    assert "must be a whole number in [2, 1000]" in err and "\n" not in err.strip()


@pytest.mark.parametrize("spec,fragment", [
    ("paper-proportional:x", "policy 'paper-proportional' takes no argument"),
    ("tuned-pd:1", "policy 'tuned-pd' takes no argument"),
    ("pd:kp1=-5", "pd: kp1=-5.0 is outside the allowed range [0, inf)"),
    ("proportional:mu1=-1", "proportional: mu1=-1.0 is outside the allowed range [0, inf)"),
])
def test_policy_spec_messages_name_what_was_typed(spec, fragment, capsys):
    assert main(["evaluate", "--policy", spec]) == 2
    assert fragment in capsys.readouterr().err


def test_periodic_json_is_strict(capsys):
    assert main(["periodic", "--e", "0", "0.01", "--json"]) == 0
    out = _strict(capsys.readouterr().out)
    assert len(out["solutions"]) == 2


def test_every_help_shows_the_defaults():
    import argparse

    from gym_libration.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        text = " ".join(p.format_help().split())
        for action in p._actions:
            if (not action.option_strings or action.default is None
                    or isinstance(action.default, bool) or action.default is argparse.SUPPRESS):
                continue
            said = "default" in (action.help or "") and "%(default)" not in action.help
            assert said or f"(default: {action.default})" in text, (name, action.dest)


def test_evaluate_plot_band_is_about_the_reference_and_the_title_fits():
    """0.3.0 drew the band about psi - psi_e = 0 (a settled elliptic run ended outside it) and
    cut the title off."""
    import matplotlib.pyplot as plt

    from gym_libration.benchmark.evaluation import rollout
    from gym_libration.cli.evaluate import plot_figure
    from gym_libration.suites.scenarios import Scenario

    sc = [Scenario(name="elliptic", K=0.9, e=0.1, B_fp=0.1, dpsi0=0.5, dphi0=0.3, orbits=6)]
    ro = rollout("tuned-tracking-pd", sc)
    assert not ro.tumbled[0]
    fig = plot_figure(ro, "tuned-tracking-pd", "a scenario file with a long name.json")
    try:
        dev = fig.axes[0].lines[0].get_ydata()
        assert np.all(np.abs(dev[-120:]) < 0.02)  # settled: inside the band at the end
        th, xs, _ = ro.member(0)
        from gym_libration.dynamics import equilibrium_pitch_array

        off = xs[-120:, 0] - equilibrium_pitch_array(th[-120:], sc[0].params().as_array())
        assert np.max(np.abs(off)) > 0.05  # about psi_e it would not be
        fig.canvas.draw()
        box = fig._suptitle.get_window_extent(fig.canvas.get_renderer())
        width, height = fig.canvas.get_width_height()
        assert 0 <= box.x0 and box.x1 <= width and box.y1 <= height  # the title fits
    finally:
        plt.close(fig)


def test_evaluate_help_lists_every_registered_policy(capsys):
    """0.3.0's help did not list optimal, tracking-pd or tuned-tracking-pd."""
    from gym_libration.benchmark.policies import policy_prefixes
    from gym_libration.cli.evaluate import SPEC_FORMS

    assert set(SPEC_FORMS) == set(policy_prefixes())
    with pytest.raises(SystemExit):
        main(["evaluate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for prefix in policy_prefixes():
        assert f"| {prefix}" in text or f"{prefix} |" in text, prefix
    assert "4 to 8 minutes" in text  # --policy optimal solves what is not cached


def _value_options():
    """(command, option, a value it parses) for every value-taking option of every command."""
    import argparse

    from gym_libration.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        for a in p._actions:
            if (a.option_strings and a.nargs is None and not isinstance(a, argparse._AppendAction)
                    and (a.choices or a.default not in (None, argparse.SUPPRESS))):
                yield name, a.option_strings[-1], str(a.choices[0] if a.choices else a.default)


@pytest.mark.parametrize("command,option,value", list(_value_options()))
def test_an_option_given_twice_is_refused_by_name(command, option, value, capsys):
    """argparse keeps the last of a repeated option and drops the first without a word; every
    command refuses it instead, naming the option, before any work."""
    with pytest.raises(SystemExit) as exc:
        main([command, option, value, option, value])
    assert exc.value.code == 2
    assert f"{option} is given twice" in capsys.readouterr().err


def test_repeatable_options_and_repeated_flags_still_parse():
    from gym_libration.cli import build_parser

    args = build_parser().parse_args(["demo", "--out", "x", "--policy", "tuned-pd", "--policy",
                                      "none", "--no-agents", "--no-agents"])
    assert args.policy == ["tuned-pd", "none"] and args.no_agents is True
    assert len(list(_value_options())) > 20  # the refusal above covers the commands' options


def test_every_command_line_of_the_project_parses_through_parse_once():
    """One rule for repeated options everywhere: the scripts and the agents' commands parse
    with :func:`gym_libration.inputs.parse_once`, never argparse's ``parse_args`` directly."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    direct = [str(f.relative_to(root)) for d in ("scripts", "agents", "gym_libration")
              for f in sorted((root / d).rglob("*.py"))
              if ".parse_args(" in f.read_text() and f != root / "gym_libration" / "inputs.py"]
    assert direct == []


@pytest.mark.parametrize("module,argv,option", [
    ("agents.zoo.ship", ["--json", "a.json", "--json", "b.json", "run"], "--json"),
    ("agents.common.fold", ["run", "--out", "a", "--out", "b"], "--out"),
])
def test_the_agents_commands_refuse_an_option_given_twice(module, argv, option, capsys):
    import importlib

    with pytest.raises(SystemExit) as exc:
        importlib.import_module(module).main(argv)
    assert exc.value.code == 2 and f"{option} is given twice" in capsys.readouterr().err
