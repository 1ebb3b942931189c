"""The balancing-cam NLP (CasADi + IPOPT).

Decision variables (each named as its config key / result field):

* ``lift_coefficients`` — the Fourier coefficients [a_0..a_H, b_1..b_H] of the
  M-node trigonometric lift (:mod:`.lift`), band-limited to
  ``design.lift.max_harmonic`` H (reported as ``lift_nodes``); ``lift_m``,
  ``lift_slope_m_per_rad``, ``lift_curvature_m_per_rad2`` on the grid, tied to
  them by linear rows,
* ``smoothing_window_deg`` — width of the periodic box kernel forming the lift,
* ``wire_diameter_m``, ``mean_diameter_m``, ``active_coils``, ``free_length_m``,
  ``preload_N`` — the spring; its rate follows from Eq. 47,
* ``base_radius_m`` — the cam's pitch radius at zero lift,
* ``plate_thickness_m`` — the cam plate's thickness (continuous between the
  stock sizes; the design rounds it up),
* ``omega_dev_rad_s`` — crank speed minus its mean at each grid angle, and
  ``load_torque_Nm``, the load that closes the cycle (periodic dynamics as
  constraints, direct transcription),
* ``lift_min_m``, ``lift_max_m`` — epigraph variables for the lift range,
* ``flywheel_inertia_kg_m2`` — a flywheel change at the crank (fixed at 0
  unless the problem frees it; docs/flywheel.md).

Objective: the crank-angle variance of the coupled engine + mechanism speed
(its square root, the residual speed standard deviation, is reported), plus
optionally a weight on the friction loss per cycle; or, with a
``design.targets`` goal (:class:`balancecam.optimize.goal.Goal`), the added
mass, added inertia or friction power held to a speed target.

The constraints are the rows of :data:`balancecam.constraints.REGISTRY` (the
same set the checking simulation reports), each group written ``g ≥ 0`` (or
``= 0``) in smooth, dimensionless form, with every limit tightened by
``design.constraints.limit_margin`` plus the solver's back-off; a
slack-relaxed copy of the same NLP tells which groups conflict when the
problem is infeasible (:func:`solve`).
"""

from __future__ import annotations

import collections
import dataclasses
import hashlib
import math
import pickle
import sys
import time

import casadi as ca
import numpy as np

from .. import constraints as cons, spring as sp
from ..cam import PeriodicSpline
from ..construction import construction_lift, construction_residuals
from ..errors import UserError
from ..mechanism import spring_follower_mass
from .lift import LiftBasis

SPRING_VARIABLES = ("wire_diameter_m", "mean_diameter_m", "active_coils", "free_length_m", "preload_N")
SCALAR_VARIABLES = ("smoothing_window_deg",) + SPRING_VARIABLES + ("base_radius_m", "plate_thickness_m",
                                                                   "flywheel_inertia_kg_m2")


@dataclasses.dataclass(frozen=True)
class EngineTorque:
    """The engine as the NLP sees it: T(θ, ω) = T0 + T1 ω + T2 ω² on a uniform grid.

    Attributes
    ----------
    theta_rad : ndarray (N,)
        Uniform crank angle grid over one cycle, endpoint excluded [rad].
    T0, T1, T2 : ndarray (N,)
        Torque coefficients [N m], [N m s/rad], [N m s²/rad²].
    inertia_kg_m2 : float
        Engine rotating inertia including flywheel [kg m²] (mechanism inertia is added separately).
    omega_mean_rad_s : float
        Operating speed: mean over crank angle [rad/s].
    gear_ratio : float
        Crank turns per cam turn.
    """

    theta_rad: np.ndarray
    T0: np.ndarray
    T1: np.ndarray
    T2: np.ndarray
    inertia_kg_m2: float
    omega_mean_rad_s: float
    gear_ratio: float

    def torque(self, omega):
        return self.T0 + self.T1 * omega + self.T2 * omega * omega


@dataclasses.dataclass(frozen=True, kw_only=True)
class Envelope(cons.FollowerTrain):
    """What the NLP holds fixed: the follower train, the spring's kind, the limits and the speed range (SI).

    Built from the problem's ``[mechanism]`` and ``[design]`` sections by
    :func:`balancecam.optimize.solve.envelope`; the limits are the config
    object itself (``limits``), not copies of its fields. The follower
    train's fields are :class:`balancecam.constraints.FollowerTrain`'s
    (shared with the check's :class:`balancecam.design.Mechanism`).

    Attributes
    ----------
    material, ends, end_support : str
        Spring material key, end type and end condition (``mechanism.spring``).
    rate_override_N_per_m : float
        A measured spring rate (``mechanism.spring.rate_N_per_m``) replacing
        Eq. 47's rate from the geometry; 0 uses Eq. 47 [N/m].
    limits : balancecam.config.design.ConstraintsConfig
        ``[design.constraints]``: every limit the registry reads.
    range_omega_rad_s : tuple of float
        Crank speeds at both ends of the speed range, where every load is held [rad/s].
    backoff : float
        Solver back-off fraction on top of ``limits.limit_margin`` [-].
    """

    material: str
    ends: str
    end_support: str
    rate_override_N_per_m: float
    limits: object
    range_omega_rad_s: tuple
    backoff: float


@dataclasses.dataclass(frozen=True)
class Variable:
    name: str
    lower: float
    upper: float
    value: float
    ref: float
    fixed: bool = False


@dataclasses.dataclass
class NLPSettings:
    """The NLP's settings, built from ``[design]`` by :func:`balancecam.optimize.solve.nlp_settings`.

    No defaults here: they live in one place, the config (``design.lift``, ``design.solver``).
    """

    nodes: int                          # lift nodes (design.lift.nodes, or the construction's points)
    lift_lower_m: float                 # design.lift.lower_m
    lift_upper_m: float                 # design.lift.upper_m
    max_iter: int                       # design.solver.max_iter
    tol: float                          # design.solver.tol
    friction_weight_rad_s_per_J: float  # design.solver.friction_weight_rad_s_per_J
    print_level: int                    # design.solver.print_level
    progress: bool                      # print IPOPT's iterations
    family: str                         # "nodes" | "construction" (design.lift.family)
    construction_step_deg: float        # crank step of the construction (Table 7)
    torque_convention: str              # "thesis" | "energy" (construction.construction_lift)
    goal: object = None                 # optimize.goal.Goal: objective and speed targets (None: the speed design)


def spring_quantities(x, env: Envelope, nominal_d: float):
    """Rate, effective follower mass and strengths of the spring, for numbers or symbols.

    Parameters
    ----------
    x : dict
        ``wire_diameter_m``, ``mean_diameter_m``, ``active_coils``, ``free_length_m``, ``preload_N``.
    env : Envelope
    nominal_d : float
        Wire diameter used to pick the strength band of multi-band materials [m].
    """
    mat = sp.get_material(env.material)
    d, D, Na = x["wire_diameter_m"], x["mean_diameter_m"], x["active_coils"]
    k = env.rate_override_N_per_m if env.rate_override_N_per_m > 0 else sp.rate(d, D, Na, mat.shear_modulus_Pa)
    m_spring = sp.wire_mass(d, D, Na, mat.density_kg_m3)
    strengths = sp.material_strengths(d, mat, nominal_diameter_m=nominal_d)
    return {"rate": k, "spring_mass": m_spring,
            "mass": spring_follower_mass(env.follower_mass_kg, d, D, Na, env.follower_end_coils, mat.density_kg_m3),
            "material": mat, **strengths}


