"""Ringing read mode by mode: band-passed free decays of a two-mode signal.

Against a synthetic signal of two damped modes of known frequencies and
damping ratios (link 1's ~1.9 Hz and link 2's ~5.6 Hz, as the rig's
gauge 2 sees them), with bounds from the band-pass itself: its transient
(the slowest pole's decay, solved here from the filter's poles) and its
stop band's leakage of the other mode (its gain, from `scipy.signal`).
"""

import numpy as np
import pytest
from scipy.signal import butter, sos2zpk, sosfreqz

import tlfm
from tlfm.analysis.ringing import BAND_ORDER, modal_decays, ringing_bands, zero_phase

DT = 0.002
T = np.arange(0, 12, DT)
MODES = ((1.9, 0.02, 1.0, 0.3), (5.6, 0.03, 0.6, -1.0))   # f_n, zeta, amplitude, phase


def _mode(f, zeta, amplitude, phase):
    wn = 2 * np.pi * f
    wd = wn * np.sqrt(1 - zeta ** 2)
    return amplitude * np.exp(-zeta * wn * T) * np.cos(wd * T + phase), wd / (2 * np.pi)


def _filter(band):
    nyquist = 0.5 / DT
    return butter(BAND_ORDER, [band[0] / nyquist, band[1] / nyquist], btype="bandpass",
                  output="sos")


def test_bands_part_the_intervals_with_margins():
    bands = ringing_bands([1.8, 4.1, 9.8], [3.3, 6.9, 10.7])
    np.testing.assert_allclose(bands, [[0.9, np.sqrt(3.3 * 4.1)],
                                       [np.sqrt(3.3 * 4.1), np.sqrt(6.9 * 9.8)],
                                       [np.sqrt(6.9 * 9.8), 21.4]], rtol=1e-15)
    with pytest.raises(ValueError, match="apart"):
        ringing_bands([1.8, 3.0], [3.3, 6.9])


def test_two_modes_read_apart_match_their_frequencies_and_dampings():
    """Each band's reading is its mode's: frequency and damping within what
    the band-pass's transient at the window's start and its leakage of the
    other mode at the last extremum used leave of them, spread over the N
    cycles read (the frequency, a line through the extrema's times, by
    eps / (pi N); the decrement, by eps / N of delta = 2 pi zeta).  The
    single reading of the mixed signal (`free_decay`) misses link 2's mode."""
    (y1, fd1), (y2, fd2) = (_mode(*m) for m in MODES)
    bands = ringing_bands([1.8, 4.1, 9.8], [3.3, 6.9, 10.7])[:2]
    start = 3.0
    decays = modal_decays(T, y1 + y2, bands, start=start, stop=9.0)
    for k, (decay, fd, (f, zeta, amplitude, _)) in enumerate(
            zip(decays, (fd1, fd2), MODES)):
        assert decay is not None
        sos = _filter(bands[k])
        poles = np.log(sos2zpk(sos)[1]) / DT
        slowest = -poles.real.max()
        sigma = zeta * 2 * np.pi * f
        transient = np.exp(-(slowest - sigma) * start)
        other = MODES[1 - k]
        f_other = other[0] * np.sqrt(1 - other[1] ** 2)
        gain = np.abs(sosfreqz(sos, worN=[fd, f_other], fs=1 / DT)[1]) ** 2
        t_end = decay.times[-1]
        leak = (other[2] * gain[1] * np.exp(-other[1] * 2 * np.pi * other[0] * t_end)
                / (amplitude * gain[0] * np.exp(-sigma * t_end)))
        eps = transient + leak
        n = decay.cycles
        assert abs(decay.frequency / fd - 1) <= eps / (np.pi * n)
        assert abs(decay.log_decrement - 2 * np.pi * zeta / np.sqrt(1 - zeta ** 2)) \
            <= eps / n
    # Read at once, the mixed signal gives at most one of them.
    mixed = tlfm.free_decay(T[T >= start], (y1 + y2)[T >= start])
    assert abs(mixed.frequency / fd2 - 1) > 0.1


def test_a_band_without_its_mode_reads_none():
    """Only link 1's mode rings: link 2's band holds its leakage alone, at
    1.9 Hz, outside the band: not read as a mode."""
    y1, fd1 = _mode(*MODES[0])
    bands = ringing_bands([1.8, 4.1, 9.8], [3.3, 6.9, 10.7])[:2]
    one, two = modal_decays(T, y1, bands, start=3.0)
    assert two is None
    assert one.frequency == pytest.approx(fd1, rel=1e-3)


