"""Neutral starting values for an engine known only from its spec sheet.

:func:`engine_tables` gives the ``[engine]`` tables of a problem file for a
bore, stroke, compression ratio, rated speed and power: the spec-sheet
numbers as given, everything else a neutral default with its source, never
one of the GX120's bench calibrations (its dry piston friction μ = 1.5,
dipper C_d = 19.1, 25°/40° combustion, 0.3 bar idle intake). Two presets:

``spark``
    A small air-cooled petrol single: throttled (the load target sets the
    intake pressure), single Wiebe law, λ = 1.
``compression``
    A small naturally aspirated direct-injection diesel: intake at ambient,
    no throttle (the load target sets the fuelling), double Wiebe law of a
    premixed and a diffusion phase, diesel fuel, start of injection and
    ignition delay, no vaporisation during compression (the fuel enters at
    injection).

Both use the friction mean effective pressure correlation of
:func:`balancecam.engine.losses.fmep_correlation` instead of Eq. 17–21's
coefficients, which no spec sheet gives. Each value carries a tag: ``spec``
(from the command line: the spec sheet), ``default`` (with its source) —
``balancecam init`` writes them as comments.

The reference engine for the scaled values (masses, inertias) is the
thesis' GX120 (Table 3): 60 × 43.5 mm, 123 cm³ swept.
"""

from __future__ import annotations

import math

from . import losses
from .config import IGNITIONS

#: The GX120 of the thesis' Table 3, the reference of the scaled estimates.
REFERENCE_BORE_M = 0.060
REFERENCE_DISPLACEMENT_M3 = math.pi / 4.0 * 0.060 ** 2 * 0.0435
REFERENCE_PISTON_MASS_KG = 0.144
REFERENCE_ROD_MASS_KG = 0.123
REFERENCE_ENGINE_INERTIA_KG_M2 = 1.254e-3
REFERENCE_FLYWHEEL_INERTIA_KG_M2 = 1.349e-2

#: Connecting-rod length over crank radius, R = l/a: 3 to 4 for small and medium engines
#: (Heywood, *Internal Combustion Engine Fundamentals*, 1988, §2.2).
ROD_RATIO = 3.5

#: Small DI diesel defaults (double Wiebe after Miyamoto et al., SAE 850107, 1985: a premixed
#: phase of the fuel injected during the ignition delay, m_p ≈ 3 over 5–10°, and a diffusion phase,
#: m_d ≈ 0.5–1.5 over 40–80°; the premixed share falls with load, 0.1–0.3 at medium to full load).
#: The values are mid-range choices within those ranges, not a fit to one engine.
DIESEL_COMBUSTION = dict(wiebe_a=6.9, premixed_fraction=0.15, premixed_duration_deg=8.0, premixed_wiebe_m=3.0,
                         diffusion_duration_deg=60.0, diffusion_wiebe_m=1.0)
#: Start of injection before TDC of small mechanical-pump DI diesels (typically 13–20°).
DIESEL_INJECTION_ADVANCE_DEG = 15.0
#: Ignition delay: about 0.5 ms for a warm DI diesel at full load (Heywood 1988, §10.6: 0.4–1 ms);
#: in crank degrees at the rated speed, 0.5 ms × 6 N deg/s.
DIESEL_IGNITION_DELAY_S = 0.5e-3
#: Diesel fuel: lower heating value and stoichiometric air–fuel ratio (Heywood 1988, App. D:
#: light diesel, 42.5–43 MJ/kg; (A/F)s 14.5).
DIESEL_LHV_J_KG = 42.8e6
DIESEL_STOICHIOMETRIC_AFR = 14.5
#: Combustion efficiency of diesels, which run lean: about 0.98 (Heywood 1988, ch. 3, the combustion efficiency
#: against equivalence ratio; section not re-checked here).
DIESEL_COMBUSTION_EFFICIENCY = 0.98
#: Petrol single: Wiebe duration of a small SI engine's whole burn (0–100 %, Heywood 1988 ch. 9: 40–70°,
#: the thesis' a = 5, m = 2) and a spark advance near the maximum brake torque timing.
PETROL_DURATION_DEG = 60.0
PETROL_IGNITION_ADVANCE_DEG = 25.0


#: Highest intake pressure a two-stroke's load search uses, as a fraction of ambient (see engine_tables).
TWO_STROKE_MAX_INTAKE_FRACTION = 0.6

