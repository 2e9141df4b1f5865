"""Stability in the large (Figs. 3, 7): exact planar bound, symmetry, trends, executors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gym_libration import LibrationParams
from gym_libration.analysis.stability import stability_map, stable_disturbances, sweep
from gym_libration.cli import main

SMALL = {"orbits": 5, "grid": (21, 11), "n_rays": 40}


@pytest.mark.parametrize("K", [1.0, 0.5])
def test_planar_bound_is_sqrt_3K_after_refinement(K: float) -> None:
    # Circular orbit, no atmosphere, φ0' = 0: ψ'' + 3K sψ cψ = 0 tumbles iff |ψ0'| > √(3K).
    m = stability_map(LibrationParams(K=K), **SMALL, tol=1e-4)
    spacing = m.dpsi[1] - m.dpsi[0]
    bound = math.sqrt(3 * K)
    # The grid alone only knows the bound to a cell; the bisection must do much better.
    assert abs(m.max_dpsi_pos - bound) < 0.02 * spacing
    assert abs(m.max_dpsi_neg + bound) < 0.02 * spacing
    assert m.center == 0.0


def test_map_is_symmetric_in_dphi() -> None:
    # Only |φ0'| is propagated; check the mirrored half by propagating it explicitly.
    p = LibrationParams(K=1.0, e=0.1)
    m = stability_map(p, **SMALL)
    lower = m.dphi < 0
    A, B = np.meshgrid(m.dpsi, m.dphi[lower])
    direct = stable_disturbances(p, A, B, orbits=SMALL["orbits"])
    np.testing.assert_array_equal(direct, m.mask[lower])
    np.testing.assert_array_equal(m.mask, m.mask[::-1])
    # The boundary polyline is mirror-symmetric too.
    np.testing.assert_allclose(m.ray_radius[1:], m.ray_radius[1:][::-1])


def test_area_of_a_one_sign_dphi_range_is_the_whole_region() -> None:
    """``area`` is the whole stable region by the φ0' → −φ0' symmetry, also for a one-sign
    ``dphi_range`` (the sweep of 0.5.6 found it reported as if of the range), while
    ``area_grid`` covers the grid's range only."""
    from gym_libration.analysis.stability import DPHI_RANGE

    p = LibrationParams(K=1.0, e=0.1)
    hi = max(abs(x) for x in DPHI_RANGE)
    whole = stability_map(p, **{**SMALL, "grid": (21, 21)}, dphi_range=(-hi, hi))
    upper = stability_map(p, **SMALL, dphi_range=(0.0, hi))
    assert upper.area == pytest.approx(whole.area, rel=1e-3)
    assert upper.area_grid == pytest.approx(0.5 * whole.area_grid, rel=0.25)
    assert upper.area_grid < 0.8 * upper.area


@pytest.mark.slow
def test_area_shrinks_with_eccentricity_for_K1() -> None:
    maps = sweep([LibrationParams(K=1.0, e=e) for e in (0.0, 0.05, 0.1)], backend="serial",
                 orbits=10, grid=(41, 21), n_rays=40)
    areas = [m.area for m in maps]
    assert areas[0] > areas[1] > areas[2] > 0
    fractions = [m.stable_fraction for m in maps]
    assert fractions[0] > fractions[1] > fractions[2]


def test_unstable_origin_moves_the_ray_centre() -> None:
    # K = 0.5, e = 0.1: the undisturbed satellite tumbles (forced planar motion), but a
    # negative pitch impulse survives; rays start inside that stable set.
    m = stability_map(LibrationParams(K=0.5, e=0.1), **SMALL)
    assert not stable_disturbances(m.params, np.zeros(1), np.zeros(1), orbits=5)[0]
    assert m.center < 0
    assert stable_disturbances(m.params, np.array([m.center]), np.zeros(1), orbits=5)[0]
    assert m.max_dpsi_neg < m.center < m.max_dpsi_pos


def _masks(maps: list) -> list[np.ndarray]:
    return [m.mask for m in maps]


