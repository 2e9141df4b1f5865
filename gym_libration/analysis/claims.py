"""The paper's statements as numerical checks (Figs. 2–10 and the conclusions).

Each function computes the numbers behind one group of statements and returns a dict with
the numbers and, for each statement, whether they agree (``agrees``). They are used by
``tests/test_paper_claims.py`` (short settings), ``scripts/reproduce_figures.py`` (the
paper's settings) and ``docs/REPRODUCTION.md``.

Trajectories come from the compiled propagator (:func:`gym_libration.simulate`); damping times
from :func:`gym_libration.metrics.damping_time`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import pairwise
from typing import Any

import numpy as np

from ..control import Proportional
from ..dynamics import equilibrium_pitch_array
from ..metrics import damping_time, residual_amplitude
from ..orbit import b_fe_ratio
from ..params import LibrationParams
from ..propagate import simulate


def aerodynamic_reach(e_values: Sequence[float] = (0.01, 0.02, 0.05, 0.1, 0.2),
                      theta_deg: float = 60.0, threshold: float = 0.05) -> dict[str, Any]:
    """Fig. 4: ``B_fE(θ)/B_fp`` at ``|θ| = theta_deg`` for each ``e`` (Eq. 22, 200 miles,
    ``n = −6``). "Negligible" is taken as below ``threshold`` of the perigee value.

    Statement: "even for small eccentricity orbits, e < 0.1, the aerodynamic torque becomes
    negligible for |θ| > 60°".
    """
    th = math.radians(theta_deg)
    ratios = {float(e): float(b_fe_ratio(th, LibrationParams(e=e).as_array())) for e in e_values}
    # Smallest e for which the ratio at theta_deg falls below the threshold (bisection).
    lo, hi = 1e-4, 0.5
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if b_fe_ratio(th, LibrationParams(e=mid).as_array()) < threshold:
            hi = mid
        else:
            lo = mid
    sym = {}
    for e in (0.05, 0.1):
        p = LibrationParams(K=1.0, e=e, B_fp=0.5).as_array()
        t = np.linspace(0, math.pi, 61)
        sym[e] = float(np.max(np.abs(equilibrium_pitch_array(t, p)
                                     - equilibrium_pitch_array(-t, p))))
    return {"theta_deg": theta_deg, "ratio": ratios, "threshold": threshold,
            "e_negligible_from": hi, "psi_e_asymmetry_rad": sym,
            "agrees": {"negligible_beyond_60deg_for_e_0.1": ratios.get(0.1, 1.0) < threshold,
                       "negligible_beyond_60deg_for_all_e_below_0.1":
                           all(r < threshold for e, r in ratios.items() if e < 0.1)}}


def _run(p: LibrationParams, x0: Sequence[float], orbits: float, law: Any = None,
         step_deg: float = 3.0) -> Any:
    return simulate(p, np.asarray(x0, dtype=float), orbits, controller=law, step_deg=step_deg)


def instability_examples(orbits: float = 20.0) -> dict[str, Any]:
    """Fig. 6: ``ψ0' = φ0' = 1`` from ``ψ0 = φ0 = 0``: stable for ``K = 1, e = 0``; tumbling
    for ``K = 0.5``, for ``e = 0.15`` and for ``B_f = 1`` (clockwise, i.e. pitch sign −1);
    the cross-plane motion bounded (the tumble is in pitch) in all of them."""
    cases = {"K=1,e=0": LibrationParams(K=1.0), "K=0.5": LibrationParams(K=0.5),
             "e=0.15": LibrationParams(K=1.0, e=0.15), "B_f=1": LibrationParams(K=1.0, B_fp=1.0)}
    rows = {}
    for name, p in cases.items():
        tr = _run(p, [0.0, 1.0, 0.0, 1.0], orbits)
        rows[name] = {"tumbled": tr.tumbled, "tumble_orbit": tr.tumble_orbit,
                      "tumble_axis": tr.tumble_axis, "tumble_sign": tr.tumble_sign,
                      "max_abs_psi": tr.max_abs_psi, "max_abs_phi": tr.max_abs_phi}
    unstable = [rows[k] for k in ("K=0.5", "e=0.15", "B_f=1")]
    return {"orbits": orbits, "cases": rows, "agrees": {
        "K1_e0_stable": not rows["K=1,e=0"]["tumbled"],
        "K05_tumbles": rows["K=0.5"]["tumbled"],
        "e015_tumbles": rows["e=0.15"]["tumbled"],
        "Bf1_tumbles_clockwise": rows["B_f=1"]["tumbled"] and rows["B_f=1"]["tumble_sign"] == -1,
        "cross_plane_bounded": all(r["tumble_axis"] == "pitch" for r in unstable)}}


def responses(orbits: float = 10.0) -> dict[str, Any]:
    """Fig. 5: responses with eccentricity and aerodynamic torque (``K = 1``, ``0.5``;
    ``ψ0' = φ0' = 0.5`` and no disturbance).

    Statements: planar oscillations appear without any disturbance because of the
    atmosphere, even in a circular orbit; the modulations grow with ``B_fp``; the combined
    ``e`` and ``B_fE`` give a larger planar motion, particularly for short satellites; the
    planar component is more susceptible to instability.
    """
    rows = []
    for K in (1.0, 0.5):
        for e in (0.0, 0.05):
            for b in (0.0, 0.1, 0.3):
                p = LibrationParams(K=K, e=e, B_fp=b)
                for d in (0.0, 0.5):
                    tr = _run(p, [0.0, d, 0.0, d], orbits)
                    ok = ~np.isnan(tr.states[:, 0])
                    psi_e = equilibrium_pitch_array(tr.theta[ok], p.as_array())
                    rows.append({"K": K, "e": e, "B_fp": b, "dpsi0": d, "dphi0": d,
                                 "tumbled": tr.tumbled, "tumble_orbit": tr.tumble_orbit,
                                 "max_dev_psi": float(np.max(np.abs(tr.states[ok, 0] - psi_e))),
                                 "max_abs_phi": tr.max_abs_phi})

    def get(K: float, e: float, b: float, d: float) -> dict:
        return next(r for r in rows if (r["K"], r["e"], r["B_fp"], r["dpsi0"]) == (K, e, b, d))

    undisturbed = get(1.0, 0.0, 0.1, 0.0)["max_dev_psi"]
    grow = [get(1.0, 0.05, b, 0.5)["max_dev_psi"] for b in (0.0, 0.1, 0.3)]
    short = get(0.5, 0.05, 0.1, 0.0)["max_dev_psi"] > get(1.0, 0.05, 0.1, 0.0)["max_dev_psi"]
    tumbles = [r for r in rows if r["tumbled"]]
    return {"rows": rows, "agrees": {
        "aero_excites_planar_motion_in_circular_orbit": undisturbed > 0.01,
        "planar_modulation_grows_with_Bfp": grow[0] < grow[1] < grow[2],
        "e_and_aero_larger_for_short_satellites": short,
        "planar_more_susceptible": all(r["max_dev_psi"] >= r["max_abs_phi"] for r in tumbles)
        if tumbles else None}}


def damped_responses(orbits: float = 8.0, step_deg: float = 3.0) -> dict[str, Any]:
    """Figs. 9 (circular, ``τ_max = 2``) and 10 (elliptic, ``(τ_max)_p = 2``, 200 miles):
    the velocity-proportional controller (Eq. 24) and the damping time
    (:func:`gym_libration.metrics.damping_time`, tolerances 0.02 rad and 0.02 rad/rad).

    Statements (Fig. 9): the time index "may be as small as the orbital period"; it "remains
    relatively unaffected" by ``K`` and ``B_f``; the final configuration is the equilibrium;
    even for ``ψ0' = φ0' = 2.0`` it "is limited to three orbits"; conclusions: "less than
    two orbits". (Fig. 10): a small limit cycle in ``ψ``, the cross-plane motion damped
    completely, the limit cycle grows with ``e``, "the time index still remains less than
    the orbital period".
    """
    circ = []
    for K, B, mu, d in [(1.0, 0.1, 0.0, 1.0), (1.0, 0.1, 0.5, 1.0), (1.0, 0.1, 1.0, 1.0),
                        (1.0, 0.1, 2.0, 1.0), (0.5, 0.1, 1.0, 1.0), (1.0, 0.5, 1.0, 1.0),
                        (0.5, 0.5, 1.0, 1.0), (1.0, 0.1, 1.0, 2.0), (0.5, 0.5, 1.0, 2.0),
                        (1.0, 0.1, 2.0, 2.0)]:
        p = LibrationParams(K=K, B_fp=B, tau1_max=2.0, tau2_max=2.0)
        tr = _run(p, [0.0, d, 0.0, d], orbits, Proportional(mu, mu), step_deg)
        res = residual_amplitude(tr.theta, tr.states, p, tumbled=tr.tumbled)
        circ.append({"K": K, "B_f": B, "mu": mu, "dpsi0": d, "tumbled": tr.tumbled,
                     "damping_time": damping_time(tr.theta, tr.states, p, tumbled=tr.tumbled),
                     "residual_psi": res[0], "residual_phi": res[1]})
    ell = []
    for K, e, B, mu, d in [(1.0, 0.05, 0.1, 1.0, 1.0), (1.0, 0.1, 0.1, 1.0, 1.0),
                           (1.0, 0.2, 0.1, 1.0, 1.0), (1.0, 0.1, 0.1, 2.0, 0.5),
                           (1.0, 0.1, 0.1, 2.0, 1.0), (1.0, 0.1, 0.1, 1.0, 2.0)]:
        p = LibrationParams(K=K, e=e, B_fp=B, tau1_max=2.0, tau2_max=2.0)
        tr = _run(p, [0.0, d, 0.0, d], orbits + 4, Proportional(mu, mu), step_deg)
        res = residual_amplitude(tr.theta, tr.states, p, tumbled=tr.tumbled)
        ell.append({"K": K, "e": e, "B_fp": B, "mu": mu, "dpsi0": d, "tumbled": tr.tumbled,
                    "damping_time": damping_time(tr.theta, tr.states, p, tumbled=tr.tumbled),
                    "residual_psi": res[0], "residual_phi": res[1]})
    damped = [r for r in circ if r["mu"] > 0]
    times = [r["damping_time"] for r in damped]
    worst = [r["damping_time"] for r in damped if r["dpsi0"] == 2.0]
    base = [r["damping_time"] for r in damped if r["dpsi0"] == 1.0 and r["mu"] == 1.0]
    e_cycle = [r["residual_psi"] for r in ell[:3]]
    ell_ok = [r for r in ell if not r["tumbled"]]
    return {"circular": circ, "elliptic": ell, "agrees": {
        "undamped_does_not_settle": math.isinf(circ[0]["damping_time"]),
        "time_index_about_one_orbit": min(times) <= 1.0,
        "time_index_unaffected_by_K_Bf": (max(base) - min(base)) <= 0.5,
        # not vacuous: at least one damped response must settle for the statement to hold
        "final_state_is_equilibrium": any(math.isfinite(t) for t in times) and all(
            r["residual_psi"] < 0.02 and r["residual_phi"] < 0.02
            for r in damped if math.isfinite(r["damping_time"])),
        "worst_case_within_three_orbits": max(worst) <= 3.0,
        "large_motion_within_two_orbits": max(worst) < 2.0,
        "elliptic_roll_damped_completely": all(r["residual_phi"] < 0.02 for r in ell_ok),
        "elliptic_limit_cycle_grows_with_e": e_cycle[0] < e_cycle[1] < e_cycle[2],
        "elliptic_time_index_below_one_orbit": all(r["damping_time"] < 1.0 for r in ell)}}


def stability_claims(maps: Sequence[Any]) -> dict[str, Any]:
    """Figs. 3 and 7 from a set of :class:`~gym_libration.analysis.stability.StabilityMap` (``K`` ×
    ``e`` × ``B_fp``; Fig. 3's set has ``B_fp = 0``).

    Statements: the region shrinks rapidly with ``e``, more for smaller ``K`` (``K ≥ 0.5``)
    and more in the orbital plane; a relatively large positive ``ψ0'`` is withstood (``K ≥
    0.5``; the paper says ``K = 0.25`` reverses some trends); symmetric
    about ``φ' = 0``; the transverse (roll) motion is more stable; ``K = 0.25`` is more stable
    than ``K = 0.5`` in eccentric orbits and withstands a larger negative impulse; the
    atmosphere shrinks the region further, mostly in ``ψ`` (taken as: in at least 3/4 of
    the ``(K, e, B_fp)`` cases the ``ψ0'`` extent shrinks by a larger factor than ``φ0'``).
    """
    def find(K: float, e: float, b: float = 0.0) -> Any:
        return next((m for m in maps if (m.params.K, m.params.e, m.params.B_fp) == (K, e, b)),
                    None)

    def ext_psi(m: Any) -> float:
        return 0.0 if math.isnan(m.max_dpsi_pos) else m.max_dpsi_pos - m.max_dpsi_neg

    def ext_phi(m: Any) -> float:
        return 0.0 if math.isnan(m.max_dphi) else 2.0 * m.max_dphi

    Ks = sorted({m.params.K for m in maps}, reverse=True)
    es = sorted({m.params.e for m in maps})
    table = [{"K": m.params.K, "e": m.params.e, "B_fp": m.params.B_fp, "area": m.area,
              "area_grid": m.area_grid, "stable_fraction": m.stable_fraction,
              "max_dpsi_pos": m.max_dpsi_pos, "max_dpsi_neg": m.max_dpsi_neg,
              "max_dphi": m.max_dphi, "center": m.center} for m in maps]
    out: dict[str, Any] = {"table": table, "agrees": {}}
    ag = out["agrees"]
    e1 = next((e for e in es if e > 0), None)
    if e1 is not None:
        shrink = {K: find(K, e1).area_grid / find(K, 0.0).area_grid for K in Ks
                  if find(K, e1) and find(K, 0.0)}
        out["area_ratio_first_e"] = {"e": e1, "ratio": shrink}
        ag["shrinks_with_e"] = all(
            all(find(K, a).area_grid >= find(K, b).area_grid for a, b in pairwise(es)
                if find(K, a) and find(K, b)) for K in Ks if K >= 0.5)
        big = [K for K in Ks if K >= 0.5 and K in shrink]
        ag["more_for_smaller_K"] = all(shrink[a] >= shrink[b] for a, b in pairwise(big))
        plane = {K: (ext_psi(find(K, e1)) / ext_psi(find(K, 0.0)),
                     ext_phi(find(K, e1)) / ext_phi(find(K, 0.0))) for K in big}
        out["extent_ratio_first_e"] = {"e": e1, "psi_phi": plane}
        ag["shrinks_more_in_plane"] = all(a < b for a, b in plane.values())
        pos = [find(K, e) for K in Ks for e in es if K >= 0.5 and e > 0 and find(K, e)
               and find(K, e).center == 0.0]
        ag["larger_positive_dpsi"] = all(m.max_dpsi_pos > -m.max_dpsi_neg for m in pos)
    ag["symmetric_in_dphi"] = all(np.array_equal(m.mask, m.mask[::-1]) for m in maps
                                  if np.allclose(m.dphi, -m.dphi[::-1]))
    ag["roll_more_stable"] = all(m.max_dphi > max(m.max_dpsi_pos, -m.max_dpsi_neg)
                                 for m in maps if m.params.e == 0.0 and m.params.B_fp == 0.0
                                 and m.center == 0.0)
    ecc = [e for e in es if e >= 0.1]
    if find(0.25, 0.0) and find(0.5, 0.0) and ecc:
        ag["K025_more_stable_than_K05_eccentric"] = all(
            find(0.25, e).area_grid > find(0.5, e).area_grid for e in ecc if find(0.25, e))
        neg = {e: (find(0.25, e).max_dpsi_neg, find(0.5, e).max_dpsi_neg) for e in es
               if e > 0 and find(0.25, e) and find(0.5, e)}
        out["most_negative_dpsi_K025_K05"] = neg
        wins = [(not math.isnan(a)) and (math.isnan(b) or a < b) for a, b in neg.values()]
        out["K025_larger_negative_impulse_cases"] = f"{sum(wins)}/{len(wins)}"
        ag["K025_larger_negative_impulse"] = all(wins)
    aero = [m for m in maps if m.params.B_fp > 0]
    if aero:
        ratios = []
        for m in aero:
            ref = find(m.params.K, m.params.e, 0.0)
            if ref is not None:
                ratios.append({"K": m.params.K, "e": m.params.e, "B_fp": m.params.B_fp,
                               "area_ratio": m.area_grid / ref.area_grid,
                               "psi_extent_ratio": ext_psi(m) / ext_psi(ref),
                               "phi_extent_ratio": ext_phi(m) / ext_phi(ref)})
        out["aero_ratios"] = ratios
        ag["aero_shrinks_region"] = all(r["area_ratio"] < 1.0 for r in ratios)
        in_psi = [r["psi_extent_ratio"] <= r["phi_extent_ratio"] for r in ratios]
        out["aero_shrinks_more_in_psi_cases"] = f"{sum(in_psi)}/{len(in_psi)}"
        ag["aero_shrinks_mostly_in_psi"] = sum(in_psi) >= 0.75 * len(in_psi)
    return out
