r"""Measured runs of the real rig: load, save, and the runs bundled with tlfm.

A `Recording` is one run in SI units: its time [s], sample time `dt`, and
the channels present, named as the package's signals are
(``name[i]``, ``i`` the stage):

=====================  ======  ==========================================
channel                unit    what it is
=====================  ======  ==========================================
``theta_ref[i]``       rad     reference of joint ``i``
``theta[i]``           rad     hub angle (encoder)
``gauge[i]``           rad     what the strain gauge at the root of link
                               ``i`` reads, calibrated as a deflection
                               angle, as the controller receives it
                               (Quanser's rig: 0 until the gauge is
                               switched on, its bias removed after)
``gauge_filtered[i]``  rad     that reading through the rig's 2 Hz gauge
                               filter, as Quanser's scopes record it
``dtheta[i]``          rad/s   hub rate as the rig estimated it
``dgauge[i]``          rad/s   gauge rate as the rig estimated it
``i_cmd[i]``           A       motor current commanded (after the
                               controller's current limit)
``i_m[i]``             A       motor current measured
=====================  ======  ==========================================

``rec.channels`` lists them in that order (`CHANNELS`); ``rec.locked``
the stages held during the run; ``rec.gauge_on`` when each gauge starts
reading (a gauge that reads exactly 0 from the first sample on is off
until its first non-zero sample); ``rec.moves()`` the changes of the
references.

The gauge readings
------------------
Quanser's controller passes each gauge reading :math:`g` through a 2 Hz
low-pass, its "Filter3" (:math:`\omega_a^2 / (s^2 + 2\zeta_f\omega_a s +
\omega_a^2)`, :math:`\omega_a = 2\pi\cdot 2` rad/s, :math:`\zeta_f = 0.9`,
forward Euler at the 2 ms step; see `tlfm.controllers.quanser`), uses the
output as the gauge, and records that output, not the reading.  The
readers keep the recorded channel as ``gauge_filtered[i]`` and recover
the reading ``gauge[i]`` from it by inverting that filter exactly
(`tlfm.controllers.quanser_gauge_reading`): the readings so found lie on
the data-acquisition card's lattice (calibration x 20 V / 2^14 in 2011,
/ 2^16 in 2026), which a wrong filter would not give.  A reading shows
in the filter's output two samples later, so the last two readings cannot
be recovered: every channel of a recording read from the rigs' MAT files
ends two samples before the file does.

Reading
-------
`load` reads Quanser's ``data_<prefix>_<ch>.mat`` sets (a folder or any
one of its files; columns time [s], reference, measurement; degrees and
amperes), the 2026 unit's ``lqr_full_state.mat`` and
``lqg_step_<amp>deg_run<k>.mat`` files, and the package's own NPZ and CSV
files.  Every variable used is checked before anything is converted; a
missing channel, a wrong shape, unequal lengths, a time that does not
increase, a non-finite value, an unknown channel, unit, extension or
content is refused with a ValueError (or TypeError) that names the file
and the field.

Sample time
-----------
``dt = (t[-1] - t[0]) / (n - 1)``.  Sampling is uniform if every step is
within `UNIFORM_TOLERANCE` (1e-6) of ``dt``, relative (a fixed-rate
clock's stamps are off by a few ulps, 1e-14 s at 100 s); steps off by more,
up to `JITTER_LIMIT` (10 %), are accepted with a
`NonUniformSamplingWarning` and ``rec.uniform`` False; a larger step (a
gap, a change of rate) is refused.  The bundled runs are at 500 Hz.

The package's own format
------------------------
`Recording.save` writes ``.npz`` or ``.csv`` atomically (a temporary file
in the same folder, then `os.replace`), and `load` reads them back
exactly.

* CSV: line 1 ``# tlfm-recording 1``; line 2 ``#`` and a JSON object
  ``{"format", "source", "notes", "locked", "units"}``; line 3 the column
  names with their units, ``time [s],theta[0] [rad],...``; then one row per
  sample, each number written as the shortest decimal that reads back to
  the same double.
* NPZ: an array ``time``, one array per channel under its name, and
  ``__meta__``, the same JSON as a string.

Units in either must be those of the table above (a file in degrees is
refused, not converted).

Bundled runs
------------
Measurements of two physical Quanser 2DSFL units travel with the package
(`DATA_FOLDER`, with their MIT ``LICENSE``, from the repository
basta/quanser-2-dof-serial-flexible-link); `available` lists them:
`quanser_2011_full_state`, `unit_2026_full_state`, `unit_2026_lqg_step`,
`unit_2026_lqg_sequence`.  `unit_2026_controllers` reads the 2026 unit's
``controllers.mat`` (LQG, H-infinity, MPC) as arrays, and
`unit_2026_controller` builds its LQG or H-infinity law as it ran on the
rig (the law the ``lqg_stage1`` runs ran, with Quanser's LQR on stage 2).

Replaying and fitting
---------------------
`replay` runs a recording's loop on the model, `replay_lumped` on Quanser's
lumped model, `identify` fits the model's parameters to recordings,
`spectrum` reads which modes a channel carries (measured or replayed), and
`repeats` how alike a channel is through like moves (what of it a
deterministic model can replay), and `excess_by_direction` what a model
lacks of a channel in the moves each way and in the holds.

Examples
--------
>>> import tlfm
>>> rec = tlfm.recordings.quanser_2011_full_state()
>>> rec.channels[:8]
('theta_ref[0]', 'theta_ref[1]', 'theta[0]', 'theta[1]', 'gauge[0]', 'gauge[1]', 'gauge_filtered[0]', 'gauge_filtered[1]')
>>> rec.gauge_on
(1.0, 0.2)
"""

