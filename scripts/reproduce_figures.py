"""Reproduce every figure of the paper (PNG) with its data (CSV), and the claims' numbers.

    python scripts/reproduce_figures.py --out docs/figures [--quick]

Writes ``fig2_butenin`` … ``fig10_damped_elliptic``, ``fig3_periodic_family`` and
``linear_gains`` (``.png`` + ``.csv``), and ``claims.json`` with every number quoted in
``docs/REPRODUCTION.md``. ``--quick`` uses small grids and short horizons (a smoke test, not
the paper's settings). Deterministic: no random numbers are drawn (the stability batches
are shuffled with the fixed seed ``stability.SHUFFLE_SEED``, which does not change results).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from tqdm import tqdm

from gym_libration import LibrationParams, Proportional, simulate
from gym_libration.analysis import butenin, claims, figures, linear, periodic
from gym_libration.analysis.stability import fig3_param_sets, sweep
from gym_libration.dynamics import equilibrium_pitch_array
from gym_libration.inputs import parse_once
from gym_libration.orbit import b_fe_array

K_SET = (1.0, 0.75, 0.5, 0.25)
E_SET = (0.0, 0.05, 0.1, 0.15, 0.2)


def write_csv(path: str, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def orbits_of(theta: np.ndarray) -> np.ndarray:
    return (theta - theta[0]) / (2 * math.pi)


def fig2(out: str, quick: bool) -> dict:
    """Butenin's solution against numerical integration (K = 1, 0.5; e = 0, 0.1)."""
    cases = [(1.0, 0.0), (0.5, 0.0), (1.0, 0.1), (0.5, 0.1)]
    x0 = [0.0, 0.5, 0.0, 0.5]
    panels, rows, stats = [], [], []
    show = 5.0
    for K, e in cases:
        st = butenin.compare_with_numerical(K, e, orbits=10.0 if quick else 50.0)
        stats.append(st)
        tr = simulate(LibrationParams(K=K, e=e), x0, show, step_deg=1.0)
        th = tr.theta
        pr = butenin.solution(th, x0, K, e, "printed")
        co = butenin.solution(th, x0, K, e, "corrected")
        o = orbits_of(th)
        for j, name in ((0, "ψ"), (2, "φ")):
            panels.append({"title": f"{name}: K={K:g}, e={e:g}" + (" (tumbles)" if tr.tumbled else ""),
                           "xlabel": "orbits", "ylabel": f"{name} [rad]",
                           "lines": [(o[:len(tr.states)], tr.states[:, j], "numerical", "k-"),
                                     (o, pr[:, j], "Butenin, printed Eq. 15", "b--"),
                                     (o, co[:, j], "Butenin, corrected", "r:")]})
        for k in range(len(tr.states)):
            rows.append([K, e, th[k], *tr.states[k], *pr[k], *co[k]])
    figures.plot_lines(os.path.join(out, "fig2_butenin.png"), panels, ncol=2,
                       title="Fig. 2: Butenin's solution vs numerical, ψ0' = φ0' = 0.5",
                       panel_size=(4.0, 2.4))
    write_csv(os.path.join(out, "fig2_butenin.csv"),
              ["K", "e", "theta", "psi", "dpsi", "phi", "dphi", "psi_printed", "dpsi_printed",
               "phi_printed", "dphi_printed", "psi_corrected", "dpsi_corrected",
               "phi_corrected", "dphi_corrected"], rows)
    summary = []
    for s in stats:
        for form in ("printed", "corrected"):
            if form in s:
                summary.append([s["K"], s["e"], form, s["tumbled"], *s[form].values()])
            elif form == "printed":
                summary.append([s["K"], s["e"], form, s["tumbled"]] + [""] * 8)
    keys = list(next(s["printed"] for s in stats if "printed" in s))
    write_csv(os.path.join(out, "fig2_summary.csv"), ["K", "e", "form", "tumbled", *keys], summary)
    rates = {f"a=b=0.1,K={K},e={e}": {f: butenin.rates(0.1, 0.1, K, e, f).as_array().tolist()
                                       for f in butenin.FORMS}
             for K in (1.0, 0.5) for e in (0.0, 0.1)}
    ok = [s for s in stats if not s["tumbled"]]
    return {"stats": stats, "rates_a_b_0.1": rates, "agrees": {
        "roll_agrees_better_than_pitch": all(s["corrected"]["rms_phi"] < s["corrected"]["rms_psi"]
                                             for s in ok),
        "phase_shift_below_pi_2_in_most_cases": sum(
            abs(s["corrected"]["phase_drift_psi"]) < math.pi / 2
            and abs(s["corrected"]["phase_drift_phi"]) < math.pi / 2 for s in ok) > len(ok) / 2,
        "amplitude_underpredicted_psi": all(s["corrected"]["max_psi_ratio"] > 1 for s in ok),
        "psi_agreement_worse_for_smaller_K": ok[1]["corrected"]["rms_psi"] > ok[0]["corrected"]["rms_psi"],
        "psi_agreement_worse_for_larger_e": ok[2]["corrected"]["rms_psi"] > ok[0]["corrected"]["rms_psi"]}}


