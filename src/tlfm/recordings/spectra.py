r"""A channel's power spectrum: where a run's closed loop rings, mode by mode.

A replay's overlay shows how far each channel is from the rig's; its
spectrum shows which of the arm's modes the channel carries.  A mode that
the model has and the rig has not, or one that the rig's link carries from
the other link and the model's does not, shows as a peak on one side only.

`spectrum` is Welch's average of Hann-windowed periodograms
(`scipy.signal.welch`, segments overlapping by half, each segment's mean
removed), one-sided, in the channel's unit squared per hertz, so that its
integral over frequency is the channel's variance.  Its ``resolution``
[Hz] sets the segment: the shortest power of two of samples that spans
``1 / resolution`` seconds.  A peak is read to within a bin,
``Spectrum.resolution``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_real
from .recording import Recording

__all__ = ["Spectrum", "spectrum", "SPECTRUM_RESOLUTION"]

#: The default frequency resolution [Hz]: a fifth of the gap between the
#: rigs' link-2 mode (5.5 Hz) and its neighbours' beats in closed loop.
SPECTRUM_RESOLUTION = 0.25


@dataclass(frozen=True)
class Spectrum:
    """One channel's one-sided power spectral density (see `spectrum`).

    Parameters
    ----------
    frequency : ndarray
        Frequencies [Hz], from 0 to the Nyquist frequency, evenly spaced.
    density : ndarray
        Power spectral density at each [unit^2 / Hz].
    channel : str
        The channel it is of.

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.recordings import Recording, spectrum
    >>> t = np.arange(0, 20, 0.002)
    >>> s = spectrum(Recording(t, {"gauge[0]": 0.01 * np.sin(2 * np.pi * 5.5 * t)}),
    ...              "gauge[0]")
    >>> abs(s.peak((3.0, 10.0)) - 5.5) <= s.resolution
    True
    """

    frequency: np.ndarray
    density: np.ndarray
    channel: str

    @property
    def resolution(self):
        """The spacing of the frequencies [Hz]."""
        return float(self.frequency[1] - self.frequency[0])

    def _band(self, band):
        lo, hi = band
        check_real("band[0]", lo, nonnegative=True)
        check_real("band[1]", hi, positive=True)
        if not lo < hi:
            raise ValueError(f"band must be ascending, got {band!r}")
        inside = (self.frequency >= lo) & (self.frequency <= hi)
        if not inside.any():
            raise ValueError(f"band={band!r} holds none of the spectrum's frequencies "
                             f"(0 to {self.frequency[-1]:g} Hz every "
                             f"{self.resolution:g} Hz)")
        return inside

    def peak(self, band):
        """The frequency of the largest density in ``band`` [Hz].

        Parameters
        ----------
        band : pair of float
            ``(low, high)`` [Hz], both included.

        Returns
        -------
        float

        Raises
        ------
        ValueError
            If the band is not ascending or holds no frequency of the spectrum.
        """
        inside = self._band(band)
        return float(self.frequency[inside][np.argmax(self.density[inside])])

    def at(self, frequency):
        """The density at the spectrum's frequency nearest ``frequency``.

        Parameters
        ----------
        frequency : float
            [Hz], within the spectrum's range.

        Returns
        -------
        float
            [unit^2 / Hz].
        """
        check_real("frequency", frequency, nonnegative=True)
        if frequency > self.frequency[-1] + 0.5 * self.resolution:
            raise ValueError(f"frequency={frequency!r} is above the spectrum's "
                             f"{self.frequency[-1]:g} Hz")
        return float(self.density[int(np.argmin(np.abs(self.frequency - frequency)))])

    def power(self, band):
        """The channel's variance in ``band``: the density's integral [unit^2].

        Parameters
        ----------
        band : pair of float
            ``(low, high)`` [Hz], both included.

        Returns
        -------
        float
        """
        inside = self._band(band)
        return float(np.sum(self.density[inside]) * self.resolution)


def spectrum(recording, channel, *, resolution=SPECTRUM_RESOLUTION):
    """The power spectral density of one channel of a recording (Welch).

    Parameters
    ----------
    recording : Recording
        Uniformly sampled (`Recording.uniform`).
    channel : str
        One of its channels.
    resolution : float, default `SPECTRUM_RESOLUTION`
        The finest frequency spacing wanted [Hz]: each segment spans at
        least ``1 / resolution`` seconds (the spectrum's own spacing,
        `Spectrum.resolution`, is at most this).

    Returns
    -------
    Spectrum

    Raises
    ------
    TypeError
        If ``recording`` is not a `Recording`.
    KeyError
        If the recording has no such channel.
    ValueError
        If ``resolution`` is not positive, the recording is shorter than two
        segments, or its sampling is not uniform.

    Examples
    --------
    On Quanser's 2011 run, link 1's gauge carries link 2's mode: above link
    1's own ringing, both gauges peak in the same bin.

    >>> import tlfm
    >>> rec = tlfm.recordings.quanser_2011_full_state()
    >>> g1, g2 = (tlfm.recordings.spectrum(rec, c) for c in ("gauge[0]", "gauge[1]"))
    >>> round(g1.peak((4.0, 20.0)), 1), round(g2.peak((4.0, 20.0)), 1)
    (5.6, 5.6)
    """
    from scipy.signal import welch

    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got {type(recording).__name__}")
    check_real("resolution", resolution, positive=True)
    y = recording[channel]
    if not recording.uniform:
        raise ValueError(f"recording {recording.name!r} is not uniformly sampled: a "
                         "spectrum needs it (resample it first)")
    segment = 2 ** math.ceil(math.log2(1.0 / (resolution * recording.dt)))
    if 2 * segment > y.size:
        raise ValueError(f"resolution={resolution!r} Hz needs two segments of "
                         f"{segment} samples; recording {recording.name!r} has "
                         f"{y.size}")
    frequency, density = welch(y, fs=1.0 / recording.dt, window="hann", nperseg=segment,
                               noverlap=segment // 2, detrend="constant")
    return Spectrum(frequency, density, channel)
