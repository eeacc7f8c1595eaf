"""`tlfm.recordings.excess_by_direction` on runs whose excess is set by
construction: a friction level missing from the model (odd in the
direction), a steady offset (the same everywhere), another stage's moves
(motion, not this stage's), and the refusals."""

import numpy as np
import pytest

from conftest import smooth_steps
from tlfm.recordings import SETTLE_AFTER, Recording, excess_by_direction

DT, DURATION = 0.002, 0.8
T = np.arange(0.0, 12.0, DT)
STARTS = (1.0, 5.0, 9.0)
REF = smooth_steps(T, STARTS, (0.0, 0.4, -0.2, 0.3), DURATION)


def _moving(move):
    # The samples of a move, as Recording.moves bounds it.
    return (T >= move.start) & (T <= move.stop)


def _run(current, ref2=None):
    channels = {"theta_ref[0]": REF, "i_m[0]": current}
    if ref2 is not None:
        channels["theta_ref[1]"] = ref2
    return Recording(T, channels)


def test_a_missing_friction_level_is_odd_in_the_direction():
    # The rig draws 15 mA more than the model against its motion in every
    # move of stage 1 (up, down, up), and the same in the holds.
    rng = np.random.default_rng(1)
    model = rng.normal(size=T.size) * 0.05
    moves = _run(model).moves()
    assert [m.target > m.origin for m in moves] == [True, False, True]
    extra = sum(sign * 0.015 * _moving(m) for m, sign in zip(moves, (1, -1, 1)))
    e = excess_by_direction(_run(model + extra), _run(model), "i_m[0]")
    assert e.up == pytest.approx(0.015, rel=1e-12)
    assert e.down == pytest.approx(-0.015, rel=1e-12)
    assert e.holds == pytest.approx(0.0, abs=1e-15)


def test_a_steady_offset_shows_alike_everywhere():
    model = np.sin(T)
    e = excess_by_direction(_run(model + 0.004), _run(model), "i_m[0]")
    assert e == pytest.approx((0.004, 0.004, 0.004), rel=1e-9)


def test_the_holds_begin_settle_after_any_stage_s_move():
    # Stage 2 moves at 3 s: its move and its settling are not a hold of the
    # run, nor a move of stage 1.  A 10 mA excess laid over stage 2's move
    # and settling only leaves every mean of stage 1's channel at 0.
    ref2 = smooth_steps(T, (3.0,), (0.0, 0.2), DURATION)
    during = (T >= 3.0) & (T <= 3.0 + DURATION + SETTLE_AFTER)
    e = excess_by_direction(_run(0.01 * during, ref2), _run(np.zeros(T.size), ref2), "i_m[0]")
    assert e == (0.0, 0.0, 0.0)
    # Without stage 2's reference the same stretch is a hold: its mean rises.
    e = excess_by_direction(_run(0.01 * during), _run(np.zeros(T.size)), "i_m[0]")
    assert e.holds > 0.0 and e.up == e.down == 0.0


def test_a_direction_without_moves_is_none():
    ref = smooth_steps(T, (1.0,), (0.0, 0.4), DURATION)
    run = Recording(T, {"theta_ref[0]": ref, "i_m[0]": np.ones(T.size)})
    e = excess_by_direction(run, run, "i_m[0]")
    assert e.up == 0.0 and e.down is None and e.holds == 0.0


def test_bad_arguments_are_refused_by_name():
    run = _run(np.zeros(T.size))
    with pytest.raises(TypeError, match="measured"):
        excess_by_direction({"i_m[0]": 0}, run, "i_m[0]")
    with pytest.raises(TypeError, match="simulated"):
        excess_by_direction(run, None, "i_m[0]")
    with pytest.raises(ValueError, match="'i_m\\[1\\]' is not in measured"):
        excess_by_direction(run, run, "i_m[1]")
    shorter = Recording(T[:-1], {"theta_ref[0]": REF[:-1], "i_m[0]": np.zeros(T.size - 1)})
    with pytest.raises(ValueError, match="simulated must have the measured"):
        excess_by_direction(run, shorter, "i_m[0]")