from ._checks import (CHANNELS, JITTER_LIMIT, UNIFORM_TOLERANCE, UNITS,
                      NonUniformSamplingWarning)
from .catalogue import (DATA_FOLDER, LQG_SEQUENCE, available, quanser_2011_full_state,
                        unit_2026_full_state, unit_2026_lqg_sequence, unit_2026_lqg_step)
from .controllers import (UNIT_2026_LAWS, RigControllers, unit_2026_controller,
                          unit_2026_controllers)
from .files import load
from .recording import FORMAT, Move, Recording
from .identification import (DEFAULT_BOUNDS, DEFAULT_FREE, FIT_CHANNELS, Identification,
                       identify)
from .replays import (SETTLE_AFTER, Replay, ReplayMetrics, hold_bands, replay,
                      replay_lumped, replay_metrics)
from .repetition import LIKE_TOLERANCE, Repeat, repeats
from .directions import DirectionExcess, excess_by_direction
from .spectra import SPECTRUM_RESOLUTION, Spectrum, spectrum

__all__ = [
    "Recording",
    "Move",
    "load",
    "available",
    "quanser_2011_full_state",
    "unit_2026_full_state",
    "unit_2026_lqg_step",
    "unit_2026_lqg_sequence",
    "unit_2026_controllers",
    "RigControllers",
    "unit_2026_controller",
    "UNIT_2026_LAWS",
    "NonUniformSamplingWarning",
    "CHANNELS",
    "UNITS",
    "FORMAT",
    "UNIFORM_TOLERANCE",
    "JITTER_LIMIT",
    "DATA_FOLDER",
    "LQG_SEQUENCE",
    "replay",
    "Replay",
    "ReplayMetrics",
    "replay_metrics",
    "replay_lumped",
    "SETTLE_AFTER",
    "hold_bands",
    "spectrum",
    "Spectrum",
    "SPECTRUM_RESOLUTION",
    "repeats",
    "Repeat",
    "LIKE_TOLERANCE",
    "excess_by_direction",
    "DirectionExcess",
    "identify",
    "Identification",
    "DEFAULT_FREE",
    "DEFAULT_BOUNDS",
    "FIT_CHANNELS",
]
