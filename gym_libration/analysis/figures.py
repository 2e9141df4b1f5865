"""Drawing of the paper's figures (matplotlib, Agg backend, imported lazily).

Each function takes computed results (no physics here) and writes one PNG. They are used by
``scripts/reproduce_figures.py`` and by the CLI's ``--png`` options.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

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