#: Four-stroke valve events: the GX120's (thesis Table 3), crank degrees from TDC at the start of intake.
_VALVE_EVENTS = [
    ("intake_open_deg", 0.0, "[default: GX120 Table 3 events; take yours from the service manual]"),
    ("intake_close_deg", 220.0, "[default: GX120 Table 3]"),
    ("exhaust_open_deg", 470.0, "[default: GX120 Table 3]"),
    ("exhaust_close_deg", 720.0, "[default: GX120 Table 3]"),
]
#: Two-stroke port events of problems/two_stroke.toml (crankcase-scavenged, symmetric about BDC).
_PORTS = [
    ("intake_open_deg", 120.0, "[default: transfer ports open, as problems/two_stroke.toml; measure yours]"),
    ("intake_close_deg", 240.0, "[default: transfer ports close]"),
    ("exhaust_open_deg", 100.0, "[default: exhaust port opens 100° after TDC]"),
    ("exhaust_close_deg", 260.0, "[default: exhaust port closes]"),
]


def engine_tables(*, bore_m, stroke_m, compression_ratio, speed_rpm, power_W, cycle="four-stroke",
                  ignition="spark", atmospheric_pressure_Pa=101325.0):
    """The ``[engine]`` tables of a problem file from spec-sheet data.

    Parameters
    ----------
    bore_m, stroke_m : float
        Bore and stroke [m] (spec sheet).
    compression_ratio : float
        Geometric compression ratio [-] (spec sheet).
    speed_rpm : float
        Rated (governed) speed [rpm] (spec sheet).
    power_W : float
        Brake power to meet at ``speed_rpm`` [W] (spec sheet, or the duty).
    cycle : str
        A key of :data:`balancecam.engine.cycles.CYCLES`.
    ignition : {"spark", "compression"}
    atmospheric_pressure_Pa : float
        Ambient pressure [Pa].

    Returns
    -------
    list of (str, list of (str, value, str))
        Table name (``"engine"``, ``"engine.geometry"``, ...) and its keys
        as ``(key, value, comment)``; each comment starts with ``[spec]`` or
        ``[default: source]``.
    """
    if ignition not in IGNITIONS:
        raise ValueError(f"ignition must be one of {IGNITIONS}, got {ignition!r}")
    diesel = ignition == "compression"
    return (_spec_tables(bore_m, stroke_m, compression_ratio, speed_rpm, power_W, cycle, diesel,
                         atmospheric_pressure_Pa)
            + _model_tables(cycle, diesel, speed_rpm))


