"""``libration simulate``: the JSON contract, the CSV, and one-line errors on bad arguments."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from gym_libration.cli import main

KEYS = {"tumbled", "tumble_orbit", "tumble_axis", "tumble_sign", "max_abs_psi", "max_abs_phi",
        "final_state", "jacobi_drift"}


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_json_contract_uncontrolled_circular(capsys):
    out = _json(capsys, ["simulate", "--K", "1", "--dpsi0", "0.3", "--dphi0", "0.2",
                         "--orbits", "5", "--step-deg", "1", "--json"])
    assert KEYS <= set(out)
    assert out["tumbled"] is False and out["tumble_orbit"] is None
    assert out["tumble_axis"] is None and out["tumble_sign"] is None
    assert len(out["final_state"]) == 4
    assert 0 <= out["jacobi_drift"] < 1e-8


def test_json_tumble_record(capsys):
    out = _json(capsys, ["simulate", "--K", "1", "--dpsi0", "-1.8", "--orbits", "3", "--json"])
    assert out["tumbled"] is True and out["tumble_axis"] == "pitch" and out["tumble_sign"] == -1
    assert 0 < out["tumble_orbit"] < 1 and out["max_abs_psi"] > math.pi / 2


def test_json_controlled_has_no_jacobi(capsys):
    out = _json(capsys, ["simulate", "--K", "0.9", "--e", "0.05", "--Bfp", "0.1",
                         "--controller", "pd", "--kp1", "1", "--kd1", "2", "--psi0", "equilibrium",
                         "--dpsi0", "1", "--dphi0", "1", "--orbits", "4", "--method", "abm4",
                         "--json"])
    assert out["jacobi_drift"] is None and out["tumbled"] is False
    assert max(abs(v) for v in out["final_state"]) < 0.2


def test_csv_columns(tmp_path, capsys):
    f = tmp_path / "t.csv"
    assert main(["simulate", "--controller", "proportional", "--mu1", "1", "--mu2", "1",
                 "--dpsi0", "0.5", "--orbits", "1", "--csv", str(f)]) == 0
    data = np.genfromtxt(f, delimiter=",", names=True)
    assert data.dtype.names == ("theta", "psi", "dpsi", "phi", "dphi", "u1", "u2")
    assert len(data) == 121
    assert data["u1"][0] == pytest.approx(-0.5)
    assert "no tumble" in capsys.readouterr().out


@pytest.mark.parametrize("argv,fragment", [
    (["--K", "2"], "K=2.0 is outside the allowed range (0, 1]"),
    (["--e", "1.2"], "e=1.2 is outside the allowed range [0, 1)"),
    (["--Bfp", "-1"], "B_fp=-1.0"),
    (["--orbits", "-1"], "orbits=-1.0"),
    (["--step-deg", "0"], "--step-deg=0.0 is outside the allowed range [0.01, 90]"),
    (["--mu1", "nan", "--controller", "proportional"], "mu1=nan"),
])
def test_bad_arguments_exit_nonzero_with_one_line(argv, fragment, capsys):
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err


def test_argparse_errors_and_help_via_console_script():
    bad = subprocess.run([sys.executable, "-m", "gym_libration.cli", "simulate", "--psi0", "x"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "must be a number or 'equilibrium'" in bad.stderr
    bad = subprocess.run([sys.executable, "-m", "gym_libration.cli", "simulate", "--method",
                          "euler"], capture_output=True, text=True)
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
    ok = subprocess.run([sys.executable, "-m", "gym_libration.cli", "--help"],
                        capture_output=True, text=True)
    assert ok.returncode == 0 and "simulate" in ok.stdout


@pytest.mark.parametrize("argv,fragment", [
    (["--dpsi0", "1e100"], "dpsi0=1e+100 is outside the allowed range [-10000, 10000]"),
    (["--dpsi0", "1e300"], "dpsi0=1e+300 is outside the allowed range [-10000, 10000]"),
    (["--phi0", "1e17"], "phi0=1e+17 is outside the allowed range [-6.28319, 6.28319]"),
    (["--theta0", "1e17"], "theta0=1e+17 is outside the allowed range [-1e+06, 1e+06]"),
    (["--step-deg", "1e-9"], "--step-deg=1e-09 is outside the allowed range [0.01, 90]"),
])
def test_meaningless_starts_are_refused_naming_the_range(argv, fragment, capsys):
    """0.4.0 integrated ``--dpsi0 1e300`` into NaN (written as null, printed as nan) and never
    advanced ``--theta0 1e17`` (1e17 + h == 1e17); a start the integration cannot represent
    is refused with its allowed range."""
    assert main(["simulate", *argv, "--orbits", "1", "--json"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("libration simulate: error:") and fragment in err, err


@pytest.mark.parametrize("argv,fragment", [
    (["--mu1", "5"], "--mu1 is a gain of --controller proportional and would be ignored "
                     "with --controller none"),
    (["--controller", "pd", "--mu2", "1"], "--mu2 is a gain of --controller proportional"),
    (["--controller", "proportional", "--kd1", "1"], "--kd1 is a gain of --controller pd"),
    (["--controller", "pd", "--kp1", "-5"], "--kp1=-5.0 is outside the allowed range [0, inf)"),
    (["--controller", "proportional", "--mu1", "-1"], "--mu1=-1.0 is outside the allowed range"),
])
def test_gains_without_their_controller_or_negative_are_errors(argv, fragment, capsys):
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err


def test_csv_output_path_checked_before_work_and_reported(tmp_path, capsys):
    assert main(["simulate", "--orbits", "1", "--csv", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert main(["simulate", "--orbits", "1", "--csv", str(tmp_path / "no" / "t.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "f").write_text("")
    assert main(["simulate", "--orbits", "1", "--csv", str(tmp_path / "f" / "t.csv")]) == 2
    assert "is a file, not a directory" in capsys.readouterr().err
    f = tmp_path / "t.csv"
    assert main(["simulate", "--orbits", "1", "--csv", str(f), "--json"]) == 0
    cap = capsys.readouterr()
    json.loads(cap.out)  # stdout stays one JSON object
    assert f"wrote {f}" in cap.err
    assert main(["simulate", "--orbits", "1", "--csv", str(f)]) == 0
    assert f"wrote {f}" in capsys.readouterr().out


def test_help_shows_defaults_and_the_difference_from_the_env(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--K K inertia parameter, 0 < K <= 1 (default: 1.0)" in text
    assert "(default: 0.0)" in text and "(default: rk4)" in text
    assert "NOT the environment's Libration-v0 (K = 0.9, e = 0.05, B_fp = 0.1" in text


def test_only_validation_errors_are_user_errors(monkeypatch, capsys):
    """A ValueError is a one-line user error (exit 2); a TypeError is a bug and propagates."""
    from gym_libration.cli import simulate as cmd

    def bug(args):
        raise TypeError("unsupported operand")

    monkeypatch.setattr(cmd, "run", bug)
    with pytest.raises(TypeError, match="unsupported operand"):
        main(["simulate", "--orbits", "1"])
    monkeypatch.setattr(cmd, "run", lambda args: (_ for _ in ()).throw(ValueError("K bad")))
    assert main(["simulate", "--orbits", "1"]) == 2
    assert "error: K bad" in capsys.readouterr().err


def test_version_comes_from_the_package_metadata_and_import_leaves_the_environment():
    import re
    from pathlib import Path

    import gym_libration

    text = (Path(__file__).parents[1] / "pyproject.toml").read_text()
    version = re.search(r'(?m)^version = "([^"]+)"', text).group(1)  # tomllib is 3.11+
    assert gym_libration.__version__ == version
    code = ("import os; os.environ.pop('OMP_WAIT_POLICY', None); import gym_libration, "
            "gym_libration.envs.vector; print(os.environ.get('OMP_WAIT_POLICY'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "None"


@pytest.mark.parametrize("argv,steps", [(["--step-deg", "7", "--orbits", "1"], "51.4286"),
                                        (["--orbits", "0.001"], "0.12")])
def test_horizon_that_is_not_whole_steps_is_refused(argv, steps, capsys):
    """0.3.0 stopped at θ = 357° (or ran a whole 3° step) while reporting the span asked for."""
    assert main(["simulate", *argv, "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--orbits=" in err and "--step-deg=" in err and f"({steps} steps)" in err
    out = _json(capsys, ["simulate", "--step-deg", "7.2", "--orbits", "1", "--json"])
    assert out["orbits"] == 1.0  # 50 steps of 7.2°: the span asked for is the span simulated