def periodic_family(out: str, quick: bool) -> dict:
    """Periodic librations continued in e for each K, with the largest stable e."""
    res = {}
    lines = []
    rows = []
    for K in K_SET:
        r = periodic.max_stable_eccentricity(LibrationParams(K=K), e_max=0.3 if quick else 0.6,
                                             de=0.01 if quick else 0.005)
        r3 = periodic.max_stable_eccentricity(LibrationParams(K=K), e_max=0.3 if quick else 0.6,
                                              de=0.01 if quick else 0.005, criterion="3d")
        res[K] = {k: v for k, v in r.items() if k != "scan"}
        res[K]["max_stable_e_3d"] = r3["max_stable_e"]
        res[K]["first_unstable_e_3d"] = r3["first_unstable_e"]
        e = np.array([s["e"] for s in r["scan"]])
        amp = np.array([s["max_abs_psi_deg"] for s in r["scan"]])
        st = np.array([s["stable"] for s in r["scan"]])
        lines.append((e, amp, f"K={K:g}", "-"))
        lines.append((e[~st], amp[~st], "", "kx"))
        rows += [[K, s["e"], s["dpsi0"], s["max_abs_psi_deg"], s["stable"], s["stable_3d"],
                  *[abs(complex(*z)) for z in s["floquet_multipliers"]]] for s in r["scan"]]
        res[K]["dpsi0_by_e"] = {round(s["e"], 4): s["dpsi0"] for s in r["scan"]}
    figures.plot_lines(os.path.join(out, "fig3_periodic_family.png"),
                       [{"title": "odd 2π-periodic librations (x: planar-unstable)",
                         "xlabel": "e", "ylabel": "max |ψ| [deg]", "lines": lines}], ncol=1)
    write_csv(os.path.join(out, "fig3_periodic_family.csv"),
              ["K", "e", "dpsi0", "max_abs_psi_deg", "stable_planar", "stable_3d",
               "abs_mult_pitch_1", "abs_mult_pitch_2", "abs_mult_roll_1", "abs_mult_roll_2"],
              rows)
    return res


def _map_rows(maps: Sequence[Any]) -> list[list]:
    return [[m.params.K, m.params.e, m.params.B_fp, m.area, m.area_grid, m.stable_fraction,
             m.max_dpsi_pos, m.max_dpsi_neg, m.max_dphi, m.center, m.touches_edge] for m in maps]


MAP_HEADER = ["K", "e", "B_fp", "area", "area_grid", "stable_fraction", "max_dpsi_pos",
              "max_dpsi_neg", "max_dphi", "center", "touches_edge"]