def _spec_tables(bore_m, stroke_m, compression_ratio, speed_rpm, power_W, cycle, diesel: bool,
                 atmospheric_pressure_Pa) -> list:
    """:func:`engine_tables`' tables from the spec sheet: ``engine``, its load, geometry, inertia (scaled
    from the GX120), gas and gas exchange."""
    r = 0.5 * stroke_m
    scale3 = (bore_m / REFERENCE_BORE_M) ** 3
    displacement = math.pi / 4.0 * bore_m ** 2 * stroke_m
    inertia_scale = (displacement / REFERENCE_DISPLACEMENT_M3) ** (5.0 / 3.0)
    similar = "GX120 Table 3 value scaled"
    spec = "[spec]"
    return [
        ("engine", [
            ("source", "model", "[default] the crank-angle engine model"),
            ("cycle", cycle, spec),
            ("speed_rpm", float(speed_rpm), f"{spec} rated speed"),
            ("crank_step_deg", 0.5, "[default]"),
            ("flywheel_scale", 1.0, "[default]"),
            ("kinematics", "exact", "[default]"),
            ("atmospheric_pressure_Pa", float(atmospheric_pressure_Pa), "[default: ISA sea level]"),
            ("atmospheric_temperature_K", 293.15, "[default: 20 °C]"),
        ]),
        ("engine.load", [
            ("brake_power_W", float(power_W), f"{spec} the power to meet at speed_rpm; the model sets "
             + ("combustion.air_fuel_ratio (the fuelling)" if diesel else "gas_exchange.intake_pressure_Pa (the throttle)")),
        ] + ([("max_intake_pressure_Pa", round(TWO_STROKE_MAX_INTAKE_FRACTION * atmospheric_pressure_Pa, 1),
               "[default: the model charges a two-stroke with p_intake V_d / (R T_1) (Eq. 61) although its ports "
               "trap less: above about 0.6 bar the burned gas leaves the property fits (Eq. 93, 95)]")]
             if cycle == "two-stroke" and not diesel else [])),
        ("engine.geometry", [
            ("bore_m", float(bore_m), spec),
            ("stroke_m", float(stroke_m), spec),
            ("rod_length_m", round(ROD_RATIO * r, 5), f"[default: {ROD_RATIO:g} x crank radius, Heywood 1988 §2.2 "
             "(l/a = 3-4); measure yours]"),
            ("compression_ratio", float(compression_ratio), spec),
            ("piston_mass_kg", round(REFERENCE_PISTON_MASS_KG * scale3, 4), f"[default: {similar} with bore³; "
             "weigh yours]"),
            ("rod_mass_kg", round(REFERENCE_ROD_MASS_KG * scale3, 4), f"[default: {similar} with bore³; weigh yours]"),
            ("rod_fraction_at_pin", 1.0 / 3.0, "[default: thesis Eq. 10-11]"),
        ]),
        ("engine.inertia", [
            ("method", "given", "[default]"),
            ("engine_kg_m2", float(f"{REFERENCE_ENGINE_INERTIA_KG_M2 * inertia_scale:.4g}"),
             f"[default: {similar} with displacement^(5/3), geometric similarity; measure yours "
             "(docs/your-engine.md)]"),
            ("flywheel_kg_m2", float(f"{REFERENCE_FLYWHEEL_INERTIA_KG_M2 * inertia_scale:.4g}"),
             f"[default: {similar} with displacement^(5/3); measure yours]"),
            ("reciprocating_torque", True, "[default]"),
        ]),
        ("engine.gas", [
            ("gamma", 1.3, "[default: one γ for the whole cycle, thesis §3.2]"),
            ("gas_constant_J_kgK", 287.0, "[default: air]"),
        ]),
        ("engine.gas_exchange", (_PORTS if cycle == "two-stroke" else _VALVE_EVENTS) + [
            ("intake_pressure_Pa", float(atmospheric_pressure_Pa) if diesel or cycle != "two-stroke" else
             round(TWO_STROKE_MAX_INTAKE_FRACTION * atmospheric_pressure_Pa, 1),
             "[default: ambient, unthrottled diesel]" if diesel else
             "[default: the full-load end of the throttle; the load target replaces it]"),
            ("exhaust_pressure_Pa", float(atmospheric_pressure_Pa), "[default: open exhaust]"),
            ("intake_flow_deg", 5.0, "[default: lumped gas-exchange time constant]"),
            ("exhaust_flow_deg", 5.0, "[default]"),
        ]),
    ]


def _model_tables(cycle, diesel: bool, speed_rpm) -> list:
    """:func:`engine_tables`' model tables: combustion, heat transfer, vaporisation, valves, dipper,
    friction and the cylinder count, each key with its default's source."""
    combustion, vaporisation = _combustion_tables(diesel, speed_rpm)
    return [
        ("engine.combustion", combustion),
        ("engine.heat_transfer", [
            ("enabled", True, "[default]"),
            ("annand_a", 0.49, "[default: thesis §3.2.5]"),
            ("wall_temperature_K", 350.0, "[default: thesis §3.2.5]"),
            ("radiation", True, "[default]"),
        ]),
        ("engine.vaporisation", vaporisation),
        ("engine.valves", _valve_table(cycle)),
        ("engine.dipper", [
            ("enabled", False, "[default: off; the friction correlation holds all the losses (enable with your "
             "dipper's dimensions, and C_d near 1.2 for a flat plate)]"),
        ]),
        ("engine.friction", [
            ("enabled", True, "[default]"),
            ("model", "fmep", "[default: a friction correlation, not the GX120's calibrated coefficients]"),
            ("fmep_constant_Pa", losses.HEYWOOD_SI_FMEP_PA[0], "[default: Heywood 1988 §13.6, SI engines at WOT]"),
            ("fmep_per_krpm_Pa", losses.HEYWOOD_SI_FMEP_PA[1], "[default: Heywood 1988 §13.6]"),
            ("fmep_per_krpm2_Pa", losses.HEYWOOD_SI_FMEP_PA[2], "[default: Heywood 1988 §13.6]"
             + ("; diesels run somewhat higher friction: fit it to a motoring test" if diesel else "")),
        ]),
        ("engine.cylinders", [("count", 1, "[spec]")]),
    ]