@pytest.mark.parametrize("kwargs, match", [
    (dict(bands=[[3.0, 1.0]]), "bands"), (dict(bands=[[1.0, 300.0]]), "bands"),
    (dict(start=11.99), "window")])
def test_bad_arguments_are_refused(kwargs, match):
    args = dict(bands=[[1.0, 3.0]])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        modal_decays(T, np.sin(T), **args)


def test_hold_bands_hold_each_mode_between_clamped_and_free_hubs():
    """The bands of the rig's model at a hold: each of the two lowest modes'
    frequencies with the hubs clamped and free (solved here, scipy's
    generalized eigenproblem of K and N) inside its band, the top band
    below the third mode."""
    from scipy.linalg import eigh
    from tlfm.analysis.modal import equilibrium_coordinates
    from tlfm.recordings import hold_bands
    model = tlfm.TLFMModel(tlfm.TLFMParameters.quanser_2dsfl(), n_modes=2)
    theta2 = 0.17
    bands = hold_bands(model)((0.3, theta2))
    N = model.mass_matrix(equilibrium_coordinates(model, theta2))
    K = model.stiffness_matrix()
    clamped = np.sqrt(eigh(K[2:, 2:], N[2:, 2:], eigvals_only=True)) / (2 * np.pi)
    w2 = eigh(K, N, eigvals_only=True)[2:]
    free = np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)
    for k in range(2):
        for f in (clamped[k], free[k]):
            assert bands[k, 0] < f < bands[k, 1]
    assert bands[1, 1] < min(clamped[2], free[2])


def _butterworth_gain(f, cutoff, dt=0.002, n=BAND_ORDER):
    # A digital Butterworth low-pass (bilinear, prewarped at its edge) has
    # |H|^2 = 1 / (1 + (tan(pi f dt) / tan(pi fc dt))^(2n)); forward and
    # backward, that is the signal's gain.
    return 1 / (1 + (np.tan(np.pi * f * dt) / np.tan(np.pi * cutoff * dt)) ** (2 * n))


@pytest.mark.parametrize("band, f, gain", [
    ((0.0, 10.0), 10.0, 0.5),
    ((0.0, 10.0), 20.0, _butterworth_gain(20.0, 10.0)),
    ((0.0, 10.0), 1.0, _butterworth_gain(1.0, 10.0)),
    ((25.0, 50.0), 25.0, 0.5),      # a band-pass's edges, half power each pass
    ((25.0, 50.0), 50.0, 0.5),
])
def test_zero_phase_passes_a_sinusoid_at_the_butterworth_gain_and_in_phase(band, f, gain):
    t = np.arange(0, 20, 0.002)
    y = np.cos(2 * np.pi * f * t + 0.3)
    out = zero_phase(y, 0.002, band)
    middle = slice(t.size // 4, 3 * t.size // 4)     # away from the ends' transients
    # in phase: the output is the input scaled, nothing of the quadrature left
    quadrature = np.sin(2 * np.pi * f * t + 0.3)
    scale = np.dot(out[middle], y[middle]) / np.dot(y[middle], y[middle])
    leak = np.dot(out[middle], quadrature[middle]) / np.dot(y[middle], y[middle])
    assert scale == pytest.approx(gain, rel=1e-3, abs=1e-6)
    assert abs(leak) < 1e-3 * max(gain, 1e-3)


@pytest.mark.parametrize("kwargs, match", [
    ({"band": (5.0, 3.0)}, "band must lie"),
    ({"band": (-1.0, 3.0)}, "band must lie"),
    ({"band": (1.0, 250.0)}, "band must lie"),
    ({"band": [[1.0, 2.0]]}, "one pair"),
    ({"dt": 0.0}, "dt must be positive"),
    ({"y": np.zeros(10)}, "at least 64 samples"),
    ({"y": np.zeros((100, 2))}, "1-D"),
])
def test_zero_phase_refuses_a_bad_argument_by_name(kwargs, match):
    args = {"y": np.zeros(1000), "dt": 0.002, "band": (1.0, 3.0)} | kwargs
    with pytest.raises(ValueError, match=match):
        zero_phase(args["y"], args["dt"], args["band"])
