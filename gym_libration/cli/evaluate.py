"""``libration evaluate``: run a policy over a scenario suite and report the damping metrics."""

from __future__ import annotations

import argparse
import math

from gym_libration.benchmark.evaluation import Rollout, rollout, summarize
from gym_libration.benchmark.policies import make_policy
from gym_libration.suites.scenarios import SUITES, load_scenarios

#: The SPEC of each registered policy prefix as ``--help`` shows it
#: (tests/test_cli_outputs.py holds it against ``policy_prefixes()``).
SPEC_FORMS = {
    "none": "none",
    "proportional": "proportional:mu1=..,mu2=..",
    "pd": "pd:kp1=..,kd1=..,kp2=..,kd2=..",
    "tracking-pd": "tracking-pd:kp1=..,kd1=..,kp2=..,kd2=..",
    "tuned-proportional": "tuned-proportional",
    "tuned-pd": "tuned-pd",
    "tuned-tracking-pd": "tuned-tracking-pd",
    "paper-proportional": "paper-proportional",
    "optimal": "optimal (the minimum-time sequence of each scenario; a scenario not in the "
               "on-disk cache is solved first, with a progress bar: 4 to 8 minutes for the "
               "standard suite on a fresh 2-core machine, then read from the cache)",
    "sb3": "sb3:PATH[,config=FILE|none][,vecnormalize=FILE|none][,algo=ppo|sac] (PATH a .zip "
           "or a directory holding model.zip; the run's config.yml and vecnormalize.pkl are "
           "found beside it, in its training run or in rl_zoo3's layout, else refused)",
}


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "evaluate", help="evaluate a policy on a scenario suite (damping metrics)",
        description="Run a policy through the environment on every scenario (one batched "
                    "rollout) and report damping time [orbits], tumbling, residual amplitude "
                    "[rad], control effort and return.")
    p.add_argument("--policy", required=True, metavar="SPEC",
                   help=" | ".join(SPEC_FORMS.values()) + " | any registered prefix. SB3 "
                        "models and vecnormalize.pkl are pickles: loading one runs its code, "
                        "load only files you trust")
    p.add_argument("--scenarios", default="standard", metavar="FILE|SUITE",
                   help=f"a scenario JSON file or a shipped suite {list(SUITES)}")
    p.add_argument("--horizon", type=float, default=None, metavar="ORBITS",
                   help="evaluation horizon for every scenario [orbits], a whole number in "
                        "[2, 1000] as the scenario files' 'orbits' (default: each scenario's "
                        "'orbits', 10)")
    p.add_argument("--bounds", metavar="FILE",
                   help="best known damping times, a bounds file {scenario name: "
                        "{bound_orbits, source, status}} (`libration bounds`; the plain "
                        "{name: orbits or null} of 0.3.0 reads too), for the optimality score; "
                        "default: the shipped suites' bounds, the optimal cache for other "
                        "scenarios")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--plot", metavar="FILE",
                   help="draw the responses (psi - psi_ref, phi, with the metric's band about "
                        "the reference motion) to FILE")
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
    score = ("none" if s["optimality_score"] is None else f"{s['optimality_score']:.3f}")
    if s.get("optimality_score_reason"):
        rows.append(s["optimality_score_reason"])
    rows.append(f"optimality score {score} (fraction of the best known time, capped at 1; "
                f"{s['n_bounds']} of {s['n_scenarios']} scenarios with a bound, faster than "
                f"it on {s['beats_best_known']}), mean damping time capped at the horizon "
                f"{_fmt(s['mean_damping_time_capped_orbits'])} orbits")
    return "\n".join(rows)


def plot_figure(ro: Rollout, policy: str, scenarios: str):
    """The responses of every member of ``ro``: ``ψ − ψ_ref`` (the deviation from the reference
    motion, :mod:`gym_libration.reference`) and ``φ`` [rad] against orbits, with the metric's
    band (±0.02 rad) about the reference, where a settled run ends; red: tumbled."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from gym_libration import defaults as D
    from gym_libration.reference import reference_motion

    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for i, sc in enumerate(ro.scenarios):
        th, xs, _ = ro.member(i)
        orb = (th - th[0]) / (2 * math.pi)
        ref = reference_motion(sc.params(), ro.step_deg, float(th[0])).states
        psi_ref = ref[np.arange(len(th)) % len(ref), 0]
        color = "tab:red" if ro.tumbled[i] else "tab:blue"
        axes[0].plot(orb, xs[:, 0] - psi_ref, color=color, lw=0.6, alpha=0.6)
        axes[1].plot(orb, xs[:, 2], color=color, lw=0.6, alpha=0.6)
    for ax, label in zip(axes, (r"$\psi - \psi_{ref}$ [rad]", r"$\phi$ [rad]")):
        ax.axhspan(-D.TOL, D.TOL, color="0.8", zorder=0)
        ax.set_ylabel(label)
        ax.set_ylim(-np.pi / 2, np.pi / 2)
    axes[1].set_xlabel("orbits")
    fig.suptitle(f"{policy} on {scenarios}: {len(ro.scenarios)} scenarios\n"
                 f"red: tumbled; grey: the metric's band ±{D.TOL:g} rad about the reference "
                 f"motion", fontsize=10)
    fig.tight_layout()
    return fig


def _plot(path: str, ro: Rollout, policy: str, scenarios: str) -> None:
    import matplotlib.pyplot as plt

    fig = plot_figure(ro, policy, scenarios)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    from gym_libration.cli import dumps_json, figure_formats, output_file, report_written

    plot = (output_file(args.plot, "--plot", suffix=".png", formats=figure_formats())
            if args.plot is not None else None)  # checked before any work ("" refused)
    policy = make_policy(args.policy)
    scenarios = load_scenarios(args.scenarios)
    bounds = bounds_settings = None
    if args.bounds is not None:  # "" is refused, not taken for "no file"
        from gym_libration.suites.bounds import read_bound_settings, read_bounds

        bounds = read_bounds(args.bounds, scenarios)  # validated before the rollout
        bounds_settings = read_bound_settings(args.bounds)
    update, close = _progress(not args.json and not args.no_progress)
    try:
        ro = rollout(policy, scenarios, args.horizon, progress=update)
    finally:
        close()
    result = summarize(ro, args.policy, args.horizon, bounds=bounds,
                       bounds_settings=bounds_settings)
    if plot:
        _plot(plot, ro, args.policy, args.scenarios)
    print(dumps_json(result) if args.json else _table(result))
    if plot:
        report_written([plot], to_stderr=args.json)
    return 0
