"""The spring calculator's report: every figure a spring maker's calculator gives for one spring and working range.

:func:`spring_report` evaluates the formulas of :mod:`balancecam.spring` (thesis Eq. 32–48, Shigley ch. 10,
EN 13906-1) for a :class:`~balancecam.spring.SpringGeometry` and its working forces or deflections, and lists
what falls outside Shigley's recommended design ranges (§10-7) as warnings. The design's record
(:func:`balancecam.design.evaluate`) and the ``spring`` command both read it.
"""

from __future__ import annotations

import math
from typing import Any

from .errors import UserError
from .spring import (ACTIVE_COILS_RANGE, CLASH_ALLOWANCE, FATIGUE_CRITERIA, INDEX_RANGE, MM, SOLID_SAFETY,
                     SURGE_RATIO, ZIMMERLI_MAX_DIAMETER_M, SpringGeometry, _choice, bergstrasser_factor,
                     critical_deflection, curvature_factor, fatigue_safety_factor, material_strengths,
                     rate_with_direct_shear, shear_stress, shear_stress_factor, slenderness, stable_free_length,
                     stored_energy, stress_amplitude_mean, surge_frequency, wahl_factor, wire_mass)


def _below(value, limit, rtol=1e-6):
    """``value < limit`` beyond a relative tolerance, so an optimiser's active bound does not warn."""
    return value < limit - rtol * abs(limit)


def _nan_to_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


def spring_report(geometry: SpringGeometry, *, min_force_N=None, max_force_N=None,
                  min_deflection_m=None, max_deflection_m=None, stress_factor="bergstrasser",
                  fatigue_criterion="goodman", peened=False, forcing_frequency_Hz=None,
                  index_range=INDEX_RANGE, coils_range=ACTIVE_COILS_RANGE,
                  overrun=CLASH_ALLOWANCE, solid_safety=SOLID_SAFETY,
                  surge_ratio=SURGE_RATIO) -> dict[str, Any]:
    """Everything a spring calculator reports for one spring and working range.

    Parameters
    ----------
    geometry : SpringGeometry
    min_force_N, max_force_N : float, optional
        Working force range [N] ...
    min_deflection_m, max_deflection_m : float, optional
        ... or working deflection range from the free length [m]; give exactly
        one of the two pairs.
    stress_factor : str
        ``bergstrasser`` (default, thesis Eq. 40) or ``wahl``.
    fatigue_criterion : str
        ``goodman`` (default), ``gerber`` or ``sines``; all three are reported
        in ``fatigue_safety_factors``.
    peened : bool
        Zimmerli data for shot-peened wire.
    forcing_frequency_Hz : float, optional
        Highest forcing frequency [Hz] for the surge check.
    index_range, coils_range, overrun, solid_safety, surge_ratio
        Design ranges checked for warnings (Shigley sec. 10-7 defaults).

    Returns
    -------
    dict
        SI values with unit suffixes (see docs/spring.md), ``None`` where a
        quantity does not exist (``critical_deflection_m`` of an absolutely
        stable spring), and ``warnings``: a list of strings.

    Raises
    ------
    UserError
        Missing, doubled or inconsistent working range.
    """
    g = geometry
    mat = g.material_data
    _choice(stress_factor, ("bergstrasser", "wahl"), "stress factor")
    _choice(fatigue_criterion, FATIGUE_CRITERIA, "fatigue criterion")
    f_min, f_max, y_min, y_max = _working_range(g.rate_N_per_m, min_force_N, max_force_N, min_deflection_m,
                                                max_deflection_m)
    report = {**_size_figures(g), "stress_factor": stress_factor,
              **_load_figures(g, f_min, f_max, y_min, y_max, stress_factor, fatigue_criterion, peened),
              **_stability_figures(g, y_min, y_max)}
    report["warnings"] = _warnings(report, mat, forcing_frequency_Hz, index_range, coils_range, overrun,
                                   solid_safety, surge_ratio)
    return report


