"""``libration simulate``: propagate one trajectory and print a summary (JSON) or write a CSV."""

from __future__ import annotations

import argparse
import math

import numpy as np

from gym_libration import defaults as D
from gym_libration.checks import check_number
from gym_libration.cli import CliError, dumps_json, output_file, report_written
from gym_libration.control import PD, NoControl, Proportional
from gym_libration.dynamics import equilibrium_pitch, jacobi_integral
from gym_libration.params import PAPER_N, PAPER_PERIGEE_ALT_KM, PAPER_TAU_MAX, VACUUM, LibrationParams
from gym_libration.propagate import METHODS, simulate, whole_steps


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
                                   "Angles in rad, rates in rad per rad of true anomaly. "
                                   "The defaults are the paper's circular, drag-free case "
                                   f"(K = {VACUUM['K']:g}, e = {VACUUM['e']:g}, B_fp = "
                                   f"{VACUUM['B_fp']:g}, psi0 = 0), NOT the environment's "
                                   f"Libration-v0 (K = {D.K:g}, e = {D.E:g}, B_fp = {D.B_FP:g}, "
                                   "psi0 = equilibrium): pass them to simulate the env's "
                                   "satellite.")
    p.add_argument("--K", type=float, default=VACUUM["K"], help="inertia parameter, 0 < K <= 1")
    p.add_argument("--e", type=float, default=VACUUM["e"], help="eccentricity, 0 <= e < 1")
    p.add_argument("--Bfp", type=float, default=VACUUM["B_fp"],
                   help="aerodynamic coefficient at perigee, 0 <= B_fp <= 1000")
    p.add_argument("--n", type=float, default=PAPER_N, help="density exponent (paper: -5 to -7)")
    p.add_argument("--perigee-alt-km", type=float, default=PAPER_PERIGEE_ALT_KM,
                   help="perigee altitude [km]")
    p.add_argument("--tau-max", type=float, default=PAPER_TAU_MAX,
                   help="flap torque bound at perigee, both axes")
    p.add_argument("--controller", choices=["none", "proportional", "pd"], default="none",
                   help="control law; its gains are the options below (an error without it)")
    for name, default, law in GAINS:
        p.add_argument(f"--{name}", type=float, default=None,
                       help=f"gain of --controller {law}, >= 0 (default {default:g} with it)")
    p.add_argument("--theta0", type=float, default=0.0, help="initial true anomaly [rad]")
    p.add_argument("--psi0", type=_psi0, default=0.0, help="initial pitch [rad] or 'equilibrium'")
    p.add_argument("--dpsi0", type=float, default=0.0, help="initial pitch rate [rad/rad]")
    p.add_argument("--phi0", type=float, default=0.0, help="initial roll [rad]")
    p.add_argument("--dphi0", type=float, default=0.0, help="initial roll rate [rad/rad]")
    p.add_argument("--orbits", type=float, default=5.0,
                   help="span [orbits], a whole number of steps of --step-deg")
    p.add_argument("--step-deg", type=float, default=3.0, help="integration step [deg]")
    p.add_argument("--method", choices=list(METHODS), default="rk4", help="integrator")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", metavar="FILE",
                   help="write theta,psi,dpsi,phi,dphi,u1,u2 (one row per sample; u1,u2 of the "
                        "last row are nan: no torque acts after it)")
    return p


#: Gain options: (name, default, the --controller they belong to).
GAINS = (("mu1", 1.0, "proportional"), ("mu2", 1.0, "proportional"), ("kp1", 0.0, "pd"),
         ("kd1", 1.0, "pd"), ("kp2", 0.0, "pd"), ("kd2", 1.0, "pd"))


def _gains(args: argparse.Namespace) -> dict[str, float]:
    """The gains of ``--controller`` (defaults filled in); CliError for a gain given without
    its controller or outside [0, inf)."""
    out = {}
    for name, default, law in GAINS:
        v = getattr(args, name)
        if v is not None and law != args.controller:
            raise CliError(f"--{name} is a gain of --controller {law} and would be ignored "
                           f"with --controller {args.controller}; add --controller {law}")
        if v is not None:
            try:
                check_number(f"--{name}", v, 0.0)  # the laws' rule for a gain
            except ValueError as exc:
                raise CliError(str(exc)) from None
        if law == args.controller:
            out[name] = default if v is None else v
    return out


def run(args: argparse.Namespace) -> int:
    params = LibrationParams(K=args.K, e=args.e, B_fp=args.Bfp, n=args.n,
                             perigee_alt_km=args.perigee_alt_km,
                             tau1_max=args.tau_max, tau2_max=args.tau_max)
    pa = params.as_array()
    psi0 = equilibrium_pitch(args.theta0, pa) if args.psi0 == "equilibrium" else args.psi0
    gains = _gains(args)
    whole_steps(args.orbits, args.step_deg, names=("--orbits", "--step-deg"))  # the flags' rule
    csv = output_file(args.csv, "--csv") if args.csv is not None else None  # "" refused
    law = {"none": NoControl, "proportional": Proportional, "pd": PD}[args.controller](**gains)
    x0 = np.array([psi0, args.dpsi0, args.phi0, args.dphi0], dtype=float)
    traj = simulate(params, x0, args.orbits, controller=law, theta0=args.theta0,
                    step_deg=args.step_deg, method=args.method)
    drift = None
    if (params.e == 0.0 and args.controller == "none" and len(traj.states) > 1
            and np.all(np.isfinite(traj.states))):
        H = np.array([jacobi_integral(*s, pa) for s in traj.states])
        drift = float(np.max(np.abs(H - H[0])))
    out = {
        "tumbled": traj.tumbled, "tumble_orbit": traj.tumble_orbit,
        "tumble_axis": traj.tumble_axis,
        "tumble_sign": traj.tumble_sign if traj.tumbled else None,
        "max_abs_psi": traj.max_abs_psi, "max_abs_phi": traj.max_abs_phi,
        "final_state": [float(v) for v in traj.final_state], "jacobi_drift": drift,
        "psi0": float(psi0), "orbits": args.orbits, "method": args.method,
        "step_deg": args.step_deg, "params": {**params.to_dict(), "C1": params.C1},
    }
    if gains:
        out["gains"] = gains
    if csv:
        n = len(traj.theta)
        u = np.vstack([traj.torques, np.full((1, 2), np.nan)])[:n]
        np.savetxt(csv, np.column_stack([traj.theta, traj.states, u]), delimiter=",",
                   header="theta,psi,dpsi,phi,dphi,u1,u2", comments="")
    if args.json:
        print(dumps_json(out))
    else:
        status = (f"tumbled ({traj.tumble_axis}, sign {traj.tumble_sign:+d}) at orbit "
                  f"{traj.tumble_orbit:.3f}" if traj.tumbled else "no tumble")
        print(f"{args.orbits:g} orbits, {args.method}, step {args.step_deg:g} deg: {status}")
        print(f"max |psi| = {traj.max_abs_psi:.6f} rad, max |phi| = {traj.max_abs_phi:.6f} rad")
        print("final state [psi, dpsi, phi, dphi] = "
              + ", ".join(f"{v:.6f}" for v in traj.final_state))
        if drift is not None:
            print(f"Jacobi integral drift = {drift:.3e}")
    if csv:
        report_written([csv], to_stderr=args.json)
    return 0