def fig3(out: str, quick: bool, family: dict) -> tuple[dict, list]:
    kw = {"orbits": 5, "grid": (51, 27)} if quick else {"orbits": 20, "grid": (201, 101)}
    t0 = time.perf_counter()
    maps = sweep(fig3_param_sets(K_SET, E_SET), **kw)
    wall = time.perf_counter() - t0
    dots = {}
    for K in K_SET:
        d = family[K]["dpsi0_by_e"]
        dots[K] = [(d[round(e, 4)], e) for e in E_SET if e > 0 and round(e, 4) in d]
    figures.plot_stability_maps(maps, os.path.join(out, "fig3_stability.png"), dots=dots,
                                title="Fig. 3: allowable impulses at perigee, 20 orbits "
                                      "(dots: periodic solutions)")
    write_csv(os.path.join(out, "fig3_stability.csv"), MAP_HEADER, _map_rows(maps))
    write_csv(os.path.join(out, "fig3_boundaries.csv"), ["K", "e", "dpsi0", "dphi0"],
              [[m.params.K, m.params.e, x, y] for m in maps for x, y in m.boundary])
    return {"wall_s": wall, "settings": {k: list(v) if isinstance(v, tuple) else v
                                         for k, v in kw.items()}}, maps


def fig7(out: str, quick: bool, fig3_maps: list) -> list:
    kw = {"orbits": 5, "grid": (51, 27)} if quick else {"orbits": 20, "grid": (201, 101)}
    sets = [LibrationParams(K=K, e=e, B_fp=b) for K in (1.0, 0.5) for e in (0.0, 0.05, 0.1)
            for b in (0.1, 0.3)]
    maps = sweep(sets, **kw)
    base = [m for m in fig3_maps if m.params.K in (1.0, 0.5) and m.params.e in (0.0, 0.05, 0.1)]
    allm = base + maps
    figures.plot_stability_maps(allm, os.path.join(out, "fig7_stability_aero.png"),
                                by_eccentricity=True,
                                title="Fig. 7: allowable impulses with the atmosphere")
    write_csv(os.path.join(out, "fig7_stability_aero.csv"), MAP_HEADER, _map_rows(allm))
    return allm


def fig4(out: str) -> dict:
    th = np.radians(np.arange(-180, 181, 2.0))
    lines_b, lines_p, rows = [], [], []
    for e in (0.0, 0.05, 0.1, 0.2):
        r = b_fe_array(th, LibrationParams(e=e, B_fp=1.0).as_array())
        lines_b.append((np.degrees(th), r, f"e={e:g}", "-"))
        rows += [["B_fE/B_fp", e, 1.0, 1.0, float(t), float(v)] for t, v in zip(np.degrees(th), r)]
    for K in (1.0, 0.5):
        for e in (0.0, 0.05, 0.1):
            for b in (0.1, 0.5):
                pa = LibrationParams(K=K, e=e, B_fp=b).as_array()
                psi = equilibrium_pitch_array(th, pa)
                if K == 1.0:
                    lines_p.append((np.degrees(th), np.degrees(psi), f"e={e:g}, B_fp={b:g}", "-"))
                rows += [["psi_e_deg", e, b, K, float(t), float(np.degrees(v))]
                         for t, v in zip(np.degrees(th), psi)]
    pa = LibrationParams(K=1.0, e=0.1, B_fp=0.5).as_array()
    lines_p.append((np.degrees(th), np.degrees(equilibrium_pitch_array(th, pa, printed=True)),
                    "e=0.1, B_fp=0.5, printed Eq. 23", "k:"))
    figures.plot_lines(os.path.join(out, "fig4_aero.png"), [
        {"title": "B_fE(θ)/B_fp (Eq. 22, 200 miles, n = -6)", "xlabel": "θ [deg]",
         "ylabel": "B_fE/B_fp", "lines": lines_b, "hlines": [0.05]},
        {"title": "equilibrium ψ_e(θ), K = 1 (exact root; dotted: Eq. 23)", "xlabel": "θ [deg]",
         "ylabel": "ψ_e [deg]", "lines": lines_p}], ncol=2)
    write_csv(os.path.join(out, "fig4_aero.csv"), ["quantity", "e", "B_fp", "K", "theta_deg",
                                                   "value"], rows)
    return claims.aerodynamic_reach()