def _size_figures(g: SpringGeometry) -> dict[str, Any]:
    """The spring's sizes, material constants, rate and stress correction factors (the report's first rows)."""
    mat = g.material_data
    d, D, Na, G = g.wire_diameter_m, g.mean_diameter_m, g.active_coils, mat.shear_modulus_Pa
    C = g.spring_index
    return {
        "material": mat.key,
        "ends": g.ends,
        "end_support": g.end_support,
        "wire_diameter_m": d,
        "mean_diameter_m": D,
        "outer_diameter_m": g.outer_diameter_m,
        "inner_diameter_m": g.inner_diameter_m,
        "active_coils": Na,
        "total_coils": g.total_coils,
        "free_length_m": g.free_length_m,
        "solid_length_m": g.solid_length_m,
        "pitch_m": g.pitch_m,
        "shear_modulus_Pa": G,
        "youngs_modulus_Pa": mat.youngs_modulus_Pa,
        "density_kg_m3": mat.density_kg_m3,
        "rate_N_per_m": g.rate_N_per_m,
        "rate_with_direct_shear_N_per_m": float(rate_with_direct_shear(d, D, Na, G)),
        "spring_index": C,
        "wahl_factor": float(wahl_factor(C)),
        "bergstrasser_factor": float(bergstrasser_factor(C)),
        "shear_stress_factor": float(shear_stress_factor(C)),
        "curvature_factor": float(curvature_factor(C)),
    }


def _load_figures(g: SpringGeometry, f_min, f_max, y_min, y_max, stress_factor, fatigue_criterion,
                  peened) -> dict[str, Any]:
    """Strengths, the working range's stresses, the static, solid and fatigue safety factors and the clash
    allowance of ``g`` between the forces ``f_min``..``f_max`` [N] (deflections ``y_min``..``y_max`` [m])."""
    d, D, k = g.wire_diameter_m, g.mean_diameter_m, g.rate_N_per_m
    strengths = material_strengths(d, g.material_data)
    s_ut, s_sy, s_su = (strengths["tensile_strength_Pa"], strengths["torsional_yield_Pa"],
                        strengths["shear_ultimate_Pa"])
    tau_max = shear_stress(f_max, d, D, stress_factor)
    tau_min = shear_stress(f_min, d, D, stress_factor)
    tau_a, tau_m = stress_amplitude_mean(f_min, f_max, d, D, stress_factor)
    # one static load (min = max force) has no stress amplitude: no fatigue factor (None)
    fatigue = {c: (float(fatigue_safety_factor(tau_a, tau_m, s_su, c, peened)) if tau_a > 0 else None)
               for c in FATIGUE_CRITERIA}
    y_solid = g.free_length_m - g.solid_length_m
    f_solid = k * y_solid
    tau_solid = shear_stress(f_solid, d, D, stress_factor)
    return {
        "tensile_strength_Pa": float(s_ut),
        "torsional_yield_Pa": float(s_sy),
        "shear_ultimate_Pa": float(s_su),
        "min_force_N": f_min,
        "max_force_N": f_max,
        "min_deflection_m": y_min,
        "max_deflection_m": y_max,
        "min_shear_stress_Pa": float(tau_min),
        "max_shear_stress_Pa": float(tau_max),
        "alternating_shear_stress_Pa": float(tau_a),
        "mean_shear_stress_Pa": float(tau_m),
        "static_safety_factor": float(s_sy / tau_max),
        "solid_force_N": f_solid,
        "solid_shear_stress_Pa": float(tau_solid),
        "solid_safety_factor": float(s_sy / tau_solid),
        "clash_allowance": float(y_solid / y_max - 1.0),
        "fatigue_criterion": fatigue_criterion,
        "peened": bool(peened),
        "fatigue_safety_factor": fatigue[fatigue_criterion],
        "fatigue_safety_factors": fatigue,
    }


def _stability_figures(g: SpringGeometry, y_min, y_max) -> dict[str, Any]:
    """Buckling (Eq. 32), surge, mass and stored energy of ``g`` over the deflections ``y_min``..``y_max`` [m]."""
    mat = g.material_data
    d, D, Na, L0 = g.wire_diameter_m, g.mean_diameter_m, g.active_coils, g.free_length_m
    G, E, rho = mat.shear_modulus_Pa, mat.youngs_modulus_Pa, mat.density_kg_m3
    k = g.rate_N_per_m
    return {
        "end_condition_constant": g.alpha,
        "slenderness": float(slenderness(L0, D, g.alpha)),
        "stable_free_length_m": float(stable_free_length(D, E, G, g.alpha)),
        "critical_deflection_m": _nan_to_none(critical_deflection(L0, D, E, G, g.alpha)),
        "surge_frequency_Hz": float(surge_frequency(d, D, Na, G, rho)),
        "mass_kg": float(wire_mass(d, D, g.total_coils, rho)),
        "active_mass_kg": float(wire_mass(d, D, Na, rho)),
        "stored_energy_J": float(stored_energy(k, y_min, y_max)),
        "energy_at_max_J": float(stored_energy(k, 0.0, y_max)),
    }


