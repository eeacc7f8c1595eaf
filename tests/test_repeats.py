"""`tlfm.recordings.repeats` against recordings whose repeats are known by
construction: a transient laid down alike after like moves, noise drawn
anew each time, and a slow swing that differs between moves."""

import numpy as np
import pytest

from tlfm.analysis.ringing import zero_phase
from tlfm.recordings import LIKE_TOLERANCE, Recording, repeats

from conftest import smooth_steps

DT = 0.002
T = np.arange(0, 16, DT)
STARTS = (1.0, 5.0, 9.0, 13.0)     # up, down, up, down
DURATION = 0.8
STEP = 0.4


def _reference(levels=(-STEP / 2, STEP / 2, -STEP / 2, STEP / 2, -STEP / 2)):
    # smooth steps from each level to the next, one at each of STARTS
    return smooth_steps(T, STARTS, levels, DURATION)


def _burst(t0, sign=1.0):
    # a 31 Hz ringing set off a tenth of a second into each move
    tau = T - t0 - 0.1
    return np.where(tau >= 0, sign * 0.2 * np.exp(-12 * tau) * np.sin(2 * np.pi * 31 * tau), 0.0)


def _recording(current):
    return Recording(T, {"theta_ref[0]": _reference(), "i_m[0]": current})


def test_a_transient_that_repeats_exactly_scores_one_and_keeps_its_peaks():
    # up moves ring one way, down moves the other way and twice as hard
    current = sum(_burst(t0, 1.0 if k % 2 == 0 else -2.0) for k, t0 in enumerate(STARTS))
    found = repeats(_recording(current), "i_m[0]")
    # like moves only: up with up, down with down
    assert [(r.first.start, r.second.start) for r in found] == [(1.0, 9.0), (5.0, 13.0)]
    for r in found:
        assert r.correlation == pytest.approx(1.0, abs=1e-12)
    top = _burst(1.0)[np.argmax(np.abs(_burst(1.0)))]
    # (each burst is computed from its own start: equal to rounding)
    assert found[0].peaks == pytest.approx((top, top), rel=1e-12)
    assert found[1].peaks == pytest.approx((-2 * top, -2 * top), rel=1e-12)


def test_opposite_moves_pair_each_way_and_an_odd_response_scores_minus_one():
    # up moves ring one way, down moves the other way and twice as hard: a
    # response odd in the move's direction, scaled
    current = sum(_burst(t0, 1.0 if k % 2 == 0 else -2.0) for k, t0 in enumerate(STARTS))
    found = repeats(_recording(current), "i_m[0]", pairs="opposite")
    # every up move with every down move, in time order of the pairs
    assert [(r.first.start, r.second.start) for r in found] == [
        (1.0, 5.0), (1.0, 13.0), (5.0, 9.0), (9.0, 13.0)]
    for r in found:
        assert r.correlation == pytest.approx(-1.0, abs=1e-12)
    top = _burst(1.0)[np.argmax(np.abs(_burst(1.0)))]
    assert found[0].peaks == pytest.approx((top, -2 * top), rel=1e-12)
    assert found[2].peaks == pytest.approx((-2 * top, top), rel=1e-12)
    # a response alike both ways scores +1 on the same pairs
    alike = sum(_burst(t0) for t0 in STARTS)
    assert [r.correlation for r in repeats(_recording(alike), "i_m[0]", pairs="opposite")] \
        == pytest.approx([1.0] * 4, abs=1e-12)


def test_stretches_are_aligned_at_the_moves_starts():
    # the second up move's burst a sample late: a 31 Hz line's phase moves
    # by 2 pi 31 DT, and the correlation falls to the cosine of that
    current = _burst(1.0) + _burst(9.0 + DT)
    r = repeats(_recording(current), "i_m[0]")[0]
    assert r.correlation == pytest.approx(np.cos(2 * np.pi * 31 * DT), abs=0.01)
    assert r.correlation < 0.95