def _response_figure(out: str, name: str, title: str, cases: list, orbits: float,
                     law_of: Callable[[dict], Any] | None = None) -> None:
    panels, rows = [], []
    for c in cases:
        p = LibrationParams(**c["params"])
        law = law_of(c) if law_of else None
        tr = simulate(p, c["x0"], orbits, controller=law)
        o = orbits_of(tr.theta)[:len(tr.states)]
        psi_e = equilibrium_pitch_array(tr.theta[:len(tr.states)], p.as_array())
        lines = [(o, tr.states[:, 0], "ψ", "b-"), (o, tr.states[:, 2], "φ", "r-")]
        if p.B_fp > 0 or p.e > 0:
            lines.append((o, psi_e, "ψ_e", "k:"))
        status = f" tumbles at {tr.tumble_orbit:.2f}" if tr.tumbled else ""
        panels.append({"title": c["label"] + status, "xlabel": "orbits", "ylabel": "[rad]",
                       "lines": lines, "hlines": [math.pi / 2, -math.pi / 2]})
        rows += [[c["label"], tr.theta[k], *tr.states[k]] for k in range(len(tr.states))]
    figures.plot_lines(os.path.join(out, f"{name}.png"), panels, title=title, ncol=2)
    write_csv(os.path.join(out, f"{name}.csv"), ["case", "theta", "psi", "dpsi", "phi", "dphi"],
              rows)


def fig5(out: str, quick: bool) -> dict:
    cases = []
    for K in (1.0, 0.5):
        for e, b in ((0.0, 0.0), (0.05, 0.0), (0.0, 0.1), (0.05, 0.1)):
            cases.append({"params": {"K": K, "e": e, "B_fp": b}, "x0": [0, 0.5, 0, 0.5],
                          "label": f"K={K:g}, e={e:g}, B_fp={b:g}, ψ0'=φ0'=0.5"})
    _response_figure(out, "fig5_responses", "Fig. 5: responses with e and atmosphere", cases,
                     5.0)
    return claims.responses(orbits=5.0 if quick else 10.0)


def fig6(out: str, quick: bool) -> dict:
    cases = [{"params": {"K": 1.0}, "label": "K=1, e=0, B_f=0"},
             {"params": {"K": 0.5}, "label": "K=0.5, e=0"},
             {"params": {"K": 1.0, "e": 0.15}, "label": "K=1, e=0.15"},
             {"params": {"K": 1.0, "B_fp": 1.0}, "label": "K=1, e=0, B_f=1"}]
    for c in cases:
        c["x0"] = [0, 1.0, 0, 1.0]
    _response_figure(out, "fig6_instability", "Fig. 6: ψ0' = φ0' = 1; instability by parameters",
                     cases, 5.0)
    return claims.instability_examples(orbits=10.0 if quick else 20.0)


def fig9_10(out: str, quick: bool) -> dict:
    r = claims.damped_responses(orbits=6.0 if quick else 8.0)
    circ = [c for c in r["circular"]][:6] + [r["circular"][7], r["circular"][9]]
    cases = [{"params": {"K": c["K"], "B_fp": c["B_f"]}, "x0": [0, c["dpsi0"], 0, c["dpsi0"]],
              "mu": c["mu"], "label": f"K={c['K']:g}, B_f={c['B_f']:g}, μ={c['mu']:g}, "
                                      f"ψ0'=φ0'={c['dpsi0']:g}: T={c['damping_time']:.2f}"}
             for c in circ]
    _response_figure(out, "fig9_damped_circular", "Fig. 9: damped response, τ_max = 2", cases,
                     3.0, law_of=lambda c: Proportional(c["mu"], c["mu"]))
    cases = [{"params": {"K": c["K"], "e": c["e"], "B_fp": c["B_fp"]},
              "x0": [0, c["dpsi0"], 0, c["dpsi0"]], "mu": c["mu"],
              "label": f"K={c['K']:g}, e={c['e']:g}, B_fp={c['B_fp']:g}, μ={c['mu']:g}, "
                       f"ψ0'=φ0'={c['dpsi0']:g}: T={c['damping_time']:.2f}"}
             for c in r["elliptic"]]
    _response_figure(out, "fig10_damped_elliptic",
                     "Fig. 10: damped response in elliptic orbits, (τ_max)_p = 2, 200 miles",
                     cases, 6.0, law_of=lambda c: Proportional(c["mu"], c["mu"]))
    return r