class _Builder:
    """Named decision variables and constraint groups → one CasADi nlpsol problem."""

    def __init__(self):
        self.vars, self.cons = [], []

    def var(self, name, n, lb, ub, x0, ref):
        sym = ca.SX.sym(name, n)
        self.vars.append(dict(name=name, sym=sym, n=n, lb=np.broadcast_to(lb, n) / ref,
                              ub=np.broadcast_to(ub, n) / ref, x0=np.broadcast_to(x0, n) / ref, ref=ref))
        return sym * ref

    def con(self, name, expr, lb=0.0, ub=np.inf):
        expr = ca.vec(ca.vertcat(expr))
        n = expr.shape[0]
        self.cons.append(dict(name=name, expr=expr, n=n, lb=np.broadcast_to(lb, n).astype(float),
                              ub=np.broadcast_to(ub, n).astype(float)))

    def running_sum(self, name, terms, ref=1.0):
        """Σ terms as a chain of running-sum variables; returns the total.

        A sum over the whole grid written directly in a constraint row makes
        that row dense, which defeats the Jacobian colouring (one colour per
        column): 30 s instead of 2 s to generate the derivatives.
        """
        n = terms.shape[0]
        cs = self.var(name, n, -np.inf, np.inf, 0.0, ref)
        self.con(f"{name}_chain", ca.vertcat(cs[0] - terms[0], cs[1:] - cs[:-1] - terms[1:]) / ref, 0.0, 0.0)
        return cs[n - 1]

    def vectors(self):
        x = ca.vertcat(*[v["sym"] for v in self.vars])
        g = ca.vertcat(*[c["expr"] for c in self.cons])
        cat = lambda key, items: np.concatenate([np.asarray(i[key], float) for i in items])
        return x, g, cat("lb", self.vars), cat("ub", self.vars), cat("x0", self.vars), cat("lb", self.cons), cat("ub", self.cons)

    def split_x(self, xval):
        out, i = {}, 0
        for v in self.vars:
            out[v["name"]] = np.asarray(xval[i:i + v["n"]]).ravel() * v["ref"]
            i += v["n"]
        return out

    def split_g(self, gval):
        out, i = {}, 0
        for c in self.cons:
            out[c["name"]] = np.asarray(gval[i:i + c["n"]]).ravel()
            i += c["n"]
        return out


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One operating point the cam must serve: an engine, a weight, an assembly phase error.

    Attributes
    ----------
    engine : EngineTorque
    weight : float
        Weight in the weighted objective [-].
    phase_offset_rad : float
        Cam phase error added to the mounting phase [rad of cam angle].
    name : str
    """

    engine: EngineTorque
    weight: float = 1.0
    phase_offset_rad: float = 0.0
    name: str = "nominal"


def _band(nodes: int, max_harmonic: int) -> np.ndarray:
    """Indices of the retained Fourier coefficients [a_0..a_H, b_1..b_H] within [a_0..a_K, b_1..b_{K-1}]."""
    K = nodes // 2
    H = K if max_harmonic <= 0 else min(max_harmonic, K)
    a = np.arange(H + 1)
    b = K + np.arange(1, min(H, K - 1) + 1)
    return np.concatenate([a, b])


def _limit_field(cst) -> str:
    """The ``design.constraints`` field a registry constraint's limit is (its problem key's last part)."""
    return (cst.limit_key or "").rsplit(".", 1)[-1]


def full_coefficients(reduced, nodes: int, max_harmonic: int) -> np.ndarray:
    """Band-limited coefficients embedded in the full [a_0..a_K, b_1..b_{K-1}] vector (zeros elsewhere)."""
    out = np.zeros(2 * (nodes // 2) - 1 + 1)
    out[_band(nodes, max_harmonic)] = np.asarray(reduced, dtype=float).ravel()
    return out


# ---------------------------------------------------------------------------
# the NLP, built in named steps
# ---------------------------------------------------------------------------

#: Scale references of the NLP's variables and rows, in each quantity's own unit: a variable
#: is solved as value / ref and a row of equations written as residual / ref, so both are
#: O(1) for IPOPT. (The registry's inequality rows are dimensionless by construction:
#: :meth:`balancecam.constraints.Constraint.margin_rows`.) They are fixed, not taken from the
#: engine: dividing the dynamics rows by the engine's torque scale (its torque std over the GX120's
#: 7.34 N m, rounded to a power of two: x4, x8, x4, x16) made the continuous solve slower on three
#: of four larger engines (IPOPT iterations 146 -> 346 petrol 163 cc, 225 -> 389 diesel 296 cc,
#: 421 -> 403 generator_196cc, 168 -> 522 diesel_435cc; the same optima but the petrol one, 0.35 %
#: worse): IPOPT's gradient-based scaling already evens the rows out, and what slowed those
#: engines was the start (:func:`balancecam.optimize.solve.warm_start`).
REF = {
    "lift_m": 1e-3,                          # lift, its range, the construction's points [m]
    "lift_slope_m_per_rad": 1e-2,            # ds/dφ [m/rad]
    "lift_curvature_m_per_rad2": 1e-1,       # d²s/dφ² [m/rad²]
    "construction_residual_N_m": 0.1,        # the construction's Euler steps (Eq. 106) [N m]
    "omega_dev_rad_s": 1.0,                  # crank speed deviation [rad/s]
    "omega_dev_cumsum": 10.0,                # its running sum [rad/s]
    "dynamics_N_m": 1.0,                     # the periodic dynamics rows [N m]
    "variance_sum": 10.0,                    # Σ Δω² [rad²/s²]
    "friction_sum_J": 0.01,                  # Σ friction torque × step [J]
    "plate_r4_sum_m4": 1e-3,                 # Σ r⁴ of the plate outline [m⁴] (× 1e-3 of the sum's size)
    "plate_r3_sum_m3": 1e-4,                 # Σ r³ cos/sin φ [m³]
    "plate_r2_sum_m2": 1e-1,                 # Σ r² of the plate outline [m²] (the added-mass objective)
    "roller_life_sum": 1e2,                  # Σ (N/C)³ ω_roller [rad/s]
    "shaft_life_sum": 1.0,                   # Σ (R/C)³ of a camshaft bearing [-]
    "pv_sum_N_m_s": 1e4,                     # Σ |R v| [N m/s]
}


@dataclasses.dataclass
class _Context:
    """What every build step reads and writes: the builder, the inputs, the limits and the row helpers."""

    B: _Builder
    env: Envelope
    variables: dict
    settings: NLPSettings
    init: dict
    lim: object            # design.constraints with the NLP parameters' symbols substituted
    psyms: dict            # limit key → its parameter symbol
    bsyms: dict            # constraint name → its back-off's parameter symbol
    fraction: float        # limit margin + back-off
    slack: bool
    theta: np.ndarray      # the crank grid [rad]
    gear_ratio: float
    slacks: list = dataclasses.field(default_factory=list)

    def __post_init__(self):
        self.active = cons.enabled(self.lim, {"hw": self.env.hardware})   # the registry rows this problem imposes

    @property
    def N(self) -> int:
        return self.theta.size

    @property
    def h(self) -> float:
        return float(self.theta[1] - self.theta[0])

    @property
    def cam_step(self) -> float:
        return self.h / self.gear_ratio

    def scalar(self, name):
        """A scalar design variable with its bounds, start and scale reference (a fixed one by lb = ub)."""
        v = self.variables[name]
        x0 = self.init.get(name, v.value)
        if v.fixed:
            return self.B.var(name, 1, v.value, v.value, v.value, v.ref)
        return self.B.var(name, 1, v.lower, v.upper, min(max(x0, v.lower), v.upper), v.ref)

    def ineq(self, name, expr):
        """Rows ``expr ≥ 0``; in the feasibility version each group gets one non-negative slack."""
        expr = ca.vec(ca.vertcat(expr))
        if self.slack:
            sl = self.B.var(f"slack_{name}", 1, 0.0, np.inf, 0.0, 1.0)
            self.slacks.append((name, sl))
            expr = expr + sl
        self.B.con(name, expr)

    def impose(self, cst, q, tag=""):
        """The registry constraint ``cst``'s rows on the quantities ``q``, its limit tightened.

        A numeric limit that is not finite — no limit (inf) or no published one
        (a material table's nan) — is not imposed; the check reports it.
        """
        if not cst.in_nlp:
            return
        # a parameter arrives tightened (PreparedNLP.solve: the numeric rule, as for a number); a back-off
        # that is a parameter enters the tightening as its symbol
        L = cons.limit_of(cst, q, self.lim, 0.0 if _limit_field(cst) in self.psyms else self.fraction,
                          backoff=self.bsyms.get(cst.name))
        if not isinstance(L, ca.SX) and not np.all(np.isfinite(np.asarray(L, dtype=float))):
            return
        rows = cst.margin_rows(q, L)
        if cst.equality:
            self.B.con(cst.name + tag, rows, 0.0, 0.0)
        else:
            self.ineq(cst.name + tag, rows)


@dataclasses.dataclass
class LiftRows:
    """The cam's lift as the NLP holds it, and what the later steps need of it.

    Attributes
    ----------
    s, s_phi, s_phi2 : casadi.SX
        Lift [m], slope [m/rad] and curvature [m/rad²] at the grid's cam angles (variables).
    start : ndarray
        The lift's start on the grid [m].
    amplitudes : list of casadi.SX
        Harmonic amplitudes n = 1..H [m] for the surge bound.
    top_harmonic : int
        H, the highest harmonic the surge ratio is held against.
    lift_zero : casadi.SX
        Lift at crank 0 [m].
    band : ndarray
        Retained coefficient indices of the nodes family (empty for the construction).
    outputs : dict
        The family's named outputs (``construction_*``).
    """

    s: object
    s_phi: object
    s_phi2: object
    start: np.ndarray
    amplitudes: list
    top_harmonic: int
    lift_zero: object
    band: np.ndarray
    outputs: dict

    def shifted(self, phase_offset: float, cam_step: float):
        """(s, s_φ, s_φφ) at the grid's cam angles shifted by ``phase_offset`` (a whole number of cam steps)."""
        m = int(round(phase_offset / cam_step))
        if abs(m * cam_step - phase_offset) > 1e-9:
            raise ValueError(f"phase error {math.degrees(phase_offset):g}° is not a multiple of the NLP's cam "
                             f"grid step {math.degrees(cam_step):g}°")
        if m == 0:
            return self.s, self.s_phi, self.s_phi2
        idx = ((np.arange(self.s.shape[0]) + m) % self.s.shape[0]).tolist()
        return self.s[idx], self.s_phi[idx], self.s_phi2[idx]


def _grid_lift(ctx: _Context, on_grid, start) -> tuple:
    """The lift, slope and curvature on the grid as variables tied to ``on_grid`` (three expressions) by linear rows."""
    B, N = ctx.B, ctx.N
    s = B.var("lift_m", N, -np.inf, np.inf, start[0], REF["lift_m"])
    s_phi = B.var("lift_slope_m_per_rad", N, -np.inf, np.inf, start[1], REF["lift_slope_m_per_rad"])
    s_phi2 = B.var("lift_curvature_m_per_rad2", N, -np.inf, np.inf, start[2], REF["lift_curvature_m_per_rad2"])
    B.con("lift_map", ca.vertcat((s - on_grid[0]) / REF["lift_m"], (s_phi - on_grid[1]) / REF["lift_slope_m_per_rad"],
                                 (s_phi2 - on_grid[2]) / REF["lift_curvature_m_per_rad2"]), 0.0, 0.0)
    return s, s_phi, s_phi2


def _harmonic_amplitudes(coef, band_a, band_b) -> list:
    """√(a_n² + b_n²) (smoothed at 0) for the coefficient index pairs ``band_a``, ``band_b`` (None: b_n = 0)."""
    out = []
    for ia, ib in zip(band_a, band_b):
        bn = coef[ib] if ib is not None else 0.0
        out.append(ca.sqrt(coef[ia] * coef[ia] + bn * bn + 1e-12))
    return out


def _lift_coefficients(ctx: _Context):
    """Step 1a (nodes family): the band-limited Fourier coefficients of the node interpolant, their start,
    the retained indices and the nodes' analysis matrix."""
    settings, env = ctx.settings, ctx.env
    band = _band(settings.nodes, env.max_harmonic)
    nodes0 = np.asarray(ctx.init.get("lift_nodes", np.zeros(settings.nodes)), dtype=float)
    F = LiftBasis(settings.nodes, ctx.theta).analysis
    c0 = (F @ nodes0)[band]
    c = ctx.B.var("lift_coefficients", band.size, -np.inf, np.inf, c0, REF["lift_m"])
    return c, c0, band, F


def _nodes_lift(ctx: _Context, x: dict, c, c0, band, F) -> LiftRows:
    """Step 2 (nodes family): the lift smoothed by the box kernel of ``smoothing_window_deg``, on the grid.

    The lift and its derivatives on the grid are variables of their own tied
    by rows linear in the coefficients (cheap derivatives, sparse Hessian).
    """
    settings, env, g = ctx.settings, ctx.env, ctx.gear_ratio
    K = settings.nodes // 2
    H = K if env.max_harmonic <= 0 else min(env.max_harmonic, K)
    w_cam = x["smoothing_window_deg"] * (math.pi / 180.0) / g
    w0 = math.radians(ctx.init.get("smoothing_window_deg", ctx.variables["smoothing_window_deg"].value)) / g
    basis = LiftBasis(settings.nodes, ctx.theta / g + env.phase_rad)
    hc = basis.kernel(w_cam)[band.tolist()] * c
    start = basis.evaluate(np.linalg.solve(F, full_coefficients(c0, settings.nodes, env.max_harmonic)), w0)
    E = [ca.DM(basis.synthesis(k)[:, band]) for k in range(3)]
    s, s_phi, s_phi2 = _grid_lift(ctx, [ca.mtimes(E[k], hc) for k in range(3)], start)
    at = {int(j): i for i, j in enumerate(band)}   # position of a full-vector index in the band (b_K is absent)
    ia = [at[n] for n in range(1, H + 1)]
    ib = [at.get(K + n) for n in range(1, H + 1)]
    lift_zero = ca.mtimes(ca.DM(LiftBasis(settings.nodes, np.array([env.phase_rad])).synthesis(0)[:, band]), hc)
    return LiftRows(s, s_phi, s_phi2, start[0], _harmonic_amplitudes(hc, ia, ib), H, lift_zero, band, {})


def _construction_points(ctx: _Context, eng: EngineTorque) -> tuple:
    """(crank grid points per construction step, construction points per cycle) of the construction family.

    Raises
    ------
    UserError
        A ``design.lift.construction_step_deg`` that does not divide the cycle into at least 8 points on the
        crank grid, or a smoothing window below one construction step.
    """
    g, th = eng.gear_ratio, eng.theta_rad
    grid_deg = math.degrees(th[1] - th[0])
    step = ctx.settings.construction_step_deg
    stride, nc = step / grid_deg, 360.0 * g / step
    if abs(stride - round(stride)) > 1e-9 or abs(nc - round(nc)) > 1e-9 or round(nc) < 8:
        raise UserError(f"design.lift.construction_step_deg: {step:g} must divide the {360 * g:g}° cycle into at "
                        f"least 8 points and be a multiple of design.solver.grid_step_deg ({grid_deg:g})")
    stride, nc = int(round(stride)), int(round(nc))
    w = ctx.variables["smoothing_window_deg"]
    if min(w.lower, w.value) < step - 1e-12:
        raise UserError(f"design.variables.smoothing_window_deg: with design.lift.family = \"construction\" the "
                        f"window is a moving average of window / {step:g}° points, at least 1 (no smoothing): lower "
                        f"and value must be ≥ {step:g}, got {w.lower:g} and {w.value:g}")
    return stride, nc


def _construction_lift(ctx: _Context, eng: EngineTorque, x: dict) -> LiftRows:
    r"""Step 2 (construction family): the thesis' construction (Eq. 102–107) as rows of the NLP.

    The engine torque at the nominal speed, sampled every
    ``settings.construction_step_deg`` of crank, is smoothed by the moving
    average of ``w / Δθ`` points (``w`` = ``smoothing_window_deg``, continuous:
    :func:`balancecam.cam.smooth_moving_average`, exact at the thesis' 12
    values) and integrated against the spring (rate from Eq. 47 or the
    envelope's override, force ``preload_N`` at zero lift) by
    :func:`balancecam.construction.construction_lift`; its linearly detrended points
    (the stated closure correction) are the variables ``construction_lift_m``,
    tied to that expression by one row each. The cam's lift on the grid is

    * with ``max_harmonic`` H below the points' Nyquist order (band-limited):
      the first H harmonics of the points' trigonometric interpolant, the
      nodes family's series, so the surge rows hold every harmonic the cam
      has; the construction's sharper features above H are dropped;
    * with ``max_harmonic = 0``: the periodic cubic spline through the points,
      ``design-seed``'s lift law (the thesis' construction exactly).

    The surge amplitudes are the whole spectrum when band-limited, and the
    spline's (those of the points up to its small end attenuation) below H
    otherwise. Outputs: ``construction_knots_m``, ``construction_closure_error_m``,
    ``construction_torque_Nm`` (smoothed, mean-free) and
    ``construction_harmonics_m`` (the points' Fourier coefficients).
    """
    B, env, settings, variables = ctx.B, ctx.env, ctx.settings, ctx.variables
    g = eng.gear_ratio
    th = eng.theta_rad
    step = settings.construction_step_deg
    stride, nc = _construction_points(ctx, eng)
    torque = np.asarray(eng.torque(eng.omega_mean_rad_s), dtype=float)[::stride]
    nominal_d = variables["wire_diameter_m"].value
    k = spring_quantities(x, env, nominal_d)["rate"]
    con = construction_lift(torque, x["smoothing_window_deg"] / step, k, x["preload_N"], g, step,
                            settings.torque_convention)

    def start(name):
        v = variables[name]
        return v.value if v.fixed else min(max(float(ctx.init.get(name, v.value)), v.lower), v.upper)

    x0 = {name: start(name) for name in SPRING_VARIABLES + ("smoothing_window_deg",)}
    k0 = float(spring_quantities(x0, env, nominal_d)["rate"])
    con0 = construction_lift(torque, x0["smoothing_window_deg"] / step, k0, x0["preload_N"], g, step,
                             settings.torque_convention)
    knots0 = np.asarray(con0["knots_m"], dtype=float)
    # the Euler steps as rows (sparse: each step ties two neighbouring lifts), s_0 = 0
    lift0 = np.asarray(con0["lift_m"], dtype=float)
    steps = B.var("construction_lift_m", nc, -np.inf, np.inf, lift0[1:], REF["lift_m"])
    lift = [0.0] + [steps[i] for i in range(nc)]
    B.con("construction", ca.vertcat(*construction_residuals(lift, con["torque_cam_Nm"], k, x["preload_N"],
                                                                con["cam_step_rad"])) / REF["construction_residual_N_m"],
          0.0, 0.0)
    closure = steps[nc - 1]
    knots = ca.vertcat(0.0, steps[:nc - 1] - closure * (np.arange(1, nc) / nc))   # the linear detrend
    # the points' Fourier coefficients (trigonometric interpolant), linear rows: a sparse Hessian
    Fk = LiftBasis(nc, np.zeros(1)).analysis
    coef = B.var("construction_harmonics_m", nc, -np.inf, np.inf, Fk @ knots0, REF["lift_m"])
    B.con("construction_harmonics", (coef - ca.mtimes(ca.DM(Fk), knots)) / REF["lift_m"], 0.0, 0.0)
    K = nc // 2
    banded = 0 < env.max_harmonic < K
    H = env.max_harmonic if banded else K - 1
    phi = th / g + env.phase_rad
    if banded:
        # band-limited: the cam is the points' first H harmonics (a trigonometric series, as
        # the nodes family's), so the lift has no harmonic the surge rows do not hold
        band = _band(nc, H)
        basis = LiftBasis(nc, phi)
        c_band = coef[band.tolist()]
        E = [ca.sparsify(ca.DM(basis.synthesis(j)[:, band])) for j in range(3)]
        s_init = [basis.synthesis(j)[:, band] @ (Fk @ knots0)[band] for j in range(3)]
        on_grid = [ca.mtimes(E[j], c_band) for j in range(3)]
        lift_zero = ca.mtimes(ca.DM(LiftBasis(nc, np.array([env.phase_rad])).synthesis(0)[:, band]), c_band)
    else:
        # the periodic cubic spline through the points (as design-seed's lift law), in sparse
        # form: knot second derivatives as variables with their tridiagonal rows
        spline = PeriodicSpline.uniform(nc)
        A, C = spline.knot_system()
        m0 = np.linalg.solve(A, C @ knots0)
        m = B.var("construction_knot_curvature_m_per_rad2", nc, -np.inf, np.inf, m0,
                  REF["lift_curvature_m_per_rad2"])
        B.con("construction_spline", (ca.mtimes(ca.DM(A), m) - ca.mtimes(ca.DM(C), knots))
              / REF["lift_curvature_m_per_rad2"], 0.0, 0.0)
        Y, Q = spline.local_matrices(phi)
        s_init = [Y[j] @ knots0 + Q[j] @ m0 for j in range(3)]
        on_grid = [ca.mtimes(ca.sparsify(ca.DM(Y[j])), knots)
                   + ca.mtimes(ca.sparsify(ca.DM(Q[j])), m) for j in range(3)]
        Yz, Qz = spline.local_matrices(np.array([env.phase_rad]))
        lift_zero = ca.mtimes(ca.DM(Yz[0]), knots) + ca.mtimes(ca.DM(Qz[0]), m)
    s, s_phi, s_phi2 = _grid_lift(ctx, on_grid, s_init)
    amps = _harmonic_amplitudes(coef, list(range(1, H + 1)), [K + n for n in range(1, H + 1)])
    outputs = {"construction_knots_m": knots, "construction_closure_error_m": closure,
               "construction_torque_Nm": con["torque_smoothed_Nm"], "construction_harmonics_m": coef}
    return LiftRows(s, s_phi, s_phi2, s_init[0], amps, H, lift_zero, np.zeros(0, dtype=int), outputs)


def _lift_range(ctx: _Context, lift: LiftRows):
    """Step 3: epigraph variables for the lift's smallest and largest value [m]."""
    lo, hi = ctx.settings.lift_lower_m, ctx.settings.lift_upper_m
    s_lo = ctx.B.var("lift_min_m", 1, lo, hi, min(lift.start.min(), 0.0), REF["lift_m"])
    s_hi = ctx.B.var("lift_max_m", 1, lo, hi, max(lift.start.max(), 0.0), REF["lift_m"])
    ctx.B.con("lift_range", ca.vertcat(lift.s - s_lo, s_hi - lift.s) / REF["lift_m"])
    return s_lo, s_hi


def _plate(ctx: _Context, x: dict, lift: LiftRows):
    r"""Step 4: the cam plate's polar inertia [kg m²] and unbalance [kg m] from the lift, as running sums.

    The outline is r = R0 + s − R_r on the grid's cam angles ψ_i (a star-shaped plate, dA = ρ dρ dψ):

    .. math::
        J = \rho t \tfrac14\oint r^4 d\psi - \tfrac12 \rho t \pi r_b^4,\qquad
        (Q_x, Q_y) = \rho t \tfrac13\oint r^3(\cos\psi, \sin\psi)\,d\psi,\qquad
        m e = |Q|,

    by the periodic rectangle rule (spectrally convergent for a smooth r(ψ); Trefethen & Weideman,
    *SIAM Review* 56 (2014) 385-458), the bore r_b removed; ``tests/test_constraints.py`` holds J
    against the polygon of the outline as cut (:func:`balancecam.elements.plate.polygon_properties`).
    """
    hw, env, lim = ctx.env.hardware, ctx.env, ctx.lim
    rho_t = hw.cam_material.density_kg_m3 * x["plate_thickness_m"]
    r_out = x["base_radius_m"] + lift.s - env.roller_radius_m
    dphi = ctx.cam_step
    plate_I = rho_t * 0.25 * dphi * ctx.B.running_sum("plate_r4_sum", r_out ** 4, REF["plate_r4_sum_m4"])
    plate_I = plate_I - 0.5 * rho_t * math.pi * (0.5 * hw.bore_diameter_m) ** 4
    unbalance = 0.0
    if cons.is_limited(lim.max_shaking_force_N):
        phi = ctx.theta / ctx.gear_ratio + env.phase_rad
        mx = rho_t / 3.0 * dphi * ctx.B.running_sum("plate_r3cos_sum", r_out ** 3 * np.cos(phi), REF["plate_r3_sum_m3"])
        my = rho_t / 3.0 * dphi * ctx.B.running_sum("plate_r3sin_sum", r_out ** 3 * np.sin(phi), REF["plate_r3_sum_m3"])
        unbalance = ca.sqrt(mx * mx + my * my + 1e-12)
    return plate_I, unbalance


@dataclasses.dataclass
class _Operating:
    """Step 5's outputs, one entry per operating point."""

    variances: list        # crank-angle mean of Δω² [rad²/s²]
    frictions: list        # guide friction loss per cycle [J]
    omegas: list           # crank speed on the grid [rad/s]
    torques: list          # (mechanism, its conservative part, engine) torque on the grid [N m]


def _operating_points(ctx: _Context, scenarios, lift: LiftRows, geo: dict, state_kw: dict, plate_I,
                      objective: str, coil_bound, flywheel_I=0.0) -> _Operating:
    """Step 5: each operating point's periodic dynamics and its contact and self-locking rows.

    ``coil_bound(ω)`` is the bound on the coil's force beyond the lumped
    spring at crank speed ω [N] (:func:`balancecam.constraints.coil_end_excess_bound`);
    ``flywheel_I`` is the flywheel change at the crank [kg m²] (the variable
    ``flywheel_inertia_kg_m2``).
    """
    B, env, N, h, g = ctx.B, ctx.env, ctx.N, ctx.h, ctx.gear_ratio
    hw, active = env.hardware, ctx.active
    ops = _Operating([], [], [], [])
    dw_init = ctx.init.get("omega_dev_rad_s")
    for j, sc in enumerate(scenarios):
        eng = sc.engine
        tag = "" if j == 0 else f"_{j}"
        wbar = eng.omega_mean_rad_s
        I = eng.inertia_kg_m2 + env.added_inertia_kg_m2 + plate_I / (g * g) + flywheel_I
        sj, sj1, sj2 = lift.shifted(sc.phase_offset_rad, ctx.cam_step)
        dw0 = (dw_init[j] if isinstance(dw_init, (list, tuple)) else dw_init) if dw_init is not None else None
        dw0 = np.zeros(N) if dw0 is None or len(dw0) != N else np.asarray(dw0, dtype=float)
        dw = B.var(f"omega_dev_rad_s{tag}", N, -0.5 * wbar, 0.5 * wbar, dw0, REF["omega_dev_rad_s"])
        TL = B.var(f"load_torque_Nm{tag}", 1, -1e3, 1e3, float(np.mean(eng.torque(wbar))), REF["dynamics_N_m"])
        omega = wbar + dw
        geo_j = geo if sj is lift.s else cons.geometry_quantities(
            sj, sj1, sj2, base_radius_m=state_kw["base_radius_m"], roller_radius_m=env.roller_radius_m,
            offset_m=env.offset_m)
        qj = cons.state_quantities(geo_j, omega, **state_kw, coil_end_bound_N=coil_bound(wbar))
        Tm, Tc = qj["torque_Nm"], qj["conservative_torque_Nm"]
        Te = eng.torque(omega)
        net = Te - Tm
        # periodic dynamics, trapezoidal (as dynamics.periodic_speed); rows in N m
        nxt = ca.vertcat(omega[1:], omega[0])
        net_nxt = ca.vertcat(net[1:], net[0])
        B.con(f"dynamics{tag}", (0.5 * I * (nxt * nxt - omega * omega) / h - 0.5 * (net + net_nxt) + TL)
              / REF["dynamics_N_m"], 0.0, 0.0)
        # mean speed = nominal, written as a running sum (a dense row would spoil the
        # Jacobian colouring and slow the derivative generation tenfold)
        csum = B.var(f"omega_dev_cumsum{tag}", N, -np.inf, np.inf, np.cumsum(dw0), REF["omega_dev_cumsum"])
        B.con(f"mean_speed{tag}", ca.vertcat(csum[0] - dw[0], csum[1:] - csum[:-1] - dw[1:], csum[-1]), 0.0, 0.0)
        # contact and self-locking at this operating point's own speed over the cycle
        for cst in active:
            if cst.where == "operating":
                ctx.impose(cst, {**qj, "hw": hw}, tag)
        in_constraints = (objective == "worst-case" and len(scenarios) > 1) or _holds(ctx, "max_velocity_std_rad_s")
        ops.variances.append(B.running_sum(f"variance_sum{tag}", dw * dw, REF["variance_sum"]) / N
                             if in_constraints else ca.sum1(dw * dw) / N)
        ops.frictions.append(B.running_sum(f"friction_sum{tag}", (Tm - Tc) * h, REF["friction_sum_J"])
                             if cons.is_limited(ctx.lim.max_friction_loss_J) else h * ca.sum1(Tm - Tc))
        ops.omegas.append(omega)
        ops.torques.append((Tm, Tc, Te))
    return ops


def _speed_range_loads(ctx: _Context, geo: dict, state_kw: dict, coil_bound) -> None:
    """Step 6: every machine element's load at both ends of the speed range, at constant speed.

    The cycle integrals (ISO 281 roller life, the bushes' mean p·v) are running sums; the roller's
    load is the contact force plus the coil's bound ``coil_bound(ω)`` [N].
    """
    B, env, N, h, g = ctx.B, ctx.env, ctx.N, ctx.h, ctx.gear_ratio
    hw, active = env.hardware, ctx.active
    for i, w in enumerate(env.range_omega_rad_s):
        tag = f"@{w * 30 / math.pi:.0f}rpm"
        q = cons.state_quantities(geo, float(w), **state_kw, coil_end_bound_N=coil_bound(float(w)))
        q["hw"] = hw
        q["range_top_omega_rad_s"] = float(max(env.range_omega_rad_s))
        if any(cst.where == "cycle" for cst in active):
            C = hw.roller.dynamic_rating_N
            life_sum = B.running_sum(f"roller_life_sum{i}", (q["contact_normal_high_N"] / C) ** 3 * q["roller_speed_rad_s"],
                                     REF["roller_life_sum"])
            # ISO 281 in its inverse, damage form: 1/L10h = 3600 D / (10⁶ T) with the roller's damage over one cam
            # turn D = Σ (N/C)³ n Δt / 2π, Δt = h/ω, T = 2π g/ω, i.e. 1/L10h = 3600 h Σ (N/C)³ n / (4π² g 10⁶).
            # The inverse of bearings.rating_life_hours (tests/test_constraints.py holds the two together). Written
            # out in this order: the same arithmetic through a shared function changed IPOPT's path by round-off
            # alone (diesel_435cc's continuous solve 168 -> 946 iterations), so the row stays as it was solved.
            q["roller_life_inverse_1_per_h"] = 3600.0 * h * life_sum / (4.0 * math.pi**2 * g * 1e6)
            # the camshaft's more loaded bearing, its inner ring at the cam speed ω/g
            Cs = hw.shaft_bearing.dynamic_rating_N
            shaft_sum = B.running_sum(f"shaft_life_sum{i}", (hw.shaft_reaction_factor * q["shaft_load_N"] / Cs) ** 3,
                                      REF["shaft_life_sum"])
            # the same at the cam speed ω/g: 1/L10h = 3600 (ω/g) Σ (R/C)³ / (2π 10⁶ N)
            q["shaft_bearing_life_inverse_1_per_h"] = 3600.0 * (float(w) / g) * shaft_sum / (2.0 * math.pi * 1e6 * N)
            v = q["sliding_speed_m_s"]
            for side, length in (("a", hw.support_a_length_m), ("b", hw.support_b_length_m)):
                R = q[f"support_{side}_N"]
                total = B.running_sum(f"pv_{side}_sum{i}", ca.sqrt(R * R * v * v + 1e-6), REF["pv_sum_N_m_s"])
                q[f"pv_{side}_Pa_m_s"] = total / N / (hw.rod_diameter_m * length)
        for cst in active:
            if cst.where in ("state", "operating", "cycle"):
                ctx.impose(cst, q, tag)


def _surge_frequency(x: dict, spring: dict):
    """First fixed–fixed surge frequency f₁ of the spring variables [Hz]."""
    mat = spring["material"]
    return sp.surge_frequency(x["wire_diameter_m"], x["mean_diameter_m"], x["active_coils"], mat.shear_modulus_Pa,
                              mat.density_kg_m3)


def _z_cap(lim) -> float:
    """Largest surge z = π f / f₁ the NLP's surge expressions evaluate (the surge-ratio row keeps below it)."""
    return math.pi / max(lim.min_surge_ratio, 1.05)


def _design_rows(ctx: _Context, x: dict, lift: LiftRows, spring: dict, s_lo, s_hi, geo: dict, friction_loss):
    """Step 7: the design's scalars: the spring (with its surge bound), the cam's sizes, the budgets.

    Returns the surge force bound [N] the spring's force range is widened by.
    """
    env, lim, hw, g = ctx.env, ctx.lim, ctx.env.hardware, ctx.gear_ratio
    k, P = spring["rate"], x["preload_N"]
    f_cam_top = max(env.range_omega_rad_s) / (2 * math.pi) / g
    extra = cons.surge_excess(lift.amplitudes, k, f_cam_top, _surge_frequency(x, spring), _z_cap(lim))
    R0 = x["base_radius_m"]
    qd = cons.design_quantities(
        d=x["wire_diameter_m"], D=x["mean_diameter_m"], Na=x["active_coils"], L0=x["free_length_m"], preload_N=P,
        rate_N_per_m=k, lift_min_m=s_lo, lift_max_m=s_hi, force_min_N=P + k * s_lo - extra,
        force_max_N=P + k * s_hi + extra, material=env.material, ends=env.ends, end_condition=env.end_support,
        peened=env.peened, lim=lim, nominal_wire_m=ctx.variables["wire_diameter_m"].value,
        top_harmonic_Hz=lift.top_harmonic * f_cam_top, hw=hw, outer_radius_m=R0 + s_hi - env.roller_radius_m,
        base_circle_radius_m=R0 + s_lo - env.roller_radius_m,
        hub_radius_m=hw.hub_radius_m, guide_overhang_m=env.guide_overhang_m,
        friction_loss_J=friction_loss, lift_at_crank_zero_m=lift.lift_zero, spring_mass_kg=spring["spring_mass"],
        plate_thickness_m=x["plate_thickness_m"])
    for cst in ctx.active:
        if cst.where == "geometry":
            ctx.impose(cst, {**qd, **geo})
        elif cst.where == "design":
            ctx.impose(cst, qd)
    return extra


def _holds(ctx: _Context, target: str) -> bool:
    """Whether the goal holds the speed target ``target`` (a field of :class:`balancecam.optimize.goal.Goal`)."""
    goal = ctx.settings.goal
    return goal is not None and math.isfinite(getattr(goal, target))


def _target_row(ctx: _Context, name: str, expr, bound: float):
    """The rows ``expr ≤ bound``, the bound in the rows' upper limit only (one prepared NLP serves every
    target value); in the feasibility version with a slack, as every inequality group."""
    if ctx.slack:
        sl = ctx.B.var(f"slack_{name}", 1, 0.0, np.inf, 0.0, 1.0)
        ctx.slacks.append((name, sl))
        expr = expr - sl
    ctx.B.con(name, expr, -np.inf, bound)


def _speed_targets(ctx: _Context, ops: _Operating, scenarios) -> None:
    """Step 7b: the goal's speed targets at every operating point, tightened by the solver's back-off.

    ``max_velocity_std_rad_s``: the crank-angle variance ≤ (σ (1 − back-off))²;
    ``max_speed_fluctuation``: (ω_max − ω_min)/ω̄ ≤ δ (1 − back-off), with
    epigraph variables for the largest and smallest speed on the grid.
    """
    goal, keep = ctx.settings.goal, 1.0 - ctx.env.backoff
    for j, sc in enumerate(scenarios):
        tag = "" if j == 0 else f"_{j}"
        if _holds(ctx, "max_velocity_std_rad_s"):
            _target_row(ctx, f"velocity_std_target{tag}", ops.variances[j] / REF["variance_sum"],
                        (goal.max_velocity_std_rad_s * keep) ** 2 / REF["variance_sum"])
        if _holds(ctx, "max_speed_fluctuation"):
            w, wbar = ops.omegas[j], sc.engine.omega_mean_rad_s
            hi = ctx.B.var(f"omega_max_rad_s{tag}", 1, 0.0, np.inf, wbar, wbar)
            lo = ctx.B.var(f"omega_min_rad_s{tag}", 1, 0.0, np.inf, wbar, wbar)
            ctx.B.con(f"omega_range{tag}", ca.vertcat(hi - w, w - lo) / REF["omega_dev_rad_s"])
            _target_row(ctx, f"speed_fluctuation_target{tag}", (hi - lo) / wbar, goal.max_speed_fluctuation * keep)


def _goal_value(ctx: _Context, x: dict, lift: LiftRows, spring: dict, plate_I, ops: _Operating, weights, scenarios):
    """Step 7c: the goal's objective in its own unit (None for the speed objective).

    ``added_mass`` [kg]: the parts the NLP does not size, the whole spring
    (end coils included), the cam plate from the lift (ρ t (½ ∮ r² dφ − π r_b²), as
    :func:`_plate` integrates) and the flywheel
    change costed by its mass per inertia; ``added_inertia`` [kg m²]: gears, hub
    and plate at the crank plus the flywheel change; ``friction_power`` [W]:
    each operating point's friction loss per cycle × its cycles per second.
    """
    goal = ctx.settings.goal
    if goal is None or goal.objective == "speed":
        return None
    env, g, fly = ctx.env, ctx.gear_ratio, x["flywheel_inertia_kg_m2"]
    if goal.objective == "added_inertia":
        return env.added_inertia_kg_m2 + plate_I / (g * g) + fly
    if goal.objective == "friction_power":
        return sum(float(wj) * fj * sc.engine.omega_mean_rad_s / (2 * math.pi * g)
                   for wj, fj, sc in zip(weights, ops.frictions, scenarios))
    hw, mat = env.hardware, spring["material"]
    r_out = x["base_radius_m"] + lift.s - env.roller_radius_m
    area = 0.5 * ctx.cam_step * ctx.B.running_sum("plate_r2_sum", r_out ** 2, REF["plate_r2_sum_m2"]) \
        - math.pi * (0.5 * hw.bore_diameter_m) ** 2
    plate = hw.cam_material.density_kg_m3 * x["plate_thickness_m"] * area
    coils = sp.total_coils(x["active_coils"], env.ends)
    spring_mass = sp.wire_mass(x["wire_diameter_m"], x["mean_diameter_m"], coils, mat.density_kg_m3)
    return goal.fixed_mass_kg + spring_mass + plate + goal.flywheel_mass_per_inertia_kg_per_kg_m2 * fly


def _objective(ctx: _Context, ops: _Operating, weights: np.ndarray, friction_loss, objective: str, n_scenarios: int,
               goal_value=None):
    """Step 8: the objective and the speed variance it is made of [rad²/s²].

    ``goal_value`` (:func:`_goal_value`), when given, is the objective, over the goal's scale.
    """
    if objective == "worst-case" and n_scenarios > 1:
        tv = ctx.B.var("worst_variance", 1, 0.0, np.inf, 1.0, 1.0)
        ctx.B.con("epigraph", ca.vertcat(*[tv - v for v in ops.variances]))
        var = tv
    else:
        var = sum(float(wj) * vj for wj, vj in zip(weights, ops.variances))
    if ctx.slack:
        obj = sum(sl for _, sl in ctx.slacks)
    elif goal_value is not None:
        obj = goal_value / ctx.settings.goal.scale
    elif ctx.settings.friction_weight_rad_s_per_J > 0:
        obj = ca.sqrt(var + 1e-12) + ctx.settings.friction_weight_rad_s_per_J * friction_loss
    else:
        obj = var
    return obj, var


def build(scenarios, env: Envelope, variables: dict[str, Variable], settings: NLPSettings,
          init: dict | None = None, slack: bool = False, objective: str = "weighted",
          parameters: tuple = (), backoffs: tuple = ()) -> "BuiltNLP":
    """Build the NLP in its named steps; returns the :class:`BuiltNLP`.

    Parameters
    ----------
    scenarios : EngineTorque or list of Scenario
        One engine (single operating point) or several operating points and
        phase errors sharing one cam and spring. All use the same crank grid.
    env : Envelope
        The mechanism's fixed parameters, hardware and limits.
    variables : dict of Variable
        The design variables' bounds, starts and scale references.
    settings : NLPSettings
    init : dict, optional
        Named start values (``lift_nodes``, scalar variables, ``omega_dev_rad_s``).
    slack : bool
        ``True`` builds the feasibility version: every inequality group gets
        a non-negative slack (one per group, in the group's dimensionless row
        units) and the objective is the sum of slacks, so its solution says
        which groups conflict and by how much.
    objective : {"weighted", "worst-case"}
        Weighted mean of the scenarios' speed variances, or their maximum
        (epigraph form).
    parameters : tuple of str
        Limit keys of ``env.limits`` (a budget such as ``max_friction_loss_J``)
        made NLP parameters instead of numbers: the built solver then serves
        every value of them (a Pareto sweep's ε levels) without a rebuild.
        Their rows are always on, so the values must be finite.
    backoffs : tuple of str
        Registry constraints whose own back-off (``design.constraints.backoff``)
        is an NLP parameter instead of a number (:func:`backoff_parameters`):
        the reliability loop's re-solves, which only change back-offs, then
        share one solver. ``p`` holds them after ``parameters``.

    Notes
    -----
    The steps, in order (each a function of this module):

    1. variables: the lift's coefficients (:func:`_lift_coefficients`) and
       the scalars (:data:`SCALAR_VARIABLES`), each with its scale reference;
    2. lift: the family's lift on the grid, tied by linear rows
       (:func:`_nodes_lift`, :func:`_construction_lift`);
    3. its range (:func:`_lift_range`); 4. the cam plate's inertia and
       unbalance from the lift (:func:`_plate`);
    5. dynamics: each operating point's periodic speed (direct
       transcription, trapezoidal) with its contact and self-locking rows
       (:func:`_operating_points`);
    6. machine elements: every load at both ends of the speed range
       (:func:`_speed_range_loads`);
    7. spring and sizes: the design's scalar rows with the surge bound
       (:func:`_design_rows`); 7b. the goal's speed targets
       (:func:`_speed_targets`); 7c. the goal's value (:func:`_goal_value`);
    8. the objective (:func:`_objective`).

    Every constraint row is a row of :data:`balancecam.constraints.REGISTRY`;
    variable and equation scales are :data:`REF`.
    """
    if isinstance(scenarios, EngineTorque):
        scenarios = [Scenario(scenarios)]
    ref = scenarios[0].engine
    ctx = _context(ref, env, variables, settings, init, parameters, backoffs, slack)
    # 1–2. variables and the lift
    if settings.family == "construction":
        x = {name: ctx.scalar(name) for name in SCALAR_VARIABLES}
        lift = _construction_lift(ctx, ref, x)
    else:
        c, c0, band, F = _lift_coefficients(ctx)
        x = {name: ctx.scalar(name) for name in SCALAR_VARIABLES}
        lift = _nodes_lift(ctx, x, c, c0, band, F)
    # 3–4. its range and the plate
    s_lo, s_hi = _lift_range(ctx, lift)
    spring = spring_quantities(x, env, nominal_d=variables["wire_diameter_m"].value)
    plate_I, unbalance = _plate(ctx, x, lift)
    geo = cons.geometry_quantities(lift.s, lift.s_phi, lift.s_phi2, base_radius_m=x["base_radius_m"],
                                   roller_radius_m=env.roller_radius_m, offset_m=env.offset_m)
    state_kw = dict(params=env, hw=env.hardware, rate_N_per_m=spring["rate"], preload_N=x["preload_N"],
                    mass_kg=spring["mass"], base_radius_m=x["base_radius_m"], spring_mass_kg=spring["spring_mass"],
                    plate_thickness_m=x["plate_thickness_m"], unbalance_kg_m=unbalance)
    # 5–6. dynamics at each operating point; every element's load over the speed range
    coil_bound = _coil_bound(ctx, lift, x, spring)
    ops = _operating_points(ctx, scenarios, lift, geo, state_kw, plate_I, objective, coil_bound,
                            x["flywheel_inertia_kg_m2"])
    _speed_range_loads(ctx, geo, state_kw, coil_bound)
    # 7. spring and sizes
    weights = np.array([sc.weight for sc in scenarios], dtype=float)
    weights = weights / weights.sum()
    friction_loss = sum(float(wj) * fj for wj, fj in zip(weights, ops.frictions))
    extra = _design_rows(ctx, x, lift, spring, s_lo, s_hi, geo, friction_loss)
    _speed_targets(ctx, ops, scenarios)
    goal_value = _goal_value(ctx, x, lift, spring, plate_I, ops, weights, scenarios)
    # 8. objective
    obj, var = _objective(ctx, ops, weights, friction_loss, objective, len(scenarios), goal_value)
    outputs, pvec = _outputs(ctx, lift, ops, spring, friction_loss, var, plate_I, extra, coil_bound, goal_value)
    return BuiltNLP(ctx.B, obj, outputs, [n for n, _ in ctx.slacks], lift.band, tuple(ctx.psyms), pvec,
                    tuple(ctx.bsyms))


def _context(ref, env: Envelope, variables: dict, settings: NLPSettings, init, parameters: tuple,
             backoffs: tuple, slack: bool) -> "_Context":
    """:func:`build`'s context: the builder, the limits with ``parameters`` as symbols, the back-off
    symbols of ``backoffs``, on the crank grid of the reference engine ``ref``."""
    psyms = {name: ca.SX.sym(name) for name in parameters}
    for name in psyms:
        if not hasattr(env.limits, name):
            raise ValueError(f"NLP parameter {name!r} is not a key of design.constraints")
    lim = dataclasses.replace(env.limits, **psyms) if psyms else env.limits
    bsyms = {name: ca.SX.sym(f"backoff_{name}") for name in backoffs}
    return _Context(_Builder(), env, variables, settings, init or {}, lim, psyms, bsyms,
                    lim.limit_margin + env.backoff, slack, ref.theta_rad, ref.gear_ratio)


def _coil_bound(ctx: "_Context", lift, x: dict, spring: dict):
    """``omega -> `` the bound on the coil's force beyond the lumped spring at crank speed omega [N]
    (:func:`balancecam.constraints.coil_end_excess_bound`, with the lift's harmonic amplitudes)."""
    f1 = _surge_frequency(x, spring)
    zeta = ctx.env.hardware.spring_damping_ratio

    def coil_bound(omega):
        f_cam = float(omega) / (2 * math.pi) / ctx.gear_ratio
        return cons.coil_end_excess_bound(lift.amplitudes, spring["rate"], f_cam, f1, _z_cap(ctx.lim), zeta)

    return coil_bound


def _outputs(ctx: "_Context", lift, ops, spring: dict, friction_loss, var, plate_I, extra, coil_bound, goal_value):
    """The built NLP's named outputs as one CasADi function of ``(x, p)``, and ``p``'s symbol vector.

    The first operating point's lift, speed and torques, the spring's rate and mass, friction, the variances,
    the plate inertia, the surge and coil-end bounds and the goal's value (numbers as ``0 * rate``, so every
    output is an expression of x).
    """
    env, settings, psyms, bsyms = ctx.env, ctx.settings, ctx.psyms, ctx.bsyms
    Tm0, Tc0, Te0 = ops.torques[0]
    out = {"lift_m": lift.s, "lift_slope_m_per_rad": lift.s_phi, "lift_curvature_m_per_rad2": lift.s_phi2,
           "omega_rad_s": ops.omegas[0], "mechanism_torque_Nm": Tm0, "conservative_torque_Nm": Tc0,
           "engine_torque_Nm": Te0, "rate_N_per_m": spring["rate"], "spring_mass_kg": spring["spring_mass"],
           "friction_loss_J_per_cycle": friction_loss, "variance_rad2_s2": var, "plate_inertia_kg_m2": plate_I,
           "surge_force_bound_N": extra + 0.0 * spring["rate"], **lift.outputs}
    out.update({f"coil_end_bound_N_{i}": coil_bound(w) + 0.0 * spring["rate"]
                for i, w in enumerate(env.range_omega_rad_s)})
    out.update({f"variance_{j}": v for j, v in enumerate(ops.variances)})
    out.update({f"friction_loss_{j}": f for j, f in enumerate(ops.frictions)})
    if goal_value is not None:
        out[f"goal_{settings.goal.objective}"] = goal_value + 0.0 * spring["rate"]
    syms = [*psyms.values(), *bsyms.values()]
    pvec = ca.vertcat(*syms) if syms else ca.SX(0, 1)
    outputs = ca.Function("outputs", [ctx.B.vectors()[0], pvec], list(out.values()), ["x", "p"], list(out))
    return outputs, pvec


@dataclasses.dataclass
class BuiltNLP:
    """A built NLP: the builder (variables, rows), the objective, named outputs, slack groups.

    Attributes
    ----------
    builder : _Builder
    objective : casadi.SX
    outputs : casadi.Function
        ``x`` → the named arrays of :func:`build` (``lift_m``, ``omega_rad_s``,
        ``mechanism_torque_Nm``, ``rate_N_per_m``, ``friction_loss_J_per_cycle``,
        ``variance_rad2_s2``, ``variance_{j}``, ``friction_loss_{j}`` ...).
    slack_groups : list of str
        Constraint groups with a slack (feasibility version only).
    band : ndarray
        Retained Fourier coefficient indices of the lift.
    parameters : tuple of str
        The limit keys built as NLP parameters, in the order of ``p``.
    p : casadi.SX
        Their symbols, then the back-offs' (empty column when none).
    backoffs : tuple of str
        The constraints whose back-off is a parameter, in the order of ``p``
        after ``parameters``.
    """

    builder: "_Builder"
    objective: object
    outputs: object
    slack_groups: list
    band: np.ndarray
    parameters: tuple = ()
    p: object = None
    backoffs: tuple = ()


@dataclasses.dataclass
class NLPResult:
    status: str                 # "optimal", "infeasible", "failed"
    solver_status: str
    iterations: int
    seconds: float
    objective: float
    x: dict                     # variable values by name (physical units)
    g: dict                     # constraint group values
    out: dict                   # derived arrays
    conflicts: dict | None = None   # group → slack needed (infeasible problems)
    start: "Start | None" = None    # primal–dual start for a neighbour of the same structure
    attempts: str = "cold"          # "warm": the warm attempt converged; "cold": the cold solve was needed
    compromise: "NLPResult | None" = None   # infeasible: the slack-relaxed solution (the closest design)


class _Progress(ca.Callback):
    """IPOPT iteration callback printing one line every few iterations to stderr.

    With a ``monitor`` (``x, p`` → the objective's speed variance [rad²/s²]:
    weighted over the operating points, or the worst-case epigraph variable;
    friction loss [J/cycle]; the rows g) the line gives the iterate's residual
    speed std in rad/s and its friction loss next to IPOPT's objective, and
    with ``lbg``/``ubg`` its largest row violation (rows scaled by
    :data:`REF`), which says how far that residual is from one a simulation
    would confirm. The rows are evaluated from the iterate by the monitor, not
    taken from the callback's ``g``, which older casadi releases pass in
    IPOPT's own gradient-based row scaling (casadi issue #4122).
    """

    def __init__(self, nx, ng, every=10, label="nlp"):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.every, self.label, self.it, self.enabled = nx, ng, every, label, 0, True
        self.cap = None   # stop IPOPT after this many iterations (None: its own max_iter)
        self.monitor = self.lbg = self.ubg = None
        self.p = np.zeros(0)
        self.construct("progress", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n in ("f",):
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        if self.enabled and self.it % self.every == 0:
            line = f"  [{self.label}] iteration {self.it:4d}  objective {float(arg[1]):.6g}"
            if self.monitor is not None:
                var, loss, g = self.monitor(arg[0], self.p)
                line += f"  residual {math.sqrt(max(float(var), 0.0)):.4g} rad/s, friction {float(loss):.4g} J/cycle"
                if self.lbg is not None:
                    g = np.asarray(g).ravel()
                    viol = float(np.max(np.concatenate([[0.0], self.lbg - g, g - self.ubg])))
                    line += f", largest scaled row violation {viol:.2g}"
            print(line, file=sys.stderr, flush=True)
        self.it += 1
        return [int(self.cap is not None and self.it > self.cap)]  # 1 stops IPOPT (User_Requested_Stop)


def _ipopt_options(settings: NLPSettings) -> dict:
    return {"ipopt.max_iter": settings.max_iter, "ipopt.tol": settings.tol,
            "ipopt.print_level": settings.print_level, "print_time": False, "ipopt.sb": "yes",
            "ipopt.mu_strategy": "adaptive", "ipopt.nlp_scaling_method": "gradient-based"}


#: IPOPT's warm start (a prepared NLP is solved again from a neighbour's primal and dual
#: solution): the start's multipliers are used, its point is pushed 1e-3 inside its bounds,
#: and the barrier starts small (1e-5) and falls monotonically, since the start is near an
#: optimum. Measured on gx120_optimal's 15-point friction front: with a 1e-6 push the level
#: where the wire diameter leaves its upper bound (1.69 J, started from 1.88 J) took 294
#: iterations warm (pinned at the bound by its multiplier), with 1e-4 74, with 1e-3 28;
#: the other levels 9–34 either way, the anchor 50 (67 with 1e-6), a discrete candidate's
#: re-solve 10–20. The whole front took 305 iterations against 1016. A far neighbour can
#: still take many iterations on these options: :class:`PreparedNLP` stops the warm
#: attempt early and solves cold instead.
WARM_START_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-3,
                      "ipopt.warm_start_mult_bound_push": 1e-3,
                      "ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-5}


def solve_built(B, objective, settings: NLPSettings, label="nlp"):
    """Create IPOPT for a builder (no parameters) and solve it once from the builder's start."""
    x, g, lbx, ubx, x0, lbg, ubg = B.vectors()
    opts = _ipopt_options(settings)
    if settings.progress:
        opts["iteration_callback"] = _Progress(x.shape[0], g.shape[0], label=label)
    solver = ca.nlpsol("balancecam", "ipopt", {"x": x, "f": objective, "g": g}, opts)
    t0 = time.perf_counter()
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    seconds = time.perf_counter() - t0
    stats = solver.stats()
    return sol, stats, seconds


#: nlpsol's options for its derivative functions, and the names it generates them under.
_DERIVATIVES = {"grad_f": "nlp_grad_f", "jac_g": "nlp_jac_g", "hess_lag": "nlp_hess_l"}

_OK_STATUSES = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
_INFEASIBLE_STATUSES = {"Infeasible_Problem_Detected", "Restoration_Failed", "Local_Infeasibility"}


def _result(B, outputs, sol, stats, seconds, status, conflicts=None, p=None, key=None):
    xval = np.asarray(sol["x"]).ravel()
    o = outputs(x=xval, p=np.zeros(0) if p is None else p)
    out = {k: np.asarray(v).ravel() if np.asarray(v).size > 1 else float(v) for k, v in o.items()}
    start = Start(key, np.asarray(sol["x"]).ravel(), np.asarray(sol["lam_x"]).ravel(),
                  np.asarray(sol["lam_g"]).ravel()) if key is not None else None
    return NLPResult(status=status, solver_status=str(stats.get("return_status")),
                     iterations=int(stats.get("iter_count", 0)), seconds=seconds,
                     objective=float(sol["f"]), x=B.split_x(xval), g=B.split_g(np.asarray(sol["g"]).ravel()),
                     out=out, conflicts=conflicts, start=start)


# ---------------------------------------------------------------------------
# build once, solve many: the structure key, the prepared solver and its cache
# ---------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Start:
    """A primal–dual start for a prepared NLP: a solution of the same structure (its scaled vectors).

    Attributes
    ----------
    key : str
        :func:`structure_key` of the NLP that produced it; a start is only used
        by an NLP with the same key (the same variables and rows in the same order).
    x, lam_x, lam_g : ndarray
        Scaled primal point and the bound and row multipliers.
    """

    key: str
    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray


def backoff_parameters(parameters: tuple = ()) -> tuple:
    """The constraints whose own back-off :class:`PreparedNLP` builds as an NLP parameter.

    Every registry row the NLP holds (the rows the reliability loop may back
    off, :func:`balancecam.asbuilt.next_backoffs`), except those whose limit is
    itself one of ``parameters`` (a Pareto budget: it arrives tightened).
    """
    return tuple(c.name for c in cons.REGISTRY if c.in_nlp and _limit_field(c) not in parameters)


def structure_key(scenarios, env: Envelope, variables: dict, settings: NLPSettings, objective: str = "weighted",
                  parameters: tuple = (), backoffs: tuple = ()) -> str:
    """What decides the NLP's expression graph: a hash of everything :func:`build` reads except numbers it only bounds.

    The variables' bounds, fixedness and start values, the values of the
    ``parameters`` (limit keys built as NLP parameters) and the back-offs of
    the ``backoffs`` constraints only set ``lbx``, ``ubx``, ``x0`` and ``p``;
    the plate's stock list (``hardware.thickness_options_m``) only bounds the
    thickness variable, so the next-size study's wider list re-solves the same
    NLP; everything else — the engines, the envelope and its limits, the
    settings, the objective, each variable's scale reference and the
    strength band its nominal wire diameter picks — is in the key, so two
    builds with one key are the same expressions.
    """
    if isinstance(scenarios, EngineTorque):
        scenarios = [Scenario(scenarios)]
    mat = sp.get_material(env.material)
    band = mat.bands.index(mat.band(variables["wire_diameter_m"].value)) if len(mat.bands) > 1 else 0
    limits = dataclasses.replace(env.limits, **{name: 0.0 for name in parameters})
    if backoffs:
        limits = dataclasses.replace(limits, backoff=tuple(b for b in limits.backoff if b.constraint not in backoffs))
    shape = {name: (v.ref,) for name, v in sorted(variables.items())}
    settings = dataclasses.replace(settings, progress=False)  # printing is a call option
    if settings.goal is not None:  # a target's value is a row bound only
        settings = dataclasses.replace(settings, goal=settings.goal.structure())
    # the plate's stock list only bounds its thickness variable (next size widens it)
    hardware = dataclasses.replace(env.hardware, thickness_options_m=())
    blob = pickle.dumps((list(scenarios), dataclasses.replace(env, limits=limits, hardware=hardware), shape, band,
                         settings, objective, tuple(parameters), tuple(backoffs)), protocol=4)
    return hashlib.sha1(blob).hexdigest()


class PreparedNLP:
    """One built NLP and its IPOPT solvers, solved again for other bounds, starts and parameter values.

    The derivative generation of ``casadi.nlpsol`` is most of a cold solve's
    cost, so the discrete spring candidates (``d`` and ``Na`` fixed by their
    bounds), the ε levels of a Pareto sweep (the budget a parameter), the
    reliability loop's re-solves (each constraint's back-off a parameter,
    :func:`backoff_parameters`) and repeated solves of one problem share it.
    Each call rebuilds the
    expression graph (cheap) only to read the new bounds and start from the
    same code that built the first one.

    Two IPOPT configurations, each generated when first needed: ``warm``
    (:data:`WARM_START_OPTIONS`) is tried first, from a neighbour's
    primal–dual solution when one of the same structure is given, and is
    stopped after :attr:`WARM_ITERATIONS`; if it has not converged by then
    (a far neighbour, a start it cannot use), ``cold`` (IPOPT's defaults:
    adaptive barrier from 0.1, the usual bound push) solves from the named
    start with the full iteration budget, which is the solve a fresh build
    would do.
    """

    #: Iterations the warm attempt may take. Measured on gx120_optimal: cold starts on the
    #: warm options converge in 38–67 iterations (the shipped problems), warm re-solves of
    #: neighbours in 7–60; the far jumps that took 300–3000 go to the cold solver instead.
    WARM_ITERATIONS = 80

    def __init__(self, scenarios, env: Envelope, variables: dict, settings: NLPSettings,
                 init: dict | None = None, objective: str = "weighted", parameters: tuple = (),
                 key: str | None = None):
        self.parameters = tuple(parameters)
        self.backoffs = backoff_parameters(self.parameters)
        self.key = key or structure_key(scenarios, env, variables, settings, objective, parameters, self.backoffs)
        self.scenarios, self.env, self.settings, self.objective = scenarios, env, settings, objective
        self.built = build(scenarios, env, variables, settings, init, objective=objective, parameters=self.parameters,
                           backoffs=self.backoffs)
        self.nx = self.built.builder.vectors()[0].shape[0]
        self.solvers, self.callbacks = {}, {}
        self.setup_seconds = 0.0
        self.solves = 0
        self.solver("warm")

    def solver(self, kind: str):
        """The ``warm`` or ``cold`` IPOPT of this NLP (generated on first use)."""
        if kind not in self.solvers:
            x, g, *_ = self.built.builder.vectors()
            cb = _Progress(x.shape[0], g.shape[0], label="nlp")
            out = dict(zip(self.built.outputs.name_out(), self.built.outputs(x, self.built.p)))
            cb.monitor = ca.Function("monitor", [x, self.built.p],
                                     [out["variance_rad2_s2"], out["friction_loss_J_per_cycle"], g])
            opts = {**_ipopt_options(self.settings), **(WARM_START_OPTIONS if kind == "warm" else {}),
                    "iteration_callback": cb}
            # the other configuration's derivative functions, generated from this same problem,
            # instead of generating them again (most of the set-up; the same functions either way)
            for other in self.solvers.values():
                opts.update({option: other.get_function(name) for option, name in _DERIVATIVES.items()})
            t0 = time.perf_counter()
            self.solvers[kind] = ca.nlpsol(f"balancecam_{kind}", "ipopt",
                                           {"x": x, "f": self.built.objective, "g": g, "p": self.built.p}, opts)
            self.setup_seconds += time.perf_counter() - t0
            self.callbacks[kind] = cb
        return self.solvers[kind]

    def solve(self, variables: dict, values: dict | None = None, init: dict | None = None,
              start: Start | None = None, label: str = "nlp", progress: bool = False,
              settings: NLPSettings | None = None, limits=None) -> NLPResult:
        """Solve for ``variables``' bounds and the parameters' ``values``, from ``start`` or ``init``.

        Parameters
        ----------
        variables : dict of Variable
            Bounds and values (a fixed variable is held by ``lbx = ubx``).
        values : dict
            Each parameter's value (finite), by limit key.
        init : dict, optional
            Named start values, as for :func:`build`.
        start : Start, optional
            A primal–dual start of the same structure (a neighbour's solution);
            the warm attempt starts there when its key matches.
        label, progress : str, bool
            Print IPOPT's iterations to stderr under ``label``.
        settings : NLPSettings, optional
            This solve's settings (default: the build's); they may differ from
            the build's only where :func:`structure_key` ignores them (a goal's
            target values: row bounds).
        limits : design.constraints, optional
            This solve's limits, whose back-offs (``backoff``) are given to the
            back-off parameters (default: the build's); they may differ from
            the build's only there.

        Returns
        -------
        NLPResult
            ``status`` is ``"optimal"`` or ``"not_converged"`` (the caller
            diagnoses); ``seconds`` and ``iterations`` count both attempts.
        """
        values = values or {}
        missing = [n for n in self.parameters if n not in values]
        if missing:
            raise ValueError(f"values for the NLP parameters {missing} are missing")
        if not all(math.isfinite(float(values[n])) for n in self.parameters):
            raise ValueError(f"NLP parameters {values} must be finite")
        # each limit tightened as a number would be (margin + back-off), then handed to the NLP
        fraction = self.env.limits.limit_margin + self.env.backoff
        lim = self.env.limits if limits is None else limits
        pval = np.array([_tightened(n, float(values[n]), fraction) for n in self.parameters]
                        + [cons.backoff_of(lim, n) for n in self.backoffs])
        B = build(self.scenarios, self.env, variables, self.settings if settings is None else settings, init,
                  objective=self.objective, parameters=self.parameters, backoffs=self.backoffs).builder
        x, g, lbx, ubx, x0, lbg, ubg = B.vectors()
        if x.shape[0] != self.nx:
            raise RuntimeError("the prepared NLP's structure changed (a build input missing from structure_key)")
        named = {"x0": x0, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg, "p": pval}
        warm = dict(named)
        if start is not None and start.key == self.key:
            warm.update(x0=np.clip(start.x, lbx, ubx), lam_x0=start.lam_x, lam_g0=start.lam_g)
        seconds = iterations = 0
        for kind, args, cap in (("warm", warm, self.WARM_ITERATIONS), ("cold", named, None)):
            solver = self.solver(kind)
            cb = self.callbacks[kind]
            cb.label, cb.it, cb.enabled, cb.cap = f"{label}:{kind}", 0, progress, cap
            cb.p, cb.lbg, cb.ubg = pval, np.asarray(lbg, dtype=float).ravel(), np.asarray(ubg, dtype=float).ravel()
            t0 = time.perf_counter()
            sol = solver(**args)
            seconds += time.perf_counter() - t0
            self.solves += 1
            stats = solver.stats()
            iterations += int(stats.get("iter_count", 0))
            gval = np.asarray(sol["g"]).ravel()
            viol = float(np.max(np.concatenate([[0.0], lbg - gval, gval - ubg])))
            ok = str(stats.get("return_status")) in _OK_STATUSES and viol <= 1e-6
            if ok:
                break
        res = _result(self.built.builder, self.built.outputs, sol, stats, seconds,
                      "optimal" if ok else "not_converged", p=pval, key=self.key)
        return dataclasses.replace(res, iterations=iterations, attempts=kind)


def _tightened(field: str, value: float, fraction: float) -> float:
    """``value`` of the limit ``field`` moved inwards as :func:`balancecam.constraints.tighten` moves a number."""
    users = [c for c in cons.REGISTRY if _limit_field(c) == field]
    if len({(c.kind, c.scale) for c in users}) != 1:
        raise ValueError(f"NLP parameter {field!r} must be the limit of exactly one kind of registry row")
    return cons.tighten(value, users[0].kind, fraction, users[0].scale)


class SolverCache:
    """The prepared NLPs of this process, by :func:`structure_key` (least recently used dropped first)."""

    def __init__(self, size: int = 4):
        self.size, self.items = size, collections.OrderedDict()
        self.hits = self.misses = 0

    def get(self, scenarios, env, variables, settings, init=None, objective="weighted", parameters=()):
        key = structure_key(scenarios, env, variables, settings, objective, parameters, backoff_parameters(parameters))
        if key in self.items:
            self.items.move_to_end(key)
            self.hits += 1
            return self.items[key]
        self.misses += 1
        prepared = PreparedNLP(scenarios, env, variables, settings, init, objective, parameters, key=key)
        if self.size <= 0:
            return prepared
        self.items[key] = prepared
        while len(self.items) > self.size:
            self.items.popitem(last=False)
        return prepared

    def clear(self):
        self.items.clear()


#: The process's solver cache (worker processes of a sweep each have their own).
SOLVERS = SolverCache()


def solve(scenarios, env: Envelope, variables: dict[str, Variable], settings: NLPSettings,
          init: dict | None = None, label: str = "nlp", objective: str = "weighted",
          parameters: dict | None = None, start: Start | None = None,
          cache: SolverCache | None = None) -> NLPResult:
    """Solve the design NLP; on failure, diagnose with the slack-relaxed NLP.

    Parameters
    ----------
    parameters : dict, optional
        Limit keys built as NLP parameters with their values (a Pareto
        sweep's ε budget): every value shares one solver. The envelope's own
        value of such a key is not used. Each held constraint's back-off
        (``env.limits.backoff``) is a parameter as well
        (:func:`backoff_parameters`), its value read from ``env``.
    start : Start, optional
        A primal–dual start (a neighbour's ``NLPResult.start``), used when the
        structure matches.
    cache : SolverCache, optional
        Where the prepared solver is looked up and kept (default: this
        process's :data:`SOLVERS`; ``SolverCache(0)`` keeps nothing).

    Returns
    -------
    NLPResult
        ``status`` is ``"optimal"`` when IPOPT converged (to tolerance or the
        acceptable level) *and* every constraint group holds to 1e-6;
        ``"infeasible"`` when the slack-relaxed problem needs positive slack
        (``conflicts`` lists the groups and the slack each needs, in the
        group's dimensionless row units, and ``compromise`` is the
        slack-relaxed solution: the design closest to feasible, which
        :func:`balancecam.optimize.solve.solve_problem` checks to state each
        conflict in its constraint's own units); ``"failed"`` otherwise, with
        IPOPT's status.
    """
    parameters = dict(parameters or {})
    names = tuple(sorted(parameters))
    prepared = (SOLVERS if cache is None else cache).get(scenarios, env, variables, settings, init, objective, names)
    res = prepared.solve(variables, parameters, init=init, start=start, label=label, progress=settings.progress,
                         settings=settings, limits=env.limits)
    if res.status == "optimal":
        return res
    # diagnose: same constraints with one slack per inequality group (the parameters as numbers)
    env_p = dataclasses.replace(env, limits=dataclasses.replace(env.limits, **parameters)) if parameters else env
    fb = build(scenarios, env_p, variables, settings, init, slack=True, objective=objective)
    Bs, objs, groups = fb.builder, fb.objective, fb.slack_groups
    sol_s, stats_s, sec_s = solve_built(Bs, objs, dataclasses.replace(settings, max_iter=max(settings.max_iter, 500)),
                                        label + ":feasibility")
    compromise = _result(Bs, fb.outputs, sol_s, stats_s, sec_s, "compromise")
    xs = compromise.x
    conflicts = {n: float(xs[f"slack_{n}"][0]) for n in groups if xs[f"slack_{n}"][0] > 1e-6}
    feas_ok = str(stats_s.get("return_status")) in _OK_STATUSES
    status = "infeasible" if feas_ok and conflicts else "failed"
    return dataclasses.replace(res, status=status, seconds=res.seconds + sec_s, conflicts=conflicts or None,
                               start=None, compromise=compromise if status == "infeasible" else None)
