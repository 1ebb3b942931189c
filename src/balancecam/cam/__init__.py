"""Plate-cam geometry for a translating roller follower, its lift laws and periodic smoothing.

The package's public API; each name lives in the module of its topic:

* :mod:`balancecam.cam.geometry` — angle conventions (:func:`cam_angle`,
  :func:`crank_angle`), the pitch curve, pressure angle, curvature, cam
  surface and undercut margin, and :func:`profile_check` (every geometric
  constraint value of a sampled lift law). Its docstring states the
  conventions (cam frame, lift, offset, signs; ``docs/cam.md``).
* :mod:`balancecam.cam.lift` — the periodic C2 lift laws
  :class:`PeriodicSpline` and :class:`FourierSeries` (linear in their
  parameters) and the numeric :class:`PeriodicLift`.
* :mod:`balancecam.cam.smoothing` — continuous box/Gaussian smoothing of one
  period of samples, MATLAB's ``movmean`` and its continuous-window form,
  periodic resampling.

Every function the NLP uses also accepts CasADi SX/MX through
:func:`balancecam._backend.ops`. The thesis' cam construction (Eq. 102-111),
built from these, is :mod:`balancecam.construction`.
"""

from .geometry import (cam_angle, cam_surface, crank_angle, pitch_curvature, pitch_curvature_radius, pitch_point,
                       pitch_radius, pitch_tangent, pressure_angle, profile_check, surface_curvature_radius,
                       undercut_margin)
from .lift import FourierSeries, PeriodicLift, PeriodicSpline
from .smoothing import (MOVING_AVERAGE_ENDPOINTS, SMOOTHING_KINDS, equivalent_points, moving_average,
                        moving_average_factor, moving_average_matrix, resample_periodic, smooth_moving_average,
                        smooth_periodic, smoothing_factor, smoothing_matrix)

__all__ = [
    # geometry
    "cam_angle", "crank_angle", "pitch_point", "pitch_radius", "pitch_tangent", "pressure_angle", "pitch_curvature",
    "pitch_curvature_radius", "surface_curvature_radius", "undercut_margin", "cam_surface", "profile_check",
    # lift laws
    "PeriodicSpline", "FourierSeries", "PeriodicLift",
    # smoothing
    "SMOOTHING_KINDS", "smoothing_factor", "smoothing_matrix", "smooth_periodic", "equivalent_points",
    "MOVING_AVERAGE_ENDPOINTS", "moving_average_matrix", "moving_average", "moving_average_factor",
    "smooth_moving_average", "resample_periodic",
]
