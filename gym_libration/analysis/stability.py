"""Stability in the large (Figs. 3 and 7): the impulsive disturbances a satellite survives.

A satellite at ``ψ0 = φ0 = 0`` at true anomaly ``θ0`` (perigee by default) receives an
impulse ``(ψ0', φ0')`` [rad per rad of true anomaly]. The disturbance is *stable* when the
motion does not tumble (``|ψ|`` and ``|φ|`` stay below ``π/2``) over ``orbits`` orbits
(default 20; the paper used 15–20).

:func:`stability_map` computes

1. a grid of disturbances in **one** batched propagation (:func:`gym_libration.simulate`
   with ``store_history=False``); the equations are invariant under ``φ → −φ``
   (Eqs. 5, 21), so only the rows with ``φ0' ≥ 0`` are propagated and mirrored;
2. the boundary of the region around the origin, refined along rays from the origin by
   bisection (the paper's secant search), every bisection level one batched propagation
   over all rays;
3. the region's area, the stable fraction of the grid, and the extreme stable ``ψ0'``
   (positive and negative) on the ``φ0' = 0`` axis and ``φ0'`` on the ``ψ0' = 0`` axis.

:func:`sweep` runs many ``(K, e, B_fp)`` maps as independent tasks through an executor:
local processes by default, or Ray (``backend="ray"``, the ``ray`` extra).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..checks import check_number
from ..params import LibrationParams
from ..propagate import simulate

#: Default disturbance ranges [rad/rad] and grid (ψ0' points, φ0' points) of a map.
DPSI_RANGE = (-2.5, 2.5)
DPHI_RANGE = (-2.5, 2.5)
GRID = (201, 101)
#: Backends of :func:`sweep`.
BACKENDS = ("process", "ray", "serial")
#: Seed of the member shuffle that balances the parallel batch (results do not depend on it).
SHUFFLE_SEED = 20240613

Progress = Callable[[int], None]


@dataclass
class StabilityMap:
    """Result of :func:`stability_map`.

    :ivar params: the satellite/orbit parameters.
    :ivar orbits: horizon [orbits].
    :ivar dpsi: grid of ``ψ0'`` (nx,) [rad/rad]. :ivar dphi: grid of ``φ0'`` (ny,) [rad/rad].
    :ivar mask: stable disturbances, shape (ny, nx), ``mask[j, i]`` for ``(dpsi[i], dphi[j])``.
    :ivar ray_angles: ray directions in the ``(ψ0', φ0')`` plane (R,) [rad], from the
        ``+ψ0'`` axis, covering ``[0, 2π)``; the rays start at ``(center, 0)``.
    :ivar ray_radius: first unstable radius along each ray after bisection (R,) [rad/rad].
    :ivar boundary: closed polyline ``(R+1, 2)`` of ``(ψ0', φ0')`` on the refined boundary.
    :ivar area: area enclosed by ``boundary`` [(rad/rad)²]: the whole stable region, both
        signs of ``φ0'`` (the map is symmetric in ``φ0' → −φ0'``; the rays reach the largest
        ``|φ0'|`` of ``dphi_range``), also when ``dphi_range`` holds one sign only.
    :ivar area_grid: stable grid cells times the cell area [(rad/rad)²] (counts islands too;
        the grid's ``φ0'`` range only).
    :ivar stable_fraction: fraction of the grid that is stable [-].
    :ivar max_dpsi_pos: largest stable ``ψ0'`` with ``φ0' = 0`` [rad/rad] (the positive end of
        the stable interval of the ``φ0' = 0`` axis that holds ``center``).
    :ivar max_dpsi_neg: the negative end of that interval [rad/rad] (≤ 0 when the origin is
        stable).
    :ivar max_dphi: largest stable ``φ0'`` along ``ψ0' = center`` [rad/rad] (the ``ψ0' = 0``
        axis when the origin is stable).
    :ivar center: where the rays start on the ``φ0' = 0`` axis [rad/rad]: 0 when the
        undisturbed motion is stable, else the middle of the longest stable run of the axis;
        NaN (and every extreme NaN, area 0) when no disturbance on the axis is stable.
    :ivar touches_edge: the stable set reaches the edge of the grid (ranges too small).
    """

    params: LibrationParams
    orbits: float
    dpsi: np.ndarray
    dphi: np.ndarray
    mask: np.ndarray
    ray_angles: np.ndarray
    ray_radius: np.ndarray
    boundary: np.ndarray
    area: float
    area_grid: float
    stable_fraction: float
    max_dpsi_pos: float
    max_dpsi_neg: float
    max_dphi: float
    center: float
    touches_edge: bool
    settings: dict = field(default_factory=dict)
    #: Rays whose boundary the grid does not resolve: the stable run along the ray spans
    #: fewer than 2 grid cells, or the refined boundary lies more than 2 cells from the
    #: grid's estimate. Nonzero: the grid is too coarse (``mask``, ``stable_fraction`` and
    #: ``area_grid`` are not to be trusted; the ray values are refined by propagation).
    unresolved_rays: int = 0

    def summary(self) -> dict[str, Any]:
        """JSON-serialisable scalars (the ``--json`` output of ``libration stability-map``);
        NaN becomes ``None``."""
        def num(v: float) -> float | None:
            return None if math.isnan(v) else float(v)

        return {
            "K": self.params.K, "e": self.params.e, "B_fp": self.params.B_fp,
            "orbits": self.orbits, "area": self.area, "area_grid": self.area_grid,
            "stable_fraction": self.stable_fraction, "max_dpsi_pos": num(self.max_dpsi_pos),
            "max_dpsi_neg": num(self.max_dpsi_neg), "max_dphi": num(self.max_dphi),
            "center": num(self.center),
            "touches_edge": self.touches_edge, "unresolved_rays": self.unresolved_rays,
            "grid_resolves_boundary": self.unresolved_rays == 0,
            "grid": [self.dpsi.size, self.dphi.size],
            "dpsi_range": [float(self.dpsi[0]), float(self.dpsi[-1])],
            "dphi_range": [float(self.dphi[0]), float(self.dphi[-1])], **self.settings,
        }

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays of the map (what ``--npz`` writes)."""
        return {"dpsi": self.dpsi, "dphi": self.dphi, "mask": self.mask,
                "ray_angles": self.ray_angles, "ray_radius": self.ray_radius,
                "boundary": self.boundary}


def _check_range(name: str, rng: Sequence[float]) -> tuple[float, float]:
    if len(rng) != 2:
        raise ValueError(f"{name} must be two numbers LO HI, got {rng!r}")
    lo, hi = float(rng[0]), float(rng[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= 0.0 <= hi and lo < hi):
        raise ValueError(f"{name}=({lo!r}, {hi!r}) must be finite with LO <= 0 <= HI and "
                         f"LO < HI (the boundary is traced along rays from the origin)")
    return lo, hi


def _check_settings(orbits: float, grid: Sequence[int], n_rays: int, tol: float
                    ) -> tuple[float, int, int, int, float]:
    orbits = check_number("orbits", orbits, 0.0, 1e4, lo_open=True)
    if len(grid) != 2 or any(int(g) != g or not 3 <= int(g) <= 4001 for g in grid):
        raise ValueError(f"grid must be two integers in [3, 4001] (dpsi points, dphi points), "
                         f"got {grid!r}")
    if int(n_rays) != n_rays or n_rays < 4 or n_rays % 4 or n_rays > 100000:
        raise ValueError(f"n_rays={n_rays!r} must be a multiple of 4 in [4, 100000]")
    tol = check_number("tol", tol, 0.0, 1.0, lo_open=True, hi_open=True)
    return orbits, int(grid[0]), int(grid[1]), int(n_rays), tol


def stable_disturbances(params: LibrationParams, dpsi0: np.ndarray, dphi0: np.ndarray,
                        orbits: float = 20.0, theta0: float = 0.0, step_deg: float = 3.0,
                        method: str = "rk4", shuffle: bool = True) -> np.ndarray:
    """Whether each impulse ``(ψ0', φ0')`` from ``ψ0 = φ0 = 0`` at ``θ0`` survives ``orbits``.

    One batched propagation of all members (no history kept). Members are shuffled with a
    fixed seed before the call so that the expensive (long-lived) ones spread over the
    parallel workers; the result is returned in the input order.

    :param dpsi0: pitch impulses [rad/rad]. :param dphi0: roll impulses [rad/rad] (same shape).
    :returns: boolean array, ``True`` where the motion did not tumble.
    """
    a = np.asarray(dpsi0, dtype=float)
    b = np.asarray(dphi0, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"dpsi0 and dphi0 must have the same shape, got {a.shape} and {b.shape}")
    n = a.size
    if n == 0:
        return np.zeros(a.shape, dtype=bool)
    x0 = np.zeros((n, 4))
    x0[:, 1] = a.ravel()
    x0[:, 3] = b.ravel()
    order = np.random.default_rng(SHUFFLE_SEED).permutation(n) if shuffle else np.arange(n)
    traj = simulate(params, x0[order], orbits, theta0=theta0, step_deg=step_deg, method=method,
                    store_history=False)
    out = np.empty(n, dtype=bool)
    out[order] = ~np.asarray(traj.tumbled, dtype=bool)
    return out.reshape(a.shape)


class _Lookup:
    """Nearest-cell lookup of the stable set on a grid of ``ψ0'`` (uniform) and ``|φ0'|``
    (sorted, possibly non-uniform) values; outside the grid counts as unstable."""

    def __init__(self, dpsi: np.ndarray, rows: np.ndarray, mask: np.ndarray) -> None:
        self.x0, self.dx, self.nx = dpsi[0], dpsi[1] - dpsi[0], dpsi.size
        self.rows = rows
        self.mids = 0.5 * (rows[1:] + rows[:-1])
        self.ytop = rows[-1] + (0.5 * (rows[-1] - rows[-2]) if rows.size > 1 else 0.0)
        self.mask = mask

    def __call__(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        i = np.rint((x - self.x0) / self.dx).astype(int)
        j = np.searchsorted(self.mids, y)
        inside = (i >= 0) & (i < self.nx) & (y <= self.ytop)
        out = np.zeros(x.shape, dtype=bool)
        out[inside] = self.mask[j[inside], i[inside]]
        return out


def _ray_limits(angles: np.ndarray, dpsi_rng: tuple[float, float],
                dphi_rng: tuple[float, float]) -> np.ndarray:
    """Radius at which each ray from the origin leaves the grid rectangle (0 if the origin
    is outside it)."""
    c, s = np.cos(angles), np.sin(angles)
    big = np.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        rx = np.where(c > 1e-15, dpsi_rng[1] / c, np.where(c < -1e-15, dpsi_rng[0] / c, big))
        ry = np.where(s > 1e-15, dphi_rng[1] / s, np.where(s < -1e-15, dphi_rng[0] / s, big))
    return np.maximum(np.minimum(rx, ry), 0.0)


def _refine_rays(center: float, angles: np.ndarray, rmax: np.ndarray, lookup: _Lookup,
                 delta: float, tol: float, run: Callable,
                 moved: np.ndarray | None = None) -> np.ndarray:
    """First unstable radius along each ray from ``(center, 0)``: bracket from the grid,
    check the bracket ends by propagation (moving them by ``delta``, then 2, 4, ... times
    ``delta`` until they hold, so that a grid far too coarse still brackets the boundary),
    then bisect to ``tol``.

    ``run(dpsi, dphi) -> stable`` is one batched propagation; ``center`` must be stable. A
    ray stable up to the grid edge gets ``rmax``. ``moved`` (R,), when given, receives how
    far each bracket moved from the grid's estimate [rad/rad].
    """
    c, s = np.cos(angles), np.sin(angles)
    nsamp = int(np.ceil(rmax.max() / delta)) + 1
    r = np.arange(nsamp) * delta
    stab = lookup(center + r[None, :] * c[:, None], r[None, :] * s[:, None]) & (
        r[None, :] <= rmax[:, None])
    stab[:, 0] = True  # the centre is stable (checked by the caller)
    first_bad = np.where(~stab.all(axis=1), np.argmax(~stab, axis=1), nsamp)
    hi = np.minimum(first_bad * delta, rmax)
    lo = np.maximum(hi - delta, 0.0)
    hi_grid = hi.copy()
    step = np.full(angles.size, delta)  # doubles at every move of a bracket

    def run_r(rr: np.ndarray, aa: np.ndarray) -> np.ndarray:
        return run(center + rr * np.cos(aa), rr * np.sin(aa))
    # Make every bracket valid: lo stable, hi unstable (or at the edge).
    lo_ok = np.zeros(angles.size, dtype=bool)
    hi_ok = hi >= rmax
    for _ in range(64):
        il, ih = np.flatnonzero(~lo_ok), np.flatnonzero(~hi_ok)
        if il.size == 0 and ih.size == 0:
            break
        rr = np.concatenate([lo[il], hi[ih]])
        aa = np.concatenate([angles[il], angles[ih]])
        st = run_r(rr, aa)
        st_lo, st_hi = st[:il.size], st[il.size:]
        inward = il[~(st_lo | (lo[il] <= 0.0))]  # lo tumbles: the boundary is nearer
        lo_ok[il] = True
        hi[inward] = lo[inward]
        hi_ok[inward] = True
        lo[inward] = np.maximum(lo[inward] - step[inward], 0.0)
        step[inward] *= 2.0
        lo_ok[inward] = lo[inward] <= 0.0
        keep = ~np.isin(ih, inward)
        ih, st_hi = ih[keep], st_hi[keep]
        hi_ok[ih[~st_hi]] = True
        fwd = ih[st_hi]  # hi is stable: the boundary is further out
        lo[fwd] = hi[fwd]
        lo_ok[fwd] = True
        hi[fwd] = np.minimum(hi[fwd] + step[fwd], rmax[fwd])
        step[fwd] *= 2.0
        hi_ok[fwd] = hi[fwd] >= rmax[fwd]
    open_ = hi >= rmax  # stable up to the edge: nothing to bisect
    idx = np.flatnonzero(~open_ & (hi > lo))
    width = float(np.max(hi[idx] - lo[idx])) if idx.size else 0.0
    n_bis = max(0, int(np.ceil(np.log2(max(width, delta) / tol))))
    for _ in range(n_bis):
        if idx.size == 0:
            break
        mid = 0.5 * (lo[idx] + hi[idx])
        st = run_r(mid, angles[idx])
        lo[idx[st]] = mid[st]
        hi[idx[~st]] = mid[~st]
    out = np.where(open_, rmax, 0.5 * (lo + hi))
    if moved is not None:
        moved[:] = np.abs(out - hi_grid)
    return out


def stability_map(params: LibrationParams, orbits: float = 20.0, grid: Sequence[int] = GRID,
                  dpsi_range: Sequence[float] = DPSI_RANGE,
                  dphi_range: Sequence[float] = DPHI_RANGE, n_rays: int = 360,
                  tol: float = 1e-3, theta0: float = 0.0, step_deg: float = 3.0,
                  method: str = "rk4", progress: Progress | None = None) -> StabilityMap:
    """Map of the impulsive disturbances ``(ψ0', φ0')`` that do not tumble (Figs. 3, 7).

    :param params: satellite and orbit (``K``, ``e``, ``B_fp`` ...).
    :param orbits: horizon [orbits]; default 20.
    :param grid: number of ``ψ0'`` and ``φ0'`` grid points (the paper's Fig. 3 set uses
        201 × 101 here).
    :param dpsi_range: ``ψ0'`` range ``(LO, HI)`` [rad/rad].
    :param dphi_range: ``φ0'`` range ``(LO, HI)`` [rad/rad]; only ``|φ0'|`` is propagated.
    :param n_rays: rays from the origin for the boundary (multiple of 4, so that the
        ``±ψ0'`` and ``±φ0'`` axes are rays); by symmetry only the ``φ0' ≥ 0`` half is
        propagated.
    :param tol: bisection tolerance on the boundary radius [rad/rad].
    :param theta0: true anomaly of the impulse [rad]; default 0 (perigee).
    :param step_deg: integration step [deg]; default 3° (the paper's).
    :param method: ``"rk4"`` or ``"abm4"``.
    :param progress: called with the number of trajectories finished after each batch.
    """
    if not isinstance(params, LibrationParams):
        raise TypeError(f"params must be LibrationParams, got {type(params).__name__}")
    orbits, nx, ny, n_rays, tol = _check_settings(orbits, grid, n_rays, tol)
    xr = _check_range("dpsi_range", dpsi_range)
    yr = _check_range("dphi_range", dphi_range)
    dpsi = np.linspace(xr[0], xr[1], nx)
    dphi = np.linspace(yr[0], yr[1], ny)

    def run(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        out = stable_disturbances(params, a, np.abs(b), orbits, theta0, step_deg, method)
        if progress is not None:
            progress(a.size)
        return out

    # 1. grid: propagate the distinct |φ0'| rows only (φ → −φ symmetry), plus the φ0' = 0 axis.
    key = np.round(np.abs(dphi), 12)
    rows, inverse = np.unique(np.concatenate([key, [0.0]]), return_inverse=True)
    A, B = np.meshgrid(dpsi, rows)
    mask_rows = run(A.ravel(), B.ravel()).reshape(rows.size, nx)
    mask = mask_rows[inverse[:-1]]

    # 2. boundary along rays of the upper half plane from a stable centre on the φ0' = 0
    #    axis (the origin when it is stable), mirrored.
    half = n_rays // 2
    up = np.linspace(0.0, math.pi, half + 1)
    center = _ray_center(dpsi, mask_rows[0], run)
    unresolved = 0
    if center is None:  # nothing on the φ0' = 0 axis survives
        radius = np.zeros(n_rays)
        r_up = np.full(half + 1, np.nan)
        cx = math.nan
    else:
        cx = center
        rmax_up = _ray_limits(up, (xr[0] - cx, xr[1] - cx), (0.0, float(rows[-1])))
        delta = 0.5 * min(dpsi[1] - dpsi[0], dphi[1] - dphi[0])
        moved = np.zeros(up.size)
        r_up = _refine_rays(cx, up, rmax_up, _Lookup(dpsi, rows, mask_rows), delta, tol, run,
                            moved)
        radius = np.concatenate([r_up, r_up[-2:0:-1]])
        # the grid cell seen along each ray [rad/rad]
        cell_r = (np.abs(np.cos(up)) * (dpsi[1] - dpsi[0])
                  + np.abs(np.sin(up)) * (dphi[1] - dphi[0] if dphi.size > 1 else 0.0))
        unresolved = int(np.sum((r_up < 2.0 * cell_r) | (moved > 2.0 * cell_r)))
    angles = np.concatenate([up, 2.0 * math.pi - up[-2:0:-1]])
    boundary = np.column_stack([(0.0 if center is None else cx) + radius * np.cos(angles),
                                radius * np.sin(angles)])
    boundary = np.vstack([boundary, boundary[:1]])
    area = 0.5 * abs(float(np.sum(radius * np.roll(radius, -1)))) * math.sin(2 * math.pi / n_rays)

    cell = (dpsi[1] - dpsi[0]) * (dphi[1] - dphi[0])
    edge = bool(mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
    return StabilityMap(
        params=params, orbits=orbits, dpsi=dpsi, dphi=dphi, mask=mask, ray_angles=angles,
        ray_radius=radius, boundary=boundary, area=area, area_grid=float(mask.sum() * cell),
        stable_fraction=float(mask.mean()), max_dpsi_pos=float(cx + r_up[0]),
        max_dpsi_neg=float(cx - r_up[half]), max_dphi=float(r_up[half // 2]), center=cx,
        touches_edge=edge, unresolved_rays=unresolved,
        settings={"n_rays": n_rays, "tol": tol, "theta0": theta0, "step_deg": step_deg,
                  "method": method})


def _ray_center(dpsi: np.ndarray, axis_stable: np.ndarray, run: Callable) -> float | None:
    """Centre of the rays on the ``φ0' = 0`` axis [rad/rad]: the origin if it is stable, else
    the middle grid point of the longest stable run of the axis; ``None`` if none is stable."""
    if run(np.zeros(1), np.zeros(1))[0]:
        return 0.0
    if not axis_stable.any():
        return None
    padded = np.concatenate([[False], axis_stable, [False]]).astype(int)
    starts = np.flatnonzero(np.diff(padded) == 1)
    ends = np.flatnonzero(np.diff(padded) == -1)
    k = int(np.argmax(ends - starts))
    return float(dpsi[(starts[k] + ends[k] - 1) // 2])


def expected_work(grid: Sequence[int] = GRID, dphi_range: Sequence[float] = DPHI_RANGE,
                  n_rays: int = 360) -> int:
    """Rough number of trajectories of one map (for progress bars) [-]; ValueError on the
    settings :func:`stability_map` rejects, so a bar never starts on bad input."""
    _check_settings(1.0, grid, n_rays, 0.5)
    lo, hi = _check_range("dphi_range", dphi_range)
    dphi = np.linspace(lo, hi, int(grid[1]))
    rows = np.unique(np.round(np.abs(dphi), 12)).size
    return int(grid[0]) * rows + (n_rays // 2 + 1) * 12


# -- sweeps -------------------------------------------------------------------------------------

def _init_worker(threads: int) -> None:
    """Process-pool initialiser: one numba thread per worker (the pool is the parallelism)."""
    import numba

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _map_task(params: LibrationParams, kwargs: dict) -> StabilityMap:
    return stability_map(params, **kwargs)


def _ray_task(params: LibrationParams, kwargs: dict, threads: int) -> StabilityMap:
    _init_worker(threads)
    return stability_map(params, **kwargs)


def sweep(param_sets: Sequence[LibrationParams], backend: str = "process",
          workers: int | None = None, progress: Callable[[StabilityMap], None] | None = None,
          ray_address: str | None = None, **map_kwargs: Any) -> list[StabilityMap]:
    """Stability maps of many parameter sets, each an independent task of an executor.

    :param param_sets: the ``(K, e, B_fp, ...)`` sets, one map each.
    :param backend: ``"process"`` (a local :class:`concurrent.futures.ProcessPoolExecutor`,
        default), ``"ray"`` (Ray tasks; connects to ``ray_address`` or starts a local
        instance; needs the ``ray`` extra) or ``"serial"`` (in this process, numba threads).
    :param workers: processes / Ray CPUs; default the machine's CPU count.
    :param progress: called with each finished map (in completion order).
    :param map_kwargs: passed to :func:`stability_map` (``orbits``, ``grid``, ...).
    :returns: the maps in the order of ``param_sets``.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    sets = list(param_sets)
    for q in sets:
        if not isinstance(q, LibrationParams):
            raise TypeError(f"param_sets must hold LibrationParams, got {type(q).__name__}")
    ncpu = os.cpu_count() or 1
    workers = ncpu if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers={workers!r} must be at least 1")
    map_kwargs.pop("progress", None)
    results: list[StabilityMap | None] = [None] * len(sets)
    if backend == "serial" or len(sets) <= 1:
        for i, q in enumerate(sets):
            results[i] = stability_map(q, **map_kwargs)
            if progress is not None:
                progress(results[i])
        return results  # type: ignore[return-value]
    threads = max(1, ncpu // workers)
    if backend == "process":
        import multiprocessing as mp

        with ProcessPoolExecutor(max_workers=min(workers, len(sets)),
                                 mp_context=mp.get_context("spawn"),
                                 initializer=_init_worker, initargs=(threads,)) as ex:
            futs = {ex.submit(_map_task, q, map_kwargs): i for i, q in enumerate(sets)}
            for f in as_completed(futs):
                results[futs[f]] = f.result()
                if progress is not None:
                    progress(results[futs[f]])
        return results  # type: ignore[return-value]
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("backend='ray' needs ray: pip install 'gym-libration[ray]'") from exc
    started = False
    if not ray.is_initialized():
        ray.init(address=ray_address, num_cpus=None if ray_address else workers,
                 include_dashboard=False, log_to_driver=False)
        started = True
    try:
        task = ray.remote(num_cpus=1)(_ray_task)
        refs = {task.remote(q, map_kwargs, threads): i for i, q in enumerate(sets)}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                results[refs[ref]] = ray.get(ref)
                if progress is not None:
                    progress(results[refs[ref]])
    finally:
        if started:
            ray.shutdown()
    return results  # type: ignore[return-value]


def fig3_param_sets(K_values: Sequence[float] = (1.0, 0.75, 0.5, 0.25),
                    e_values: Sequence[float] = (0.0, 0.05, 0.1, 0.15, 0.2),
                    B_fp: float = 0.0) -> list[LibrationParams]:
    """The paper's Fig. 3 set: every ``(K, e)`` pair, no atmosphere."""
    return [LibrationParams(K=k, e=e, B_fp=B_fp) for k in K_values for e in e_values]