@pytest.mark.slow
@pytest.mark.parametrize("backend,K2", [("process", 0.75), ("ray", 0.5)])
def test_parallel_sweep_matches_serial(backend: str, K2: float) -> None:
    if backend == "ray":
        pytest.importorskip("ray")
    sets = [LibrationParams(K=1.0, e=0.05), LibrationParams(K=K2, e=0.0)]
    kw = {"orbits": 3, "grid": (15, 9), "n_rays": 16}
    serial = sweep(sets, backend="serial", **kw)
    par = sweep(sets, backend=backend, workers=2, **kw)
    for a, b in zip(serial, par):
        np.testing.assert_array_equal(a.mask, b.mask)
        assert a.area == pytest.approx(b.area)
        assert a.max_dphi == pytest.approx(b.max_dphi)
        assert a.params == b.params


def test_bad_settings_raise_value_error() -> None:
    p = LibrationParams()
    with pytest.raises(ValueError, match="grid"):
        stability_map(p, grid=(2, 5))
    with pytest.raises(ValueError, match="dpsi_range"):
        stability_map(p, dpsi_range=(0.5, 2.0))
    with pytest.raises(ValueError, match="n_rays"):
        stability_map(p, n_rays=10)
    with pytest.raises(ValueError, match="backend"):
        sweep([p], backend="dask")


def test_cli_json_has_the_contract_keys(capsys: pytest.CaptureFixture, tmp_path) -> None:
    npz = tmp_path / "m.npz"
    rc = main(["stability-map", "--K", "1", "--e", "0", "--orbits", "3", "--grid", "11", "7",
               "--rays", "16", "--json", "--no-progress", "--npz", str(npz)])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("area", "stable_fraction", "max_dpsi_pos", "max_dpsi_neg", "max_dphi"):
        assert key in out
    assert out["max_dpsi_pos"] == pytest.approx(math.sqrt(3), abs=0.01)
    assert np.load(npz)["mask"].shape == (1, 7, 11)
    assert main(["stability-map", "--grid", "2", "--json", "--no-progress"]) == 2


def test_coarse_grid_is_refined_and_flagged(capsys: pytest.CaptureFixture) -> None:
    # 11 points over [-1000, 1000]: one grid cell (200) holds the whole stable interval (1.73)
    rc = main(["stability-map", "--grid", "11", "--dpsi-range", "-1000", "1000", "--orbits", "1",
               "--json", "--no-progress"])
    assert rc == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["max_dpsi_pos"] == pytest.approx(math.sqrt(3), abs=0.01)  # was 67.5
    assert out["grid_resolves_boundary"] is False and out["unresolved_rays"] > 0
    assert "too coarse to resolve the boundary" in cap.err
    assert main(["stability-map", "--grid", "41", "--orbits", "2", "--rays", "16", "--json",
                 "--no-progress"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["grid_resolves_boundary"] is True and "coarse" not in cap.err


def test_output_paths_checked_before_work_and_reported(capsys: pytest.CaptureFixture,
                                                       tmp_path) -> None:
    base = ["stability-map", "--grid", "11", "7", "--orbits", "1", "--rays", "8", "--no-progress"]
    for opt in ("--png", "--npz"):
        assert main([*base, opt, str(tmp_path)]) == 2  # a directory
        assert "is a directory" in capsys.readouterr().err
        assert main([*base, opt, str(tmp_path / "missing" / "m")]) == 2
        assert "does not exist" in capsys.readouterr().err
    assert main([*base, "--png", str(tmp_path / "m.xyz")]) == 2
    assert "unknown file format 'xyz'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # nothing written
    assert main([*base, "--png", str(tmp_path / "m"), "--npz", str(tmp_path / "m")]) == 0
    out = capsys.readouterr().out
    assert f"wrote {tmp_path / 'm.npz'}" in out and f"wrote {tmp_path / 'm.png'}" in out
    assert (tmp_path / "m.png").is_file() and (tmp_path / "m.npz").is_file()