def _combustion_tables(diesel: bool, speed_rpm: float) -> tuple[list, list]:
    """The ``[engine.combustion]`` and ``[engine.vaporisation]`` keys of a compression- or spark-ignition engine."""
    spec = "[spec]"
    if diesel:
        delay_deg = DIESEL_IGNITION_DELAY_S * 6.0 * speed_rpm
        afr = DIESEL_STOICHIOMETRIC_AFR / 0.5
        miyamoto = "[default: Miyamoto et al., SAE 850107, 1985 ranges]"
        combustion = [
            ("enabled", True, "[default]"),
            ("ignition", "compression", spec),
            ("law", "double-wiebe", "[default: premixed + diffusion phases, Miyamoto et al. 1985]"),
            ("injection_advance_deg", DIESEL_INJECTION_ADVANCE_DEG, "[default: typical static injection timing "
             "of small DI diesels, 13-20° bTDC; take yours from the service manual]"),
            ("ignition_delay_deg", round(delay_deg, 2), f"[default: {DIESEL_IGNITION_DELAY_S * 1e3:g} ms at "
             f"{speed_rpm:g} rpm, Heywood 1988 §10.6 (0.4-1 ms)]"),
            ("wiebe_a", DIESEL_COMBUSTION["wiebe_a"], "[default: 99.9 % burned at the end of each phase]"),
            ("premixed_fraction", DIESEL_COMBUSTION["premixed_fraction"], miyamoto),
            ("premixed_duration_deg", DIESEL_COMBUSTION["premixed_duration_deg"], miyamoto),
            ("premixed_wiebe_m", DIESEL_COMBUSTION["premixed_wiebe_m"], miyamoto),
            ("diffusion_duration_deg", DIESEL_COMBUSTION["diffusion_duration_deg"], miyamoto),
            ("diffusion_wiebe_m", DIESEL_COMBUSTION["diffusion_wiebe_m"], miyamoto),
            ("air_fuel_ratio", afr, "[default: φ = 0.5 start value; the load target replaces it]"),
            ("stoichiometric_air_fuel_ratio", DIESEL_STOICHIOMETRIC_AFR, "[default: diesel, Heywood 1988 App. D]"),
            ("efficiency_model", "constant", "[default: Eq. 65 is a gasoline fit]"),
            ("efficiency", DIESEL_COMBUSTION_EFFICIENCY, "[default: lean diesel combustion, about 0.98, Heywood 1988 ch. 3]"),
            ("heating_value_J_kg", DIESEL_LHV_J_KG, "[default: diesel LHV, Heywood 1988 App. D]"),
        ]
        vaporisation = [("enabled", False, "[default: direct injection, the fuel enters at injection, not during "
                                           "compression]")]
    else:
        combustion = [
            ("enabled", True, "[default]"),
            ("ignition", "spark", spec),
            ("law", "wiebe", "[default: thesis Eq. 87]"),
            ("ignition_advance_deg", PETROL_IGNITION_ADVANCE_DEG, "[default: near MBT timing; fixed-timing "
             "magnetos of small engines fire 20-30° bTDC]"),
            ("duration_deg", PETROL_DURATION_DEG, "[default: whole burn of a small SI engine, 40-70°, Heywood 1988 ch. 9]"),
            ("wiebe_a", 5.0, "[default: thesis §3.2.4]"),
            ("wiebe_m", 2.0, "[default: thesis §3.2.4]"),
            ("air_fuel_ratio", 14.7, "[default: stoichiometric]"),
            ("stoichiometric_air_fuel_ratio", 14.7, "[default: gasoline]"),
            ("efficiency_model", "lambda", "[default: thesis Eq. 65]"),
            ("max_efficiency", 0.9, "[default: thesis §3.2.3]"),
            ("heating_value_J_kg", 44.0e6, "[default: gasoline LHV]"),
        ]
        vaporisation = [("enabled", True, "[default: thesis Eq. 100-101]"),
                        ("latent_heat_J_kg", 350.0e3, "[default: gasoline]")]
    return combustion, vaporisation


def _valve_table(cycle: str) -> list:
    """The ``[engine.valves]`` keys: a GX120-size valve train, none for a ported two-stroke."""
    if cycle == "two-stroke":
        return [("enabled", False, "[default: a ported two-stroke has no valve train]")]
    return [
        ("enabled", True, "[default]"),
        ("lift_law", "cycloidal", "[default]"),
        ("intake_cam_lift_m", 0.006, "[default: GX120-size; measure yours]"),
        ("exhaust_cam_lift_m", 0.006, "[default]"),
        ("intake_rocker_ratio", 1.0, "[default]"),
        ("exhaust_rocker_ratio", 1.0, "[default]"),
        ("spring_rate_N_m", 5880.0, "[default: GX120 Table 3; measure yours]"),
        ("spring_preload_N", 47.0, "[default: GX120 Table 3]"),
    ]
