"""``libration evaluate``: run a policy over a scenario suite and report the damping metrics."""

from __future__ import annotations

import argparse
import math

from gym_libration.benchmark.evaluation import Rollout, rollout, summarize
from gym_libration.benchmark.policies import make_policy
from gym_libration.benchmark.scenarios import SUITES, load_scenarios


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "evaluate", help="evaluate a policy on a scenario suite (damping metrics)",
        description="Run a policy through the environment on every scenario (one batched "
                    "rollout) and report damping time [orbits], tumbling, residual amplitude "
                    "[rad], control effort and return.")
    p.add_argument("--policy", required=True, metavar="SPEC",
                   help="none | proportional:mu1=..,mu2=.. | pd:kp1=..,kd1=..,kp2=..,kd2=.. | "
                        "tuned-proportional | tuned-pd | paper-proportional | "
                        "sb3:PATH[,config=FILE|none][,vecnormalize=FILE|none][,algo=ppo|sac] "
                        "(PATH a .zip or a directory holding model.zip; the run's config.yml "
                        "and vecnormalize.pkl are found beside it, in its training run or in "
                        "rl_zoo3's layout, else refused) | any registered prefix. SB3 models "
                        "and vecnormalize.pkl are pickles: loading one runs its code, load only "
                        "files you trust")
    p.add_argument("--scenarios", default="standard", metavar="FILE|SUITE",
                   help=f"a scenario JSON file or a shipped suite {list(SUITES)}")
    p.add_argument("--horizon", type=float, default=None, metavar="ORBITS",
                   help="evaluation horizon for every scenario [orbits], a whole number in "
                        "[2, 1000] as the scenario files' 'orbits' (default: each scenario's "
                        "'orbits', 10)")
    p.add_argument("--bounds", metavar="FILE",
                   help="minimum-time bounds, a JSON object {scenario name: orbits or null} "
                        "(`libration bounds`), for the optimality score; default: the shipped "
                        "suites' bounds, the optimal cache for other scenarios")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--plot", metavar="FILE", help="draw the responses (psi - psi_e, phi) to FILE")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def _progress(enabled: bool):
    if not enabled:
        return None, lambda: None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=None, unit="step", desc="evaluate", leave=False)

    def update(k: int, total: int) -> None:
        bar.total = total
        bar.update(k - bar.n)

    return update, bar.close


def _fmt(v: float | None, spec: str = ".3f") -> str:
    return "inf" if v is None else format(v, spec)


def _table(result: dict) -> str:
    rows = [f"{'scenario':32s} {'damp[orb]':>9s} {'tumbled':>7s} {'res_psi':>8s} "
            f"{'res_phi':>8s} {'effort':>8s} {'return':>9s} {'bound':>7s}"]
    for r in result["scenarios"]:
        bnd = "-" if r.get("bound_orbits") is None else _fmt(r["bound_orbits"])
        rows.append(f"{r['name'][:32]:32s} {_fmt(r['damping_time_orbits']):>9s} "
                    f"{r['tumbled']!s:>7s} {_fmt(r['residual_psi'], '.4f'):>8s} "
                    f"{_fmt(r['residual_phi'], '.4f'):>8s} {r['control_effort']:8.3f} "
                    f"{r['return']:9.3f} {bnd:>7s}")
    s = result["summary"]
    rows.append(f"policy {result['policy']}: median damping time "
                f"{_fmt(s['median_damping_time_orbits'])} orbits, settled "
                f"{100 * s['settled_fraction']:.0f}%, tumbles {s['tumbles']}/{s['n_scenarios']}")
    score = "none" if s["optimality_score"] is None else f"{s['optimality_score']:.3f}"
    rows.append(f"optimality score {score} ({s['n_bounds']} of "
                f"{s['n_scenarios']} scenarios with a bound), mean damping time capped at the "
                f"horizon {_fmt(s['mean_damping_time_capped_orbits'])} orbits")
    return "\n".join(rows)


def _plot(path: str, ro: Rollout, policy: str, scenarios: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from gym_libration.dynamics import equilibrium_pitch_array

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for i, sc in enumerate(ro.scenarios):
        th, xs, _ = ro.member(i)
        orb = (th - th[0]) / (2 * math.pi)
        psi_e = equilibrium_pitch_array(th, sc.params().as_array())
        color = "tab:red" if ro.tumbled[i] else "tab:blue"
        axes[0].plot(orb, xs[:, 0] - psi_e, color=color, lw=0.6, alpha=0.6)
        axes[1].plot(orb, xs[:, 2], color=color, lw=0.6, alpha=0.6)
    for ax, label in zip(axes, (r"$\psi - \psi_e$ [rad]", r"$\phi$ [rad]")):
        ax.axhspan(-0.02, 0.02, color="0.85", zorder=0)
        ax.set_ylabel(label)
        ax.set_ylim(-np.pi / 2, np.pi / 2)
    axes[1].set_xlabel("orbits")
    axes[0].set_title(f"{policy} on {scenarios}: {len(ro.scenarios)} scenarios "
                      f"(red: tumbled; grey band: metric tolerance 0.02 rad)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    from gym_libration.cli import dumps_json, figure_formats, output_file, report_written

    plot = (output_file(args.plot, "--plot", suffix=".png", formats=figure_formats())
            if args.plot else None)  # checked before any work
    policy = make_policy(args.policy)
    scenarios = load_scenarios(args.scenarios)
    bounds = None
    if args.bounds:
        from gym_libration.benchmark.bounds import read_bounds

        bounds = read_bounds(args.bounds, scenarios)  # validated before the rollout
    update, close = _progress(not args.json and not args.no_progress)
    try:
        ro = rollout(policy, scenarios, args.horizon, progress=update)
    finally:
        close()
    result = summarize(ro, args.policy, args.horizon, bounds=bounds)
    if plot:
        _plot(plot, ro, args.policy, args.scenarios)
    print(dumps_json(result) if args.json else _table(result))
    if plot:
        report_written([plot], to_stderr=args.json)
    return 0