def linear_gains(out: str, quick: bool) -> dict:
    p = LibrationParams(K=1.0, B_fp=0.1, tau1_max=2.0, tau2_max=2.0)
    best = linear.best_damping_gains(p)
    mus = np.linspace(0.0, 8.0, 81)
    pitch = [linear.axis_decay_rate(p, Proportional(m, 0.0), 0) for m in mus]
    roll = [linear.axis_decay_rate(p, Proportional(0.0, m), 1) for m in mus]
    direct = [float(-np.max(linear.closed_loop_eigenvalues(p, Proportional(m, m), "direct").real))
              for m in mus]
    scan_mu = np.arange(0.5, 8.01, 1.0 if quick else 0.25)
    scans = {d: linear.damping_time_scan(p, scan_mu, [0, d, 0, d], orbits=8.0)
             for d in (0.1, 1.0, 2.0)}
    figures.plot_lines(os.path.join(out, "linear_gains.png"), [
        {"title": "linear decay rate, K=1, B_f=0.1 (local modifications)", "xlabel": "μ",
         "ylabel": "decay rate [1/rad]",
         "lines": [(mus, pitch, "pitch (μ1)", "b-"), (mus, roll, "roll (μ2)", "r-"),
                   (mus, direct, "slowest mode, μ1=μ2, scipy eig", "k:")]},
        {"title": "nonlinear damping time, τ_max = 2, μ1 = μ2 = μ", "xlabel": "μ",
         "ylabel": "damping time [orbits]",
         "lines": [(scan_mu, np.minimum(s["damping_time_orbits"], 10.0), f"ψ0'=φ0'={d:g}", "-o")
                   for d, s in scans.items()]}], ncol=2)
    write_csv(os.path.join(out, "linear_gains.csv"), ["mu", "decay_pitch", "decay_roll",
                                                      "decay_slowest_direct"],
              [[m, a, b, c] for m, a, b, c in zip(mus, pitch, roll, direct)])
    write_csv(os.path.join(out, "linear_gains_nonlinear.csv"), ["dpsi0", "mu", "damping_time"],
              [[d, m, t] for d, s in scans.items() for m, t in zip(s["mu"], s["damping_time_orbits"])])
    return {"linear_best": best, "nonlinear": {str(d): {"preferred_mu": s["preferred_mu"],
                                                        "damping_time": s["preferred_damping_time"]}
                                               for d, s in scans.items()}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--quick", action="store_true", help="small grids, short horizons")
    args = parse_once(ap)
    os.makedirs(args.out, exist_ok=True)
    res: dict[str, Any] = {"quick": args.quick}
    steps = ["fig2", "periodic", "fig3", "fig7", "fig4", "fig5", "fig6", "fig9_10", "linear"]
    with tqdm(total=len(steps), unit="figure") as bar:
        for step in steps:
            bar.set_description(step)
            t0 = time.perf_counter()
            if step == "fig2":
                res["fig2"] = fig2(args.out, args.quick)
            elif step == "periodic":
                res["periodic"] = periodic_family(args.out, args.quick)
            elif step == "fig3":
                res["fig3_timing"], fig3_maps = fig3(args.out, args.quick, res["periodic"])
                res["fig3"] = claims.stability_claims(fig3_maps)
            elif step == "fig7":
                res["fig7"] = claims.stability_claims(fig7(args.out, args.quick, fig3_maps))
            elif step == "fig4":
                res["fig4"] = fig4(args.out)
            elif step == "fig5":
                res["fig5"] = fig5(args.out, args.quick)
            elif step == "fig6":
                res["fig6"] = fig6(args.out, args.quick)
            elif step == "fig9_10":
                res["fig9_10"] = fig9_10(args.out, args.quick)
            elif step == "linear":
                res["linear"] = linear_gains(args.out, args.quick)
            res.setdefault("step_wall_s", {})[step] = round(time.perf_counter() - t0, 2)
            bar.update(1)
    with open(os.path.join(args.out, "claims.json"), "w") as fh:
        json.dump(res, fh, indent=1, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))


if __name__ == "__main__":
    main()
