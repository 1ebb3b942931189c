"""Torque components: conservation laws, closed forms, polynomial speed form, cylinders, csv source."""


import numpy as np
import pytest

from balancecam.engine import inertia, kinematics as kin, losses
from balancecam.engine.cycles import periodic_shift
from balancecam.engine.model import run_engine
from balancecam.errors import ProblemError
from balancecam.output import write_csv
from balancecam.problem import load_problem, problem_from_dict

GX120 = "problems/gx120_idle.toml"


@pytest.fixture(scope="module")
def gx120(request):
    root = request.config.rootpath
    problem = load_problem(root / GX120)
    return problem, run_engine(problem.engine)


def test_inertia_torque_integrates_to_zero(gx120):
    # ∮ T_i dθ = −Δ(kinetic energy of the piston) over a cycle = 0 at constant speed (exact on
    # the periodic grid up to the trapezoid error of a smooth periodic function: spectral, ~1e-15)
    _, c = gx120
    assert abs(c.inertia_Nm.sum() * c.step_rad) < 1e-12 * np.abs(c.inertia_Nm).max()
    assert abs(c.valve_Nm.sum() * c.step_rad) < 1e-3 * np.abs(c.valve_Nm).max()  # springs return their energy


def test_inertia_torque_is_minus_rate_of_piston_kinetic_energy(gx120):
    # second method: T_i = −d/dθ(½ m_b ω² x'²) by central differences (O(h²) ≈ 1e-5 relative)
    problem, c = gx120
    g = problem.engine.geometry
    _, mb = inertia.reciprocating_masses(g.piston_mass_kg, g.rod_mass_kg)
    w = c.omega_nominal_rad_s
    ke = 0.5 * mb * w ** 2 * kin.piston_velocity_factor(c.theta_rad, g.stroke_m / 2, g.rod_length_m) ** 2
    d = -(np.roll(ke, -1) - np.roll(ke, 1)) / (2 * c.step_rad)
    np.testing.assert_allclose(c.inertia_Nm, d, atol=1e-4 * np.abs(d).max())


def test_eq12_is_series_form_without_lambda_squared_term():
    # −m_b x''x' with the series kinematics = Eq. 12 − (m_b/4) r² λ² sin 4θ (expanding the products)
    th = np.linspace(0, 2 * np.pi, 721)
    r, l, m = 0.02175, 0.073, 0.185
    lam = r / l
    series = inertia.reciprocating_torque_coefficient(th, r, l, m, "series")
    eq12 = inertia.reciprocating_torque_coefficient(th, r, l, m, "eq12")
    np.testing.assert_allclose(series - eq12, -0.25 * m * r * r * lam ** 2 * np.sin(4 * th), atol=1e-15)


def test_indicated_work_equals_driving_torque_work(gx120):
    # ∮ p dV = ∮ (p − p_atm) dV = ∮ T_d dθ (Eq. 5, 7; gauge reference drops out since ∮ dV = 0).
    # Both are trapezoid sums on the 0.5° grid; they differ by O(h²) ≈ 1e-5 relative → rtol 1e-3
    _, c = gx120
    np.testing.assert_allclose(c.driving_Nm.sum() * c.step_rad, c.indicated_work_J, rtol=1e-3)
    dv = np.roll(c.volume_m3, -1) - c.volume_m3
    gauge = c.pressure_Pa - 101325.0
    np.testing.assert_allclose(np.sum(0.5 * (gauge + np.roll(gauge, -1)) * dv), c.indicated_work_J, rtol=1e-9)


def test_polynomial_speed_form(gx120):
    # torque(ω) == T0 + T1 ω + T2 ω² exactly, and at the nominal speed it is the sum of the components
    _, c = gx120
    t0, t1, t2 = c.torque_coefficients()
    w = np.linspace(120, 180, c.theta_rad.size)
    np.testing.assert_allclose(c.torque(w), t0 + t1 * w + t2 * w * w, rtol=1e-14, atol=1e-12)
    parts = c.driving_Nm + c.inertia_Nm + c.valve_Nm + c.dipper_Nm + c.friction_Nm
    np.testing.assert_allclose(c.torque(c.omega_nominal_rad_s), parts, atol=1e-10)
    np.testing.assert_allclose(c.total_Nm, parts, atol=1e-10)
    # the ω² terms are exactly the reciprocating inertia and the dipper (Eq. 12, 16)
    np.testing.assert_allclose(t2 * c.omega_nominal_rad_s ** 2, c.inertia_Nm + c.dipper_Nm, atol=1e-12)


def test_dipper_is_eq16(gx120):
    # Eq. 16 as printed, with |sin(θ/2)|
    problem, c = gx120
    d, r, w = problem.engine.dipper, problem.engine.geometry.stroke_m / 2, c.omega_nominal_rad_s
    eq16 = -0.5 * d.oil_density_kg_m3 * (w * r * np.abs(np.sin(c.theta_rad / 2))) ** 2 * d.drag_coefficient \
        * d.length_m * d.thickness_m * r
    np.testing.assert_allclose(c.dipper_Nm, eq16, rtol=1e-12, atol=1e-15)


