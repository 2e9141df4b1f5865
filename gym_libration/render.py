"""Frames of the libration environment drawn in plain numpy (no plotting library).

:func:`render_frame` returns a ``uint8`` H×W×3 image with three panels:

* left: the orbit to scale (Earth at the focus, radius ``R/r_p``), the satellite at its true
  anomaly θ, and its axis at the pitch angle ψ from the local vertical (radial line);
* right top: pitch: the local vertical (grey), the moving equilibrium ψ_e (green) and the
  satellite's axis at ψ (blue), with the pitch flap deflection ``a_1`` as a bar underneath;
* right bottom: roll: the local vertical (grey) and the axis at φ (orange), with the roll flap
  deflection ``a_2`` as a bar underneath (bars run from the centre, full width = ±1).

Every panel is labelled in a built-in 3×5 pixel font: ``ORBIT`` (orbits since θ = 0 and θ
in degrees) on the left, ``PITCH PSI`` and ``ROLL PHI`` [rad] over the right panels, and the
flap bars ``A1`` and ``A2`` with their deflections.

It is cheap (a few small array operations per primitive), so ``RecordVideo`` can use it.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .params import LibrationParams

BG = (255, 255, 255)
GREY = (170, 170, 170)
EARTH = (120, 170, 230)
ORBIT = (60, 60, 60)
SAT = (200, 30, 30)
PITCH = (30, 80, 200)
ROLL = (230, 120, 20)
EQUI = (40, 160, 60)


def _segment(img: np.ndarray, x0: float, y0: float, x1: float, y1: float,
             color: tuple[int, int, int], width: float = 2.0) -> None:
    """Draw a thick segment from (x0, y0) to (x1, y1) [px] (distance test over its box)."""
    h, w = img.shape[:2]
    r = 0.5 * width
    i0, i1 = max(int(min(y0, y1) - r), 0), min(int(max(y0, y1) + r) + 1, h)
    j0, j1 = max(int(min(x0, x1) - r), 0), min(int(max(x0, x1) + r) + 1, w)
    if i0 >= i1 or j0 >= j1:
        return
    yy, xx = np.mgrid[i0:i1, j0:j1]
    dx, dy = x1 - x0, y1 - y0
    ll = dx * dx + dy * dy
    t = np.clip(((xx - x0) * dx + (yy - y0) * dy) / ll, 0.0, 1.0) if ll > 0 else 0.0
    d2 = (xx - x0 - t * dx) ** 2 + (yy - y0 - t * dy) ** 2
    img[i0:i1, j0:j1][d2 <= r * r] = color


def _disc(img: np.ndarray, cx: float, cy: float, radius: float,
          color: tuple[int, int, int]) -> None:
    h, w = img.shape[:2]
    i0, i1 = max(int(cy - radius), 0), min(int(cy + radius) + 1, h)
    j0, j1 = max(int(cx - radius), 0), min(int(cx + radius) + 1, w)
    if i0 >= i1 or j0 >= j1:
        return
    yy, xx = np.mgrid[i0:i1, j0:j1]
    img[i0:i1, j0:j1][(xx - cx) ** 2 + (yy - cy) ** 2 <= radius * radius] = color


def _bar(img: np.ndarray, cx: float, cy: float, half: float, a: float,
         color: tuple[int, int, int]) -> None:
    """Deflection bar: a grey frame of ±1 and a filled part from the centre to ``a``."""
    _segment(img, cx - half, cy, cx + half, cy, GREY, 1.0)
    _segment(img, cx, cy - 6, cx, cy + 6, GREY, 1.0)
    a = float(np.clip(a, -1.0, 1.0))
    if a != 0.0:
        _segment(img, cx, cy, cx + a * half, cy, color, 8.0)


#: A 3×5 pixel font (rows top to bottom, ``#`` lit) for the labels.
_FONT = {
    "A": ("###", "#.#", "###", "#.#", "#.#"), "B": ("##.", "#.#", "##.", "#.#", "##."),
    "C": ("###", "#..", "#..", "#..", "###"), "D": ("##.", "#.#", "#.#", "#.#", "##."),
    "E": ("###", "#..", "##.", "#..", "###"), "G": ("###", "#..", "#.#", "#.#", "###"),
    "H": ("#.#", "#.#", "###", "#.#", "#.#"), "I": ("###", ".#.", ".#.", ".#.", "###"),
    "L": ("#..", "#..", "#..", "#..", "###"), "O": ("###", "#.#", "#.#", "#.#", "###"),
    "P": ("###", "#.#", "###", "#..", "#.."), "R": ("##.", "#.#", "##.", "#.#", "#.#"),
    "S": ("###", "#..", "###", "..#", "###"), "T": ("###", ".#.", ".#.", ".#.", ".#."),
    "0": ("###", "#.#", "#.#", "#.#", "###"), "1": (".#.", "##.", ".#.", ".#.", "###"),
    "2": ("###", "..#", "###", "#..", "###"), "3": ("###", "..#", "###", "..#", "###"),
    "4": ("#.#", "#.#", "###", "..#", "..#"), "5": ("###", "#..", "###", "..#", "###"),
    "6": ("###", "#..", "###", "#.#", "###"), "7": ("###", "..#", "..#", "..#", "..#"),
    "8": ("###", "#.#", "###", "#.#", "###"), "9": ("###", "#.#", "###", "..#", "###"),
    ".": ("...", "...", "...", "...", ".#."), "-": ("...", "...", "###", "...", "..."),
    "+": ("...", ".#.", "###", ".#.", "..."), "=": ("...", "###", "...", "###", "..."),
    " ": ("...", "...", "...", "...", "..."),
}
_GLYPHS = {ch: np.array([[c == "#" for c in row] for row in rows]) for ch, rows in _FONT.items()}
TEXT = (20, 20, 20)


def _text(img: np.ndarray, x: float, y: float, text: str, color: tuple[int, int, int] = TEXT,
          scale: int = 2) -> None:
    """Write ``text`` (the characters of :data:`_FONT`) with its top-left corner at (x, y)."""
    h, w = img.shape[:2]
    for k, ch in enumerate(text.upper()):
        g = np.kron(_GLYPHS.get(ch, _GLYPHS[" "]), np.ones((scale, scale), dtype=bool))
        i0, j0 = int(y), int(x) + k * 4 * scale
        i1, j1 = min(i0 + g.shape[0], h), min(j0 + g.shape[1], w)
        if i0 < 0 or j0 < 0 or i0 >= i1 or j0 >= j1:
            continue
        img[i0:i1, j0:j1][g[:i1 - i0, :j1 - j0]] = color


def render_frame(theta: float, state: np.ndarray, params: LibrationParams, psi_e: float,
                 action: np.ndarray | None = None, height: int = 400,
                 width: int = 600) -> np.ndarray:
    """One frame (``uint8``, height × width × 3).

    :param theta: true anomaly [rad]. :param state: ``[ψ, ψ', φ, φ']`` [rad, rad/rad].
    :param params: the parameters (orbit shape ``e`` and ``R/r_p``).
    :param psi_e: moving equilibrium ``ψ_e(θ)`` [rad].
    :param action: the flap deflections ``(a_1, a_2)`` last applied [-], or ``None``.
    """
    img = _background(params.e, params.R_over_rp, height, width).copy()
    psi, phi = float(state[0]), float(state[2])
    a1, a2 = (0.0, 0.0) if action is None else (float(action[0]), float(action[1]))

    # Left: the satellite on its orbit, its axis turned by ψ from the local vertical (radial).
    e = params.e
    lw = 0.5 * width
    scale, fx, fy = _orbit_frame(e, height, width)
    rs = (1.0 + e) / (1.0 + e * math.cos(theta)) * scale
    sx, sy = fx + rs * math.cos(theta), fy - rs * math.sin(theta)
    ang = theta + psi  # axis direction: local vertical (radial) turned by the pitch angle
    rod = 0.12 * min(lw, height)
    _segment(img, sx - rod * math.cos(ang), sy + rod * math.sin(ang),
             sx + rod * math.cos(ang), sy - rod * math.sin(ang), PITCH, 3.0)
    _disc(img, sx, sy, 6.0, SAT)
    _text(img, 8, 8, f"ORBIT {theta / (2 * math.pi):.2f}")
    _text(img, 8, 22, f"THETA {math.degrees(theta) % 360:.0f} DEG")

    # Right: pitch (top) and roll (bottom), axis against the local vertical (up).
    cx = 0.75 * width
    half = 0.18 * width
    for row, (angle, color, a, ref) in enumerate(((psi, PITCH, a1, psi_e), (phi, ROLL, a2, 0.0))):
        cy = (0.25 + 0.5 * row) * height - 0.04 * height
        length = 0.15 * height
        _segment(img, cx, cy - 1.2 * length, cx, cy + 1.2 * length, GREY, 1.0)
        if row == 0:
            _segment(img, cx - length * math.sin(ref), cy + length * math.cos(ref),
                     cx + length * math.sin(ref), cy - length * math.cos(ref), EQUI, 1.5)
        dx, dy = length * math.sin(angle), length * math.cos(angle)
        _segment(img, cx - dx, cy + dy, cx + dx, cy - dy, color, 5.0)
        _disc(img, cx, cy, 5.0, SAT)
        _bar(img, cx, cy + 1.45 * length, half, a, color)
        top = 0.5 * row * height + 6
        _text(img, 0.5 * width + 8, top, f"{'PITCH PSI' if row == 0 else 'ROLL PHI'} "
                                         f"{angle:+.3f}", color)
        _text(img, 0.5 * width + 8, cy + 1.45 * length - 14, f"A{row + 1} {a:+.2f}", color)
    return img


def _orbit_frame(e: float, height: int, width: int) -> tuple[float, float, float]:
    """Pixels per perigee radius and the focus position (the ellipse centred in the panel)."""
    lw = 0.5 * width
    ra = (1.0 + e) / (1.0 - e)  # apogee radius / perigee radius
    scale = 0.45 * min(lw, height) / ra
    return scale, 0.5 * lw + 0.5 * (ra - 1.0) * scale, 0.5 * height


@lru_cache(maxsize=8)
def _background(e: float, r_over_rp: float, height: int, width: int) -> np.ndarray:
    """The static layer: Earth to scale at the focus, the orbit (perigee to the right,
    motion counter-clockwise), the panel separators."""
    img = np.empty((height, width, 3), dtype=np.uint8)
    img[:] = BG
    scale, fx, fy = _orbit_frame(e, height, width)
    _disc(img, fx, fy, r_over_rp * scale, EARTH)
    th = np.linspace(0.0, 2.0 * math.pi, 181)
    r = (1.0 + e) / (1.0 + e * np.cos(th)) * scale
    px, py = fx + r * np.cos(th), fy - r * np.sin(th)
    for k in range(th.size - 1):
        _segment(img, px[k], py[k], px[k + 1], py[k + 1], ORBIT, 1.5)
    _segment(img, 0.5 * width, 0, 0.5 * width, height - 1, GREY, 1.0)
    _segment(img, 0.5 * width, 0.5 * height, width - 1, 0.5 * height, GREY, 1.0)
    img.setflags(write=False)
    return img
