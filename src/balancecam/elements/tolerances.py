"""Manufacturing tolerances of the mechanism's parts: sourced bands, their distributions, seeded draws.

A built mechanism is its drawing plus the deviations its processes allow. This
module holds the bands (as published, or stated as assumptions where no
table was found) and turns them into seeded draws that
:mod:`balancecam.asbuilt` puts through the checking simulation.

* :data:`PROCESSES` — the cam plate's cutting processes: the profile's band
  and finish, and the spectrum the band is spread over (per cam harmonic).
* :data:`COIL_DIAMETER_TOLERANCE_MM` — EN 15800 / DIN 2095 permissible
  deviation of the mean coil diameter, quality grades 1–3.
* :func:`coil_diameter_tolerance` — the table's value for one spring.
* :func:`profile_error_sigma` — σ of each harmonic's cosine and sine
  coefficient of the profile error, from the band and the spectrum.
* :func:`draw_band` — seeded draws of a banded deviation (truncated normal
  with the band at ±3σ, or uniform over the band).
* :func:`wilson_interval` — the Monte-Carlo confidence interval of a pass rate.

Conventions
-----------
* SI units; a band is the half-width ± of a symmetric tolerance.
* "normal" bands are ±3σ (process capability C_p = 1), truncated at the band:
  parts outside it are rejected at inspection.
"""

from __future__ import annotations

import dataclasses
import math
from statistics import NormalDist

import numpy as np

from ._tables import lookup

#: The distributions a banded deviation may take.
DISTRIBUTIONS = ("normal", "uniform")


@dataclasses.dataclass(frozen=True)
class Process:
    """A cam-cutting process (one row of :data:`PROCESSES`).

    Attributes
    ----------
    key : str
    profile_band_m : float
        Profile tolerance ± of the cut track, normal to the surface [m].
    finish_ra_m : float
        Surface finish Ra of the track as cut [m].
    spectrum_exponent : float
        p in σ_n ∝ n^−p: how the band spreads over the cam harmonics n [-].
    max_harmonic : int
        Highest cam harmonic of the error that is drawn [-].
    relative_cost : float
        Cost of cutting one plate relative to laser cutting [-].
    source : str
    """

    key: str
    profile_band_m: float
    finish_ra_m: float
    spectrum_exponent: float
    max_harmonic: int
    relative_cost: float
    source: str


_SPECTRUM_NOTE = ("spectrum assumed: σ_n ∝ 1/n for cam harmonics n = 1..64 (form error concentrated in the low "
                  "orders, waviness falling with order; no published spectrum found), scaled so the profile's RMS "
                  "deviation is band/3; relative cost assumed")

#: Cam-cutting processes: profile band, finish and the error spectrum.
PROCESSES = {
    "laser": Process("laser", 0.10e-3, 6.3e-6, 1.0, 64, 1.0,
                     "band: ISO 9013:2017 range 1 perpendicularity u = 0.05 + 0.003 a mm = 0.086 mm at a = 12 mm, "
                     "and shop practice ±0.05-0.1 mm (Norton, Cam Design and Manufacturing Handbook, ch. on cam "
                     "manufacturing); Ra 6.3 µm, ISO 9013 Rz5 range 2-3 at 10 mm; " + _SPECTRUM_NOTE),
    "wire-edm": Process("wire-edm", 0.010e-3, 0.8e-6, 1.0, 64, 4.0,
                        "band: wire EDM with one skim cut, ±0.01 mm (shop practice quoted by Norton, Cam Design and "
                        "Manufacturing Handbook); Ra 0.8 µm; " + _SPECTRUM_NOTE),
    "milled": Process("milled", 0.020e-3, 1.6e-6, 1.0, 64, 3.0,
                      "band: CNC contour milling, ±0.02 mm (Norton, Cam Design and Manufacturing Handbook, cam "
                      "manufacturing: milled cams to about ±0.001 in); Ra 1.6 µm; " + _SPECTRUM_NOTE),
    "ground": Process("ground", 0.005e-3, 0.4e-6, 1.0, 64, 6.0,
                      "band: CNC cam grinding, ±0.005 mm (Norton, Cam Design and Manufacturing Handbook: ground "
                      "cams to about ±0.0002 in); Ra 0.4 µm; " + _SPECTRUM_NOTE),
}


def get_process(key) -> Process:
    """The :data:`PROCESSES` row named ``key`` (a one-line error lists the known ones)."""
    return lookup(PROCESSES, key, Process, "manufacturing process", lambda s: s.strip().lower().replace("_", "-"))


