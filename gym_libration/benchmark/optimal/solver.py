"""The minimum-time solver of one initial condition (:mod:`gym_libration.benchmark.optimal`):
bisection on the entry sample, warm starts, the classical policies' sequences, replay.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ... import defaults as D
from ...checks import finite_or_none
from ...control import PD, NoControl, Proportional
from ...metrics import RATE_TOL, TOL, damping_metrics
from ...orbit import b_fe_ratio, lift_inverse
from ...params import P_LIFT, LibrationParams
from ...propagate import simulate
from ...reference import samples_per_orbit
from .reference import DEFAULT_PD, HOLDS, SOLVER_PD, default_law, reference_orbit
from .shooting import (
    feasible_path,
    lm_solve,
    shoot,
    track_law,
)

#: Statuses of :class:`OptimalResult`.
STATUSES = ("solved", "tumbling_start", "horizon_too_short", "no_reference", "no_solution")
#: Fraction of the metric band the optimizer aims inside (slack for the replay).
BAND_MARGIN = 0.9
#: Terminal accuracy on the reference, as a fraction of the band.
TERMINAL_TOL = 1e-3
#: The path keeps ``|ψ|, |φ| ≤ π/2 − GUARD`` [rad] (tumbling is ``π/2``).
GUARD = 0.1
#: Initial Levenberg–Marquardt damping of :func:`lm_solve`, relative to ``tr(J Jᵀ)/m`` [-].
LM_LAMBDA0 = 1e-3
#: Trial points per local solve (:func:`lm_solve`) when refining a policy's sequence (full horizon).
REFINE_NFEV = 50
#: Further PD laws whose trajectories warm-start the local solver (several homotopy classes).
EXTRA_WARM = (DEFAULT_PD, PD(kp1=3.0, kd1=3.0, kp2=3.0, kd2=3.0))
#: The names of the classical laws that bound every solve from above (:func:`fallback_laws`;
#: the tracking PD runs on the observation only).
FALLBACK_LAWS = ("tuned-pd", "tuned-proportional", "paper-proportional")
#: Their laws, the 0.3.0 gains (frozen with the solver; see :data:`.reference.SOLVER_PD`).
SOLVER_FALLBACK = (SOLVER_PD, Proportional(mu1=2.336516030382736, mu2=2.6460855426153747),
                   Proportional(mu1=1.0, mu2=1.0))


@dataclass
class OptimalResult:
    """Outcome of :func:`minimum_time` for one initial condition.

    :ivar status: ``"solved"``; ``"tumbling_start"`` (already tumbled, or the tuned PD
        tumbles and no sequence found keeps ``|ψ|, |φ|`` below π/2); ``"horizon_too_short"``
        (no sequence found settles and stays settled for one orbit within the horizon);
        ``"no_reference"`` (``e > 0`` and neither a forced periodic libration nor a limit cycle
        of the hold PD exists to settle on); ``"no_solution"`` (the replay of the optimizer's
        sequence did not settle: a solver failure, reported rather than hidden).
    :ivar message: one line saying why.
    :ivar damping_time_orbits: the optimizer's minimum time: first sample of the band
        ``s h / 2π`` [orbits] (``None`` unless solved).
    :ivar replayed_damping_time_orbits: damping time of the replayed sequence with the
        project's metric [orbits]: the reported bound (``None`` when not settled).
    :ivar entry_step: ``s``, first control interval inside the band.
    :ivar deflections: the optimal sequence (N, 2) ``[a1, a2]`` [-] over the control grid.
    :ivar hold: law after the sequence (``"none"`` or ``"pd"``); ``"pd"`` also when ``"none"``
        was asked but the uncontrolled satellite has no forced periodic libration (for
        ``e > 0``), so the PD limit cycle is the target.
    :ivar warm_damping_time_orbits: damping time of the warm-start PD law [orbits].
    :ivar replay: :class:`~gym_libration.metrics.DampingMetrics` of the replay, as a dict.
    :ivar wall_s: wall-clock time of the solve [s]. :ivar solves: local solves (:func:`lm_solve`) run.
    :ivar cached: read from the cache (``wall_s`` is then the original solve's).
    :ivar source: ``"optimizer"``, or the classical policy whose own sequence was faster
        (:func:`policy_sequence`), ``"<policy>+optimizer"`` when the optimizer warm-started
        from it (:func:`refine_sequence`) improved it.
    :ivar refined: the policy's sequence went through :func:`refine_sequence`.
    """

    status: str
    message: str
    damping_time_orbits: float | None = None
    replayed_damping_time_orbits: float | None = None
    entry_step: int | None = None
    deflections: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    hold: str = "none"
    warm_damping_time_orbits: float | None = None
    replay: dict | None = None
    wall_s: float = 0.0
    solves: int = 0
    cached: bool = False
    source: str = "optimizer"
    refined: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (the deflections as a list of pairs)."""
        d = asdict(self)
        d["deflections"] = np.asarray(self.deflections).tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> OptimalResult:
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        d["deflections"] = np.asarray(d.get("deflections", []), dtype=float).reshape(-1, 2)
        return cls(**d)


class _Problem:
    """The fixed-``s`` feasibility problem of the module docstring, for one initial state."""

    def __init__(self, params: LibrationParams, x0: np.ndarray, theta0: float, ref: np.ndarray,
                 band: np.ndarray, step_deg: float, tail: int, max_nfev: int) -> None:
        self.pa = params.as_array()
        self.x0 = np.asarray(x0, dtype=float)
        self.theta0 = float(theta0)
        self.ref = ref
        self.band = band
        self.h = math.radians(step_deg)
        self.tail = tail
        self.max_nfev = max_nfev
        self.solves = 0
        self.last = np.zeros((0, 2))  # the last sequence tried by :meth:`search`
        self.progress: Any = None  # called with a short status line before every search
        # refinement of a policy's sequence (:func:`refine_sequence`): a fixed length, no
        # terminal constraint, a narrower margin and the replayed metric as feasibility test
        self.fixed_n: int | None = None
        self.margin = BAND_MARGIN
        self.term_scale = TERMINAL_TOL
        self.check: Any = None

    def states(self, a: np.ndarray) -> np.ndarray:
        """States (N+1, 4) of the deflections ``a`` (N, 2) on the control grid."""
        n = a.shape[0]
        X = np.empty((n + 1, 4))
        dummy = np.empty((1, 4, 4)), np.empty((1, 4, 2))
        shoot(self.theta0, self.x0, self.pa, np.ascontiguousarray(a), self.h, X, dummy[0],
               dummy[1], False, 1e-6)
        return X

    def ref_at(self, n: int) -> np.ndarray:
        """Reference at samples ``0 … n`` (n+1, 4)."""
        return self.ref[np.arange(n + 1) % self.ref.shape[0]]

    def feasible(self, a: np.ndarray, s: int) -> bool:
        """Whether ``a`` meets every constraint for entry sample ``s`` (with replay slack)."""
        if self.check is not None:
            return bool(self.check(a, s))
        n = a.shape[0]
        return bool(feasible_path(self.states(a), self.ref_at(n), self.band, s, BAND_MARGIN + 0.05,
                              TERMINAL_TOL, 0.5 * math.pi - GUARD + 1e-3))

    def solve(self, s: int, guess: np.ndarray) -> np.ndarray:
        """Projected Levenberg–Marquardt (:func:`lm_solve`) from ``guess`` for entry sample ``s``,
        at most ``max_nfev`` trial points; the sequence found."""
        n = s + self.tail if self.fixed_n is None else self.fixed_n
        a = np.zeros((n, 2))
        m = min(n, guess.shape[0])
        a[:m] = np.clip(guess[:m], -1.0, 1.0)
        args = (self.theta0, self.x0, self.pa, self.h, self.ref_at(n), self.band, s, self.margin,
                self.term_scale, 0.5 * math.pi - GUARD)
        self.solves += 1
        if self.check is None:  # the compiled feasibility test stops the solver
            lm_solve(*args, BAND_MARGIN + 0.05, TERMINAL_TOL, 0.5 * math.pi - GUARD + 1e-3, a,
                LM_LAMBDA0, self.max_nfev, False)
            return a
        used, lam = 0, LM_LAMBDA0  # a test outside (a replay): after each accepted step
        while used < self.max_nfev:
            status, trials, lam = lm_solve(*args, -1.0, 0.0, 0.0, a, lam, self.max_nfev - used, True)
            used += trials
            if status != 1 or self.check(a, s):
                break
        return a

    def search(self, s: int, guesses: Iterable[np.ndarray]) -> np.ndarray | None:
        """The first feasible sequence for entry ``s`` from the guesses in turn, or None."""
        if self.progress is not None:
            self.progress(f"entry {s / (self.ref.shape[0]):.3f} orbits, {self.solves} solves")
        for guess in guesses:
            a = self.solve(s, guess)
            self.last = a
            if self.feasible(a, s):
                return a
        return None


def _compress(a: np.ndarray, s_from: int, s_to: int, tail: int) -> np.ndarray:
    """Warm start for entry ``s_to`` from a sequence for ``s_from``: the approach part resampled
    onto ``s_to`` intervals, then the holding tail."""
    if s_to <= 0:
        return a[s_from:s_from + tail].copy()
    idx = np.minimum((np.arange(s_to) * s_from) // max(s_to, 1), max(s_from - 1, 0))
    return np.vstack([a[idx], a[s_from:s_from + tail]])


def replay(params: LibrationParams, x0: np.ndarray, theta0: float, deflections: np.ndarray,
           orbits: int, hold: str = "none", hold_law: PD = DEFAULT_PD,
           step_deg: float = D.STEP_DEG) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Replay a deflection sequence through :func:`gym_libration.simulate`, then the hold law.

    :returns: ``(theta, states, torques, tumbled)`` over ``orbits`` orbits on the control grid
        (the inputs of :func:`gym_libration.metrics.damping_metrics`).
    """
    n_orb = samples_per_orbit(step_deg)
    h = math.radians(step_deg)
    total = int(orbits) * n_orb
    a = np.clip(np.asarray(deflections, dtype=float).reshape(-1, 2), -1.0, 1.0)[:total]
    n = a.shape[0]
    theta = theta0 + h * np.arange(total + 1)
    states = np.full((total + 1, 4), np.nan)
    torques = np.full((total, 2), np.nan)
    states[0] = x0
    x = np.asarray(x0, dtype=float)
    done = 0
    if n > 0:
        def sequence(th: float, state: np.ndarray, q: LibrationParams) -> tuple[float, float]:
            k = min(round((th - theta0) / h), n - 1)
            return float(a[k, 0]), float(a[k, 1])

        seg = simulate(params, x, n / n_orb, controller=sequence, theta0=theta0,
                       step_deg=step_deg)
        m = len(seg.theta)
        states[:m] = seg.states
        torques[:m - 1] = seg.torques
        if seg.tumbled:
            return theta, states, torques, True
        x, done = seg.final_state, n
    if done < total:
        law = NoControl() if hold == "none" else hold_law
        seg = simulate(params, x, (total - done) / n_orb, controller=law,
                       theta0=theta0 + done * h, step_deg=step_deg)
        m = len(seg.theta)
        states[done:done + m] = seg.states
        torques[done:done + m - 1] = seg.torques
        if seg.tumbled:
            return theta, states, torques, True
    return theta, states, torques, False


def fallback_laws() -> list[tuple[str, Any]]:
    """The classical policies whose own sequences bound every solve from above
    (:func:`minimum_time`), frozen with the solver (:data:`.reference.SOLVER_PD`): the tuned PD
    and tuned proportional laws of 0.3.0 and the paper's proportional law."""
    return [(name, law) for name, law in zip(FALLBACK_LAWS, SOLVER_FALLBACK)]


def _law_sequence(params: LibrationParams, torques: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The deflections (M, 2) that give ``torques`` (M, 2) on the grid ``theta`` (M+1,)
    (inverse of Eqs. 25–27: ``a = L⁻¹(u / τ_max(θ))``)."""
    pa = params.as_array()
    tau = np.array([params.tau1_max, params.tau2_max])
    ratio = np.array([b_fe_ratio(t, pa) for t in theta[:-1]])[:, None]
    frac = np.clip(torques / np.where(tau * ratio > 0, tau * ratio, 1.0), -1.0, 1.0)
    return np.vectorize(lift_inverse)(frac, pa[P_LIFT])


def policy_sequence(params: LibrationParams, x0: Any, theta0: float, orbits: int,
                    laws: Iterable[tuple[str, Any]] | None = None, tol: float = TOL,
                    rate_tol: float = RATE_TOL, step_deg: float = D.STEP_DEG
                    ) -> tuple[float, str, np.ndarray, dict] | None:
    """The fastest classical policy as an open-loop sequence: each law of ``laws`` (default
    :func:`fallback_laws`) is run over the horizon, its torques are turned back into
    deflections and the sequence is replayed (:func:`replay`) and measured.

    :returns: ``(replayed damping time [orbits], law name, deflections (M, 2), replay
        metrics)`` of the fastest law that settles, or None when none does. Any policy's
        closed-loop run is an achievable open-loop sequence, so this bounds the minimum time
        wherever a classical policy settles.
    """
    x0 = np.asarray(x0, dtype=float).reshape(4)
    n_orb = samples_per_orbit(step_deg)
    total = int(orbits) * n_orb
    wth = theta0 + math.radians(step_deg) * np.arange(total + 1)
    best = None
    for name, law in (fallback_laws() if laws is None else laws):
        tr = simulate(params, x0, float(orbits), controller=law, theta0=theta0,
                      step_deg=step_deg)
        if tr.tumbled or len(tr.theta) != total + 1:
            continue
        a = _law_sequence(params, np.asarray(tr.torques), wth)
        th, st, tq, tumbled = replay(params, x0, theta0, a, orbits, "none", DEFAULT_PD, step_deg)
        m = damping_metrics(th, st, tq, params, tumbled, tol, rate_tol)
        t = finite_or_none(m.damping_time_orbits)
        if t is not None and (best is None or t < best[0]):
            best = (t, name, a, m.to_dict())
    return best


def refine_sequence(params: LibrationParams, x0: Any, theta0: float, orbits: int,
                    deflections: np.ndarray, tol: float = TOL, rate_tol: float = RATE_TOL,
                    step_deg: float = D.STEP_DEG, max_nfev: int = 200, progress: Any = None
                    ) -> tuple[float, np.ndarray, dict, int] | None:
    """The optimizer warm-started from a policy's own sequence over the whole horizon.

    The reference is the last orbit of the sequence's replay (the motion that policy settles
    on); for a fixed entry sample ``s`` the constraints are ``|x_k − r_k| ≤ 0.45·band`` for
    ``s ≤ k < N`` (so that the new last orbit stays within the band of the old) over the full
    horizon ``N`` without a terminal constraint, and a candidate counts as feasible when its
    replay settles by ``s`` (:func:`gym_libration.metrics.damping_metrics`). ``s`` is bisected
    below the policy's entry.

    :returns: ``(replayed damping time [orbits], deflections, replay metrics, solves)`` of the
        fastest sequence found, or None when the replay of ``deflections`` does not settle.
    """
    x0 = np.asarray(x0, dtype=float).reshape(4)
    n_orb = samples_per_orbit(step_deg)
    total = int(orbits) * n_orb
    a0 = np.clip(np.asarray(deflections, dtype=float).reshape(-1, 2), -1.0, 1.0)[:total]
    if a0.shape[0] < total:
        return None

    def measure(a: np.ndarray) -> tuple[float | None, dict, np.ndarray]:
        th, st, tq, tumbled = replay(params, x0, theta0, a, orbits, "none", DEFAULT_PD,
                                     step_deg)
        m = damping_metrics(th, st, tq, params, tumbled, tol, rate_tol)
        return finite_or_none(m.damping_time_orbits), m.to_dict(), st

    t0, m0, st0 = measure(a0)
    if t0 is None:
        return None
    band = np.array([tol, rate_tol, tol, rate_tol])
    prob = _Problem(params, x0, theta0, st0[total - n_orb:total].copy(), band, step_deg, 0,
                    max_nfev)
    prob.fixed_n, prob.margin, prob.term_scale = total, 0.5 * BAND_MARGIN, 1e12
    prob.progress = progress
    found: list[Any] = [None]  # (sequence, time, metrics) of the last feasible check

    def check(a: np.ndarray, s: int) -> bool:
        t, m, _ = measure(a)
        if t is not None and t * n_orb <= s + 1e-9:
            found[0] = (a, t, m)
            return True
        return False

    prob.check = check
    best, t_best, m_best = a0, t0, m0
    lo, hi = -1, int(round(t0 * n_orb))
    while hi - lo > 1:
        mid = (lo + hi) // 2
        a = prob.search(mid, [best] if best is a0 else [best, a0])
        if a is None:
            lo = mid
            continue
        t, m = found[0][1:] if found[0] is not None and found[0][0] is a else measure(a)[:2]
        best, t_best, m_best = a, t, m
        hi = min(mid, int(round(t * n_orb)))
    return t_best, best, m_best, prob.solves


def minimum_time(params: LibrationParams, x0: Any, theta0: float = 0.0,
                 orbits: int = D.EVAL_ORBITS, hold: str = "none", hold_law: PD | None = None,
                 warm_law: PD | None = None, tol: float = TOL, rate_tol: float = RATE_TOL,
                 step_deg: float = D.STEP_DEG, max_nfev: int = 200,
                 laws: Iterable[tuple[str, Any]] | None = None,
                 progress: Any = None, refine: bool = True) -> OptimalResult:
    """Minimum-time damping sequence for one initial condition (see the module docstring).

    The optimizer's replayed time is compared with the classical policies' own sequences
    (:func:`policy_sequence`, ``laws``: default :func:`fallback_laws`): where a policy settles
    faster, or the optimizer finds nothing (e.g. std-34, where the tuned PD settles only after
    8 orbits), the policy's sequence is the result (``source`` names it), so a bound exists
    wherever some classical policy settles and is never slower than one. With ``refine``, that
    sequence then warm-starts the optimizer (:func:`refine_sequence`). The other parameters
    are those of the optimizer (:func:`_optimize`, below).
    """
    t_start = time.perf_counter()
    res = _optimize(params, x0, theta0, orbits, hold, hold_law, warm_law, tol, rate_tol,
                    step_deg, max_nfev, progress)
    x0 = np.asarray(x0, dtype=float).reshape(4)
    if abs(x0[0]) >= 0.5 * math.pi or abs(x0[2]) >= 0.5 * math.pi or orbits < 2:
        return res
    pol = policy_sequence(params, x0, theta0, orbits, laws, tol, rate_tol, step_deg)
    mine = res.replayed_damping_time_orbits if res.status == "solved" else None
    if pol is None or (mine is not None and mine <= pol[0]):
        return res
    t, name, a, metrics = pol
    was = (f"optimizer {res.status}: {res.message}" if mine is None
           else f"optimizer replayed {mine:.4f} orbits")
    out = OptimalResult(status="solved", message=f"the {name} sequence replayed open loop "
                        f"settles at {t:.4f} orbits ({was})", damping_time_orbits=t,
                        replayed_damping_time_orbits=t,
                        entry_step=int(round(t * samples_per_orbit(step_deg))),
                        deflections=a, hold=res.hold,
                        warm_damping_time_orbits=res.warm_damping_time_orbits, replay=metrics,
                        wall_s=time.perf_counter() - t_start, solves=res.solves, source=name)
    if refine:
        out = refined(out, params, x0, theta0, orbits, tol, rate_tol, step_deg, max_nfev,
                       progress)
        out.wall_s = time.perf_counter() - t_start
    return out


def refined(res: OptimalResult, params: LibrationParams, x0: Any, theta0: float, orbits: int,
             tol: float, rate_tol: float, step_deg: float, max_nfev: int = 200,
             progress: Any = None) -> OptimalResult:
    """``res`` (a policy's sequence) after :func:`refine_sequence`, marked ``refined``."""
    t_start = time.perf_counter()
    r = refine_sequence(params, x0, theta0, orbits, res.deflections, tol, rate_tol, step_deg,
                        min(max_nfev, REFINE_NFEV), progress)
    d = res.to_dict()
    d.update(refined=True, cached=False, deflections=res.deflections)
    out = OptimalResult(**d)
    out.wall_s = res.wall_s + time.perf_counter() - t_start
    t0 = res.replayed_damping_time_orbits
    if r is not None:
        out.solves += r[3]
        if t0 is None or r[0] < t0:
            out.damping_time_orbits = out.replayed_damping_time_orbits = r[0]
            out.deflections, out.replay = r[1], r[2]
            out.entry_step = int(round(r[0] * samples_per_orbit(step_deg)))
            out.message += f"; refined by the optimizer from it: {r[0]:.4f} orbits"
            out.source = f"{res.source}+optimizer"
            return out
    out.message += "; the optimizer warm-started from it found nothing faster"
    return out


def _optimize(params: LibrationParams, x0: Any, theta0: float = 0.0,
              orbits: int = D.EVAL_ORBITS, hold: str = "none", hold_law: PD | None = None,
              warm_law: PD | None = None, tol: float = TOL, rate_tol: float = RATE_TOL,
              step_deg: float = D.STEP_DEG, max_nfev: int = 200,
              progress: Any = None) -> OptimalResult:
    """The optimizer alone (see :func:`minimum_time` and the module docstring).

    :param params: satellite and orbit. :param x0: ``[ψ0, ψ0', φ0, φ0']`` [rad, rad/rad].
    :param theta0: initial true anomaly [rad]. :param orbits: evaluation horizon [orbits].
    :param hold: law after the sequence, ``"none"`` (zero deflection) or ``"pd"``
        (``hold_law``); it defines the reference motion for ``e > 0``.
    :param hold_law: the ``hold="pd"`` law; default :func:`default_law` (tuned PD).
    :param warm_law: PD law whose trajectory warm-starts the search and bounds it above;
        default :func:`default_law`; the laws of :data:`EXTRA_WARM` warm-start it too.
    :param tol: angle band [rad]. :param rate_tol: rate band [rad/rad] (the metric's).
    :param step_deg: control interval [deg of true anomaly]. :param max_nfev: trial points per
        local solve (:func:`lm_solve`). :param progress: called with a one-line status before each
        search step (``libration optimal``'s progress line), or None.
    """
    t_start = time.perf_counter()
    hold_law = default_law() if hold_law is None else hold_law
    warm_law = default_law() if warm_law is None else warm_law
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {HOLDS}, got {hold!r}")
    x0 = np.asarray(x0, dtype=float).reshape(4)
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be finite, got {x0}")
    n_orb = samples_per_orbit(step_deg)
    total = int(orbits) * n_orb
    tail = n_orb  # held in the band for one orbit, then on the reference

    def done(status: str, message: str, **kw: Any) -> OptimalResult:
        return OptimalResult(status=status, message=message, hold=hold,
                             wall_s=time.perf_counter() - t_start, **kw)

    if abs(x0[0]) >= 0.5 * math.pi or abs(x0[2]) >= 0.5 * math.pi:
        return done("tumbling_start", f"the initial state {x0.tolist()} has |psi| or |phi| >= "
                                      f"pi/2: the satellite has already tumbled")
    if orbits < 2:
        return done("horizon_too_short", f"orbits={orbits}: the metric needs at least 2 orbits "
                                         f"(one to settle in, the last one as reference)")
    band = np.array([tol, rate_tol, tol, rate_tol])
    note = ""
    try:
        ref = reference_orbit(params, theta0, hold, hold_law, step_deg)
    except ValueError as exc:  # no forced periodic libration: hold the PD limit cycle instead
        if hold != "none":
            raise
        hold = "pd"
        note = f" (held by the PD law: {exc})"
        try:
            ref = reference_orbit(params, theta0, hold, hold_law, step_deg)
        except ValueError as exc_pd:
            return done("no_reference", f"nothing to settle on: {exc}; and {exc_pd}")
    wth = theta0 + math.radians(step_deg) * np.arange(total + 1)
    tr = simulate(params, x0, float(orbits), controller=warm_law, theta0=theta0,
                  step_deg=step_deg)
    st = np.full((total + 1, 4), np.nan)
    st[:len(tr.theta)] = tr.states
    tq = np.full((total, 2), np.nan)
    tq[:len(tr.theta) - 1] = tr.torques
    warm_t = finite_or_none(damping_metrics(wth, st, tq, params, tr.tumbled, tol,
                                             rate_tol).damping_time_orbits)
    starts = []  # (first sample of the band for good, deflections) per warm-start law
    pa = params.as_array()
    h = math.radians(step_deg)
    for law in (warm_law, *EXTRA_WARM):
        a_law = np.empty((total, 2))
        X = np.empty((total + 1, 4))
        track_law(theta0, x0, pa, law.as_array(), ref, h, a_law, X)
        out = np.any(np.abs(X - ref[np.arange(total + 1) % n_orb]) > BAND_MARGIN * band, axis=1)
        bad = np.flatnonzero(out | ~np.all(np.isfinite(X), axis=1))
        entry = 0 if bad.size == 0 else int(bad[-1]) + 1
        starts.append((entry if entry <= total - tail else None, a_law))
    if hold == "pd" and warm_t is not None and not tr.tumbled:
        # the hold law's own trajectory settles on its limit cycle, the reference here
        tau = np.array([params.tau1_max, params.tau2_max])
        ratio = np.array([b_fe_ratio(t, pa) for t in wth[:-1]])[:, None]
        frac = np.clip(tq / np.where(tau * ratio > 0, tau * ratio, 1.0), -1.0, 1.0)
        a_hold = np.vectorize(lift_inverse)(frac, pa[P_LIFT])
        starts.insert(0, (min(round(warm_t * n_orb), total - tail), a_hold))
    guesses = [a for _, a in starts]

    prob = _Problem(params, x0, theta0, ref, band, step_deg, tail, max_nfev)
    prob.progress = progress
    s_max = total - tail
    best, s_hi = None, s_max
    for s_law, a_law in sorted((t for t in starts if t[0] is not None), key=lambda t: t[0]):
        best = prob.search(s_law, [a_law])
        if best is not None:
            s_hi = s_law
            break
    if best is None:
        best = prob.search(s_max, [*guesses, np.zeros((1, 2))])
    if best is None:
        a = prob.last
        X = prob.states(a)
        kw = {"warm_damping_time_orbits": warm_t, "solves": prob.solves, "deflections": a}
        if tr.tumbled and not np.all(np.abs(X[:, [0, 2]]) < 0.5 * math.pi - GUARD + 1e-3):
            return done("tumbling_start", "no deflection sequence found keeps |psi|, |phi| "
                                          "below pi/2 from this start", **kw)
        return done("horizon_too_short", f"no deflection sequence found settles within the "
                                         f"{orbits}-orbit horizon and stays settled for one "
                                         f"orbit", **kw)
    lo = -1
    while s_hi - lo > 1:  # bisection on the entry sample (feasibility is monotone in s)
        mid = (lo + s_hi) // 2
        found = prob.search(mid, [best, _compress(best, s_hi, mid, tail), *guesses])
        if found is None:
            lo = mid
        else:
            best, s_hi = found, mid
    th, st, tq, tumbled = replay(params, x0, theta0, best, orbits, hold, hold_law, step_deg)
    rm = damping_metrics(th, st, tq, params, tumbled, tol, rate_tol)
    t_opt = s_hi / n_orb
    t_rep = finite_or_none(rm.damping_time_orbits)
    kw = {"damping_time_orbits": t_opt, "replayed_damping_time_orbits": t_rep, "entry_step": s_hi,
              "deflections": best, "warm_damping_time_orbits": warm_t, "replay": rm.to_dict(),
              "solves": prob.solves}
    if t_rep is None:
        return done("no_solution", f"the replayed optimal sequence did not settle{note}", **kw)
    return done("solved", f"settled at sample {s_hi} ({t_opt:.4f} orbits), replayed "
                          f"{t_rep:.4f} orbits{note}", **kw)
