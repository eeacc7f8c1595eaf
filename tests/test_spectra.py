"""tlfm.recordings.spectrum against closed forms: a sum of sines.

A sine of amplitude A carries the variance A^2 / 2, all at its frequency
(Parseval): the spectrum's peak must sit within a bin of it and its power
in a band about it must be A^2 / 2, to the Hann window's leakage beyond the
band (a few bins hold all but a fraction 1e-3 of it).  A constant offset
is no frequency but 0 Hz, which each segment's mean removes.
"""

import math
import warnings

import numpy as np
import pytest

from tlfm.recordings import NonUniformSamplingWarning, Recording, spectrum

DT = 0.002
T = np.arange(0, 40, DT)
#: Two of the rig's modes (link 2's, and the model's link-1 rocking mode).
SINES = ((5.5, 0.01), (9.6, 0.003))


def _sines(offset=0.0):
    y = offset + sum(a * np.sin(2 * np.pi * f * T + 0.3) for f, a in SINES)
    return Recording(T, {"gauge[0]": y})


def test_each_sine_peaks_within_a_bin_and_carries_its_variance():
    s = spectrum(_sines(), "gauge[0]")
    for f, a in SINES:
        assert abs(s.peak((f - 1.5, f + 1.5)) - f) <= s.resolution
        # Parseval: the band's power is the sine's variance, to the window's
        # leakage beyond +-1.5 Hz (six bins) and the other sine's below it.
        assert s.power((f - 1.5, f + 1.5)) == pytest.approx(a * a / 2, rel=0.01)
    total = sum(a * a / 2 for _, a in SINES)
    assert s.power((0.0, 250.0)) == pytest.approx(total, rel=0.01)


def test_the_offset_is_removed_not_spread():
    with_offset = spectrum(_sines(offset=0.5), "gauge[0]")
    without = spectrum(_sines(), "gauge[0]")
    # 0.5^2 = 0.25 of variance at 0 Hz, if the mean were not removed: the
    # sines' variance is 5e-5.
    assert with_offset.power((0.0, 1.0)) < 1e-3 * 0.25
    np.testing.assert_allclose(with_offset.density, without.density,
                               rtol=1e-6, atol=1e-6 * without.density.max())


def test_the_resolution_sets_the_segment():
    for wanted in (0.1, 0.25, 1.0):
        s = spectrum(_sines(), "gauge[0]", resolution=wanted)
        assert wanted / 2 < s.resolution <= wanted
        assert s.frequency[-1] == pytest.approx(0.5 / DT)


def test_density_at_reads_the_nearest_bin():
    s = spectrum(_sines(), "gauge[0]")
    k = int(np.argmax(s.density))
    assert s.at(s.frequency[k] + 0.4 * s.resolution) == s.density[k]
    with pytest.raises(ValueError, match="frequency=300"):
        s.at(300.0)


@pytest.mark.parametrize("resolution", [0.0, -1.0, math.nan])
def test_a_bad_resolution_is_refused(resolution):
    with pytest.raises(ValueError, match="resolution"):
        spectrum(_sines(), "gauge[0]", resolution=resolution)


def test_a_recording_too_short_for_the_resolution_is_refused():
    short = Recording(T[:500], {"gauge[0]": np.zeros(500)})
    with pytest.raises(ValueError, match=r"resolution=0\.25 Hz needs two segments of 2048"):
        spectrum(short, "gauge[0]")


def test_bad_arguments_are_refused():
    s = spectrum(_sines(), "gauge[0]")
    with pytest.raises(ValueError, match="band must be ascending"):
        s.peak((6.0, 5.0))
    with pytest.raises(ValueError, match="holds none"):
        s.power((251.0, 260.0))
    with pytest.raises(KeyError, match="'gauge\\[1\\]' is not a channel"):
        spectrum(_sines(), "gauge[1]")
    with pytest.raises(TypeError, match="recording must be a Recording"):
        spectrum({"gauge[0]": np.zeros(3)}, "gauge[0]")


def test_a_recording_not_uniformly_sampled_is_refused():
    t = T + 0.02 * DT * np.sin(np.arange(T.size))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NonUniformSamplingWarning)
        jittered = Recording(t, {"gauge[0]": np.zeros(T.size)})
    with pytest.raises(ValueError, match="not uniformly sampled"):
        spectrum(jittered, "gauge[0]")
