"""Disturbance and measurement-noise blocks."""

import numpy as np
import pytest

import tlfm


def test_deterministic_waveforms():
    t = np.array([0.0, 0.9, 1.0, 1.05, 1.2, 3.0])
    a = np.array([0.2, -0.1])
    np.testing.assert_allclose(tlfm.disturbance("constant", a).signal.evaluate(t),
                               np.outer(a, np.ones(6)))
    np.testing.assert_allclose(tlfm.disturbance("step", a, start=1.0).signal.evaluate(t),
                               np.outer(a, [0, 0, 1, 1, 1, 1]))
    np.testing.assert_allclose(
        tlfm.disturbance("pulse", a, start=1.0, duration=0.1).signal.evaluate(t),
        np.outer(a, [0, 0, 1, 1, 0, 0]))
    sine = tlfm.disturbance("sinusoid", a, start=1.0, frequency=2.0, phase=0.3)
    expected = np.outer(a, np.sin(2 * np.pi * 2.0 * (t - 1.0) + 0.3) * (t >= 1.0))
    np.testing.assert_allclose(sine.signal.evaluate(t), expected, atol=1e-15)
    # The block's output is the same function.
    np.testing.assert_allclose(sine.output(1.05, [], []), expected[:, 3])
    assert sine.output_labels == ["tau_d[0]", "tau_d[1]"]


def test_random_disturbance_is_seeded_band_limited_with_the_given_std():
    d = tlfm.disturbance("random", [0.05, 0.2], bandwidth=3.0, seed=7).signal
    t = np.arange(0, 400, 0.01)
    x = d.evaluate(t)
    np.testing.assert_allclose(x.std(axis=1), [0.05, 0.2], rtol=0.15)
    np.testing.assert_array_equal(x, tlfm.disturbance("random", [0.05, 0.2], bandwidth=3.0,
                                                      seed=7).signal.evaluate(t))
    other = tlfm.disturbance("random", [0.05, 0.2], bandwidth=3.0, seed=8).signal
    assert np.abs(other.evaluate(t) - x).max() > 0.01
    # No power above the bandwidth (a sum of tones below 3 Hz); a Blackman
    # window keeps the leakage of the finite record far below that.
    spectrum = np.abs(np.fft.rfft(x[1] * np.blackman(t.size))) ** 2
    freqs = np.fft.rfftfreq(t.size, 0.01)
    assert spectrum[freqs > 3.1].sum() < 1e-8 * spectrum.sum()
    assert spectrum[(freqs > 0.5) & (freqs < 2.5)].sum() > 0.5 * spectrum.sum()


def test_callable_disturbance():
    d = tlfm.disturbance(lambda t: [t, -t])
    np.testing.assert_allclose(d.signal.evaluate([1.0, 2.0]), [[1, 2], [-1, -2]])
    with pytest.raises(ValueError, match="must return 2 torques"):
        tlfm.disturbance(lambda t: [t]).signal.at(0.0)


def test_measurement_noise_is_held_seeded_and_of_the_given_std():
    block = tlfm.measurement_noise(["theta", "delta[1]"], std=[1e-3, 2e-3, 5e-5],
                                   dt=0.01, seed=3)
    assert block.input_labels == ["theta[0]", "theta[1]", "delta[1]"]
    assert block.output_labels == ["theta_meas[0]", "theta_meas[1]", "delta_meas[1]"]
    noise = block.noise
    # Constant within a sample, different across samples.
    np.testing.assert_array_equal(noise.at(0.101), noise.at(0.109))
    assert np.all(noise.at(0.101) != noise.at(0.111))
    samples = noise.evaluate(np.arange(20000) * 0.01 + 0.005)
    np.testing.assert_allclose(samples.std(axis=1), [1e-3, 2e-3, 5e-5], rtol=0.03)
    # Reproducible for any time, without simulating from zero.
    again = tlfm.measurement_noise(["theta", "delta[1]"], std=[1e-3, 2e-3, 5e-5],
                                   dt=0.01, seed=3).noise
    np.testing.assert_array_equal(again.at(123.456), noise.at(123.456))
    u = np.array([0.5, -0.5, 1e-3])
    np.testing.assert_allclose(block.output(0.2, [], u), u + noise.at(0.2))


def test_bad_arguments():
    with pytest.raises(ValueError, match="kind must be one of"):
        tlfm.disturbance("ramp")
    with pytest.raises(ValueError, match="amplitude must be a scalar or have 2 entries"):
        tlfm.disturbance("step", [1, 2, 3])
    with pytest.raises(ValueError, match="bandwidth must be > 0"):
        tlfm.disturbance("random", 0.1, bandwidth=0)
    with pytest.raises(ValueError, match="unknown signal .speed."):
        tlfm.measurement_noise(["speed"])
    with pytest.raises(ValueError, match="std must be a scalar or have 2 entries"):
        tlfm.measurement_noise(["theta"], std=[1, 2, 3])
    with pytest.raises(ValueError, match="std must be >= 0"):
        tlfm.measurement_noise(["theta"], std=-1.0)
    with pytest.raises(ValueError, match="dt must be > 0"):
        tlfm.measurement_noise(["theta"], dt=0)
