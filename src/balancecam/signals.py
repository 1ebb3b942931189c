"""Synthetic trigger-wheel oscilloscope records from a known crank speed profile.

The thesis (§3.4.1) measures the crank speed with a 36-tooth trigger wheel read
by a variable-reluctance (VR) or a light-dependent-resistor (LDR) sensor and a
Keysight EDUX1052A oscilloscope (20 ms/div × 10 div, 2 V/div, 10 000 points,
8-bit vertical resolution, Table 4). This module produces such records from a
speed profile ω(θ) that is known exactly, so that :mod:`balancecam.measured`
can be tested against the truth and an example data set can be shipped.

What a record contains, and the parameters that set it:

* crank motion: θ(t) integrated from dθ/dt = ω(θ) (:func:`crank_angle_history`);
* run-to-run variation: a speed scale per record and a cycle-to-cycle jitter of
  the fluctuation amplitude (combustion variability);
* the wheel: ``teeth`` equally spaced positions, ``missing_teeth`` of them
  removed (36-1 etc.), each present tooth displaced by a fixed tooth-spacing
  error (machining), so the error repeats every revolution and in every run;
* the sensor: VR, whose voltage is the rate of change of a Gaussian flux bump
  per tooth, hence amplitude ∝ speed, a rising zero crossing at each tooth
  centre and a falling one midway between teeth (in the middle of the gap
  where a tooth is missing); or LDR, a square-ish wave (light blocked by the
  tooth) whose amplitude does not depend on speed;
* amplitude modulation: once-per-revolution runout plus a per-tooth height
  scatter;
* the instrument: white voltage noise, 8-bit quantisation over the screen's
  full scale (8 div × volts/div) with clipping, sample rate and window;
* an optional second channel: a once-per-cycle cam/phase reference pulse.

Default acquisition (thesis §3.4.1): 200 ms window at 50 kSa/s (10 000 points).
At 1500 rpm that window holds 5 crank revolutions (2.5 four-stroke cycles), and
a 36-tooth wheel gives 900 teeth per second, so 55 samples per tooth period:
enough for linear interpolation of the zero crossing (the sine is almost
straight there) — the timing error is set by noise/slope, not by the sample
spacing. Both the window and the rate are parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .errors import UserError

#: Fourier coefficients (a_k, b_k), k = 1..14 orders per 720° cycle, of an
#: analytic GX120-like idle speed profile [rad/s]: speed falls through intake and
#: compression to ≈141.6 rad/s just before firing TDC (360°) and peaks at ≈155 rad/s
#: in the expansion stroke; standard deviation 3.75 rad/s over crank angle, the
#: thesis' measured VR value (Cardoso, PhD thesis, Universidade da Beira Interior, 2026,
#: §3.4.1, 1500 rpm experiment).
#: Derived once from a combustion-pulse torque (peak ≈34 N m at 386°) and a
#: 14.74e-3 kg m² inertia (thesis §3.3.2) through the energy equation.
GX120_LIKE_FOURIER = (
    (2.195, -1.272, 1.089, -1.194, 0.656, -0.458, 0.310, -0.199, 0.122, -0.070,
     0.038, -0.018, 0.008, -0.003),
    (-3.679, 1.857, -0.932, 0.584, -0.337, 0.155, -0.044, -0.013, 0.036, -0.039,
     0.033, -0.024, 0.016, -0.009),
)

#: Sensor kinds understood by :func:`trigger_wheel_voltage`.
SENSORS = ("vr", "ldr")


def analytic_speed(theta_deg, omega_mean_rad_s=150.0, scale=1.0, cycle_deg=720.0):
    """Smooth periodic GX120-like crank speed profile and its angle derivative.

    Parameters
    ----------
    theta_deg : array_like
        Crank angle [deg] (any range; the profile is periodic in ``cycle_deg``).
    omega_mean_rad_s : float
        Mean speed over crank angle [rad/s].
    scale : float
        Factor on the fluctuation about the mean [-].
    cycle_deg : float
        Cycle length [deg]: 720 (four-stroke) or 360 (two-stroke, the same
        shape compressed into one revolution).

    Returns
    -------
    omega : ndarray
        Speed ω(θ) [rad/s].
    domega_dtheta : ndarray
        dω/dθ [rad/s per rad], exact (term-by-term derivative of the series).

    Notes
    -----
    :math:`\\omega = \\bar\\omega + s\\sum_k a_k\\cos(2\\pi k\\theta/\\Theta) + b_k\\sin(2\\pi k\\theta/\\Theta)`
    with the coefficients :data:`GX120_LIKE_FOURIER`. The torque that goes
    with it is :math:`T = I\\omega\\,d\\omega/d\\theta` (thesis Eq. 24 in
    differential form), see :func:`analytic_torque`.
    """
    th = np.asarray(theta_deg, dtype=float)
    a = np.asarray(GX120_LIKE_FOURIER[0])
    b = np.asarray(GX120_LIKE_FOURIER[1])
    k = np.arange(1, a.size + 1).reshape((-1,) + (1,) * th.ndim)
    wk = 2.0 * np.pi * k / np.radians(cycle_deg)          # rad⁻¹ of crank angle
    x = wk * np.radians(th)
    ar = a.reshape(k.shape)
    br = b.reshape(k.shape)
    omega = omega_mean_rad_s + scale * (ar * np.cos(x) + br * np.sin(x)).sum(axis=0)
    domega = scale * (wk * (-ar * np.sin(x) + br * np.cos(x))).sum(axis=0)
    return omega, domega


def analytic_torque(theta_deg, inertia_kg_m2, omega_mean_rad_s=150.0, scale=1.0, cycle_deg=720.0):
    """Net crank torque of :func:`analytic_speed`: T = I ω dω/dθ [N m].

    Parameters
    ----------
    theta_deg : array_like
        Crank angle [deg].
    inertia_kg_m2 : float
        Rotating inertia referred to the crank [kg m²].
    omega_mean_rad_s, scale, cycle_deg : float
        As in :func:`analytic_speed`.

    Returns
    -------
    ndarray
        Net torque (driving minus load) [N m]; zero mean over a cycle.
    """
    omega, d = analytic_speed(theta_deg, omega_mean_rad_s, scale, cycle_deg)
    return inertia_kg_m2 * omega * d


def tabulated_speed(theta_deg, omega_rad_s, cycle_deg=720.0):
    """Make a periodic ω(θ) callable from a table (e.g. the engine model's engine.csv).

    Parameters
    ----------
    theta_deg : array_like, shape (n,)
        Uniform crank angles over one cycle [deg], starting at 0, endpoint excluded.
    omega_rad_s : array_like, shape (n,)
        Speed at those angles [rad/s].
    cycle_deg : float
        Cycle length [deg].

    Returns
    -------
    callable
        ``f(theta_deg) -> omega_rad_s``, periodic cubic spline through the table.
    """
    th = np.asarray(theta_deg, dtype=float)
    w = np.asarray(omega_rad_s, dtype=float)
    spl = CubicSpline(np.append(th, th[0] + cycle_deg), np.append(w, w[0]), bc_type="periodic")
    return lambda t: spl(np.mod(np.asarray(t, dtype=float) - th[0], cycle_deg) + th[0])


def crank_angle_history(time_s, speed, start_angle_deg=0.0, step_deg=0.05):
    """Crank angle θ(t) for a speed given as a function of angle, dθ/dt = ω(θ).

    Parameters
    ----------
    time_s : ndarray
        Sample times [s], increasing, starting at the record's first sample.
    speed : callable
        ``speed(phi_deg) -> omega_rad_s`` on the unwrapped crank angle [deg].
    start_angle_deg : float
        Crank angle at ``time_s[0]`` [deg].
    step_deg : float
        Angle step of the quadrature [deg].

    Returns
    -------
    ndarray
        Unwrapped crank angle at each sample [deg].

    Notes
    -----
    :math:`t(\\theta) = \\int d\\theta/\\omega(\\theta)` by the trapezoid rule
    (relative error ≈ h²/12 · ω''/ω ≈ 1e-7 for 0.05° steps: a few ns over a
    200 ms record, and smooth, so tooth intervals are unaffected), then
    inverted by linear interpolation at the sample times (the interpolation
    error between 0.05° nodes is O(h²ω') ≈ 1e-9 s).
    """
    t = np.asarray(time_s, dtype=float)
    duration = t[-1] - t[0]
    probe = np.linspace(start_angle_deg, start_angle_deg + 720.0, 721)
    wmin = float(np.min(speed(probe)))
    if not wmin > 0:
        raise UserError(f"speed profile must stay positive, found min {wmin:g} rad/s")
    span = np.degrees(duration * float(np.max(speed(probe)))) * 1.2 + 10 * step_deg
    n = int(np.ceil(span / step_deg))
    phi = start_angle_deg + step_deg * np.arange(n + 1)
    inv = 1.0 / speed(phi)
    h = np.radians(step_deg)
    t_phi = np.concatenate(([0.0], np.cumsum(0.5 * h * (inv[1:] + inv[:-1]))))
    if t_phi[-1] < duration:
        raise UserError("speed profile too slow for the record window")  # pragma: no cover
    return np.interp(t - t[0], t_phi, phi)


@dataclass
class Wheel:
    """A trigger wheel: tooth count, missing teeth and fixed spacing errors.

    Attributes
    ----------
    teeth : int
        Tooth positions around the wheel (36 for the thesis' wheel).
    missing_teeth : int
        Consecutive positions left empty (the gap); the first present tooth
        after the gap is the reference mark.
    mark_angle_deg : float
        Crank angle of the reference mark (first tooth after the gap) [deg];
        it passes the sensor at this angle and at this angle + 360.
    tooth_error_deg : ndarray
        Angular displacement of each present tooth from its nominal position [deg].
    height : ndarray
        Relative flux-bump height (VR) of each present tooth [-].
    """

    teeth: int = 36
    missing_teeth: int = 1
    mark_angle_deg: float = 0.0
    tooth_error_deg: np.ndarray | None = None
    height: np.ndarray | None = None

    def __post_init__(self):
        if self.teeth < 3 or not 0 <= self.missing_teeth <= self.teeth // 4:
            raise UserError(f"wheel: teeth={self.teeth}, missing_teeth={self.missing_teeth} "
                            "(need teeth >= 3 and 0 <= missing <= teeth/4)")
        n = self.teeth - self.missing_teeth
        self.tooth_error_deg = np.zeros(n) if self.tooth_error_deg is None else np.asarray(self.tooth_error_deg, float)
        self.height = np.ones(n) if self.height is None else np.asarray(self.height, float)
        if self.tooth_error_deg.shape != (n,) or self.height.shape != (n,):
            raise UserError(f"wheel: tooth_error_deg and height need {n} entries (present teeth)")

    @classmethod
    def random(cls, teeth=36, missing_teeth=1, mark_angle_deg=0.0, tooth_error_rms_deg=0.012,
               height_rms=0.0, rng=None):
        """A wheel with Gaussian spacing errors [deg rms] and tooth-height scatter [-, rms].

        The default 0.012° makes the 10-run mean of a constant-speed record at
        157 rad/s scatter by 0.22 rad/s std, the thesis' VR validation figure
        (§3.4.1; see docs/measurement.md). Height scatter shifts a VR sensor's
        midway (falling) crossings by w² ln(h_{j+1}/h_j) pitches.
        """
        rng = np.random.default_rng(rng)
        n = teeth - missing_teeth
        err = rng.normal(0.0, tooth_error_rms_deg, n)
        return cls(teeth, missing_teeth, mark_angle_deg, err - err.mean(),
                   1.0 + rng.normal(0.0, height_rms, n))

    @property
    def pitch_deg(self) -> float:
        return 360.0 / self.teeth

    def tooth_angles_deg(self) -> np.ndarray:
        """Actual angle of each present tooth relative to the mark [deg]."""
        return np.arange(self.teeth - self.missing_teeth) * self.pitch_deg + self.tooth_error_deg


def trigger_wheel_voltage(phi_deg, omega_rad_s, wheel: Wheel, sensor="vr", amplitude_v=3.0,
                          omega_ref_rad_s=157.0, runout=0.05, bump_width=0.25, edge_width=0.04,
                          tooth_fraction=0.5):
    """Noise-free sensor voltage for a crank at angle φ turning at ω.

    Parameters
    ----------
    phi_deg : ndarray
        Unwrapped crank angle [deg].
    omega_rad_s : ndarray
        Crank speed at those angles [rad/s] (VR amplitude ∝ speed).
    wheel : Wheel
        The trigger wheel.
    sensor : {"vr", "ldr"}
        Variable reluctance or light-dependent resistor.
    amplitude_v : float
        Peak voltage [V]: VR at ``omega_ref_rad_s``; LDR always.
    omega_ref_rad_s : float
        Speed at which the VR peak equals ``amplitude_v`` [rad/s].
    runout : float
        Once-per-revolution amplitude modulation (wheel eccentricity) [-].
    bump_width : float
        VR: standard deviation of the Gaussian flux bump per tooth [pitch].
    edge_width : float
        LDR: edge width of the shadow (tanh scale) [pitch].
    tooth_fraction : float
        LDR: angular width of a tooth [pitch] (duty cycle of the shadow).

    Returns
    -------
    ndarray
        Voltage [V].

    Notes
    -----
    VR: flux :math:`\\Phi(x)=\\sum_j h_j e^{-(x-x_j)^2/2w^2}` with x in pitches;
    :math:`V = -A\\,(\\omega/\\omega_{ref})\\,w\\sqrt{e}\\,d\\Phi/dx` (peak A for a
    lone tooth), rising zero crossing at each tooth centre, falling midway.
    LDR: :math:`V = A\\,(1 - 2\\,\\mathrm{shadow})`, shadow = ½(1+tanh((f/2-|x-x_j|)/ε)),
    falling edge as a tooth starts to cover the light, rising as it leaves.
    """
    if sensor not in SENSORS:
        raise UserError(f"sensor={sensor!r}: allowed {SENSORS}")
    phi = np.asarray(phi_deg, dtype=float)
    p = wheel.pitch_deg
    rel = np.mod(phi - wheel.mark_angle_deg, 360.0)        # angle since the mark, this rev
    x = rel / p                                             # in pitches
    centres = wheel.tooth_angles_deg() / p
    n_present = centres.size
    # neighbours: nearest nominal tooth and its two neighbours (bumps are local)
    j0 = np.floor(x + 0.5).astype(int)
    total = np.zeros_like(x)
    for dj in (-2, -1, 0, 1, 2):
        j = j0 + dj
        jj = np.mod(j, wheel.teeth)
        present = jj < n_present
        jc = np.where(present, jj, 0)
        xc = centres[jc] + (j - jj)                          # unwrapped to this revolution
        d = x - xc
        h = np.where(present, wheel.height[jc], 0.0)
        if sensor == "vr":
            total += h * (d / bump_width**2) * np.exp(-0.5 * (d / bump_width) ** 2)
        else:
            total += np.where(present, 0.5 * (1 + np.tanh((tooth_fraction / 2 - np.abs(d)) / edge_width)), 0.0)
    mod = 1.0 + runout * np.sin(np.radians(rel))
    if sensor == "vr":
        return amplitude_v * mod * (np.asarray(omega_rad_s) / omega_ref_rad_s) * bump_width * np.sqrt(np.e) * total
    return amplitude_v * mod * (1.0 - 2.0 * np.clip(total, 0.0, 1.0))


@dataclass
class Acquisition:
    """Oscilloscope settings (defaults: the thesis' Keysight EDUX1052A set-up, §3.4.1).

    Attributes
    ----------
    window_s : float
        Record length [s] (20 ms/div × 10 div).
    sample_rate_hz : float
        Samples per second [Hz] (10 000 points in 200 ms).
    volts_per_div : float
        Vertical scale [V/div]; full scale is 8 divisions.
    bits : int
        Vertical resolution [bit] (0: no quantisation).
    noise_v : float
        White noise on the sensor voltage [V rms].
    """

    window_s: float = 0.2
    sample_rate_hz: float = 50_000.0
    volts_per_div: float = 2.0
    bits: int = 8
    noise_v: float = 0.02


def synthetic_record(speed, wheel: Wheel, acquisition: Acquisition | None = None, *, sensor="vr",
                     start_angle_deg=0.0, speed_scale=1.0, cycle_jitter=0.0, cycle_deg=720.0,
                     reference_angle_deg=None, reference_width_deg=30.0, rng=None, **sensor_kw):
    """One synthetic oscilloscope record of a trigger wheel (and a phase reference).

    Parameters
    ----------
    speed : callable
        ``speed(theta_deg) -> omega_rad_s``, periodic in ``cycle_deg`` (crank angle,
        0 = TDC at start of intake).
    wheel : Wheel
        Trigger wheel (its errors are shared by all records made with it).
    acquisition : Acquisition, optional
        Oscilloscope settings.
    sensor : {"vr", "ldr"}
        Sensor kind.
    start_angle_deg : float
        Crank angle at the first sample [deg].
    speed_scale : float
        Run-to-run factor on the whole speed profile [-].
    cycle_jitter : float
        Relative rms scatter of the fluctuation amplitude from cycle to cycle [-]
        (interpolated smoothly between cycle centres).
    cycle_deg : float
        Cycle length [deg] (720 four-stroke, 360 two-stroke).
    reference_angle_deg : float, optional
        If given, a second channel with a 0–5 V pulse once per cycle starting at
        this crank angle [deg] (a cam sensor).
    reference_width_deg : float
        Width of that pulse [deg].
    rng : numpy Generator or seed
        Random source for noise and jitter.
    **sensor_kw
        Passed to :func:`trigger_wheel_voltage` (amplitude_v, runout, ...).

    Returns
    -------
    dict
        ``time_s``, ``ch1`` [V], optionally ``ch2`` [V] (reference), and the truth:
        ``phi_deg`` (unwrapped crank angle per sample), ``omega_rad_s`` (speed per
        sample), ``speed`` (the callable on unwrapped angle actually used).
    """
    acq = acquisition or Acquisition()
    rng = np.random.default_rng(rng)
    n = int(round(acq.window_s * acq.sample_rate_hz))
    if n < 10:
        raise UserError(f"acquisition: {n} samples in the window; need at least 10")
    t = np.arange(n) / acq.sample_rate_hz

    # cycle-to-cycle jitter of the fluctuation amplitude, smooth across cycles
    c0 = np.floor(start_angle_deg / cycle_deg) - 1
    n_cyc = int(np.ceil(np.degrees(acq.window_s * 400.0) / cycle_deg)) + 4
    centres = (c0 + np.arange(n_cyc) + 0.5) * cycle_deg
    eps = rng.normal(0.0, cycle_jitter, n_cyc) if cycle_jitter > 0 else np.zeros(n_cyc)
    mean_speed = float(np.mean(speed(np.linspace(0.0, cycle_deg, 1441)[:-1])))

    def run_speed(phi):
        w0 = speed(np.mod(phi, cycle_deg))
        return speed_scale * (mean_speed + (1.0 + np.interp(phi, centres, eps)) * (w0 - mean_speed))

    phi = crank_angle_history(t, run_speed, start_angle_deg)
    omega = run_speed(phi)
    v = trigger_wheel_voltage(phi, omega, wheel, sensor=sensor, **sensor_kw)
    out = {"time_s": t, "ch1": _instrument(v, acq, rng)}
    if reference_angle_deg is not None:
        rel = np.mod(phi - reference_angle_deg, cycle_deg)
        ref = np.where(rel < reference_width_deg, 5.0, 0.0)
        out["ch2"] = _instrument(ref, acq, rng)
    out.update(phi_deg=phi, omega_rad_s=omega, speed=run_speed)
    return out


def _instrument(v, acq: Acquisition, rng):
    """Add noise, clip to the screen and quantise to the ADC (8 div full scale)."""
    v = v + rng.normal(0.0, acq.noise_v, v.shape) if acq.noise_v > 0 else v.copy()
    full = 4.0 * acq.volts_per_div
    v = np.clip(v, -full, full)
    if acq.bits:
        lsb = 2.0 * full / 2**acq.bits
        v = np.round(v / lsb) * lsb
    return v


def write_scope_csv(path, time_s, channels: dict, fmt="keysight", digits=6):
    """Write a record in one of the oscilloscope CSV layouts read by :func:`balancecam.measured.read_scope_csv`.

    Parameters
    ----------
    path : path-like
        Output file.
    time_s : ndarray
        Sample times [s], uniform.
    channels : dict
        ``{name: volts}``; names like ``"ch1"``.
    fmt : {"keysight", "tektronix", "rigol", "plain"}
        Layout: Keysight/Agilent InfiniiVision (``x-axis,1`` / ``second,Volt``),
        Tektronix (metadata rows then ``TIME,CH1``), Rigol (``X,CH1,Start,Increment``
        with sample indices), or a plain ``time_s,ch1`` table.
    digits : int
        Significant digits of the voltages (8-bit data need no more than 4).
    """
    t = np.asarray(time_s, dtype=float)
    names = list(channels)
    cols = [np.asarray(channels[k], dtype=float) for k in names]
    nums = [k.lower().removeprefix("ch") for k in names]
    vf = f"%.{digits}g"
    lines = []
    if fmt == "keysight":
        lines += ["x-axis," + ",".join(nums), "second," + ",".join("Volt" for _ in names)]
        rows = zip(t, *cols)
        lines += [f"{r[0]:.7E}," + ",".join(vf % x for x in r[1:]) for r in rows]
    elif fmt == "tektronix":
        dt = t[1] - t[0]
        lines += ["Model,MDO3024", "Firmware Version,1.26", "", "Point Format,Y",
                  "Horizontal Units,s", f"Horizontal Scale,{(t[-1] - t[0] + dt) / 10:g}",
                  f"Sample Interval,{dt:.6e}", f"Record Length,{t.size}", "Gating,0.0% to 100.0%",
                  "Probe Attenuation,1", "Vertical Units,V", "Label,", "Trigger Point,0",
                  "", "TIME," + ",".join(f"CH{k}" for k in nums)]
        lines += [f"{r[0]:.8e}," + ",".join(vf % x for x in r[1:]) for r in zip(t, *cols)]
    elif fmt == "rigol":
        dt = t[1] - t[0]
        lines += ["X," + ",".join(f"CH{k}" for k in nums) + ",Start,Increment,",
                  "Sequence," + ",".join("Volt" for _ in names) + f",{t[0]:.6e},{dt:.6e}"]
        lines += [f"{i}," + ",".join(vf % x for x in r) + "," for i, r in enumerate(zip(*cols))]
    elif fmt == "plain":
        lines += ["time_s," + ",".join(names)]
        lines += [f"{r[0]:.9g}," + ",".join(vf % x for x in r[1:]) for r in zip(t, *cols)]
    else:
        raise UserError(f"fmt={fmt!r}: allowed keysight, tektronix, rigol, plain")
    with open(path, "w", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")
