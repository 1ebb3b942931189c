"""Spectral lower bound on the residual crankshaft speed std: the crank's speed content
above cycle order 2H that no design of the family can remove.

The argument (docs/design.md, "The spectral bound", states every inequality):

1. **Band limit.** The lift is a trigonometric polynomial of degree H in the cam
   angle φ = θ/g (``design.lift.max_harmonic``); the cam turns once per engine
   cycle, so cam harmonic n is cycle order n (crank order n/g). The spring
   energy P s + k s²/2 and the follower's m s_θ²/2 are polynomials of degree ≤ 2
   in (s, s_θ): cycle orders ≤ 2H, exactly, on any grid with more than 4H
   points.
2. **Energy split.** On the periodic grid the model (NLP and check alike) is
   E_{i+1} − E_i = (h/2)(T_i + T_{i+1}) − h T_L with E = I ω²/2 and
   T = T_e(θ, ω) − T_mech. Writing T_mech = U_θ + ω² J_θ + T_f (spring,
   follower, guide friction) and T_e = T_c + (T_1 δ + T_2 (ω² − ω̄²)),
   T_c the torque at the mean speed, the periodic energy deviation is
   e = W − 𝒰 − ω̄² 𝒥 − 𝒯T_f + 𝒯ρ with W = 𝒯T_c the stock energy swing at
   frozen speed, 𝒯 the trapezoid's periodic inverse (multiplier of modulus
   g_n = (h/2) cot(π n / N) at order n) and ρ = T_1 δ + (T_2 − J_θ)(ω² − ω̄²).
   Above order 2H, 𝒰 and 𝒥 vanish: P_{>2H} e = P_{>2H}(W − 𝒯T_f + 𝒯ρ).
3. **Remainders.** Friction: T_f ∈ [0, T_f,max] with mean ≤ μ_max, so its
   Fourier coefficients satisfy |T̂_n| ≤ μ and Σ_n |T̂_n|² ≤ μ(T_f,max − μ)
   (Bhatia–Davis); the worst reach above 2H is a fractional knapsack
   (:func:`friction_tail_reach`). Speed coupling: ‖ρ‖ ≤ c_ρ σ.
4. **Energy to speed.** e + Iσ²/2 = I δ (2ω̄ + δ)/2, so ‖e‖ ≤ I (ω̄ + Δ/2) σ while
   |δ| ≤ Δ; a larger excursion forces σ up by itself (:func:`excursion_bound`).

Everything a design must satisfy for the inequalities to hold is in
:class:`FamilyCaps`, built from the problem's envelope and variable box by
:func:`family_caps` (nominal limits, not the solver's tightened ones, so the
bound covers every design that meets the problem's limits).
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .. import spring as sp
from ..constraints import enabled
from ..dynamics import cumulative_work
from ..mechanism import guide_friction_factor, spring_follower_mass


@dataclasses.dataclass(frozen=True)
class FamilyCaps:
    """What every design of the family satisfies, as numbers (SI).

    Attributes
    ----------
    max_harmonic : int
        H, the lift's band limit in cam harmonics (0: the lift is not band-limited) [-].
    gear_ratio : float
        g, crank turns per cam turn [-].
    inertia_min_kg_m2, inertia_max_kg_m2 : float
        Crank-side inertia without the cam plate, and with the largest plate the
        box admits (a full disc of the largest outer radius and thickness) [kg m²].
    range_omega_rad_s : tuple of float
        Crank speeds at both ends of the speed range, where every load is held [rad/s].
    roller_load_max_N : float
        Largest roller load at the range ends, C0 / s0 (inf: not limited) [N].
    lift_slope_max_m_per_rad : float
        Largest |ds/dθ| (pressure-angle limit at the largest pitch radius, and the
        guides' sliding-speed limit at the top of the range) [m/rad].
    friction_factor_max : float
        Largest guide friction factor κ (Eq. 112–115) at the lowest admissible lift [-].
    tan_pressure_max : float
        tan of the pressure-angle limit [-].
    follower_mass_max_kg : float
        Largest effective follower mass (follower + a third of the heaviest spring) [kg].
    guide_friction_power_max_W : float
        Largest cycle-mean friction power μ_A|R_A| v + μ_B|R_B| v the bushes' p·v
        limits admit at a constant speed of the range (inf: not limited) [W].
    friction_budget_J : float
        ``design.constraints.max_friction_loss_J`` (inf: none) [J].
    """

    max_harmonic: int
    gear_ratio: float
    inertia_min_kg_m2: float
    inertia_max_kg_m2: float
    range_omega_rad_s: tuple
    roller_load_max_N: float
    lift_slope_max_m_per_rad: float
    friction_factor_max: float
    tan_pressure_max: float
    follower_mass_max_kg: float
    guide_friction_power_max_W: float
    friction_budget_J: float


@dataclasses.dataclass
class SpectralBound:
    """Result of :func:`spectral_bound` (every energy is an rms over crank angle)."""

    lower_bound_velocity_std_rad_s: float   # certified for the family (≥ 0)
    status: str                             # "certified", "nothing certified: ...", "not applicable: ..."
    limited_by: str                         # the term that uses up the margin
    band_limit_order: int                   # 2H [cycle order]
    untouchable_energy_J: float             # ‖P_{>2H} W‖, the stock swing the mechanism cannot reach
    stock_energy_J: float                   # ‖W‖
    friction_reach_J: float                 # worst ‖P_{>2H} 𝒯T_f‖
    friction_mean_max_Nm: float             # μ_max at the chosen excursion
    friction_peak_max_Nm: float             # T_f,max
    coupling_J_per_rad_s: float             # g_{2H+1} c_ρ
    inertia_max_kg_m2: float
    excursion_rad_s: float                  # Δ of the case split
    excursion_bound_rad_s: float            # σ that an excursion beyond Δ forces
    frictionless_velocity_std_rad_s: float  # the same argument with T_f ≡ 0 (frictionless guides)
    seconds: float

    def as_record(self) -> dict:
        return {k: v for k, v in dataclasses.asdict(self).items()}


def trapezoid_gain(N: int, step_rad: float) -> np.ndarray:
    """Modulus of the periodic trapezoid's inverse at each cycle order n = 0..N//2 [J per N m].

    Parameters
    ----------
    N : int
        Grid points over one cycle [-].
    step_rad : float
        Grid step h [rad].

    Returns
    -------
    g : ndarray (N//2 + 1,)
        g_0 = 0 and g_n = (h/2) cot(π n / N) [rad]; g_{N/2} = 0 for even N.

    Notes
    -----
    E_{i+1} − E_i = (h/2)(f_i + f_{i+1}) for a mean-free periodic f has, in the
    DFT, Ê_n (z − 1) = (h/2)(1 + z) f̂_n with z = e^{2πin/N}, so
    |Ê_n| = (h/2) cot(πn/N) |f̂_n|. Since x cot x ≤ 1 this is at most
    Nh/(2πn), the continuous integral's 1/ω_n, and it decreases with n.
    """
    n = np.arange(N // 2 + 1)
    g = np.zeros(n.size)
    g[1:] = 0.5 * step_rad / np.tan(np.pi * n[1:] / N)
    if N % 2 == 0:
        g[-1] = 0.0
    return np.maximum(g, 0.0)


def order_power(x) -> np.ndarray:
    """Mean-square content of a periodic sequence per cycle order n = 0..N//2 [x²].

    ``order_power(x)[1:].sum()`` is the variance of ``x``; order n < N/2 collects
    the pair ±n (2 |x̂_n|²), the Nyquist order once.
    """
    x = np.asarray(x, dtype=float)
    N = x.size
    c = np.fft.rfft(x) / N
    p = 2.0 * np.abs(c) ** 2
    p[0] = abs(c[0]) ** 2
    if N % 2 == 0:
        p[-1] = abs(c[-1]) ** 2
    return p


def frozen_speed_swing(torque_Nm, step_rad: float) -> np.ndarray:
    """W: the periodic, mean-free energy swing of a torque on the trapezoid grid [J].

    The kinetic-energy deviation the stock engine would have at constant speed
    (the load T_L = mean torque closes the cycle), the target the mechanism works against.
    """
    T = np.asarray(torque_Nm, dtype=float)
    W = cumulative_work(T - T.mean(), step_rad)[:-1]
    return W - W.mean()


def friction_tail_reach(gain, order: int, mean_max: float, peak_max: float) -> float:
    """Largest ‖P_{>order} 𝒯(T_f − mean)‖ over torques 0 ≤ T_f ≤ peak_max with mean ≤ mean_max [J].

    Parameters
    ----------
    gain : ndarray
        :func:`trapezoid_gain` of the grid [rad].
    order : int
        Orders above this one count [-].
    mean_max : float
        μ_max, the largest cycle mean of T_f [N m].
    peak_max : float
        T_f,max, its largest value [N m].

    Notes
    -----
    With a_n the mean-square of order n (2|T̂_n|², Nyquist |T̂_n|²): |T̂_n| ≤ mean
    (T_f ≥ 0) gives a_n ≤ 2μ², and Σ_{n≥1} a_n = Var T_f ≤ μ (T_max − μ)
    (Bhatia & Davis, *Amer. Math. Monthly* 107 (2000) 353). The reach² is
    Σ_{n>order} g_n² a_n, largest when the budget fills the highest gains first
    (a fractional knapsack; g_n decreases with n). Both bounds grow with μ up to
    T_max/2, so μ_max may stand for μ.
    """
    mu, top = float(mean_max), float(peak_max)
    if mu <= 0.0 or top <= 0.0:
        return 0.0
    if not (math.isfinite(mu) and math.isfinite(top)):
        return math.inf
    mu = min(mu, top)
    budget = mu * (top - mu) if mu <= 0.5 * top else 0.25 * top * top
    g = np.asarray(gain, dtype=float)
    N2 = g.size - 1
    total = 0.0
    for n in range(order + 1, N2 + 1):          # g_n decreasing: fill the largest first
        cap = (mu * mu) if n == N2 else 2.0 * mu * mu
        take = min(cap, budget)
        total += g[n] ** 2 * take
        budget -= take
        if budget <= 0.0:
            break
    return math.sqrt(total)


def _engine_abs_max(T0, T1, T2, w_lo, w_hi):
    """max over the grid and ω ∈ [w_lo, w_hi] of |T0 + T1 ω + T2 ω²| [N m] (ends and the vertex)."""
    out = np.maximum(np.abs(T0 + T1 * w_lo + T2 * w_lo**2), np.abs(T0 + T1 * w_hi + T2 * w_hi**2))
    with np.errstate(divide="ignore", invalid="ignore"):
        wv = np.where(T2 != 0.0, -T1 / (2.0 * T2), w_lo)
    inside = (wv > w_lo) & (wv < w_hi)
    out = np.where(inside, np.maximum(out, np.abs(T0 + T1 * wv + T2 * wv * wv)), out)
    return float(out.max())


def excursion_bound(delta, *, theta_step_rad, N, omega_mean, T0, T1, T2, caps: FamilyCaps, sigma_assumed):
    """σ that a speed excursion beyond ``delta`` forces by itself [rad/s].

    Parameters
    ----------
    delta : float
        Δ: the case split ‖ω − ω̄‖_∞ > Δ [rad/s]; [ω̄ − Δ, ω̄ + Δ] must lie in the speed range.
    theta_step_rad, N : float, int
        Grid step h [rad] and points per cycle.
    omega_mean : float
        ω̄ [rad/s].
    T0, T1, T2 : ndarray
        Engine torque polynomial on the grid [N m, N m s, N m s²].
    caps : FamilyCaps
    sigma_assumed : float
        The σ being certified: the argument assumes σ < ``sigma_assumed`` (else
        nothing is left to prove), which bounds ⟨ω²⟩ = ω̄² + σ² and so T_L [rad/s].

    Notes
    -----
    Inside the band |δ| ≤ Δ every load is bounded by the range-end limits (each is
    affine in ω²), so one grid step changes ω by at most
    s_in = h Γ / (I_min (ω̄ − Δ)) with Γ ≥ |T_i + T_{i+1}|/2 + |T_L|. Outside the
    band the axial force is the affine extrapolation of its two end values in
    [0, N_cap]: |F_ax(ω²)| ≤ N_cap (1 + dist(ω², [ω_lo², ω_hi²]) / (ω_hi² − ω_lo²)),
    so the step that leaves the band is at most s_last. If every |δ_i| ≥ Δ/2,
    σ ≥ Δ/2. Otherwise the excursion is entered and left through runs of
    consecutive points with |δ| ∈ [Δ/2, Δ], each at least
    c = ⌊(Δ/2 − s_last) / s_in⌋ + 1 points long: σ² ≥ 2c (Δ/2)² / N.
    """
    w_lo, w_hi = min(caps.range_omega_rad_s), max(caps.range_omega_rad_s)
    if w_hi <= w_lo or not math.isfinite(caps.roller_load_max_N):
        return 0.0
    h, I = theta_step_rad, caps.inertia_min_kg_m2
    s_max, N_cap = caps.lift_slope_max_m_per_rad, caps.roller_load_max_N
    span = w_hi * w_hi - w_lo * w_lo
    a0, a1, a2 = float(np.abs(T0).max()), float(np.abs(T1).max()), float(np.abs(T2).max())
    w2 = omega_mean**2 + sigma_assumed**2                       # ⟨ω²⟩ under the assumption
    # |T_L| = |⟨T_e⟩ − ⟨T_mech⟩|, with |F_ax| ≤ N_cap (1 + (ω² + ω_lo²)/span) at any speed
    TL = a0 + a1 * omega_mean + a2 * w2 + s_max * N_cap * (1.0 + (w2 + w_lo * w_lo) / span)
    lo, hi = omega_mean - delta, omega_mean + delta
    T_in = _engine_abs_max(T0, T1, T2, lo, hi) + s_max * N_cap
    s_in = h * (T_in + TL) / (I * lo)
    # the step that leaves the band, upward from ω_a ∈ [ω̄ − Δ, ω̄ + Δ]:
    # ½I(ω_b² − ω_a²) ≤ h(T_in + T_b)/2 + h T_L with |T_b| ≤ c0 + a1 ω_b + c2 ω_b²
    # (the engine polynomial, and |F_ax| ≤ N_cap (1 + (ω_b² + ω_lo²)/span) at any speed)
    c2 = a2 + s_max * N_cap / span
    c0 = a0 + s_max * N_cap * (1.0 + w_lo * w_lo / span)
    A = 0.5 * I - 0.5 * h * c2
    if A <= 0.0:
        return 0.0
    B = -0.5 * h * a1

    def top(w_a):
        C = -(0.5 * I * w_a * w_a + 0.5 * h * (T_in + c0) + h * TL)
        return (-B + math.sqrt(B * B - 4.0 * A * C)) / (2.0 * A)
    # top(ω_a) − ω_a is convex in ω_a: its largest value over the band is at an end
    up = max(top(lo) - lo, top(hi) - hi)
    # downward to ω_b < ω̄ − Δ: |T_b| ≤ the engine over [0, ω̄ − Δ] + s_max N_cap (1 + ω_lo²/span);
    # ω_a − √(ω_a² − drop) is largest at the band's lower edge
    T_down = _engine_abs_max(T0, T1, T2, 0.0, lo) + s_max * N_cap * (1.0 + w_lo * w_lo / span)
    drop = (2.0 * h / I) * (0.5 * (T_in + T_down) + TL)
    down = lo - math.sqrt(max(lo * lo - drop, 0.0))
    s_last = max(up, down)
    room = 0.5 * delta - s_last
    if room <= 0.0:
        return 0.0
    c = math.floor(room / s_in) + 1
    return 0.5 * delta * min(1.0, math.sqrt(2.0 * c / N))


def spectral_bound(theta_rad, T0, T1, T2, omega_mean_rad_s: float, caps: FamilyCaps) -> SpectralBound:
    """Lower bound on the crank-angle std of ω for every design of the family [rad/s].

    Parameters
    ----------
    theta_rad : ndarray (N,)
        Uniform crank grid over one cycle, the model's own (NLP or check) [rad].
    T0, T1, T2 : ndarray (N,)
        Engine torque T_e = T0 + T1 ω + T2 ω² on that grid [N m, N m s/rad, N m s²/rad²].
    omega_mean_rad_s : float
        ω̄, the operating speed (crank-angle mean of ω) [rad/s].
    caps : FamilyCaps

    Returns
    -------
    SpectralBound

    Notes
    -----
    For each excursion Δ inside the speed range, case ‖δ‖_∞ ≤ Δ gives

    .. math::

        σ ≥ \\frac{‖P_{>2H} W‖ − R_f}{I_{max}(ω̄ + Δ/2) + g_{2H+1} c_ρ},
        \\quad c_ρ = ‖T_1‖_∞ + (2ω̄ + Δ)(‖T_2‖_∞ + m_{max} H s_{θ,max}^2/(2g)),

    with R_f from :func:`friction_tail_reach`; the other case gives
    :func:`excursion_bound`. The bound is the best Δ's smaller figure.
    """
    t0 = time.perf_counter()
    th, N, h = _cam_turn_grid(theta_rad, caps.gear_ratio)
    g_ratio = caps.gear_ratio
    T0, T1, T2 = (np.broadcast_to(np.asarray(c, dtype=float), th.shape) for c in (T0, T1, T2))
    wbar = float(omega_mean_rad_s)
    H = int(caps.max_harmonic)
    K = 2 * H
    W = frozen_speed_swing(T0 + T1 * wbar + T2 * wbar * wbar, h)
    pw = order_power(W)
    stock_E = math.sqrt(pw[1:].sum())
    gain = trapezoid_gain(N, h)

    def result(lb, status, limited, **kw):
        base = dict(band_limit_order=K, untouchable_energy_J=kw.pop("tail", 0.0), stock_energy_J=stock_E,
                    friction_reach_J=math.nan, friction_mean_max_Nm=math.nan, friction_peak_max_Nm=math.nan,
                    coupling_J_per_rad_s=math.nan, inertia_max_kg_m2=caps.inertia_max_kg_m2,
                    excursion_rad_s=math.nan, excursion_bound_rad_s=math.nan, frictionless_velocity_std_rad_s=0.0)
        base.update(kw)
        return SpectralBound(float(lb), status, limited, seconds=time.perf_counter() - t0, **base)

    if H <= 0:
        return result(0.0, "not applicable: the lift is not band-limited (design.lift.max_harmonic = 0)", "")
    if K + 1 > N // 2:
        return result(0.0, f"not applicable: 2H = {K} leaves no order below the grid's Nyquist order {N // 2}", "")
    tail = math.sqrt(pw[K + 1:].sum())
    w_lo, w_hi = min(caps.range_omega_rad_s), max(caps.range_omega_rad_s)
    room = min(wbar - w_lo, w_hi - wbar)
    if not (w_hi > w_lo and room > 0.0 and math.isfinite(caps.roller_load_max_N)):
        return result(0.0, "not applicable: the loads are not held at two speeds around the operating point "
                      "(design.constraints.min_speed_rpm / max_speed_rpm)", "", tail=tail)

    s_max, m_max = caps.lift_slope_max_m_per_rad, caps.follower_mass_max_kg
    # max |m s_θ s_θθ| (Bernstein on s_θ², degree 2H in φ); s_max is a grid maximum, and a degree-H
    # polynomial's supremum exceeds its maximum on N equispaced points by at most 1/(1 − πH/N) (the
    # nearest point is within π/N in φ, where the polynomial changes at most H sup|p| per radian)
    s_sup = s_max / (1.0 - math.pi * H / N)
    J_rate = m_max * H * s_sup * s_sup / (2.0 * g_ratio)
    peak = caps.roller_load_max_N * caps.friction_factor_max * caps.tan_pressure_max * s_max
    span = w_hi * w_hi - w_lo * w_lo
    period = N * h
    a1, a2 = float(np.abs(T1).max()), float(np.abs(T2).max())

    def case_a(delta, friction=True):
        lam_max = (w_hi * w_hi - (wbar - delta) ** 2) / span
        lam_min = (w_hi * w_hi - (wbar + delta) ** 2) / span
        mu = min(caps.friction_budget_J / period,
                 caps.guide_friction_power_max_W * (lam_max / w_lo + (1.0 - lam_min) / w_hi), peak)
        reach = friction_tail_reach(gain, K, mu, peak) if friction and peak > 0.0 else 0.0
        c_rho = a1 + (2.0 * wbar + delta) * (a2 + J_rate)
        coupling = gain[K + 1] * c_rho
        sigma = max(tail - reach, 0.0) / (caps.inertia_max_kg_m2 * (wbar + 0.5 * delta) + coupling)
        return sigma, reach, mu, coupling

    best = free = None
    for delta in np.geomspace(min(0.25, 0.5 * room), room, 40):
        sa, reach, mu, coupling = case_a(delta)
        sf = case_a(delta, friction=False)[0]
        sb = excursion_bound(delta, theta_step_rad=h, N=N, omega_mean=wbar, T0=T0, T1=T1, T2=T2, caps=caps,
                             sigma_assumed=max(sa, sf))
        cand = (min(sa, sb), float(delta), sb, reach, mu, coupling)
        if best is None or cand[0] > best[0]:
            best = cand
        free = max(free or 0.0, min(sf, sb))
    lb, delta, sb, reach, mu, coupling = best
    lb_free = free
    limited = _limiting(lb, K, tail, reach, peak, mu, delta, sb)
    status = "certified" if lb > 0.0 else "nothing certified: " + limited
    return result(lb, status, limited, tail=tail, friction_reach_J=reach, friction_mean_max_Nm=mu,
                  friction_peak_max_Nm=peak, coupling_J_per_rad_s=coupling, excursion_rad_s=delta,
                  excursion_bound_rad_s=sb, frictionless_velocity_std_rad_s=lb_free)


def _cam_turn_grid(theta_rad, gear_ratio: float) -> tuple:
    """(θ [rad], N, step [rad]) of a uniform crank grid that spans one cam turn 2π g; ValueError if not."""
    th = np.asarray(theta_rad, dtype=float)
    N = th.size
    h = float(th[1] - th[0])
    if abs(N * h - 2.0 * math.pi * gear_ratio) > 1e-6 * N * h:
        raise ValueError(f"the grid spans {N * h:g} rad, not one cam turn 2π g = {2 * math.pi * gear_ratio:g} rad")
    return th, N, h


def _limiting(lb, K, tail, reach, peak, mu, delta, sb) -> str:
    """What limits :func:`spectral_bound`'s figure ``lb``: friction's reach above order ``K`` [J] against the
    untouchable ``tail`` [J], the speed excursion ``delta`` (whose bound is ``sb``) [rad/s], or the tail."""
    if reach >= tail:
        return (f"friction: its worst reach above order {K} ({reach:.3g} J, from T_f ≤ {peak:.3g} N m and a "
                f"cycle mean ≤ {mu:.3g} N m) is not below the untouchable {tail:.3g} J")
    if sb <= lb * (1 + 1e-12):
        return f"the speed excursion: an excursion beyond {delta:.3g} rad/s only forces {sb:.3g} rad/s"
    return (f"friction's reach {reach:.3g} J of the untouchable {tail:.3g} J above order {K}"
            if reach > 0 else f"the untouchable content above order {K} itself")


def family_caps(engine, env, variables: dict, settings) -> FamilyCaps:
    """The :class:`FamilyCaps` of a problem's envelope and variable box (nominal limits).

    Parameters
    ----------
    engine : balancecam.optimize.nlp.EngineTorque
        Supplies the engine inertia [kg m²].
    env : balancecam.optimize.nlp.Envelope
    variables : dict of balancecam.optimize.nlp.Variable
    settings : balancecam.optimize.nlp.NLPSettings

    Notes
    -----
    Each cap is the constraint that holds it (docs/design.md): the roller load
    C0/s0 and the contact force at both range ends; the pressure angle
    |s_φ − e| ≤ tan ψ_max (√(R0² − e²) + s) and the sliding speed
    ω_hi |s_θ| ≤ v_max; κ(s) decreasing in s (Eq. 112–115) at the lift's lower
    bound; the bushes' p·v means at both range ends; the plate no larger than a
    full disc of the largest outer radius. A limit that is off leaves its cap
    infinite.
    """
    lim, hw = env.limits, env.hardware
    g = env.gear_ratio
    val = lambda name, side: (variables[name].value if variables[name].fixed else getattr(variables[name], side))
    names = {c.name for c in enabled(lim)}
    if env.max_harmonic > 0:
        H = int(env.max_harmonic)
    else:
        H = settings.nodes // 2 if settings.family == "nodes" else 0
    R0_max = val("base_radius_m", "upper")
    s_lo, s_hi = settings.lift_lower_m, settings.lift_upper_m
    e = abs(env.offset_m)
    t_max = math.tan(math.radians(lim.max_pressure_angle_deg))
    slope = (t_max * (math.sqrt(max(R0_max * R0_max - e * e, 0.0)) + s_hi) + e) / g
    w_hi = max(env.range_omega_rad_s)
    if "max_sliding_speed_m_s" in names:
        v_max = min(hw.support_a_material.max_speed_m_s, hw.support_b_material.max_speed_m_s)
        slope = min(slope, v_max / w_hi)
    r_out = R0_max + s_hi - env.roller_radius_m
    if math.isfinite(lim.max_outer_radius_m):
        r_out = min(r_out, lim.max_outer_radius_m)
    t_plate = val("plate_thickness_m", "upper")
    plate = 0.5 * hw.cam_material.density_kg_m3 * t_plate * math.pi * max(r_out, 0.0) ** 4
    I_min = engine.inertia_kg_m2 + env.added_inertia_kg_m2
    kappa = float(guide_friction_factor(s_lo, env.guide_spacing_m, env.guide_overhang_m, env.mu_bushing,
                                        env.mu_guide))
    d, D, Na = (val(k, "upper") for k in ("wire_diameter_m", "mean_diameter_m", "active_coils"))
    m_max = float(spring_follower_mass(env.follower_mass_kg, d, D, Na, env.follower_end_coils,
                                       sp.get_material(env.material).density_kg_m3))
    n_cap = (hw.roller.static_rating_N / lim.roller_static_safety_factor
             if "max_roller_load_N" in names and lim.roller_static_safety_factor > 0 else math.inf)
    power = math.inf
    if {"max_bush_pv_a_Pa_m_s", "max_bush_pv_b_Pa_m_s"} <= names:
        cap_a = hw.support_a_material.max_pv_Pa_m_s * hw.rod_diameter_m * hw.support_a_length_m
        cap_b = hw.support_b_material.max_pv_Pa_m_s * hw.rod_diameter_m * hw.support_b_length_m
        a_max = env.guide_overhang_m - s_lo
        b = env.guide_spacing_m
        # both bushes' limits, or A's alone with |R_B| = |R_A| a/(a + b)
        power = min(env.mu_bushing * cap_a + env.mu_guide * cap_b,
                    (env.mu_bushing + env.mu_guide * a_max / (a_max + b)) * cap_a)
    elif "max_bush_pv_a_Pa_m_s" in names:
        a_max, b = env.guide_overhang_m - s_lo, env.guide_spacing_m
        power = ((env.mu_bushing + env.mu_guide * a_max / (a_max + b)) * hw.support_a_material.max_pv_Pa_m_s
                 * hw.rod_diameter_m * hw.support_a_length_m)
    if not math.isfinite(power) and env.mu_bushing == 0.0 and env.mu_guide == 0.0:
        power = 0.0
    return FamilyCaps(max_harmonic=H, gear_ratio=g, inertia_min_kg_m2=I_min,
                      inertia_max_kg_m2=I_min + plate / (g * g), range_omega_rad_s=tuple(env.range_omega_rad_s),
                      roller_load_max_N=n_cap, lift_slope_max_m_per_rad=slope, friction_factor_max=kappa,
                      tan_pressure_max=t_max, follower_mass_max_kg=m_max, guide_friction_power_max_W=power,
                      friction_budget_J=float(lim.max_friction_loss_J))
