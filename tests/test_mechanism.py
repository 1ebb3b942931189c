"""Mechanism forces and torque: thesis Eq. 104–115, conservation, NumPy vs CasADi."""

import math

import casadi as ca
import numpy as np
import pytest

from balancecam.mechanism import (follower_forces, guide_friction_factor, mechanism_torque, spring_energy,
                                  tan_pressure_angle)

G = 2.0
KW = dict(rate_N_per_m=24.2e3, preload_N=242.0, mass_kg=0.2, base_radius_m=0.05, gear_ratio=G)
R0 = KW["base_radius_m"]
FRICTION = dict(guide_spacing_m=0.08, guide_overhang_m=0.03, mu_bushing=0.03, mu_guide=0.20)


def _lift(th):
    """A smooth periodic lift over one cam turn (θ crank, φ = θ/2), analytic derivatives."""
    phi = th / G
    s = 0.008 * np.sin(phi) + 0.003 * np.cos(3 * phi)
    s1 = 0.008 * np.cos(phi) - 0.009 * np.sin(3 * phi)
    s2 = -0.008 * np.sin(phi) - 0.027 * np.cos(3 * phi)
    return s, s1 / G, s2 / G**2


def _pitch_point(th, e):
    """Roller centre in the cam frame, written out from the convention of balancecam.cam (module docstring):
    follower axis u(φ) = (cos φ, sin φ), v = u turned +90°, P = (√(R0² − e²) + s) u + e v, φ = θ/g."""
    phi = th / G
    d = math.sqrt(R0**2 - e**2) + _lift(th)[0]
    u = np.array([np.cos(phi), np.sin(phi)])
    v = np.array([-np.sin(phi), np.cos(phi)])
    return d * u + e * v, u, v


@pytest.mark.parametrize("e", [0.0, 0.012, -0.008])
def test_torque_is_the_moment_of_the_contact_force_about_the_cam_centre(e):
    # Statics instead of virtual work (thesis Eq. 102–104 derive T from F_s and ψ): the frictionless
    # contact force on the follower acts along the pitch curve's normal through the roller centre P;
    # its axial component balances F_s + m s̈ (Eq. 105 and the follower's inertia), its moment about
    # the cam centre is the cam torque, and the gears pass T_cam dφ = T_crank dθ (T_crank = T_cam / g).
    # The pitch curve's tangent comes from central differences of P in crank angle, not from s_θ.
    th = np.linspace(0, 4 * math.pi, 97, endpoint=False)
    h = 1e-5                                         # rad of crank: O(h²) ≈ 1e-10, round-off ≈ 1e-16/h ≈ 1e-11
    P, u, v = _pitch_point(th, e)
    tangent = (_pitch_point(th + h, e)[0] - _pitch_point(th - h, e)[0]) / (2 * h)
    n = np.array([tangent[1], -tangent[0]]) / np.hypot(*tangent)   # tangent turned −90°: the outward normal
    assert np.all(np.sum(n * P, axis=0) > 0)
    s, st, stt = _lift(th)
    omega = 157.0
    axial = KW["rate_N_per_m"] * s + KW["preload_N"] + KW["mass_kg"] * omega**2 * stt
    N = axial / np.sum(n * u, axis=0)                # contact force magnitude: N (n·u) = F_ax
    force_on_cam = -N * n
    T_cam = P[0] * force_on_cam[1] - P[1] * force_on_cam[0]
    T, f = mechanism_torque(s, st, stt, omega, **KW, offset_m=e)
    # tolerance: the finite-difference error above, relative to the largest torque
    np.testing.assert_allclose(T, T_cam / G, rtol=0, atol=1e-8 * np.abs(T).max())
    np.testing.assert_allclose(f["normal_N"], N, rtol=0, atol=1e-8 * N.max())
    # the pressure angle is the angle from the follower axis u to the normal, positive while rising
    # (cam.pressure_angle's convention), which turns the normal towards −v
    np.testing.assert_allclose(f["tan_psi"], -np.sum(n * v, axis=0) / np.sum(n * u, axis=0), rtol=0, atol=1e-9)
    side = N * np.sum(n * v, axis=0)                 # the guides take the contact force's lateral part
    np.testing.assert_allclose(np.abs(f["side_N"]), np.abs(side), rtol=0, atol=1e-8 * N.max())


