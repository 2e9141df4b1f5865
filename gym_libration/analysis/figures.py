"""Drawing of the paper's figures and of the demo's comparison (matplotlib, Agg backend,
imported lazily).

Each function takes computed results and writes one PNG. They are used by
``scripts/reproduce_figures.py``, the CLI's ``--png`` options and ``libration demo``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..dynamics import equilibrium_pitch_array

#: Figure resolution [dots per inch]; small enough for PNGs under 200 KB.
DPI = 72


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: str) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    _pyplot().close(fig)


def plot_stability_maps(maps: Sequence[Any], path: str, title: str | None = None,
                        by_eccentricity: bool = False,
                        dots: dict[float, Sequence[tuple[float, float]]] | None = None) -> None:
    """Allowable impulsive disturbances (Figs. 3, 7): one panel per ``K`` (or per ``(K, e)``
    with ``by_eccentricity``), one boundary per map; a single map also shows its stable cells.

    :param maps: :class:`gym_libration.analysis.stability.StabilityMap` objects.
    :param dots: per ``K``, ``(ψ0', e)`` of periodic solutions drawn as dots on ``φ0' = 0``.
    """
    plt = _pyplot()
    key = (lambda m: (m.params.K, m.params.e)) if by_eccentricity else (lambda m: (m.params.K,))
    groups = sorted({key(m) for m in maps}, key=lambda k: (-k[0],) + tuple(k[1:]))
    ncol = min(3 if by_eccentricity else 2, len(groups))
    nrow = (len(groups) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.9 * nrow), squeeze=False)
    for ax, g in zip(axes.ravel(), groups):
        sel = [m for m in maps if key(m) == g]
        if len(maps) == 1:
            m = sel[0]
            ax.pcolormesh(m.dpsi, m.dphi, m.mask.astype(float), cmap="Greys", vmin=0, vmax=2.5,
                          shading="nearest")
        for m in sel:
            lab = (f"B_fp={m.params.B_fp:g}" if by_eccentricity else f"e={m.params.e:g}"
                   + (f", B_fp={m.params.B_fp:g}" if m.params.B_fp else ""))
            ax.plot(m.boundary[:, 0], m.boundary[:, 1], lw=1.1, label=lab)
        pts = (dots or {}).get(g[0], [])
        if pts:
            ax.plot([d for d, _ in pts], [0.0] * len(pts), "k.", ms=5)
        ax.axhline(0, color="k", lw=0.4)
        ax.axvline(0, color="k", lw=0.4)
        ax.set_xlabel("ψ0' [rad/rad]")
        ax.set_ylabel("φ0' [rad/rad]")
        ax.set_title(f"K = {g[0]:g}" + (f", e = {g[1]:g}" if by_eccentricity else ""))
        ax.legend(fontsize=7, loc="upper right")
    for ax in axes.ravel()[len(groups):]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    _save(fig, path)


def plot_lines(path: str, panels: Sequence[dict], title: str | None = None,
               ncol: int = 2, panel_size: tuple[float, float] = (5.0, 3.2)) -> None:
    """Generic panels of curves.

    :param panels: each ``{"title", "xlabel", "ylabel", "lines": [(x, y, label, style)],
        "hlines": [y, ...] (optional)}``.
    :param panel_size: width and height of one panel [in].
    """
    plt = _pyplot()
    ncol = min(ncol, len(panels))
    nrow = (len(panels) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(panel_size[0] * ncol, panel_size[1] * nrow),
                             squeeze=False)
    for ax, p in zip(axes.ravel(), panels):
        for x, y, label, style in p["lines"]:
            ax.plot(x, y, style, lw=1.0, ms=3, label=label)
        for y in p.get("hlines", []):
            ax.axhline(y, color="k", lw=0.5, ls=":")
        ax.set_title(p.get("title", ""), fontsize=9)
        ax.set_xlabel(p.get("xlabel", ""))
        ax.set_ylabel(p.get("ylabel", ""))
        if any(label for _, _, label, _ in p["lines"]):
            ax.legend(fontsize=7)
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    _save(fig, path)


def plot_comparison(result: dict[str, Any], rollouts: dict[str, Any], path: str,
                    hard: int) -> None:
    """The demo's figure: (top) the damping time [orbits] of every scenario for every policy,
    unsettled ones on the 'not settled' line, and (bottom) ``ψ − ψ_e`` and ``φ`` [rad] of
    scenario ``hard`` for every policy overlaid.

    :param result: :func:`gym_libration.benchmark.comparison.compare`'s result.
    :param rollouts: policy name → its :class:`~gym_libration.benchmark.evaluation.Rollout`.
    :param hard: index of the overlaid scenario
        (:func:`~gym_libration.benchmark.comparison.hard_scenario`).
    """
    plt = _pyplot()
    names = list(result["policies"])
    scs = rollouts[names[0]].scenarios
    horizon = max(s.orbits for s in scs)
    top = horizon + 0.6
    fig = plt.figure(figsize=(12, 9), layout="constrained")
    gs = fig.add_gridspec(3, 1, height_ratios=[1.3, 1, 1])
    ax0 = fig.add_subplot(gs[0])
    x = np.arange(len(scs))
    width = 0.8 / len(names)
    for k, name in enumerate(names):
        rows = result["policies"][name]["evaluation"]["scenarios"]
        y = np.array([top if r["damping_time_orbits"] is None else r["damping_time_orbits"]
                      for r in rows])
        med = result["policies"][name]["aggregate"]["median_damping_time_orbits"]
        label = f"{name} (median {'inf' if med is None else f'{med:.2f}'})"
        ax0.bar(x + (k - (len(names) - 1) / 2) * width, y, width, label=label)
    ax0.axhline(top, color="k", lw=0.5, ls=":")
    ax0.text(len(scs) - 0.5, top, "not settled / tumbled", ha="right", va="bottom", fontsize=8)
    ax0.set_xticks(x, [s.name for s in scs], rotation=90, fontsize=6)
    ax0.set_ylabel("damping time [orbits]")
    ax0.set_ylim(0, top + 0.6)
    ax0.legend(fontsize=8, ncol=min(len(names), 3), loc="upper left")
    ax0.set_title("Damping time per scenario (standard metric: tol 0.02 rad, rate tol 0.02)")
    ax1 = fig.add_subplot(gs[1])
    ax2 = fig.add_subplot(gs[2], sharex=ax1)
    sc = scs[hard]
    for name in names:
        th, xs, _ = rollouts[name].member(hard)
        orb = (th - th[0]) / (2 * math.pi)
        psi_e = equilibrium_pitch_array(th, sc.params().as_array())
        ax1.plot(orb, xs[:, 0] - psi_e, lw=1, label=name)
        ax2.plot(orb, xs[:, 2], lw=1, label=name)
    for ax, lab in ((ax1, r"$\psi - \psi_e$ [rad]"), (ax2, r"$\phi$ [rad]")):
        ax.axhspan(-0.02, 0.02, color="0.88", zorder=0)
        ax.set_ylabel(lab)
    ax1.set_title(f"Responses on {sc.name} (K={sc.K:g}, e={sc.e:g}, B_fp={sc.B_fp:g}, "
                  f"psi0'={sc.dpsi0:g}, phi0'={sc.dphi0:g})")
    ax1.legend(fontsize=8, ncol=3)
    ax2.set_xlabel("orbits from the disturbance")
    fig.savefig(path, dpi=110)
    plt.close(fig)
