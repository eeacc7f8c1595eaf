"""References within the rig's limits, and the check of a reference before a run.

Independent references: Quanser's recorded 2011 reference (the file), the
closed forms of the moves (peak rate sqrt(a D / gamma), duration), finite
differences, the rigid arm's closed form (`RigidArm`: M0 + cos(theta2) Mc
and its Christoffel symbols) against the model's assembly, beam theory for
the quasi-static deflection, and the 1/k^2 law of time scaling.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.io import loadmat

import tlfm
from tlfm._names import REFERENCE_SIGNALS
from tlfm.analysis import (REFERENCE_CHECKS, check_reference, reference_deflections,
                           reference_torques, scale_to_limits)
from tlfm.analysis.reference_limits import SCALE_MARGIN
from tlfm.controllers._rigid_arm import RigidArm
from tlfm.drives import drive_limits
from tlfm.references import (MOVE_SHAPES, BoundedMoveTrajectory, SigmoidWaveTrajectory,
                             TimeScaledTrajectory, continuous_sigmoid, smooth_rest_to_rest,
                             time_scaled)
from tlfm.trajectories import CallableTrajectory, TrajectoryBlock

EPS = np.finfo(float).eps
GAMMA = {"trapezoidal": 1.0, "sinusoidal": 0.5 * math.pi}

# The recorded 2011 run.  It is to be bundled with the package (under
# src/tlfm/data/rig-recordings/); until then the shared copy is read, and the
# test is skipped where it is absent.
RECORDING = Path("/work/shared/rig-recordings/quanser-2011-full-state")


@pytest.fixture(scope="module")
def rig():
    return tlfm.TLFMParameters.quanser_2dsfl()


@pytest.fixture(scope="module")
def undamped(rig):
    return rig.replace(Beq1=0.0, Beq2=0.0)


# ----------------------------------------------------------------------
# Quanser's continuous sigmoid against the recording
# ----------------------------------------------------------------------
@pytest.mark.skipif(not RECORDING.is_dir(), reason="the 2011 recording is not here")
@pytest.mark.parametrize("joint, channel", [(0, "th11"), (1, "th21")])
def test_sigmoid_is_the_reference_of_quansers_2011_run(joint, channel):
    data = loadmat(RECORDING / f"data_fsf_{channel}.mat")[f"data_{channel}"]
    t, recorded = data[:, 0], np.radians(data[:, 1])
    # The run holds 4 moves of each stage (the first from 0, half as long).
    assert np.ptp(recorded) == pytest.approx(2 * tlfm.references.QUANSER_SIGMOID[
        "amplitude"][joint], rel=1e-12)
    ref = continuous_sigmoid().trajectory
    # QUARC's block advances its time by += 0.002 s, at most 443 times in a
    # move (0.886 s), each rounding by ulp(0.9 s) / 2: 2.5e-14 s at up to
    # 2 rad/s is 5e-14 rad; the degrees of the file add a few ulps.
    np.testing.assert_allclose(ref.evaluate(t)[0, joint], recorded, rtol=0, atol=1e-13)
    np.testing.assert_allclose([ref.at(tk)[joint] for tk in t], recorded, rtol=0,
                               atol=1e-13)


def test_quansers_sigmoid_never_cruises_and_peaks_at_sqrt_a_d():
    wave = continuous_sigmoid().trajectory
    amplitude = np.radians([25.0, 10.0])
    amax, vmax = np.array([4.45, 5.0]), np.array([2.35, 2.0])
    # A full move of 2A: triangular (2A < vmax^2 / amax), 2 sqrt(2A / a) long.
    assert np.all(2 * amplitude < vmax ** 2 / amax)
    np.testing.assert_allclose(wave.peak_rate, np.sqrt(amax * 2 * amplitude), rtol=1e-15)
    np.testing.assert_allclose(wave.move_time, 2 * np.sqrt(2 * amplitude / amax),
                               rtol=1e-15)
    t = np.arange(0.0, 20.0, 1e-3)
    _, v, a = wave.evaluate(t)
    assert np.all(np.abs(a).max(axis=1) == amax)
    # Sampled, the rate peak is missed by at most amax times half a step.
    assert np.all(np.abs(v).max(axis=1) <= wave.peak_rate * (1 + 4 * EPS))
    assert np.all(np.abs(v).max(axis=1) >= wave.peak_rate - amax * 0.5e-3)


# ----------------------------------------------------------------------
# Moves: peaks equal the bounds, smoothness as promised
# ----------------------------------------------------------------------
@pytest.mark.parametrize("shape", list(MOVE_SHAPES))
@pytest.mark.parametrize("distance", [3.0, 0.1], ids=["cruising", "short"])
def test_move_peaks_equal_the_bounds(shape, distance):
    vmax, amax, gamma = 1.0, 2.0, GAMMA[shape]
    move = BoundedMoveTrajectory([0.2, 0.0], [0.2 + distance, -distance], vmax, amax,
                                 shape=shape, synchronize=False)
    peak = min(vmax, math.sqrt(amax * distance / gamma))
    ta = gamma * peak / amax
    # The acceleration pulse peaks at its middle, the rate at its end.
    _, v, a = move.evaluate(np.array([0.5 * ta, ta]))
    assert a[0, 0] == pytest.approx(amax, rel=4 * EPS)
    assert v[0, 1] == pytest.approx(peak, rel=4 * EPS)
    assert a[1, 0] == pytest.approx(-amax, rel=4 * EPS)
    np.testing.assert_allclose(move.peak_rate, peak, rtol=4 * EPS)
    np.testing.assert_allclose(move.peak_acceleration, amax, rtol=4 * EPS)
    # D = v_p (T_a + T_c): the move lasts T_a + D / v_p.
    np.testing.assert_allclose(move.durations, ta + distance / peak, rtol=8 * EPS)
    t = np.linspace(-0.5, move.duration + 0.5, 20001)
    x, v, a = move.evaluate(t)
    assert np.abs(v).max() <= peak * (1 + 4 * EPS)
    assert np.abs(a).max() <= amax * (1 + 4 * EPS)
    np.testing.assert_allclose(x[:, -1], [0.2 + distance, -distance], rtol=4 * EPS)
    assert np.all(v[:, [0, -1]] == 0) and np.all(a[:, [0, -1]] == 0)


def test_synchronized_moves_arrive_together_within_their_bounds():
    move = smooth_rest_to_rest([0, 0], [1.0, 0.1], max_rate=[1.0, 2.0],
                               max_acceleration=[2.0, 3.0]).trajectory
    alone = BoundedMoveTrajectory([0, 0], [1.0, 0.1], [1.0, 2.0], [2.0, 3.0],
                                  synchronize=False)
    np.testing.assert_allclose(move.durations, alone.duration)
    # Joint 2 stretched by k = T1 / T2: its peaks divided by k and k^2.
    k = alone.durations[0] / alone.durations[1]
    np.testing.assert_allclose(move.peak_rate, alone.peak_rate / [1, k], rtol=1e-14)
    np.testing.assert_allclose(move.peak_acceleration, alone.peak_acceleration / [1, k * k],
                               rtol=1e-14)
    np.testing.assert_allclose(move.evaluate(move.duration)[0], [1.0, 0.1], rtol=1e-15)


def _difference_errors(traj, t, h):
    """|central difference - evaluated derivative| of the angle and the rate,
    and the rounding of each difference: a few ulps of the values and the
    rounding of the times (ulp(t) times the derivative), over h."""
    x, v, a = traj.evaluate(t)
    xp, vp, _ = traj.evaluate(t + h)
    xm, vm, _ = traj.evaluate(t - h)
    tmax = np.abs(t).max() + h
    rounding = [(4 * np.abs(x).max() + tmax * np.abs(v).max()) * EPS / h,
                (4 * np.abs(v).max() + tmax * np.abs(a).max()) * EPS / h]
    return (np.abs((xp - xm) / (2 * h) - v), np.abs((vp - vm) / (2 * h) - a), rounding)


def _sinusoidal_jerk(distance, vmax, amax):
    """Peak jerk of a sinusoidal move, pi a_max / T_a, from the closed form."""
    peak = min(vmax, math.sqrt(amax * distance / GAMMA["sinusoidal"]))
    return math.pi * amax / (GAMMA["sinusoidal"] * peak / amax)


#: Smooth references and the peak acceleration and jerk of their moves.
SMOOTH_CASES = {
    "sigmoid, sinusoidal": (
        SigmoidWaveTrajectory([0.4, -0.2], 0.25, [1.0, 3.0], [4.0, 5.0], delay=[0.1, 0.3],
                              shape="sinusoidal"),
        5.0, max(_sinusoidal_jerk(d, v, a) for d, v, a in
                 [(0.4, 1.0, 4.0), (0.8, 1.0, 4.0), (0.2, 3.0, 5.0), (0.4, 3.0, 5.0)])),
    "rest to rest": (
        BoundedMoveTrajectory([0.1, 0.2], [1.5, -0.4], [1.0, 2.0], [3.0, 4.0], t0=0.2,
                              synchronize=False),
        4.0, max(_sinusoidal_jerk(1.4, 1.0, 3.0), _sinusoidal_jerk(0.6, 2.0, 4.0))),
    "stretched": (
        TimeScaledTrajectory(SigmoidWaveTrajectory(0.3, 0.25, 1.0, 4.0, shape="sinusoidal"),
                             1.7),
        4.0 / 1.7 ** 2, _sinusoidal_jerk(0.3, 1.0, 4.0) / 1.7 ** 3),
}


@pytest.mark.parametrize("traj, amax, jerk", SMOOTH_CASES.values(), ids=SMOOTH_CASES.keys())
def test_sinusoidal_moves_are_twice_differentiable(traj, amax, jerk):
    t = np.linspace(0.0, 5.0, 5001)
    h = 1e-4
    dx, dv, rounding = _difference_errors(traj, t, h)
    # A central difference is the mean of the derivative over [t-h, t+h]:
    # off by at most h^2/6 max|x^(3)| (h/2 max|v^(2)| for the rate).
    assert dx.max() <= h * h / 6 * jerk + rounding[0]
    assert dv.max() <= h / 2 * jerk + rounding[1]
    # The bound is not loose: the rate's difference error reaches a part of it.
    assert dv.max() > 1e-3 * h / 2 * jerk


def test_trapezoidal_moves_are_once_differentiable_with_acceleration_steps():
    wave = SigmoidWaveTrajectory(0.4, 0.25, 1.0, 4.0, shape="trapezoidal")
    amax = 4.0
    t = np.linspace(0.0, 5.0, 5001)
    h = 1e-4
    dx, dv, rounding = _difference_errors(wave, t, h)
    # The rate is Lipschitz with constant a_max: C^1.
    assert dx.max() <= h / 2 * amax + rounding[0]
    # The acceleration steps (0 -> a_max at the start of each move): not C^2.
    before, after = wave.evaluate([2.0 - 1e-9, 2.0])[2, 0]
    assert (before, after) == (0.0, amax)
    # Away from the corners (moves of 0.4 and 0.8 rad: 0.25 s up to 1 rad/s,
    # a cruise of 0.15 and 0.55 s, 0.25 s down) a central difference of the
    # rate is exact: the acceleration is constant over [t-h, t+h].
    corners = np.r_[0.0, 0.25, 0.4, 0.65,
                    np.add.outer([2.0, 4.0], [0.0, 0.25, 0.8, 1.05]).ravel()]
    far = np.min(np.abs(t[:, None] - corners), axis=1) > 2 * h
    assert dv[0, far].max() <= rounding[1]
    assert dv[0].max() > 0.4 * amax


CASES = dict({name: case[0] for name, case in SMOOTH_CASES.items()}, **{
    "sigmoid, Quanser": continuous_sigmoid().trajectory,
    "trapezoidal move": BoundedMoveTrajectory([0, 0], [1.0, 0.0], 2.0, 4.0,
                                              shape="trapezoidal"),
})


@pytest.mark.parametrize("traj", CASES.values(), ids=CASES.keys())
def test_scalar_path_equals_the_vectorised_one(traj):
    rng = np.random.default_rng(5)
    # Random times, and the phase boundaries of the recording's first moves.
    times = np.r_[rng.uniform(-1.0, 12.0, 200), 0.0, 0.3131, 0.6263, 2.5, 5.0, 5.443]
    batch = traj.evaluate(times)
    for j, tj in enumerate(times):
        np.testing.assert_allclose(traj.at(tj), batch[..., j].reshape(6), rtol=1e-13,
                                   atol=1e-15)


@pytest.mark.parametrize("block", [continuous_sigmoid(), time_scaled(
    tlfm.paper_trajectory(), 2.0), smooth_rest_to_rest([0, 0], [1, 1], 1.0, 1.0)])
def test_factories_return_trajectory_blocks(block):
    assert isinstance(block, TrajectoryBlock)
    assert block.output_labels == list(REFERENCE_SIGNALS)
    np.testing.assert_array_equal(block.output(0.7, [], []), block.trajectory.at(0.7))


def test_time_scaling_stretches_time_and_divides_the_derivatives():
    base = tlfm.paper_trajectory()
    slow = time_scaled(time_scaled(base, 2.0), 1.5).trajectory
    assert slow.k == 3.0 and slow.base is base.trajectory
    t = np.linspace(0.0, 9.0, 31)
    # (3 t) / 3 is t to an ulp: compare to the rounding of the rate times it.
    np.testing.assert_allclose(slow.evaluate(3 * t),
                               base.trajectory.evaluate(t) * [[[1]], [[1 / 3]], [[1 / 9]]],
                               rtol=4 * EPS, atol=20 * EPS)
    np.testing.assert_array_equal(slow.final_value(), base.trajectory.final_value())


# ----------------------------------------------------------------------
# Rigid-arm torques and the quasi-static deflection
# ----------------------------------------------------------------------
def test_torques_are_the_rigid_arms_closed_form(rig):
    model = tlfm.TLFMModel(rig)
    ref = continuous_sigmoid(shape="sinusoidal").trajectory
    t = np.linspace(0.0, 10.0, 401)
    theta, rate, accel = ref.evaluate(t)
    arm = RigidArm(model)
    expected = (np.einsum("nij,jn->in", arm.inertia(theta[1]), accel)
                + arm.christoffel(theta[1], rate.T, rate.T).T
                + np.array([[rig.Beq1], [rig.Beq2]]) * rate)
    tau = reference_torques(ref, model, t)
    # Two assemblies of the same terms: rounding of the largest (B dtheta).
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e3 * EPS * np.abs(tau).max())
    np.testing.assert_allclose(reference_torques(continuous_sigmoid(), rig, t),
                               reference_torques(continuous_sigmoid(), model, t))


def test_time_scaling_divides_the_undamped_torques_by_k_squared(undamped):
    ref, k = tlfm.paper_trajectory(), 2.7
    t = np.linspace(0.0, 10.0, 201)
    tau = reference_torques(ref, undamped, t)
    scaled = reference_torques(time_scaled(ref, k), undamped, k * t)
    np.testing.assert_allclose(scaled, tau / k ** 2, rtol=0,
                               atol=64 * EPS * np.abs(tau).max())


def test_time_scaling_of_damped_torques_keeps_the_damping_at_1_over_k(rig):
    ref, k = continuous_sigmoid(), 1.8
    t = np.linspace(0.0, 10.0, 201)
    rate = ref.trajectory.evaluate(t)[1]
    viscous = np.array([[rig.Beq1], [rig.Beq2]]) * rate
    tau = reference_torques(ref, rig, t)
    expected = (tau - viscous) / k ** 2 + viscous / k
    np.testing.assert_allclose(reference_torques(time_scaled(ref, k), rig, k * t), expected,
                               rtol=0, atol=64 * EPS * np.abs(tau).max())
    assert np.abs(expected - tau / k ** 2).max() > 1.0     # the damping matters here


def _beam_tip_angle(force, moment, distributed, L, EI):
    """w(L)/L of a clamped-free beam: tip force, tip moment and a load
    growing linearly to ``distributed`` at the tip (per length)."""
    return (force * L ** 2 / 3 + moment * L / 2 + 11 * distributed * L ** 3 / 120) / EI


@pytest.mark.parametrize("joint", [0, 1])
def test_quasi_static_deflection_is_beam_theorys(paper_params, joint):
    p, alpha = paper_params, 2.0
    accel = [alpha, 0.0] if joint == 0 else [0.0, alpha]
    ref = CallableTrajectory(lambda t: [0.0, 0.0], lambda t: [0.0, 0.0],
                             lambda t: accel, final=[0, 0])
    if joint == 1:      # link 2 carries the payload at its tip
        exact = -_beam_tip_angle(p.Mp * p.L2 * alpha, p.Jp * alpha, p.m2 * alpha,
                                 p.L2, p.EI2)
    else:               # link 1 carries hub 2, link 2 and the payload, straight
        first = p.m2 * (p.L1 + p.L2 / 2) + p.Mp * (p.L1 + p.L2)
        tip = (p.Jh2 + p.Jp + p.m2 * p.L2 ** 2 / 3 + p.Mp * p.L2 ** 2
               + (p.m2 * p.L2 / 2 + p.Mp * p.L2) * p.L1)
        assert p.mh2 == 0 and p.Jt1 == 0 and p.Jr2 == 0
        exact = -_beam_tip_angle(first * alpha, tip * alpha, p.m1 * alpha, p.L1, p.EI1)
    y6, y12 = (reference_deflections(ref, tlfm.TLFMModel(p, n_modes=n), [0.0])[joint, 0]
               for n in (6, 12))
    # The Ritz estimate converges as n^-2 (a tip moment) or faster: its
    # error at n is within 4/3 of its change from n to 2n; 2x is kept.
    assert abs(y6 - exact) <= 2 * abs(y6 - y12)
    assert abs(y12 - exact) <= 1e-3 * abs(exact)


# ----------------------------------------------------------------------
# Scaling to the limits
# ----------------------------------------------------------------------
def test_undamped_scale_is_the_square_root_of_the_torque_ratio(undamped):
    ref = continuous_sigmoid()
    t = np.linspace(0.0, 10.0, 2001)
    peak = np.abs(reference_torques(ref, undamped, t)).max(axis=1)
    limits = [0.2, 0.01]
    k = scale_to_limits(ref, undamped, limits, t)
    assert k == pytest.approx(math.sqrt(np.max(peak / limits)) * (1 + SCALE_MARGIN), rel=8 * EPS)
    assert scale_to_limits(ref, undamped, 2 * peak, t) == 1.0


def test_speed_scale_is_the_rate_ratio(rig):
    ref = continuous_sigmoid()
    t = np.linspace(0.0, 10.0, 2001)
    limits = dataclasses.replace(drive_limits(rig), speed=np.array([0.5, 0.2]))
    rate = np.abs(ref.trajectory.evaluate(t)[1]).max(axis=1)
    k = scale_to_limits(ref, rig, limits, t, checks=["speed"])
    assert k == pytest.approx(np.max(rate / [0.5, 0.2]) * (1 + SCALE_MARGIN), rel=8 * EPS)


@pytest.mark.parametrize("shape", list(MOVE_SHAPES))
def test_scale_brings_the_binding_peak_to_its_limit(rig, shape):
    ref = continuous_sigmoid(shape=shape)
    dt = 2e-3
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    limits = drive_limits(rig)
    k = scale_to_limits(ref, rig, limits, t)
    assert k > 1
    check = check_reference(time_scaled(ref, k), rig, limits, k * t)
    ratios = {key: peak / check.limit(*key) for key, peak in check.peaks.items()}
    # At the stretched samples, at the limit but for the stretch's margin
    # (P/k^2 + V/k falls by at most 2 SCALE_MARGIN), and within it.
    assert max(ratios.values()) == pytest.approx(1.0, abs=2.5 * SCALE_MARGIN)
    assert check.within
    # A little faster exceeds it.
    faster = check_reference(time_scaled(ref, k * (1 - 1e-6)), rig, limits, k * t)
    assert not faster.within
    # Between the samples the peak can exceed the limit by what the signal
    # changes over half a step, its rate bounded by the sampled differences
    # (twice, for the acceleration steps of a trapezoidal reference).
    dense = np.linspace(0.0, 10.0 * k, 20001)
    stretched = time_scaled(ref, k)
    tau = reference_torques(stretched, rig, dense)
    slope = np.abs(np.diff(reference_torques(stretched, rig, k * t), axis=1)).max(axis=1)
    bound = np.minimum(limits.torque, limits.torque_available)
    assert np.all(np.abs(tau).max(axis=1) <= bound + 2 * slope)


# ----------------------------------------------------------------------
# The check before a run
# ----------------------------------------------------------------------
def test_the_papers_reference_exceeds_the_rig(rig):
    check = check_reference(tlfm.paper_trajectory(), rig)
    assert not check.within
    assert check.exceeded == (("torque", 0), ("torque", 1))
    # Its start: 1 rad/s with the arm at rest, joint damping Beq1 on it.
    np.testing.assert_allclose(check.initial_rate, [7 / 4 - 14 / 19, 7 / 4 - 14 / 11])
    assert check.peaks["torque", 0] >= rig.Beq1 * check.initial_rate[0] * 0.9
    assert check.scale > 1
    assert "starts at dtheta_d" in check.table()


def test_quansers_sigmoid_on_the_rig(rig, undamped):
    # Quanser's reference keeps the rate and the links within the limits,
    # but the preset's joint damping (Beq1 = 4, Beq2 = 1.5 N m s/rad) alone
    # needs 7.9 and 2.0 N m at the peak rates, more than the drives deliver
    # (8.39 and 1.04 N m with the inertial torques): the torque checks fail
    # on the preset, and pass without joint damping.
    check = check_reference(continuous_sigmoid(), rig)
    assert set(check.exceeded) == {("saturation", 0), ("saturation", 1),
                                   ("torque", 0), ("torque", 1)}
    peak_rate = np.sqrt(np.array([4.45, 5.0]) * 2 * np.radians([25.0, 10.0]))
    for joint in range(2):
        assert check.peaks["speed", joint] == pytest.approx(peak_rate[joint], abs=5.0 * 0.5e-3)
        assert check.peaks["saturation", joint] > [rig.Beq1, rig.Beq2][joint] * peak_rate[
            joint] * 0.99
    assert check_reference(continuous_sigmoid(), undamped).within
    np.testing.assert_array_equal(check.initial_rate, [0.0, 0.0])
    table = check.table()
    lines = table.splitlines()
    # Header, rule, 8 rows, then the notes in one parenthesis.
    assert sum(line.startswith(tuple(REFERENCE_CHECKS)) for line in lines) == 8
    assert lines[10].startswith("(") and lines[-1].endswith(")")
    assert table.count(" NO") == 4 and max(map(len, lines)) <= 80


def test_check_peaks_are_the_signals_peaks(rig):
    ref = continuous_sigmoid()
    t = np.linspace(0.0, 10.0, 1001)
    check = check_reference(ref, rig, t=t)
    tau = reference_torques(ref, rig, t)
    y = reference_deflections(ref, rig, t)
    for joint in range(2):
        assert check.peaks["torque", joint] == np.abs(tau[joint]).max()
        assert check.peaks["deflection", joint] == np.abs(y[joint]).max()
        assert check.times["deflection", joint] == t[np.argmax(np.abs(y[joint]))]
    assert set(check.peaks) == {(c, j) for c in REFERENCE_CHECKS for j in range(2)}


# ----------------------------------------------------------------------
# Bad arguments
# ----------------------------------------------------------------------
def _move(**kw):
    args = dict(start=[0, 0], stop=[1, 1], max_rate=1.0, max_acceleration=1.0)
    return BoundedMoveTrajectory(**{**args, **kw})


def _wave(**kw):
    args = dict(amplitude=0.1, frequency=0.1, max_rate=1.0, max_acceleration=1.0)
    return SigmoidWaveTrajectory(**{**args, **kw})


BAD = [
    (lambda: _move(max_rate=-1.0), ValueError, "max_rate"),
    (lambda: _move(max_rate=0.0), ValueError, "max_rate"),
    (lambda: _move(max_acceleration=[1.0, 0.0]), ValueError, "max_acceleration"),
    (lambda: _move(max_acceleration=float("nan")), ValueError, "max_acceleration"),
    (lambda: _move(shape="cubic"), ValueError, "shape"),
    (lambda: _move(start=[0, 0, 0]), ValueError, "start"),
    (lambda: _move(stop=[1, float("inf")]), ValueError, "stop"),
    (lambda: _move(t0=float("nan")), ValueError, "t0"),
    (lambda: _move(synchronize=1), TypeError, "synchronize"),
    (lambda: _wave(frequency=0.0), ValueError, "frequency"),
    (lambda: _wave(frequency=-0.1), ValueError, "frequency"),
    (lambda: _wave(delay=-1.0), ValueError, "delay"),
    (lambda: _wave(amplitude=[0.1, float("nan")]), ValueError, "amplitude"),
    (lambda: _wave(center="up"), TypeError, "center"),
    (lambda: _wave(max_rate=[1.0, -1.0]), ValueError, "max_rate"),
    # 2 rad in 0.5 s: too slow to accelerate even without the rate bound ...
    (lambda: _wave(amplitude=1.0, frequency=1.0, max_rate=100.0), ValueError,
     "max_acceleration = 1 is the bound"),
    # ... or fast enough to accelerate but held back by the rate bound.
    (lambda: _wave(amplitude=1.0, frequency=1.0, max_rate=1.0, max_acceleration=100.0),
     ValueError, "max_rate = 1 is the bound"),
    (lambda: continuous_sigmoid(max_acceleration=0.1), ValueError, "joint 1"),
    (lambda: time_scaled(tlfm.paper_trajectory(), 0.0), ValueError, "k must be > 0"),
    (lambda: time_scaled(tlfm.paper_trajectory(), -2.0), ValueError, "k must be > 0"),
    (lambda: time_scaled(tlfm.paper_trajectory(), float("inf")), ValueError, "k must"),
    (lambda: time_scaled(tlfm.paper_trajectory(), "2"), TypeError, "k must"),
    (lambda: time_scaled(lambda t: t, 2.0), TypeError, "trajectory must be"),
    (lambda: reference_torques("paper", tlfm.TLFMParameters()), TypeError, "reference"),
    (lambda: reference_torques(tlfm.paper_trajectory(), {"L1": 1}), TypeError, "arm"),
    (lambda: reference_torques(tlfm.paper_trajectory(), tlfm.TLFMParameters(),
                               [[0.0, 1.0]]), ValueError, "t must"),
    (lambda: scale_to_limits(tlfm.paper_trajectory(), tlfm.TLFMParameters(), [1.0, -1.0]),
     ValueError, "limits"),
    (lambda: scale_to_limits(tlfm.paper_trajectory(), tlfm.TLFMParameters(), 0.0),
     ValueError, "limits"),
    (lambda: scale_to_limits(tlfm.paper_trajectory(), tlfm.TLFMParameters(),
                             checks=["watchdog"]), ValueError, "checks"),
    (lambda: scale_to_limits(tlfm.paper_trajectory(), tlfm.TLFMParameters(), [1.0, 1.0],
                             checks=["torque"]), ValueError, "checks"),
    (lambda: check_reference(tlfm.paper_trajectory(), tlfm.TLFMParameters(), [1.0, 1.0]),
     TypeError, "limits"),
]


@pytest.mark.parametrize("call, error, match", BAD, ids=[m for _, _, m in BAD])
def test_bad_arguments_are_refused_by_name(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_a_stretched_reference_is_checked_over_the_part_it_stretches(rig):
    # By default the check samples 0 to 10 s; a reference k times slower is
    # sampled over 0 to 10 k s, the same part of the reference, so that its
    # peaks are those of the original at the stretched samples.
    ref = continuous_sigmoid()
    k = 2.5
    check = check_reference(time_scaled(ref, k), rig)
    assert check.t_span == pytest.approx((0.0, 10.0 * k), rel=EPS)
    t = np.linspace(0.0, 10.0, 10001)
    explicit = check_reference(time_scaled(ref, k), rig, t=k * t)
    # The two sample grids differ by rounding (linspace of 0..10 k against
    # k times linspace of 0..10): a time error of a few ulps of 10 k.
    for key, peak in explicit.peaks.items():
        assert check.peaks[key] == pytest.approx(peak, rel=1e-12)
    # Sampled over 0 to 10 s only, the stretched sigmoid would miss stage 2's
    # first move down, at 2.5 + 5 s before the stretch.
    short = check_reference(time_scaled(ref, k), rig, t=t)
    assert short.times["speed", 1] < 10.0 < check.times["speed", 1]
