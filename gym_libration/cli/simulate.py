"""``libration simulate``: propagate one trajectory and print a summary (JSON) or write a CSV."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from gym_libration.control import PD, NoControl, Proportional
from gym_libration.dynamics import equilibrium_pitch, jacobi_integral
from gym_libration.params import PAPER_PERIGEE_ALT_KM, LibrationParams
from gym_libration.propagate import METHODS, simulate


def _psi0(text: str) -> float | str:
    if text == "equilibrium":
        return text
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number or 'equilibrium', got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return v


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("simulate", help="propagate one trajectory (Eqs. 5, 21, 24-27)",
                       description="Propagate one libration trajectory over true anomaly. "
                                   "Angles in rad, rates in rad per rad of true anomaly.")
    p.add_argument("--K", type=float, default=1.0, help="inertia parameter, 0 < K <= 1")
    p.add_argument("--e", type=float, default=0.0, help="eccentricity, 0 <= e < 1")
    p.add_argument("--Bfp", type=float, default=0.0, help="aerodynamic coefficient at perigee")
    p.add_argument("--n", type=float, default=-6.0, help="density exponent (paper: -5 to -7)")
    p.add_argument("--perigee-alt-km", type=float, default=PAPER_PERIGEE_ALT_KM)
    p.add_argument("--tau-max", type=float, default=2.0,
                   help="flap torque bound at perigee, both axes")
    p.add_argument("--controller", choices=["none", "proportional", "pd"], default="none")
    p.add_argument("--mu1", type=float, default=1.0)
    p.add_argument("--mu2", type=float, default=1.0)
    p.add_argument("--kp1", type=float, default=0.0)
    p.add_argument("--kd1", type=float, default=1.0)
    p.add_argument("--kp2", type=float, default=0.0)
    p.add_argument("--kd2", type=float, default=1.0)
    p.add_argument("--theta0", type=float, default=0.0, help="initial true anomaly [rad]")
    p.add_argument("--psi0", type=_psi0, default=0.0, help="initial pitch [rad] or 'equilibrium'")
    p.add_argument("--dpsi0", type=float, default=0.0)
    p.add_argument("--phi0", type=float, default=0.0)
    p.add_argument("--dphi0", type=float, default=0.0)
    p.add_argument("--orbits", type=float, default=5.0)
    p.add_argument("--step-deg", type=float, default=3.0)
    p.add_argument("--method", choices=list(METHODS), default="rk4")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", metavar="FILE", help="write theta,psi,dpsi,phi,dphi,u1,u2")
    return p


def run(args: argparse.Namespace) -> int:
    params = LibrationParams(K=args.K, e=args.e, B_fp=args.Bfp, n=args.n,
                             perigee_alt_km=args.perigee_alt_km,
                             tau1_max=args.tau_max, tau2_max=args.tau_max)
    pa = params.as_array()
    psi0 = equilibrium_pitch(args.theta0, pa) if args.psi0 == "equilibrium" else args.psi0
    law = {"none": NoControl(), "proportional": Proportional(args.mu1, args.mu2),
           "pd": PD(args.kp1, args.kd1, args.kp2, args.kd2)}[args.controller]
    x0 = np.array([psi0, args.dpsi0, args.phi0, args.dphi0], dtype=float)
    traj = simulate(params, x0, args.orbits, controller=law, theta0=args.theta0,
                    step_deg=args.step_deg, method=args.method)
    drift = None
    if params.e == 0.0 and args.controller == "none":
        H = np.array([jacobi_integral(*s, pa) for s in traj.states])
        drift = float(np.max(np.abs(H - H[0])))
    out = {
        "tumbled": traj.tumbled, "tumble_orbit": traj.tumble_orbit,
        "tumble_axis": traj.tumble_axis,
        "tumble_sign": traj.tumble_sign if traj.tumbled else None,
        "max_abs_psi": traj.max_abs_psi, "max_abs_phi": traj.max_abs_phi,
        "final_state": [float(v) for v in traj.final_state], "jacobi_drift": drift,
        "psi0": float(psi0), "orbits": args.orbits, "method": args.method,
        "step_deg": args.step_deg, "params": params.to_dict(),
    }
    if args.csv:
        n = len(traj.theta)
        u = np.vstack([traj.torques, np.full((1, 2), np.nan)])[:n]
        np.savetxt(args.csv, np.column_stack([traj.theta, traj.states, u]), delimiter=",",
                   header="theta,psi,dpsi,phi,dphi,u1,u2", comments="")
    if args.json:
        print(json.dumps(out))
    else:
        status = (f"tumbled ({traj.tumble_axis}, sign {traj.tumble_sign:+d}) at orbit "
                  f"{traj.tumble_orbit:.3f}" if traj.tumbled else "no tumble")
        print(f"{args.orbits:g} orbits, {args.method}, step {args.step_deg:g} deg: {status}")
        print(f"max |psi| = {traj.max_abs_psi:.6f} rad, max |phi| = {traj.max_abs_phi:.6f} rad")
        print("final state [psi, dpsi, phi, dphi] = "
              + ", ".join(f"{v:.6f}" for v in traj.final_state))
        if drift is not None:
            print(f"Jacobi integral drift = {drift:.3e}")
    return 0