def test_valve_torque_virtual_work():
    # T dθ = −F dδ: the work of the spring torque from opening to full lift is −(P L + k L²/2)
    th = np.linspace(0, 110, 22001)
    lift, dl = losses.valve_lift(th, 0.0, 220.0, 0.006, "cycloidal")
    T = losses.valve_spring_torque(lift, dl, 5880.0, 47.0)
    work = np.trapezoid(T, np.radians(th))
    np.testing.assert_allclose(work, -(47.0 * 0.006 + 0.5 * 5880.0 * 0.006 ** 2), rtol=1e-6)
    np.testing.assert_allclose(lift.max(), 0.006, rtol=1e-9)


@pytest.mark.parametrize("law", ["harmonic", "cycloidal", "polynomial-345"])
def test_lift_law_derivative(law):
    # dδ/dθ [m/rad] against central differences of δ (O(h²))
    th = np.linspace(470, 720, 50001)
    lift, dl = losses.valve_lift(th, 470.0, 720.0, 0.006, law)
    fd = np.gradient(lift, np.radians(th))
    np.testing.assert_allclose(dl[1:-1], fd[1:-1], atol=1e-5 * np.abs(dl).max())


def test_four_cylinder_torque_is_180_periodic(request):
    # four cylinders firing every 180° (§2.3.3): every component repeats every 180° of crank,
    # exactly (the shifts are whole grid steps)
    c = run_engine(load_problem(request.config.rootpath / "problems/four_cylinder.toml").engine)
    k = int(round(180.0 / 0.5))
    for arr in (c.total_Nm, c.driving_Nm, c.inertia_Nm, c.friction_Nm):
        np.testing.assert_allclose(np.roll(arr, k), arr, atol=1e-9 * np.abs(arr).max())
    assert not np.allclose(np.roll(c.total_Nm, k // 2), c.total_Nm, atol=1e-3)


def test_two_cylinder_is_single_cylinder_twice_shifted(gx120, request):
    # sum of cylinders (§2.3.3): T_2cyl(θ) = T_1(θ) + T_1(θ − 360°)
    _, one = gx120
    two = run_engine(load_problem(request.config.rootpath / "problems/two_cylinder.toml").engine)
    np.testing.assert_allclose(two.total_Nm, one.total_Nm + np.roll(one.total_Nm, 720), atol=1e-9)
    assert two.indicated_work_J == pytest.approx(2 * one.indicated_work_J, rel=1e-12)


def test_periodic_shift_fractional():
    # a sinusoid shifted by a non-integer number of steps: linear interpolation error h²/8·f'' ≈ 4e-5
    th = np.arange(720) * 0.5
    f = np.sin(np.radians(th))
    np.testing.assert_allclose(periodic_shift(f, 30.25, 0.5), np.sin(np.radians(th - 30.25)), atol=1e-4)


def test_cycles_lengths_and_gear_ratios(request):
    root = request.config.rootpath
    for name, deg, gear in (("two_stroke", 360, 1), ("gx120_idle", 720, 2), ("eight_stroke", 1440, 4)):
        c = run_engine(load_problem(root / f"problems/{name}.toml").engine)
        assert c.cycle_deg == deg and c.gear_ratio == gear
        assert c.theta_rad.size == deg / 0.5 and c.theta_rad[0] == 0.0
    # eight-stroke: two expansions, at ~385° and ~1105°, the second weaker (Fig. 25)
    c = run_engine(load_problem(root / "problems/eight_stroke.toml").engine)
    th = c.theta_deg
    first, second = c.driving_Nm[th < 720].max(), c.driving_Nm[th >= 720].max()
    assert 0.2 * first < second < first
    assert abs(th[np.argmax(c.driving_Nm)] - 385) < 15


def test_csv_source_roundtrip(gx120, tmp_path):
    # a measured torque file (2° steps) becomes T0 on the 0.5° grid by periodic linear interpolation;
    # T1 = T2 = 0. Interpolating the smooth model torque at 2° misses by < 1.5 N m at the sharp peak.
    _, c = gx120
    idx = np.arange(0, c.theta_rad.size, 4)
    write_csv(tmp_path / "t.csv", {"crank_angle_deg": c.theta_deg[idx], "torque_Nm": c.total_Nm[idx]})
    table = {"engine": {"source": "csv", "torque_csv": "t.csv"}}
    p = problem_from_dict(table, path=tmp_path / "p.toml")
    m = run_engine(p.engine, base_dir=p.base_dir)
    t0, t1, t2 = m.torque_coefficients()
    assert not t1.any() and not t2.any()
    np.testing.assert_allclose(t0[idx], c.total_Nm[idx], atol=1e-9)
    np.testing.assert_allclose(t0, c.total_Nm, atol=1.5)
    assert m.inertia_kg_m2 == pytest.approx(14.744e-3, rel=1e-12)
    with pytest.raises(ProblemError, match="engine.torque_csv"):
        problem_from_dict({"engine": {"source": "csv", "torque_csv": "missing.csv"}}, path=tmp_path / "p.toml")


def test_components_inertia_closed_form():
    # Eq. 58 with t1 = t2 is a solid disc ½ m R² (closed form); Eq. 53–54 by hand for Table 3:
    # piston 0.144·0.02175²·(1 + ½·0.298²) = 7.108e-5, rod 0.123·0.073²/12 + 0.123·0.02175² = 1.128e-4
    m = 7200 * np.pi * 0.09 ** 2 * 0.012
    np.testing.assert_allclose(inertia.stepped_disc_inertia(0.012, 0.03, 0.012, 0.09, 7200), 0.5 * m * 0.09 ** 2,
                               rtol=1e-12)
    np.testing.assert_allclose(inertia.piston_equivalent_inertia(0.144, 0.02175, 0.073), 7.108e-5, rtol=1e-3)
    np.testing.assert_allclose(inertia.rod_inertia(0.123, 0.073, 0.02175), 1.128e-4, rtol=1e-3)
    c = run_engine(problem_from_dict({"engine": {"inertia": {"method": "components"}}}).engine)
    assert 1e-3 < c.inertia_kg_m2 < 5e-2


def test_components_inertia_counts_each_throw_per_cylinder_and_the_shaft_once():
    # Eq. 59 for n throws: each throw brings its piston, rod, pin, two arms and two counterweights, the
    # crankshaft its two main journals once, so the engine part grows by one throw per cylinder and what is
    # left at n = 0 is the two journals (Eq. 55, a solid cylinder each). Float sums: 1e-12 relative.
    from balancecam.engine.config import InertiaComponentsConfig
    from balancecam.engine.model import rotating_inertia
    part = {n: rotating_inertia(problem_from_dict({"engine": {"inertia": {"method": "components"},
                                                              "cylinders": {"count": n}}}).engine)
            for n in (1, 2, 4)}
    throw = part[2][0] - part[1][0]
    np.testing.assert_allclose(part[4][0] - part[2][0], 2.0 * throw, rtol=1e-12)
    c = InertiaComponentsConfig()
    journals = 2.0 * inertia.cylinder_inertia(c.main_shaft_radius_m, c.main_shaft_length_m, c.density_kg_m3)
    np.testing.assert_allclose(part[1][0] - throw, journals, rtol=1e-9)
    assert part[1][1] == part[4][1] > 0.0    # one flywheel whatever the cylinder count


def test_series_kinematics_close_to_exact():
    # the thesis' series form changes the GX120 torque by well under 1 % of its peak (λ³ ≈ 0.026)
    exact = run_engine(problem_from_dict({"engine": {}}).engine)
    series = run_engine(problem_from_dict({"engine": {"kinematics": "series"}}).engine)
    assert np.abs(exact.total_Nm - series.total_Nm).max() < 0.02 * np.abs(exact.total_Nm).max()
    assert not np.allclose(exact.total_Nm, series.total_Nm)


def test_speed_dependent_terms_casadi_agree():
    # the ω² coefficients (Eq. 12, 16) build CasADi expressions equal to the NumPy numbers
    import casadi as ca
    t = ca.SX.sym("t")
    for fn in (lambda th: inertia.reciprocating_torque_coefficient(th, 0.02175, 0.073, 0.185, "exact"),
               lambda th: inertia.reciprocating_torque_coefficient(th, 0.02175, 0.073, 0.185, "eq12"),
               lambda th: losses.dipper_torque_coefficient(th, 0.02175, 0.043, 0.003, 895.0, 1.2)):
        f = ca.Function("f", [t], [fn(t)])
        for th in (0.4, 2.5, 5.0):
            np.testing.assert_allclose(float(f(th)), fn(np.array(th)), rtol=1e-12, atol=1e-18)


def test_hydrodynamic_friction_is_linear_in_speed(gx120):
    # T1 is Eq. 18 + 20 + 21 per unit ω: −C_pc x'² − C_km (1 − β')² − C_cb. The second method: x' and β' by
    # central differences of the slider-crank's positions, x = r cos θ + √(l² − r² sin² θ), sin β = λ sin θ
    # (not the model's velocity formulas); step 1e-5 rad: truncation ~1e-11, round-off ~1e-11 relative
    problem, c = gx120
    f, g = problem.engine.friction, problem.engine.geometry
    r, l, th = g.stroke_m / 2, g.rod_length_m, c.theta_rad
    x = lambda t: r * np.cos(t) + np.sqrt(l * l - (r * np.sin(t)) ** 2)  # noqa: E731
    beta = lambda t: np.arcsin(r / l * np.sin(t))  # noqa: E731
    d = 1e-5
    xp = (x(th + d) - x(th - d)) / (2 * d)
    bp = (beta(th + d) - beta(th - d)) / (2 * d)
    expected = -f.piston_viscous_N_s_m * xp ** 2 - f.conrod_bearing_N_m_s * (1 - bp) ** 2 - f.main_bearing_N_m_s
    np.testing.assert_allclose(c.torque_coefficients()[1], expected, rtol=1e-8, atol=1e-12)
