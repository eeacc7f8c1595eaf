"""`tlfm.recordings.drive_response` against plants whose response is known.

The synthetic runs drive a known plant with a white current held over each
sample (as the rig's amplifier holds the controller's command), so the
samples of the hub are those of the plant's zero-order-hold discretisation:
its frequency response (python-control's, of `control.c2d`) is what the
estimate must find, within the random error it states.  The estimator's
own bias (the Hann window averaging the response over about a bin) is of
order (bin / frequency)^2, under 0.3 % from 20 Hz at 1 Hz bins.
"""

import control as ct
import numpy as np
import pytest

from tlfm.recordings import Recording, drive_response

DT = 0.002
KTG = 8.925


def _run(plant, seconds=60.0, noise=0.0, seed=0, reference=None):
    """A run of ``plant`` (current [A] to hub [rad], continuous) under a
    held white current, with white noise of ``noise`` rad on the hub."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, seconds, DT)
    current = 0.05 * rng.standard_normal(t.size)
    sampled = ct.c2d(plant, DT, "zoh")
    hub = ct.forced_response(sampled, T=t, U=current).outputs
    hub = hub + noise * rng.standard_normal(t.size)
    channels = {"i_m[0]": current, "theta[0]": hub}
    if reference is not None:
        channels["theta_ref[0]"] = reference(t)
    return Recording(t, channels), sampled


def _inertia(J, B):
    """Current to hub angle of a rigid inertia with viscous damping."""
    return ct.tf([KTG], [J, B, 0.0])


def _compliant(Jr, Jl, K):
    """Current to the rotor's angle of a rotor joined to a load by a spring."""
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-K / Jr, K / Jr, 0, 0], [K / Jl, -K / Jl, 0, 0]])
    return ct.ss(A, [[0], [0], [KTG / Jr], [0]], [[1, 0, 0, 0]], 0)


def _whole_run(rec):
    return [(float(rec.time[0]), float(rec.time[-1]))]


@pytest.mark.parametrize("noise", [0.0, 2e-6])
def test_finds_the_sampled_plant_response_within_its_stated_error(noise):
    rec, sampled = _run(_inertia(0.088, 2.5), noise=noise)
    r = drive_response(rec, 0, spans=_whole_run(rec), resolution=1.0)
    band = (r.frequency >= 20) & (r.frequency <= 100)
    exact = sampled(np.exp(2j * np.pi * r.frequency[band] * DT))
    error = np.abs(r.response[band] / exact - 1)
    if noise:
        assert r.coherence[band].min() < 0.99      # the noise shows
    assert np.all(error <= 4 * r.stderr[band] + 3e-3)


def test_reads_a_rigid_drive_as_its_inertia_and_damping():
    J, B = 0.088, 2.5
    rec, _ = _run(_inertia(J, B), noise=1e-6)
    r = drive_response(rec, 0, spans=_whole_run(rec), resolution=1.0)
    k = r.nearest(31.0)
    w = 2 * np.pi * r.frequency[k]
    # The hold's sampling changes |H| by the factor 1 - (w dt / 2)^2 / 6.
    expected = np.hypot(J, B / w)
    assert r.dynamic_inertia(KTG)[k] == pytest.approx(expected, rel=4 * r.stderr[k] + 5e-3)
    assert np.isnan(r.dynamic_inertia(KTG)[0])


def test_a_compliant_drive_reads_its_whole_load_below_resonance_and_less_above():
    Jr, Jl, K = 0.063, 0.2, 2000.0
    rec, _ = _run(_compliant(Jr, Jl, K), noise=1e-7)
    r = drive_response(rec, 0, spans=_whole_run(rec), resolution=0.5)
    J = r.dynamic_inertia(KTG)

    def closed_form(f):
        # the rotor's impedance over w^2: Jr minus the spring-and-load's
        w2 = (2 * np.pi * f) ** 2
        return abs(Jr - Jl * K / (Jl * w2 - K))
    load = np.sqrt(K / Jl) / (2 * np.pi)            # 15.9 Hz
    for f in (0.3 * load, 2.0 * load, 2.5 * load):
        k = r.nearest(f)
        # The hold's sampling, which the closed form has not, changes the
        # response by about (w dt / 2)^2 / 6 where the rotor's inertia
        # dominates: 1 % at 40 Hz.
        assert J[k] == pytest.approx(closed_form(r.frequency[k]), rel=4 * r.stderr[k] + 2e-2)
    assert J[r.nearest(0.3 * load)] > Jr + 0.8 * Jl
    assert J[r.nearest(4.0 * load)] < Jr


def test_default_spans_are_the_stages_moves():
    def reference(t):
        # two moves of stage 1: 2-4 s up and 7-8 s down
        return np.interp(t, [0, 2, 4, 7, 8, 10], [0, 0, 0.4, 0.4, 0.0, 0.0])
    rec, _ = _run(_inertia(0.088, 2.5), seconds=10.0, reference=reference)
    r = drive_response(rec, 0)
    segment = 64                                     # 1/8 s at 500 Hz, a power of 2
    moves = rec.moves()
    assert [m.stage for m in moves] == [0, 0]
    # each move's samples, less the two its hub's second difference takes
    expected = sum(1 + (int(round((m.stop - m.start) / DT)) + 1 - 2 - segment)
                   // (segment // 2) for m in moves)
    assert r.segments == expected
    whole = drive_response(rec, 0, spans=_whole_run(rec))
    assert whole.segments > r.segments


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(drive=2), ValueError, "drive"),
    (dict(drive=0, resolution=0.0), ValueError, "resolution"),
    (dict(drive=0, spans=[(3.0, 2.0)]), ValueError, "spans[0]"),
    (dict(drive=0, spans=[(0.0, 99.0)]), ValueError, "spans[0]"),
    (dict(drive=0, spans=[3.0]), TypeError, "spans[0]"),
    (dict(drive=0, spans=[]), ValueError, "spans"),
    (dict(drive=0, spans=[(1.0, 1.05)]), ValueError, "segment"),
    (dict(drive=0), ValueError, "no move of stage 0"),
    (dict(drive=1, spans=[(0.0, 5.0)]), KeyError, "i_m[1]"),
])
def test_refuses_bad_arguments_by_name(kwargs, error, words):
    rec, _ = _run(_inertia(0.088, 2.5), seconds=10.0)
    with pytest.raises(error, match=f".*{words.replace('[', '.').replace(']', '.')}"):
        drive_response(rec, **kwargs)


def test_refuses_what_is_not_a_recording():
    with pytest.raises(TypeError, match="recording must be a Recording"):
        drive_response({"i_m[0]": [0.0]}, 0)