def _working_range(k, min_force_N, max_force_N, min_deflection_m, max_deflection_m):
    """(F_min, F_max [N], y_min, y_max [m]) of a working range given as forces or as deflections, at rate ``k``.

    Raises
    ------
    UserError
        Both pairs, half a pair, neither, a non-finite or negative range, or min above max.
    """
    have_f = [v is not None for v in (min_force_N, max_force_N)]
    have_y = [v is not None for v in (min_deflection_m, max_deflection_m)]
    if any(have_f) and any(have_y):
        raise UserError("give the working range as forces or as deflections, not both")
    if any(have_f) and not all(have_f) or any(have_y) and not all(have_y):
        raise UserError("the working range needs both a minimum and a maximum "
                        "(min/max force or min/max deflection)")
    if not (all(have_f) or all(have_y)):
        raise UserError("missing working range: give min and max force or min and max deflection")
    if all(have_f):
        f_min, f_max = float(min_force_N), float(max_force_N)
        y_min, y_max = f_min / k, f_max / k
        what = "force"
    else:
        y_min, y_max = float(min_deflection_m), float(max_deflection_m)
        f_min, f_max = k * y_min, k * y_max
        what = "deflection"
    if not (math.isfinite(y_min) and math.isfinite(y_max)) or y_min < 0 or y_max <= 0:
        raise UserError(f"working {what} range must be finite with min >= 0 and max > 0")
    if y_min > y_max:
        raise UserError(f"minimum {what} must not exceed the maximum {what}")
    return f_min, f_max, y_min, y_max


def _warnings(r, mat, forcing_frequency_Hz, index_range, coils_range, overrun, solid_safety, surge_ratio) -> list:
    """The report ``r``'s warnings: the material's data ranges and Shigley's design ranges (sec. 10-7)."""
    d, C, Na, y_max = r["wire_diameter_m"], r["spring_index"], r["active_coils"], r["max_deflection_m"]
    y_solid = r["free_length_m"] - r["solid_length_m"]
    xi, n_static, n_solid = r["clash_allowance"], r["static_safety_factor"], r["solid_safety_factor"]
    n_f, fatigue_criterion = r["fatigue_safety_factor"], r["fatigue_criterion"]
    y_cr, f_surge = r["critical_deflection_m"], r["surge_frequency_Hz"]
    warnings = []
    d_lo, d_hi = mat.diameter_range_m
    if _below(d, d_lo) or _below(d_hi, d):
        warnings.append(f"wire diameter {d / MM:g} mm is outside the {mat.key} data range "
                        f"{d_lo / MM:g}-{d_hi / MM:g} mm: strength extrapolated")
    if d > ZIMMERLI_MAX_DIAMETER_M:
        warnings.append(f"wire diameter {d / MM:g} mm is above the "
                        f"{ZIMMERLI_MAX_DIAMETER_M / MM:g} mm of the Zimmerli fatigue data")
    if _below(C, index_range[0]) or _below(index_range[1], C):
        warnings.append(f"spring index {C:.3g} outside the recommended "
                        f"{index_range[0]:g}-{index_range[1]:g}")
    if _below(Na, coils_range[0]) or _below(coils_range[1], Na):
        warnings.append(f"active coils {Na:g} outside the recommended "
                        f"{coils_range[0]:g}-{coils_range[1]:g}")
    if _below(y_solid, y_max):
        warnings.append(f"maximum deflection {y_max * 1e3:.4g} mm exceeds the "
                        f"{y_solid * 1e3:.4g} mm to solid: the spring closes")
    if _below(xi, overrun):
        warnings.append(f"clash allowance {xi:.3g} below the recommended {overrun:g} "
                        "(force at solid / max force - 1)")
    if _below(n_static, 1.0):
        warnings.append(f"static safety factor at max force {n_static:.3g} below 1: the spring yields")
    if _below(n_solid, solid_safety):
        warnings.append(f"static safety factor at solid {n_solid:.3g} below {solid_safety:g}: "
                        "the spring takes a set when closed")
    if n_f is not None and _below(n_f, 1.0):
        warnings.append(f"fatigue safety factor ({fatigue_criterion}) {n_f:.3g} below 1: "
                        "no infinite life")
    if y_cr is not None and y_max >= y_cr:
        warnings.append(f"maximum deflection {y_max * 1e3:.4g} mm reaches the buckling "
                        f"deflection {y_cr * 1e3:.4g} mm")
    if forcing_frequency_Hz is not None and f_surge < surge_ratio * forcing_frequency_Hz:
        warnings.append(f"surge frequency {f_surge:.4g} Hz below {surge_ratio:g} x the "
                        f"forcing {forcing_frequency_Hz:g} Hz")
    return warnings
