r"""A drive's frequency response, read from a run with its loop closed.

While a joint slides, its drive's current and its hub's angle obey the
arm's equations whatever loop closes around them.  At a frequency where
both carry power, the ratio of their cross spectrum to the current's
spectrum, :math:`H_1(f) = S_{i\theta}(f) / S_{ii}(f)` [rad/A], estimates
the arm's response from the current to the hub there, and the coherence
:math:`\gamma^2 = |S_{i\theta}|^2 / (S_{ii} S_{\theta\theta})` how much of
the hub's motion there the current explains.  A torque the current does not
carry (friction's roughness, the other joint's reaction) lowers the
coherence; only a part of it correlated with the current biases the
estimate, which a coherence near 1 rules out.

`DriveResponse.dynamic_inertia` reads the response as the inertia the
motor turns against, :math:`K_{tg} / (\omega^2 |H_1|)` [kg m^2].  For a
rigid inertia :math:`J` with viscous damping :math:`B` that is
:math:`\sqrt{J^2 + (B/\omega)^2}`; for a drive whose load sits beyond a
compliance, it is the whole load's inertia well below the compliance's
resonance and falls towards the rotor's above it.  Compared with a model's
(e.g. ``1 / (omega^2 |G|)`` of `tlfm.transfer_pair`'s collocated
:math:`G = \theta_i / \tau_i`), it says whether the model's drive carries
at that frequency what the rig's does.

`drive_response` pools Welch's Hann-windowed segments (half overlapping,
each segment's linear trend removed) over the spans given, the drive's own
stage's moves by default: in the holds the joint sticks, and the response
there is that of a joint held by its friction.  It reads the hub's second
difference :math:`\theta_{k+1} - 2\theta_k + \theta_{k-1}` (its
acceleration), not its angle, and divides by that difference's exact
response, :math:`-4\sin^2(\pi f\,\Delta t)`: the angle remembers every
current before a segment (a move's speed, ramping through the segment),
which the window cannot see and which biases the ratio by some 10 % on a
move at the rigs' speeds; the acceleration's memory is the joint's
damping time, short against a segment.  `DriveResponse.stderr` is the
estimate's relative random error, :math:`\sqrt{(1 - \gamma^2) / (2 n
\gamma^2)}` for ``n`` segments (Bendat & Piersol, *Random Data*, 4th ed.,
eq. 9.90; the overlap makes it somewhat optimistic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_real
from .recording import Recording

__all__ = ["DriveResponse", "drive_response", "DRIVE_RESPONSE_RESOLUTION"]

#: The default frequency resolution [Hz] of `drive_response`: a stage's
#: move lasts 0.5-2 s on the rigs, which then holds four to sixteen
#: segments of 1/8 s.
DRIVE_RESPONSE_RESOLUTION = 8.0


@dataclass(frozen=True)
class DriveResponse:
    """A drive's response from its current to its hub angle (see `drive_response`).

    Parameters
    ----------
    frequency : ndarray
        Frequencies [Hz], from 0 to the Nyquist frequency, evenly spaced.
    response : ndarray of complex
        :math:`H_1` at each [rad/A].
    coherence : ndarray
        :math:`\\gamma^2` at each, in [0, 1].
    segments : int
        How many segments the spectra average.
    drive : int
        The drive (0 or 1).

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.recordings import DriveResponse
    >>> f = np.array([0.0, 10.0, 20.0])
    >>> r = DriveResponse(f, np.array([0j, -1e-2, -2.5e-3]), np.ones(3), 8, 0)
    >>> r.dynamic_inertia(10.0)[r.nearest(20.0)].round(3)   # 10 / (w^2 2.5e-3)
    np.float64(0.253)
    """

    frequency: np.ndarray
    response: np.ndarray
    coherence: np.ndarray
    segments: int
    drive: int

    @property
    def resolution(self):
        """The spacing of the frequencies [Hz]."""
        return float(self.frequency[1] - self.frequency[0])

    @property
    def stderr(self):
        """The relative random error of ``|response|`` at each frequency.

        :math:`\\sqrt{(1 - \\gamma^2) / (2 n \\gamma^2)}` for ``n`` segments
        (infinite where the coherence is 0).
        """
        with np.errstate(divide="ignore"):
            return np.sqrt((1.0 - self.coherence)
                           / (2.0 * self.segments * self.coherence))

    def nearest(self, frequency):
        """The index of the frequency nearest ``frequency``.

        Parameters
        ----------
        frequency : float
            [Hz], within the response's range.

        Returns
        -------
        int
        """
        check_real("frequency", frequency, nonnegative=True)
        if frequency > self.frequency[-1] + 0.5 * self.resolution:
            raise ValueError(f"frequency={frequency!r} is above the response's "
                             f"{self.frequency[-1]:g} Hz")
        return int(np.argmin(np.abs(self.frequency - frequency)))

    def dynamic_inertia(self, torque_constant):
        """The inertia the motor turns against, at each frequency [kg m^2].

        Parameters
        ----------
        torque_constant : float
            The drive's joint torque per ampere :math:`K_{tg}` [N m/A]
            (`tlfm.drives.drive_constants`).

        Returns
        -------
        ndarray
            :math:`K_{tg} / (\\omega^2 |H_1|)`; nan at 0 Hz.
        """
        check_real("torque_constant", torque_constant, positive=True)
        w2 = (2 * np.pi * self.frequency) ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            out = torque_constant / (w2 * np.abs(self.response))
        out[w2 == 0] = np.nan
        return out


def _spans(recording, drive, spans):
    """The spans to read, checked: ``[(start, stop), ...]``."""
    if spans is None:
        spans = [(m.start, m.stop) for m in recording.moves() if m.stage == drive]
        if not spans:
            raise ValueError(f"recording {recording.name!r} has no move of stage "
                             f"{drive}: give spans=")
        return spans
    t0, t1 = float(recording.time[0]), float(recording.time[-1])
    out = []
    for k, span in enumerate(spans):
        try:
            a, b = (float(x) for x in span)
        except (TypeError, ValueError):
            raise TypeError(f"spans[{k}] must be a pair of times, got {span!r}") from None
        if not (t0 <= a < b <= t1):
            raise ValueError(f"spans[{k}]={span!r} must be ascending and within the "
                             f"recording's {t0:g}-{t1:g} s")
        out.append((a, b))
    if not out:
        raise ValueError("spans must hold at least one span")
    return out


def drive_response(recording, drive, *, spans=None, resolution=DRIVE_RESPONSE_RESOLUTION):
    r"""A drive's response from its measured current to its hub angle.

    Parameters
    ----------
    recording : Recording
        Uniformly sampled, with ``i_m[drive]`` and ``theta[drive]``.
    drive : {0, 1}
        The drive.
    spans : sequence of (float, float), optional
        The stretches to read [s]; the drive's own stage's moves
        (`Recording.moves`) if None.
    resolution : float, default `DRIVE_RESPONSE_RESOLUTION`
        The finest frequency spacing wanted [Hz]: each segment spans at
        least ``1 / resolution`` seconds (a power of two of samples).  A
        span shorter than one segment adds nothing.

    Returns
    -------
    DriveResponse

    Raises
    ------
    TypeError
        If ``recording`` is not a `Recording` or a span is not a pair.
    KeyError
        If the recording lacks ``i_m[drive]`` or ``theta[drive]``.
    ValueError
        If ``drive`` is not 0 or 1, ``resolution`` is not positive, the
        sampling is not uniform, a span is not ascending within the
        recording, there is no span (no move of the stage), or no span
        holds a whole segment (and the two samples its second difference
        takes).

    Examples
    --------
    On Quanser's 2011 run, drive 1's current and hub, over stage 1's moves,
    at the line where the rig's loop rings (see :doc:`/rig_model`): the
    motor turns there as about 0.09 kg m^2 would, where the data sheet's
    drive holds 0.0635.

    >>> import tlfm
    >>> from tlfm.drives import drive_constants
    >>> rec = tlfm.recordings.quanser_2011_full_state()
    >>> r = tlfm.recordings.drive_response(rec, 0)
    >>> k = r.nearest(31.0)
    >>> ktg = drive_constants(tlfm.TLFMParameters.quanser_2dsfl().as_dict())[0][0]
    >>> bool(0.07 < r.dynamic_inertia(ktg)[k] < 0.11), bool(r.coherence[k] > 0.8)
    (True, True)
    """
    from scipy.signal import csd, welch

    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got {type(recording).__name__}")
    check_choice("drive", drive, (0, 1))
    check_real("resolution", resolution, positive=True)
    current, hub = recording[f"i_m[{drive}]"], recording[f"theta[{drive}]"]
    if not recording.uniform:
        raise ValueError(f"recording {recording.name!r} is not uniformly sampled: a "
                         "response needs it (resample it first)")
    segment = 2 ** math.ceil(math.log2(1.0 / (resolution * recording.dt)))
    step = segment // 2
    fs = 1.0 / recording.dt
    options = dict(fs=fs, window="hann", nperseg=segment, noverlap=segment - step,
                   detrend="linear")
    sii = sia = saa = 0.0
    count = 0
    for a, b in _spans(recording, drive, spans):
        inside = np.flatnonzero((recording.time >= a) & (recording.time <= b))
        if inside.size < segment + 2:
            continue
        th = hub[inside]
        i, acc = current[inside][1:-1], th[2:] - 2 * th[1:-1] + th[:-2]
        # Welch's segments in this span; weighting each span's mean spectra
        # by them pools every segment alike.
        n = 1 + (i.size - segment) // step
        frequency, pii = welch(i, **options)
        sii = sii + n * pii
        sia = sia + n * csd(i, acc, **options)[1]
        saa = saa + n * welch(acc, **options)[1]
        count += n
    if count == 0:
        raise ValueError(f"no span of recording {recording.name!r} holds a whole segment "
                         f"of {segment} samples ({segment * recording.dt:g} s): "
                         f"lower resolution={resolution!r}")
    difference = -4.0 * np.sin(np.pi * frequency * recording.dt) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        response = np.where((sii > 0) & (difference < 0), sia / sii / difference, 0j)
        coherence = np.where(sii * saa > 0, np.abs(sia) ** 2 / (sii * saa), 0.0)
    return DriveResponse(frequency, response, np.clip(coherence, 0.0, 1.0), count, drive)