#: EN 15800:2008 (as DIN 2095:1973) permissible deviation ± of the mean coil diameter D [mm], by D [mm] and the
#: spring index w = D/d (columns w 4-8, 8-14, 14-20), for quality grades 1, 2 and 3. Rows: (D from, D to,
#: grade 1, grade 2, grade 3). Values as tabulated by Gutekunst Federn (federnshop.com, "Tension spring
#: tolerances", DIN 2097 / DIN EN 15800 table of the coil diameter) and by industrial-springs.com ("What tolerances
#: does a standard compression spring have?", DIN 2095 grade table).
COIL_DIAMETER_TOLERANCE_MM = (
    (0.63, 1.00, (0.05, 0.07, 0.10), (0.07, 0.10, 0.15), (0.10, 0.15, 0.20)),
    (1.00, 1.60, (0.05, 0.07, 0.10), (0.08, 0.10, 0.15), (0.15, 0.20, 0.30)),
    (1.60, 2.50, (0.07, 0.10, 0.15), (0.10, 0.15, 0.20), (0.20, 0.30, 0.40)),
    (2.50, 4.00, (0.10, 0.10, 0.15), (0.15, 0.20, 0.25), (0.30, 0.40, 0.50)),
    (4.00, 6.30, (0.10, 0.15, 0.20), (0.20, 0.25, 0.30), (0.40, 0.50, 0.60)),
    (6.30, 10.0, (0.15, 0.15, 0.20), (0.25, 0.30, 0.35), (0.50, 0.60, 0.70)),
    (10.0, 16.0, (0.15, 0.20, 0.25), (0.30, 0.35, 0.40), (0.60, 0.70, 0.80)),
    (16.0, 25.0, (0.20, 0.25, 0.30), (0.35, 0.45, 0.50), (0.70, 0.90, 1.00)),
    (25.0, 31.5, (0.25, 0.30, 0.35), (0.40, 0.50, 0.60), (0.80, 1.00, 1.20)),
    (31.5, 40.0, (0.25, 0.30, 0.40), (0.50, 0.60, 0.80), (1.00, 1.20, 1.50)),
    (40.0, 50.0, (0.30, 0.40, 0.50), (0.60, 0.80, 1.00), (1.20, 1.50, 2.00)),
    (50.0, 63.0, (0.35, 0.50, 0.60), (0.70, 0.90, 1.10), (1.50, 1.80, 2.30)),
)


def coil_diameter_tolerance(mean_diameter_m, wire_diameter_m, grade: int) -> float:
    """EN 15800 permissible deviation ± of the mean coil diameter [m].

    Parameters
    ----------
    mean_diameter_m, wire_diameter_m : float
        D and d [m].
    grade : int
        Quality grade 1, 2 or 3 (2 is the makers' standard).

    Returns
    -------
    float
        A_D [m] from :data:`COIL_DIAMETER_TOLERANCE_MM`.

    Notes
    -----
    A spring index below 4 (outside the table, and below EN 13906-1's
    recommended range) takes the w 4–8 column; D outside 0.63–63 mm raises.
    """
    D = 1e3 * float(mean_diameter_m)
    w = float(mean_diameter_m) / float(wire_diameter_m)
    if grade not in (1, 2, 3):
        raise ValueError(f"EN 15800 quality grade must be 1, 2 or 3, got {grade!r}")
    col = 0 if w <= 8.0 else (1 if w <= 14.0 else 2)
    for lo, hi, *grades in COIL_DIAMETER_TOLERANCE_MM:
        if lo <= D <= hi:
            return 1e-3 * grades[grade - 1][col]
    raise ValueError(f"mean coil diameter {D:g} mm is outside EN 15800's table (0.63-63 mm)")


def profile_error_sigma(band_m, spectrum_exponent, max_harmonic):
    r"""σ of the cosine and sine coefficients of each harmonic of the profile error [m].

    Parameters
    ----------
    band_m : float
        Profile tolerance ± [m], taken as 3 × the error's RMS.
    spectrum_exponent : float
        p of σ_n ∝ n^−p [-].
    max_harmonic : int
        Highest harmonic N [-].

    Returns
    -------
    ndarray, shape (N,)
        σ_n for n = 1..N [m].

    Notes
    -----
    With e(φ) = Σ a_n cos nφ + b_n sin nφ and a_n, b_n ~ N(0, σ_n²), the
    mean square of e over a turn has expectation Σ σ_n². Setting it to
    (band/3)² fixes the scale:

    .. math:: σ_n = \frac{\text{band}}{3}\,\frac{n^{-p}}{\sqrt{\sum_{m=1}^{N} m^{-2p}}}
    """
    n = np.arange(1, int(max_harmonic) + 1, dtype=float)
    shape = n ** (-float(spectrum_exponent))
    return float(band_m) / 3.0 * shape / math.sqrt(float(np.sum(shape**2)))


def draw_band(rng, band, distribution: str, size):
    """Seeded deviations within ± ``band``.

    Parameters
    ----------
    rng : numpy.random.Generator
    band : float
        Half-width of the tolerance (any unit; the draws carry it).
    distribution : str
        ``"normal"``: normal with σ = band/3, truncated at ± band (redrawn);
        ``"uniform"``: uniform over ± band.
    size : int

    Returns
    -------
    ndarray, shape (size,)
    """
    if distribution == "uniform":
        return rng.uniform(-band, band, size)
    if distribution != "normal":
        raise ValueError(f"distribution must be one of {DISTRIBUTIONS}, got {distribution!r}")
    z = rng.standard_normal(size)
    bad = np.abs(z) > 3.0
    while np.any(bad):
        z[bad] = rng.standard_normal(int(bad.sum()))
        bad = np.abs(z) > 3.0
    return band / 3.0 * z


def wilson_interval(passes: int, n: int, confidence: float = 0.95):
    r"""Wilson score interval of a binomial proportion [-].

    Parameters
    ----------
    passes, n : int
        Successes and trials.
    confidence : float
        Two-sided level (0.95 uses z = 1.95996).

    Returns
    -------
    (low, high) : tuple of float

    Notes
    -----
    .. math:: \frac{\hat p + z^2/2n \pm z\sqrt{\hat p(1-\hat p)/n + z^2/4n^2}}{1 + z^2/n}

    Wilson, E. B., "Probable inference, the law of succession, and statistical
    inference", J. Am. Stat. Assoc. 22 (1927) 209–212. Unlike the normal
    interval it stays inside [0, 1] and is not empty at p̂ = 1.
    """
    if n <= 0:
        return (0.0, 1.0)
    z = NormalDist().inv_cdf(0.5 + 0.5 * confidence)
    p = passes / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    # the interval holds p̂ (to rounding: p̂ = 1 gives mid + half = 1 − 1e-16)
    return (max(0.0, min(p, mid - half)), min(1.0, max(p, mid + half)))