def test_noise_drawn_anew_scores_the_share_of_what_repeats():
    rng = np.random.default_rng(7)
    band = (25.0, 50.0)
    burst = sum(_burst(t0) for t0 in STARTS)
    noise = zero_phase(rng.standard_normal(T.size), DT, band)
    # noise of the burst's power within the compared stretch
    inside = (T >= 1.0) & (T < 1.0 + DURATION)
    noise *= np.std(burst[inside]) / np.std(noise[inside])
    r = repeats(_recording(burst + noise), "i_m[0]", band=band)[0]
    # expected: var(burst) / (var(burst) + var(noise)) = 1/2, within the
    # spread of a correlation of band-limited noise, 1 / sqrt(2 B T)
    spread = 1 / np.sqrt(2 * (band[1] - band[0]) * DURATION)
    assert abs(r.correlation - 0.5) < 3 * spread
    only_noise = zero_phase(rng.standard_normal(T.size), DT, band)
    r = repeats(_recording(only_noise), "i_m[0]", band=band)[0]
    assert abs(r.correlation) < 3 * spread


def test_a_band_judges_the_line_apart_from_a_slow_swing():
    # a slow, smooth swing in the second up move only hides the line's
    # repeat unless the channel is band-passed
    tau = T - 9.0
    swing = np.where((tau > 0) & (tau < DURATION), 1 - np.cos(2 * np.pi * tau / DURATION), 0.0)
    current = _burst(1.0) + _burst(9.0) + swing
    whole = repeats(_recording(current), "i_m[0]")[0]
    line = repeats(_recording(current), "i_m[0]", band=(25.0, 50.0))[0]
    assert whole.correlation < 0.5
    assert line.correlation > 0.99
    # the peaks are the channel's as recorded, swing and all
    inside = (T >= 9.0) & (T <= 9.0 + DURATION)
    assert line.peaks[1] == current[inside][np.argmax(np.abs(current[inside]))]


def test_moves_unlike_by_more_than_the_tolerance_are_not_paired():
    # the third move (up) overshoots the first's target by twice the
    # tolerance; the fourth (down) starts from there but still ends where the
    # second does, within the tolerance
    high = STEP / 2 + 2 * LIKE_TOLERANCE * STEP
    rec = Recording(T, {"theta_ref[0]": _reference((-STEP / 2, STEP / 2, -STEP / 2, high,
                                                    -STEP / 2)),
                        "i_m[0]": _burst(1.0)})
    assert [(r.first.start, r.second.start) for r in repeats(rec, "i_m[0]")] == []
    near = STEP / 2 + 0.5 * LIKE_TOLERANCE * STEP
    rec = Recording(T, {"theta_ref[0]": _reference((-STEP / 2, STEP / 2, -STEP / 2, near,
                                                    -STEP / 2)),
                        "i_m[0]": _burst(1.0)})
    assert [(r.first.start, r.second.start) for r in repeats(rec, "i_m[0]")] == [
        (1.0, 9.0), (5.0, 13.0)]


@pytest.mark.parametrize("kwargs, error, match", [
    ({"channel": "i_m[1]"}, ValueError, "channel 'i_m\\[1\\]' is not in the recording"),
    ({"span": 0.0}, ValueError, "span must be positive"),
    ({"band": (30.0, 300.0)}, ValueError, "band must lie"),
    ({"recording": "run.mat"}, TypeError, "recording must be a Recording"),
    ({"pairs": "alike"}, ValueError, "pairs must be 'like' or 'opposite', got 'alike'"),
])
def test_bad_arguments_are_refused_by_name(kwargs, error, match):
    args = {"recording": _recording(_burst(1.0)), "channel": "i_m[0]"} | kwargs
    recording, channel = args.pop("recording"), args.pop("channel")
    with pytest.raises(error, match=match):
        repeats(recording, channel, **args)


def test_too_short_a_stretch_is_refused_and_a_long_one_cut_at_the_run_end():
    rec = _recording(sum(_burst(t0) for t0 in STARTS))
    with pytest.raises(ValueError, match="leave 6 samples to compare, fewer than 16"):
        repeats(rec, "i_m[0]", span=0.01)
    # 4 s after the last move's start runs past the run's end: cut there,
    # and the stretches still repeat exactly
    assert [r.correlation for r in repeats(rec, "i_m[0]", span=4.0)] == pytest.approx(
        [1.0, 1.0], abs=1e-12)
