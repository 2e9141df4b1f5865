"""Frozen, validated physical parameters of the libration problem.

The parameter object follows gymnax's ``EnvParams``: an immutable dataclass that
is validated once and packed into a flat ``float64`` vector (:meth:`LibrationParams.as_array`)
for the compiled propagator. Randomising parameters is just building another object.

Symbols follow Modi & Shrivastava; every torque is normalised by ``I θ̇²`` [-].
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

from .checks import InputError, check_number, interval, shown

#: Mean equatorial Earth radius [km] (``R`` in Eq. 16).
EARTH_RADIUS_KM = 6378.137
#: The paper's perigee altitude, 200 statute miles [km].
PAPER_PERIGEE_ALT_KM = 321.87
#: The paper's vacuum case: ``K = 1``, circular orbit, no atmosphere. The defaults of
#: ``LibrationParams()`` and of the ``simulate``, ``periodic`` and ``stability-map`` CLIs (the
#: environment's defaults are the other named set, :mod:`gym_libration.defaults`).
VACUUM = {"K": 1.0, "e": 0.0, "B_fp": 0.0}
#: The paper's density exponent (Eq. 16) and flap torque bound at perigee (Eq. 26, "about
#: 2.0"), shared by both default sets.
PAPER_N = -6.0
PAPER_TAU_MAX = 2.0
#: Lift curves the flaps may have: ``L(a)`` maps a deflection fraction to a torque fraction.
LIFT_CURVES = ("linear", "sine")

# Unit conversions for the paper's imperial constructors.
_FT = 0.3048  # m per ft
_SLUG = 14.59390294  # kg per slug

# Layout of the packed parameter vector used by the compiled code.
P_K, P_E, P_BFP, P_N, P_RRP, P_TAU1, P_TAU2, P_C1, P_LIFT = range(9)
N_PARAMS = 9


def c1_from_K(K: float) -> float:
    """Cylinder shape factor ``C1 = π D0/(4 L0) = π √[(1−K)/(12(1+K))]`` (Eq. 20) [-].

    :param K: inertia parameter ``(I − I_zz)/I`` [-], ``0 < K ≤ 1``.
    """
    K = check_number("K", K, 0.0, 1.0, True, False)
    return math.pi * math.sqrt((1.0 - K) / (12.0 * (1.0 + K)))


class _Derived(float):
    """A field's value derived from the defining fields (``C1`` from ``K``), as stored. Every
    path that builds a parameter set from the stored values (``dataclasses.replace``, ``copy``,
    pickle, ``LibrationParams(**vars(p))``, :meth:`LibrationParams.to_dict`) passes this marker
    (or ``None``) back, and ``__post_init__`` derives the value again from the new defining
    fields instead of taking the old number as given. Reading ``p.C1`` gives a plain
    ``float`` (:class:`_C1`), so that a C1 the caller passes, even one read from another
    parameter set, is kept."""

    __slots__ = ()


#: Code objects of ``dataclasses.replace`` (3.13 moved its loop into ``_replace``), which reads
#: every field with ``getattr`` and must get the stored marker.
_REPLACE_CODES = frozenset(f.__code__ for f in (dataclasses.replace,
                                                 getattr(dataclasses, "_replace", None)) if f)


class _C1:
    """The ``C1`` attribute: stored as given (a number, or the :class:`_Derived` marker) in the
    instance dict; read as a plain ``float``, except by ``dataclasses.replace``, which gets the
    marker so that a derived C1 follows a changed ``K`` there too. (``dataclasses.replace``
    and a caller both read the field with ``getattr``; only the caller's frame tells a value
    the caller passes from one that ``replace`` carries over.)"""

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return None  # the field's default: derive from K
        v = obj.__dict__["C1"]
        if type(v) is _Derived and sys._getframe(1).f_code in _REPLACE_CODES:
            return v
        return float(v)

    def __set__(self, obj: Any, value: Any) -> None:
        obj.__dict__["C1"] = value


@dataclass(frozen=True)
class LibrationParams:
    """Parameters of an axisymmetric gravity-gradient satellite with aerodynamic flaps.

    The defaults are the paper's vacuum case :data:`VACUUM` (``K = 1``, ``e = 0``,
    ``B_fp = 0``), not ``Libration-v0``'s (:mod:`gym_libration.defaults`).

    :param K: inertia parameter ``(I − I_zz)/I`` [-], ``0 < K ≤ 1``.
    :param e: orbit eccentricity [-], ``0 ≤ e < 1``.
    :param B_fp: aerodynamic coefficient at perigee (Eq. 19) [-], ``≥ 0``.
    :param n: density exponent of Eq. 16 [-]; default −6 (the paper's range is −5 to −7).
    :param perigee_alt_km: perigee altitude ``r_p − R`` [km]; default 321.87 (200 miles).
    :param tau1_max: pitch flap torque bound at perigee ``(τ_1,max)_p`` (Eq. 26) [-].
    :param tau2_max: roll flap torque bound at perigee ``(τ_2,max)_p`` (Eq. 26) [-].
    :param lift_curve: flap lift curve ``L(a)``: ``"linear"`` (``L(a) = a``) or ``"sine"``
        (``L(a) = sin(πa/2)``); both have ``L(±1) = ±1``.
    :param C1: cylinder shape factor (Eq. 20) [-]; ``None`` derives it from ``K`` (and it
        follows ``K`` through :meth:`replace`, ``dataclasses.replace``, ``copy`` and pickle);
        a number is kept as given (the geometry of :meth:`from_physical`) until replaced.
    """

    K: float = VACUUM["K"]
    e: float = VACUUM["e"]
    B_fp: float = VACUUM["B_fp"]
    n: float = PAPER_N
    perigee_alt_km: float = PAPER_PERIGEE_ALT_KM
    tau1_max: float = PAPER_TAU_MAX
    tau2_max: float = PAPER_TAU_MAX
    lift_curve: str = "linear"
    C1: float | None = None

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)
        set_("K", check_number("K", self.K, 0.0, 1.0, True, False))
        set_("e", check_number("e", self.e, 0.0, 1.0, False, True))
        set_("B_fp", check_number("B_fp", self.B_fp, 0.0, 1e3, False, False))
        set_("n", check_number("n", self.n, -20.0, 0.0, False, False))
        set_("perigee_alt_km", check_number("perigee_alt_km", self.perigee_alt_km, 0.0, 1e5, True, False))
        set_("tau1_max", check_number("tau1_max", self.tau1_max, 0.0, 1e3, False, False))
        set_("tau2_max", check_number("tau2_max", self.tau2_max, 0.0, 1e3, False, False))
        if self.lift_curve not in LIFT_CURVES:
            raise ValueError(f"lift_curve must be one of {LIFT_CURVES}, got {self.lift_curve!r}")
        c1 = self.__dict__["C1"]  # as passed: None, the marker, or the caller's number
        if c1 is None or type(c1) is _Derived:
            set_("C1", _Derived(c1_from_K(self.K)))
        else:
            set_("C1", check_number("C1", c1, 0.0, 10.0, False, False))

    def __reduce__(self) -> tuple:
        """Pickle and ``copy`` rebuild through ``__init__``: validated, ``C1`` re-derived."""
        return (type(self), tuple(self.__dict__[f.name] for f in fields(self)))

    # -- derived quantities ---------------------------------------------------------------
    @property
    def R_over_rp(self) -> float:
        """Earth radius over perigee radius ``R/r_p`` [-] (Eq. 22)."""
        return EARTH_RADIUS_KM / (EARTH_RADIUS_KM + self.perigee_alt_km)

    def as_array(self) -> np.ndarray:
        """Pack into the float64 vector the compiled propagator reads (layout ``P_*``)."""
        p = np.empty(N_PARAMS)
        p[P_K], p[P_E], p[P_BFP], p[P_N] = self.K, self.e, self.B_fp, self.n
        p[P_RRP], p[P_TAU1], p[P_TAU2] = self.R_over_rp, self.tau1_max, self.tau2_max
        p[P_C1], p[P_LIFT] = self.C1, float(LIFT_CURVES.index(self.lift_curve))
        return p

    def replace(self, **changes: Any) -> LibrationParams:
        """A copy with some fields changed (re-validated), the same as ``dataclasses.replace``
        with unknown names refused: a derived ``C1`` follows ``K``, a given one is kept."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}; known: {field_names()}")
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of every field (JSON- and YAML-serialisable): the defining fields, with
        ``C1`` ``None`` where it is derived from ``K``, so that ``LibrationParams(**d)`` with
        another ``K`` derives it again (read ``p.C1`` for its value)."""
        d = asdict(self)
        d["C1"] = None if type(self.__dict__["C1"]) is _Derived else float(self.C1)
        return d

    # -- constructors from physical quantities -------------------------------------------
    @classmethod
    def from_physical(
        cls,
        *,
        K: float,
        e: float,
        rho_p: float,
        C_D: float,
        eps: float,
        D0: float,
        L0: float,
        I: float,
        perigee_alt_km: float = PAPER_PERIGEE_ALT_KM,
        flap_area: float | None = None,
        n_flaps: int | None = None,
        C_L_max: float | None = None,
        arm: float | None = None,
        units: str = "si",
        **kwargs: Any,
    ) -> LibrationParams:
        """Build from the satellite's physical data (Eqs. 19, 20, 26).

        Lengths in m, density in kg/m³, inertia in kg·m² for ``units="si"``; ft, slug/ft³
        and slug·ft² for ``units="imperial"``. ``C1`` is taken from the geometry
        ``π D0/(4 L0)`` (Eq. 20). The flap data (``flap_area`` and ``arm``, with ``n_flaps``
        2 and ``C_L_max`` 0.2, the paper's, unless given) set both torque bounds by Eq. 26;
        without them the bounds keep their defaults or ``tau1_max``/``tau2_max``. Flap data
        without ``flap_area`` or ``arm``, or beside ``tau1_max``/``tau2_max``, is refused: it
        would be dropped or overridden silently.
        """
        B_fp = b_fp_from_physical(rho_p, C_D, eps, D0, L0, I, perigee_alt_km, units)
        c1 = math.pi * check_number("D0", D0, 0.0, math.inf, True, True) / (
            4.0 * check_number("L0", L0, 0.0, math.inf, True, True)
        )
        flaps = {k: v for k, v in (("flap_area", flap_area), ("n_flaps", n_flaps),
                                   ("C_L_max", C_L_max), ("arm", arm)) if v is not None}
        if flaps:
            missing = [k for k in ("flap_area", "arm") if k not in flaps]
            if missing:
                raise InputError(f"the flap data {sorted(flaps)} set the torque bounds (Eq. 26) "
                                 f"only with {missing} too; give flap_area and arm, or no flap data")
            given = sorted(k for k in ("tau1_max", "tau2_max") if k in kwargs)
            if given:
                raise InputError(f"{given} and the flap data {sorted(flaps)} both set the torque "
                                 f"bounds; give one or the other")
            tau = tau_max_from_physical(rho_p, perigee_alt_km, flap_area, 2 if n_flaps is None
                                        else n_flaps, 0.2 if C_L_max is None else C_L_max, arm,
                                        I, units)
            kwargs.update(tau1_max=tau, tau2_max=tau)
        return cls(K=K, e=e, B_fp=B_fp, perigee_alt_km=perigee_alt_km, C1=c1, **kwargs)


LibrationParams.C1 = _C1()  # after @dataclass, which took the class attribute as the default


def field_names() -> list[str]:
    """Names of the fields of :class:`LibrationParams`."""
    return [f.name for f in fields(LibrationParams)]


def _perigee_radius_m(perigee_alt_km: float) -> float:
    alt = check_number("perigee_alt_km", perigee_alt_km, 0.0, 1e5, True, False)
    return (EARTH_RADIUS_KM + alt) * 1e3


def _to_si(units: str, rho: float, lengths: tuple[float, ...],
           I: float) -> tuple[float, tuple[float, ...], float]:
    if units == "si":
        return rho, lengths, I
    if units == "imperial":
        return rho * _SLUG / _FT**3, tuple(x * _FT for x in lengths), I * _SLUG * _FT**2
    raise ValueError(f"units must be 'si' or 'imperial', got {units!r}")


def b_fp_from_physical(rho_p: float, C_D: float, eps: float, D0: float, L0: float, I: float,
                       perigee_alt_km: float = PAPER_PERIGEE_ALT_KM, units: str = "si") -> float:
    """Aerodynamic coefficient at perigee (Eq. 19) [-].

    ``B_fp = ρ_p C_D ε D0 L0 v_p² / (2 I θ̇_p²)`` with ``v_p = r_p θ̇_p`` at perigee, so
    ``B_fp = ρ_p C_D ε D0 L0 r_p² / (2 I)``.

    :param rho_p: density at perigee [kg/m³ or slug/ft³].
    :param C_D: drag coefficient [-].
    :param eps: offset of the centre of pressure from the centre of mass [m or ft].
    :param D0: cylinder diameter [m or ft].
    :param L0: cylinder length [m or ft].
    :param I: transverse moment of inertia [kg·m² or slug·ft²].
    """
    for name, v in (("rho_p", rho_p), ("C_D", C_D), ("eps", eps), ("D0", D0), ("L0", L0)):
        check_number(name, v, 0.0, math.inf, False, True)
    check_number("I", I, 0.0, math.inf, True, True)
    rho, (eps_, d0, l0), inertia = _to_si(units, rho_p, (eps, D0, L0), I)
    rp = _perigee_radius_m(perigee_alt_km)
    return rho * C_D * eps_ * d0 * l0 * rp**2 / (2.0 * inertia)


def tau_max_from_physical(rho_p: float, perigee_alt_km: float, flap_area: float, n_flaps: int,
                          C_L_max: float, arm: float, I: float, units: str = "si") -> float:
    """Normalised flap torque bound at perigee (Eq. 26) [-].

    ``τ_max = ρ v² A_f C_L,max l_m / (2 I θ̇²) = ρ_p r_p² (n_flaps A_f) C_L,max l_m / (2 I)``
    at perigee. The paper's example (600 slug·ft², 200 miles, 3.0e−13 slug/ft³, two
    3 ft × 3 ft flaps, 5 ft arm, C_L,max = 0.2) gives about 2.17.

    :param flap_area: area of one flap [m² or ft²].
    :param n_flaps: number of flaps acting on the axis [-].
    :param arm: moment arm ``l_m`` [m or ft].
    """
    check_number("rho_p", rho_p, 0.0, math.inf, False, True)
    check_number("flap_area", flap_area, 0.0, math.inf, False, True)
    check_number("n_flaps", n_flaps, 1, 1e6, False, False)
    if float(n_flaps) != int(n_flaps):
        raise InputError(f"n_flaps={shown(n_flaps)} must be a whole number in {interval(1, 1e6)}")
    check_number("C_L_max", C_L_max, 0.0, math.inf, False, True)
    check_number("arm", arm, 0.0, math.inf, False, True)
    check_number("I", I, 0.0, math.inf, True, True)
    rho, (arm_,), inertia = _to_si(units, rho_p, (arm,), I)
    area = flap_area * (_FT**2 if units == "imperial" else 1.0)
    rp = _perigee_radius_m(perigee_alt_km)
    return rho * rp**2 * n_flaps * area * C_L_max * arm_ / (2.0 * inertia)
