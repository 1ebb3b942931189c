"""High-cycle fatigue of steel parts: Marin endurance limit, notch sensitivity, Goodman safety.

One place for the stress-life machinery that the follower rod
(:mod:`balancecam.elements.rod`) and the camshaft
(:mod:`balancecam.elements.shaft`) share: the rotating-beam endurance limit
S_e′ corrected by the Marin factors,

    S_e = k_a k_b k_c k_d k_e k_f S_e′,

the fatigue stress-concentration factor K_f = 1 + q (K_t − 1) with Neuber's
notch sensitivity q, and the modified-Goodman safety factor, also in the
distortion-energy form for shafts (DE-Goodman).

Everything follows Budynas, R. G., Nisbett, J. K., *Shigley's Mechanical
Engineering Design*, McGraw-Hill, chapter 6 (and Eq. 7-7/7-8 for shafts). The
equation and table numbers are those of the 10th edition (2015); the 9th
edition (2011) has the same numbers for every item used here.

Conventions
-----------
* SI: Pa, m, °C. Shigley's fits in kpsi, inches and °F are converted inside.
* Material constants (S_ut, finish, reliability) are data: plain floats and
  strings. The stress and safety functions use plain operators, so a stress
  that is a CasADi expression gives a CasADi safety factor.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._backend import ops
from ..errors import UserError
from ._tables import lookup

MPA = 1e6
KPSI = 6.894757293168e6          # Pa per kpsi
INCH = 0.0254

__all__ = [
    "SurfaceFinish", "SURFACE_FINISHES", "RELIABILITY_FACTORS", "rotating_beam_endurance_limit",
    "surface_factor", "size_factor", "equivalent_diameter_nonrotating", "load_factor", "temperature_factor",
    "reliability_factor", "endurance_limit", "neuber_constant_sqrt_m", "notch_sensitivity",
    "fatigue_notch_factor", "goodman_safety_factor", "de_goodman_safety_factor", "amplitude_and_mean",
    "round_bar_bending_stress",
]

_SHIGLEY = "Budynas & Nisbett, Shigley's Mechanical Engineering Design, 10th ed., 2015"


# ---------------------------------------------------------------------------
# Endurance limit and Marin factors
# ---------------------------------------------------------------------------

def rotating_beam_endurance_limit(ultimate_strength_Pa: float) -> float:
    r"""Endurance limit of the polished rotating-beam specimen, S_e′ [Pa].

    Parameters
    ----------
    ultimate_strength_Pa : float
        Minimum tensile strength S_ut [Pa] of the steel.

    Returns
    -------
    S_e′ : float [Pa]

    Notes
    -----
    .. math:: S_e' = 0.5\,S_{ut}\ (S_{ut} \le 1400\ \text{MPa}),\qquad S_e' = 700\ \text{MPa otherwise}

    References
    ----------
    Shigley 10th ed., Eq. (6-8) (the same in the 9th ed.: 0.5 S_ut up to
    200 kpsi = 1400 MPa, 100 kpsi = 700 MPa above).
    """
    sut = float(ultimate_strength_Pa)
    return 0.5 * sut if sut <= 1400.0 * MPA else 700.0 * MPA


@dataclasses.dataclass(frozen=True)
class SurfaceFinish:
    """One row of Shigley Table 6-2: Marin surface factor k_a = a S_ut^b (S_ut in MPa).

    Attributes
    ----------
    key : str
    a_MPa : float
        Factor a for S_ut in MPa [MPa^-b].
    b : float
        Exponent b [-].
    source : str
    """

    key: str
    a_MPa: float
    b: float
    source: str


_SRC_T62 = (f"{_SHIGLEY}, Table 6-2 (after Noll & Lipson 1946); the same a, b in the 9th ed. Table 6-2 p. 288 "
            "(digilib.universitaspertamina.ac.id copy of the 9th ed., page 288), with its Example 6-3: machined, "
            "S_ut 520 MPa -> k_a = 0.860")

#: Shigley Table 6-2, the Marin surface-factor parameters (S_ut in MPa).
SURFACE_FINISHES: dict[str, SurfaceFinish] = {
    row.key: row for row in (
        SurfaceFinish("ground", 1.58, -0.085, _SRC_T62),
        SurfaceFinish("machined", 4.51, -0.265, _SRC_T62 + " (machined or cold-drawn)"),
        SurfaceFinish("hot_rolled", 57.7, -0.718, _SRC_T62),
        SurfaceFinish("as_forged", 272.0, -0.995, _SRC_T62),
    )
}
SURFACE_FINISHES["cold_drawn"] = SURFACE_FINISHES["machined"]


def _finish(key) -> SurfaceFinish:
    return lookup(SURFACE_FINISHES, key, SurfaceFinish, "surface finish",
                  lambda k: k.strip().lower().replace("-", "_").replace(" ", "_"))


def surface_factor(ultimate_strength_Pa: float, finish: str) -> float:
    r"""Marin surface factor k_a [-].

    Parameters
    ----------
    ultimate_strength_Pa : float
        S_ut [Pa].
    finish : {"ground", "machined", "cold_drawn", "hot_rolled", "as_forged"}

    Returns
    -------
    k_a : float [-]

    Notes
    -----
    .. math:: k_a = a\,S_{ut}^{\,b}\quad (S_{ut}\ \text{in MPa, } a, b \text{ from Table 6-2})

    References
    ----------
    Shigley 10th ed., Eq. (6-19) and Table 6-2. Example 6-3 (9th ed., p. 288):
    a machined steel of S_ut = 520 MPa has k_a = 4.51 · 520^-0.265 = 0.860.
    """
    row = _finish(finish)
    return row.a_MPa * (float(ultimate_strength_Pa) / MPA) ** row.b


def equivalent_diameter_nonrotating(diameter_m: float) -> float:
    r"""Equivalent rotating-beam diameter of a round bar bent in one plane without rotating [m].

    Parameters
    ----------
    diameter_m : float
        Bar diameter d [m].

    Returns
    -------
    d_e : float [m]

    Notes
    -----
    .. math:: d_e = 0.370\,d

    (the diameter whose 95 % stressed area A_0.95σ equals that of the
    non-rotating round bar).

    References
    ----------
    Shigley 10th ed., Eq. (6-24) (95 % stress area, Eq. 6-22 and 6-23).
    """
    return 0.370 * float(diameter_m)


def size_factor(diameter_m: float, loading: str = "bending") -> float:
    r"""Marin size factor k_b [-] of a round bar in rotating bending or torsion.

    Parameters
    ----------
    diameter_m : float
        Diameter d [m] (for a non-rotating bar pass
        :func:`equivalent_diameter_nonrotating`), 2.79-254 mm.
    loading : {"bending", "torsion", "axial"}
        Axial loading has no size effect (k_b = 1).

    Returns
    -------
    k_b : float [-]

    Raises
    ------
    UserError
        Diameter outside 2.79-254 mm, the range of the fit.

    Notes
    -----
    .. math::
        k_b = (d/7.62)^{-0.107} = 1.24\,d^{-0.107}\ (2.79 \le d \le 51\ \text{mm}),\qquad
        k_b = 1.51\,d^{-0.157}\ (51 < d \le 254\ \text{mm})

    References
    ----------
    Shigley 10th ed., Eq. (6-20) (bending and torsion) and Eq. (6-21)
    (axial: k_b = 1).
    """
    key = str(loading).strip().lower()
    if key == "axial":
        return 1.0
    if key not in ("bending", "torsion"):
        raise UserError(f"loading {loading!r}: use 'bending', 'torsion' or 'axial'")
    d_mm = float(diameter_m) * 1e3
    if not 2.79 <= d_mm <= 254.0:
        raise UserError(f"size factor: diameter {d_mm:g} mm is outside the 2.79-254 mm of Shigley Eq. (6-20)")
    return (d_mm / 7.62) ** -0.107 if d_mm <= 51.0 else 1.51 * d_mm ** -0.157


def load_factor(loading: str = "bending") -> float:
    r"""Marin load factor k_c [-].

    Parameters
    ----------
    loading : {"bending", "axial", "torsion"}

    Returns
    -------
    k_c : float [-]
        1 (bending), 0.85 (axial), 0.59 (torsion).

    Notes
    -----
    Use 1 for a combined stress already expressed as a von Mises stress (the
    DE-Goodman shaft form of :func:`de_goodman_safety_factor`).

    References
    ----------
    Shigley 10th ed., Eq. (6-26).
    """
    table = {"bending": 1.0, "axial": 0.85, "torsion": 0.59}
    key = str(loading).strip().lower()
    if key not in table:
        raise UserError(f"loading {loading!r}: use one of {', '.join(table)}")
    return table[key]


def temperature_factor(temperature_C: float) -> float:
    r"""Marin temperature factor k_d [-] of steel, 20-540 °C.

    Parameters
    ----------
    temperature_C : float
        Operating temperature T [°C]; below 70 °F (21 °C) the factor is 1.

    Returns
    -------
    k_d : float [-]

    Raises
    ------
    UserError
        Above 540 °C (1000 °F), the end of the fit.

    Notes
    -----
    With T_F in °F, 70 ≤ T_F ≤ 1000:

    .. math::
        k_d = 0.975 + 0.432\cdot10^{-3}T_F - 0.115\cdot10^{-5}T_F^2
              + 0.104\cdot10^{-8}T_F^3 - 0.595\cdot10^{-12}T_F^4

    References
    ----------
    Shigley 10th ed., Eq. (6-27) (fourth-order fit of Table 6-4).
    """
    t_f = float(temperature_C) * 9.0 / 5.0 + 32.0
    if t_f > 1000.0:
        raise UserError(f"temperature {temperature_C:g} °C is above the 540 °C (1000 °F) of Shigley Eq. (6-27)")
    if t_f <= 70.0:
        return 1.0
    return (0.975 + 0.432e-3 * t_f - 0.115e-5 * t_f**2 + 0.104e-8 * t_f**3 - 0.595e-12 * t_f**4)


#: Shigley Table 6-5: reliability → k_e = 1 − 0.08 z_a (8 % standard deviation of S_e).
RELIABILITY_FACTORS: dict[float, float] = {
    0.50: 1.000, 0.90: 0.897, 0.95: 0.868, 0.99: 0.814, 0.999: 0.753,
    0.9999: 0.702, 0.99999: 0.659, 0.999999: 0.620,
}
RELIABILITY_SOURCE = (f"{_SHIGLEY}, Table 6-5 and Eq. (6-28) k_e = 1 - 0.08 z_a; the 99 % value 0.814 is the one "
                      "used in the 9th ed. Example 6-8 (p. 298)")


def reliability_factor(reliability: float) -> float:
    r"""Marin reliability factor k_e [-] for a tabulated reliability.

    Parameters
    ----------
    reliability : float
        One of 0.5, 0.9, 0.95, 0.99, 0.999, 0.9999, 0.99999, 0.999999.

    Returns
    -------
    k_e : float [-]

    Raises
    ------
    UserError
        A reliability that is not a row of the table.

    Notes
    -----
    .. math:: k_e = 1 - 0.08\,z_a

    with z_a the standard normal variate of the reliability (8 % standard
    deviation of the endurance limit).

    References
    ----------
    Shigley 10th ed., Eq. (6-28), Table 6-5.
    """
    r = float(reliability)
    for key, value in RELIABILITY_FACTORS.items():
        if abs(r - key) < 1e-9:
            return value
    raise UserError(f"reliability {reliability!r}: use one of {', '.join(f'{k:g}' for k in RELIABILITY_FACTORS)}")


def endurance_limit(ultimate_strength_Pa: float, finish: str, diameter_m: float, *, loading: str = "bending",
                    rotating: bool = True, temperature_C: float = 20.0, reliability: float = 0.5,
                    miscellaneous_factor: float = 1.0) -> float:
    r"""Endurance limit of the part, S_e = k_a k_b k_c k_d k_e k_f S_e′ [Pa].

    Parameters
    ----------
    ultimate_strength_Pa : float
        S_ut [Pa] at room temperature.
    finish : str
        Surface finish, a key of :data:`SURFACE_FINISHES`.
    diameter_m : float
        Diameter d [m] at the section.
    loading : {"bending", "torsion", "axial"}
    rotating : bool
        False for a bar bent in one plane without rotating (the follower
        rod): the size factor uses d_e = 0.370 d.
    temperature_C : float
        Operating temperature [°C] (:func:`temperature_factor`).
    reliability : float
        A row of :data:`RELIABILITY_FACTORS` (0.5: no reduction).
    miscellaneous_factor : float
        k_f [-]: plating, corrosion, residual stress (e.g. a chromium
        plating: Shigley §6-9 reports reductions of up to 50 %).

    Returns
    -------
    S_e : float [Pa]

    Notes
    -----
    .. math:: S_e = k_a k_b k_c k_d k_e k_f S_e'

    The notch is not a Marin factor here: it multiplies the stress (K_f σ),
    as in Shigley §6-10.

    References
    ----------
    Shigley 10th ed., Eq. (6-18) with Eq. (6-8), (6-19)-(6-21), (6-24),
    (6-26)-(6-28).
    """
    d = float(diameter_m) if rotating else equivalent_diameter_nonrotating(diameter_m)
    ka = surface_factor(ultimate_strength_Pa, finish)
    kb = size_factor(d, loading)
    return (ka * kb * load_factor(loading) * temperature_factor(temperature_C) * reliability_factor(reliability)
            * float(miscellaneous_factor) * rotating_beam_endurance_limit(ultimate_strength_Pa))


# ---------------------------------------------------------------------------
# Notches
# ---------------------------------------------------------------------------

def neuber_constant_sqrt_m(ultimate_strength_Pa: float, loading: str = "bending") -> float:
    r"""Neuber constant √a of steel [√m].

    Parameters
    ----------
    ultimate_strength_Pa : float
        S_ut [Pa], 345-1724 MPa (50-250 kpsi, the range of the fit).
    loading : {"bending", "axial", "torsion"}

    Returns
    -------
    sqrt_a : float [√m]

    Notes
    -----
    With S_ut in kpsi and √a in √in:

    .. math::
        \sqrt a = 0.246 - 3.08\cdot10^{-3}S_{ut} + 1.51\cdot10^{-5}S_{ut}^2 - 2.67\cdot10^{-8}S_{ut}^3
        \quad\text{(bending, axial)}

    .. math::
        \sqrt a = 0.190 - 2.51\cdot10^{-3}S_{ut} + 1.35\cdot10^{-5}S_{ut}^2 - 2.67\cdot10^{-8}S_{ut}^3
        \quad\text{(torsion)}

    References
    ----------
    Shigley 10th ed., Eq. (6-35a) and (6-35b) (fits of the curves of
    Fig. 6-20 and 6-21).
    """
    s = float(ultimate_strength_Pa) / KPSI
    key = str(loading).strip().lower()
    if key in ("bending", "axial"):
        root_in = 0.246 - 3.08e-3 * s + 1.51e-5 * s**2 - 2.67e-8 * s**3
    elif key == "torsion":
        root_in = 0.190 - 2.51e-3 * s + 1.35e-5 * s**2 - 2.67e-8 * s**3
    else:
        raise UserError(f"loading {loading!r}: use 'bending', 'axial' or 'torsion'")
    return root_in * math.sqrt(INCH)


def notch_sensitivity(ultimate_strength_Pa: float, notch_radius_m: float, loading: str = "bending") -> float:
    r"""Notch sensitivity q [-] of steel (Neuber).

    Parameters
    ----------
    ultimate_strength_Pa : float
        S_ut [Pa].
    notch_radius_m : float
        Notch root radius r [m] (> 0).
    loading : {"bending", "axial", "torsion"}

    Returns
    -------
    q : float [-]

    Notes
    -----
    .. math:: q = \frac{1}{1 + \sqrt a/\sqrt r}

    with √a from :func:`neuber_constant_sqrt_m`.

    References
    ----------
    Shigley 10th ed., Eq. (6-34); Fig. 6-20 (bending) and 6-21 (torsion)
    after Peterson.
    """
    r = float(notch_radius_m)
    if not r > 0.0:
        raise UserError(f"notch radius {r!r} m: must be > 0")
    return 1.0 / (1.0 + neuber_constant_sqrt_m(ultimate_strength_Pa, loading) / math.sqrt(r))


def fatigue_notch_factor(stress_concentration_factor, notch_sensitivity_q):
    r"""Fatigue stress-concentration factor K_f [-].

    Parameters
    ----------
    stress_concentration_factor : float or array_like
        Theoretical (geometric) K_t [-] (Peterson charts; Shigley Table A-15, Table 7-1).
    notch_sensitivity_q : float or array_like
        q [-], 0 ≤ q ≤ 1 (:func:`notch_sensitivity`; 1 is the conservative choice).

    Returns
    -------
    K_f : same type [-]

    Notes
    -----
    .. math:: K_f = 1 + q\,(K_t - 1)

    References
    ----------
    Shigley 10th ed., Eq. (6-32). Example 6-6 (10th ed.): S_ut 690 MPa, a
    3 mm fillet between 32 and 38 mm (K_t = 1.65): q = 0.85, K_f = 1.55.
    """
    return 1.0 + notch_sensitivity_q * (stress_concentration_factor - 1.0)


# ---------------------------------------------------------------------------
# Stress and safety factors
# ---------------------------------------------------------------------------

def round_bar_bending_stress(moment_Nm, diameter_m):
    r"""Nominal bending stress of a solid round bar [Pa].

    Parameters
    ----------
    moment_Nm : array_like or casadi expression
        Bending moment M [N m] (signed; the stress has its sign).
    diameter_m : array_like or casadi expression
        Bar diameter d [m].

    Returns
    -------
    sigma : same type [Pa]

    Notes
    -----
    .. math:: \sigma = \frac{32\,M}{\pi d^3}

    the outer-fibre stress M c / I with c = d/2, I = π d⁴/64.

    References
    ----------
    Shigley 10th ed., Eq. (3-24) and Table A-18 (round bar: Z = π d³/32).
    """
    return 32.0 * moment_Nm / (math.pi * diameter_m**3)


def goodman_safety_factor(alternating_stress_Pa, mean_stress_Pa, endurance_limit_Pa, ultimate_strength_Pa):
    r"""Modified-Goodman fatigue safety factor n_f [-].

    Parameters
    ----------
    alternating_stress_Pa : array_like or casadi expression
        Stress amplitude σ_a [Pa] (≥ 0), including K_f.
    mean_stress_Pa : array_like or casadi expression
        Mean stress σ_m [Pa] (≥ 0 for the Goodman line), including K_f.
    endurance_limit_Pa : float
        S_e [Pa] (:func:`endurance_limit`).
    ultimate_strength_Pa : float
        S_ut [Pa].

    Returns
    -------
    n_f : same type [-]

    Notes
    -----
    .. math:: \frac{1}{n_f} = \frac{\sigma_a}{S_e} + \frac{\sigma_m}{S_{ut}}

    Fully reversed (σ_m = 0): n_f = S_e/σ_a. First-cycle yield is a separate
    check (σ_a + σ_m ≤ S_y/n).

    References
    ----------
    Shigley 10th ed., Eq. (6-41).
    """
    return 1.0 / (alternating_stress_Pa / endurance_limit_Pa + mean_stress_Pa / ultimate_strength_Pa)


def de_goodman_safety_factor(diameter_m, alternating_moment_Nm, mean_moment_Nm, alternating_torque_Nm,
                             mean_torque_Nm, fatigue_notch_factor_bending, fatigue_notch_factor_torsion,
                             endurance_limit_Pa, ultimate_strength_Pa):
    r"""DE-Goodman fatigue safety factor of a round shaft in bending and torsion [-].

    Parameters
    ----------
    diameter_m : array_like or casadi expression
        Shaft diameter d [m] at the section.
    alternating_moment_Nm, mean_moment_Nm : array_like or casadi expression
        Bending moment amplitude M_a and mean M_m [N m] (a rotating shaft under
        a steady load: M_a = M, M_m = 0).
    alternating_torque_Nm, mean_torque_Nm : array_like or casadi expression
        Torque amplitude T_a and mean T_m [N m].
    fatigue_notch_factor_bending, fatigue_notch_factor_torsion : float
        K_f and K_fs [-] (:func:`fatigue_notch_factor`).
    endurance_limit_Pa : float
        S_e [Pa] for bending (k_c = 1).
    ultimate_strength_Pa : float
        S_ut [Pa].

    Returns
    -------
    n : same type [-]

    Notes
    -----
    .. math::
        \frac1n = \frac{16}{\pi d^3}\left\{\frac{1}{S_e}\left[4(K_f M_a)^2 + 3(K_{fs}T_a)^2\right]^{1/2}
        + \frac{1}{S_{ut}}\left[4(K_f M_m)^2 + 3(K_{fs}T_m)^2\right]^{1/2}\right\}

    (von Mises stresses of the alternating and mean parts on the Goodman line.)

    References
    ----------
    Shigley 10th ed., Eq. (7-7) (and its diameter form Eq. 7-8). Shigley 8th
    ed. instructor's solution manual, Problem 7-1(d): A = 2920 lbf in,
    B = 2391 lbf in, S_e = 30 kpsi, S_ut = 100 kpsi, n = 2 give d = 1.073 in.
    """
    o = ops(diameter_m, alternating_moment_Nm, mean_moment_Nm, alternating_torque_Nm, mean_torque_Nm)
    kf, kfs = fatigue_notch_factor_bending, fatigue_notch_factor_torsion
    a = o.sqrt(4.0 * (kf * alternating_moment_Nm) ** 2 + 3.0 * (kfs * alternating_torque_Nm) ** 2)
    b = o.sqrt(4.0 * (kf * mean_moment_Nm) ** 2 + 3.0 * (kfs * mean_torque_Nm) ** 2)
    return 1.0 / (16.0 / (math.pi * diameter_m**3) * (a / endurance_limit_Pa + b / ultimate_strength_Pa))


def amplitude_and_mean(history):
    r"""Amplitude and mean of a periodic load history (NumPy): ((max − min)/2, (max + min)/2).

    Parameters
    ----------
    history : array_like
        Stress, moment or force over one load cycle [any unit].

    Returns
    -------
    amplitude, mean : float
        In the unit of ``history``.

    Notes
    -----
    .. math:: x_a = \tfrac12(x_{max} - x_{min}),\qquad x_m = \tfrac12(x_{max} + x_{min})

    One cycle per period (one reversal each way), as for the follower rod's
    moment over a cam turn; a history with several sub-cycles needs rainflow
    counting instead.

    References
    ----------
    Shigley 10th ed., Eq. (6-36).
    """
    x = np.asarray(history, dtype=float)
    return 0.5 * float(x.max() - x.min()), 0.5 * float(x.max() + x.min())
