"""From trigger-wheel oscilloscope records to crank speed ω(θ) and torque T(θ).

The thesis' experimental path (§3.4.1–3.4.2): a 36-tooth trigger wheel read by a
VR or LDR sensor, recorded by an oscilloscope; the speed is the tooth pitch over
the time between zero crossings "both in the descending and ascending
directions"; ten runs are averaged; the torque is the known inertia times the
angular acceleration (T = I dω/dt, thesis Eq. 22/24 with the net torque).

The chain, one module per stage, one function per step:

1. :mod:`.scope` — :func:`read_scope_csv`: oscilloscope CSV exports (plain,
   Keysight/Agilent InfiniiVision, Tektronix, Rigol), one or more channels;
   :func:`check_record` — uniform sampling, no NaN/clipped samples.
2. :mod:`.crossings` — :func:`schmitt_crossings`: rising and falling zero
   crossings with hysteresis and sub-sample linear interpolation.
3. :mod:`.teeth` — :func:`tooth_edges`: tooth angles of the crossings
   (missing-tooth gap, primary/secondary edge sequence, tooth-count checks);
   :func:`edge_speeds` — speed samples (pitch / interval) at interval
   mid-angles; :func:`speed_noise_std` — their noise.
4. :mod:`.phase` — :func:`cycle_shift`: four-stroke cycle phase (reference
   channel, :func:`reference_pulses`; trigger; or speed signature).
5. :mod:`.profiles` — :func:`run_profile`: resample one record on a uniform
   cycle grid and average its passes; :func:`average_runs` — mean and std over
   runs; :func:`speed_statistics` — the thesis' speed figures.
6. :mod:`.torque` — :func:`torque_from_speed`: periodic smoothing
   (:func:`periodic_moving_average`) + periodic central differences of ½Iω²;
   :func:`torque_noise_std` — its noise.

:mod:`.chain` runs them: :func:`process_record` one record, :func:`measure` the
whole chain on several files. Each stage imports only the stages before it.
"""

from .chain import MeasureResult, measure, process_record
from .crossings import schmitt_crossings
from .phase import CYCLE_DEG, CYCLE_PHASE_METHODS, cycle_shift, reference_pulses
from .profiles import RunProfile, average_runs, run_profile, speed_statistics
from .scope import SCOPE_FORMATS, ScopeRecord, check_record, normalise_channel_name, read_scope_csv
from .teeth import ToothEdges, edge_speeds, speed_noise_std, tooth_edges
from .torque import periodic_moving_average, torque_from_speed, torque_noise_std

__all__ = [
    "SCOPE_FORMATS", "ScopeRecord", "normalise_channel_name", "read_scope_csv", "check_record",
    "schmitt_crossings",
    "ToothEdges", "tooth_edges", "edge_speeds", "speed_noise_std",
    "CYCLE_DEG", "CYCLE_PHASE_METHODS", "reference_pulses", "cycle_shift",
    "RunProfile", "run_profile", "average_runs", "speed_statistics",
    "periodic_moving_average", "torque_from_speed", "torque_noise_std",
    "MeasureResult", "process_record", "measure",
]