@pytest.mark.parametrize("e", [0.0, 0.006, -0.004])
def test_tan_pressure_angle_of_an_eccentric_disc_in_crank_angle(e):
    # Closed form (tests/test_cam.py, eccentric circle cam): a disc of radius Rc centred eps off the
    # cam centre gives ψ = −asin((e + eps sin φ)/(Rc + rr)). mechanism.tan_pressure_angle takes the
    # crank-angle slope s_θ = s_φ / g: the same ψ at φ = θ/g. Exact formulas: round-off only.
    Rc, eps, rr, r0 = 0.040, 0.008, 0.009, 0.045
    th = np.linspace(0, 2 * math.pi * G, 721)
    phi = th / G
    rho = Rc + rr
    q = e + eps * np.sin(phi)
    w = np.sqrt(rho**2 - q**2)
    s = eps * np.cos(phi) + w - math.sqrt(r0**2 - e**2)
    s_phi = -eps * np.sin(phi) - q * eps * np.cos(phi) / w
    psi = -np.arcsin(q / rho)
    np.testing.assert_allclose(tan_pressure_angle(s, s_phi / G, r0, G, e), np.tan(psi), rtol=0, atol=1e-12)


def test_frictionless_mechanism_returns_the_energy_it_takes():
    # ∮ T dθ = ∮ dU + ∮ d(½ m ṡ²) = 0 for a conservative cam-spring at constant speed.
    # On a uniform grid a trigonometric integrand integrates exactly (to round-off).
    th = np.linspace(0, 4 * math.pi, 720, endpoint=False)
    s, st, stt = _lift(th)
    T, _ = mechanism_torque(s, st, stt, 157.0, **KW)
    work_in = np.sum(np.clip(T, 0, None)) * (th[1] - th[0])
    np.testing.assert_allclose(np.sum(T) * (th[1] - th[0]), 0.0, atol=1e-9 * work_in)
    # and the torque is the derivative of the stored energy (independent: finite differences of U)
    U = spring_energy(s, KW["rate_N_per_m"], KW["preload_N"])
    h = th[1] - th[0]
    dU = (np.roll(U, -1) - np.roll(U, 1)) / (2 * h)
    T0, _ = mechanism_torque(s, st, stt, 0.0, **KW)
    np.testing.assert_allclose(T0, dU, rtol=0, atol=2e-4 * np.abs(T0).max())  # O(h²) of central differences


def test_friction_cycle_integral_equals_dissipated_energy():
    # Independent account of the dissipation: friction force κ|F_t| times the
    # distance slid, |Δs| summed along the path (finite differences, not s_θ).
    n = 20000
    th = np.linspace(0, 4 * math.pi, n, endpoint=False)
    s, st, stt = _lift(th)
    T, f = mechanism_torque(s, st, stt, 157.0, **KW, **FRICTION)
    cycle_work = np.sum(T) * (th[1] - th[0])
    ds = np.abs(np.diff(np.append(s, s[0])))
    friction = 0.5 * (f["friction_N"] + np.roll(f["friction_N"], -1))
    dissipated = np.sum(friction * ds)
    assert cycle_work > 0
    np.testing.assert_allclose(cycle_work, dissipated, rtol=1e-4)  # both converge as O(h²) at 0.036°


def test_support_reactions_eq_112_113():
    # κ |F_t| = μ_A |A_y| + μ_B |B_y| with A_y = F_t (a+b)/b, B_y = −F_t a/b.
    a0, b, s = 0.03, 0.08, 0.004
    Ft = 123.0
    Ay, By = Ft * (a0 - s + b) / b, -Ft * (a0 - s) / b
    kappa = guide_friction_factor(s, b, a0, 0.03, 0.20)
    np.testing.assert_allclose(kappa * Ft, 0.03 * abs(Ay) + 0.20 * abs(By), rtol=1e-12)


def test_friction_raises_the_axial_force_while_rising_and_lowers_it_while_falling():
    th = np.array([0.5, 2 * math.pi + 0.5])  # rising, falling (s_θ > 0, < 0)
    s, st, stt = _lift(th)
    f0 = follower_forces(s, st, stt, 157.0, **KW)
    f1 = follower_forces(s, st, stt, 157.0, **KW, **FRICTION)
    sign = np.sign(st)
    assert np.all(sign * (f1["axial_N"] - f0["axial_N"]) > 0)


def test_numpy_and_casadi_agree():
    th = np.linspace(0, 4 * math.pi, 50, endpoint=False)
    s, st, stt = _lift(th)
    x = ca.SX.sym("x", 3, 50)
    w = ca.SX.sym("w")
    T, f = mechanism_torque(x[0, :].T, x[1, :].T, x[2, :].T, w, **KW, **FRICTION)
    fun = ca.Function("T", [x, w], [T, f["normal_N"], f["friction_N"]])
    vals = fun(np.vstack([s, st, stt]), 150.0)
    Tn, fn = mechanism_torque(s, st, stt, 150.0, **KW, **FRICTION)
    np.testing.assert_allclose(np.asarray(vals[0]).ravel(), Tn, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.asarray(vals[1]).ravel(), fn["normal_N"], rtol=1e-12)
    np.testing.assert_allclose(np.asarray(vals[2]).ravel(), fn["friction_N"], rtol=1e-9, atol=1e-9)
