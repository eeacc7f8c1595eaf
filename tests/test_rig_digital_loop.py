"""The rig's digital loop (tlfm.rig_loop) against independent computations.

* Small motions of the frictionless arm under a linear controller: the
  loop equals the discrete-time closed loop python-control builds from the
  arm's exact linearisation at rest, discretised with a zero-order hold
  (`control.c2d`), to the size of the neglected nonlinear terms.
* The sensors: encoder counts, the gauges' readings recomputed here from the
  mode shapes, their switch-on and bias removal; the drives: the current
  limit and a first-order lag's closed form; a controller at five times the
  loop's sample time holding its output.
* The compiled run against the numpy path, and python-control's own
  simulation of the loop against its fast ``simulate``.
"""

import math

import numpy as np
import pytest
import control as ct

import tlfm
from tlfm import _compiled

DT = 0.002
PD_INPUTS = ["theta_ref[0]", "theta_ref[1]", "theta[0]", "theta[1]"]


def _pd(kp=(6.0, 2.0), dt=DT, name="pd"):
    """i = kp (theta_ref - theta), per joint, as a static discrete system."""
    D = np.hstack([np.diag(kp), -np.diag(kp)])
    return ct.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), D, dt,
                 inputs=PD_INPUTS, outputs=["i_cmd[0]", "i_cmd[1]"], name=name)


def _damped_pd(dt=DT, kp=(2.6, 1.1), kd=(0.36, 0.15), td=0.01):
    """A PD in amperes whose rate is a dirty derivative, (theta - z) / td, of
    a first-order filter state z per joint (about 10 rad/s on each joint)."""
    kp, kd = np.array(kp), np.array(kd)
    A = (1 - dt / td) * np.eye(2)
    B = np.hstack([np.zeros((2, 2)), dt / td * np.eye(2)])
    C = np.diag(kd / td)
    D = np.hstack([np.diag(kp), -np.diag(kp + kd / td)])
    return ct.ss(A, B, C, D, dt, inputs=PD_INPUTS, outputs=["i_cmd[0]", "i_cmd[1]"],
                 name="pdf")


@pytest.fixture(scope="module")
def smooth_rig():
    """The preset without friction, with its joint damping (no stiff pole)."""
    return tlfm.TLFMParameters.quanser_2dsfl()


def _channel(loop, response, name):
    return response.outputs[loop.output_labels.index(name)]


def test_small_motions_equal_pythoncontrols_discrete_closed_loop(smooth_rig, path):
    """Independent of the loop's code: the arm's exact linearisation at rest
    (`TLFMModel.rest_linearization`), sampled by `control.c2d`, closed by
    `control.feedback` with the controller, simulated by
    `control.forced_response`.  A 1e-3 rad reference keeps the nonlinear
    terms (quadratic in the rates) at ~1e-6 of the motion.

    Defects: torque per ampere wrong, the command applied a sample late or
    early, a sensor reading the wrong joint, the controller's state not
    advanced."""
    ctrl = _damped_pd()
    loop = tlfm.rig_loop(ctrl, smooth_rig, encoder_counts=(0, 0), n_modes=2)
    model = loop.plant.model
    nq = model.nq
    A, B = model.rest_linearization(np.zeros(nq))
    ktg = np.array([8.925, 0.87])
    arm = ct.ss(A, B * ktg, np.eye(2 * nq)[:2], 0)          # theta from i_cmd
    arm_d = ct.c2d(arm, DT, "zoh")
    # The controller's inputs: theta_ref (external) and theta (fed back).
    ref_part = ct.ss(ctrl.A, ctrl.B[:, :2], ctrl.C, ctrl.D[:, :2], DT)
    fb_part = ct.ss(ctrl.A, ctrl.B[:, 2:], ctrl.C, ctrl.D[:, 2:], DT)
    # u = fb(theta) + ref(r): series of ref into the feedback loop.
    closed = ct.feedback(arm_d, fb_part, sign=1)
    assert np.abs(np.linalg.eigvals(closed.A)).max() < 1      # a stable loop
    path = ct.series(ct.ss(ref_part.A, ref_part.B, ref_part.C, ref_part.D, DT), closed)
    T = np.arange(0, 1.0, DT)
    U = np.zeros((2, T.size))
    U[0], U[1] = 1e-3, -5e-4
    expected = ct.forced_response(path, T, U).outputs
    response = loop.simulate(T, U, loop.initial_state())
    theta = np.vstack([_channel(loop, response, f"theta[{i}]") for i in range(2)])
    # The RK4 steps' error on the links' modes and the neglected terms.
    scale = np.abs(expected).max()
    np.testing.assert_allclose(theta, expected, rtol=0, atol=1e-3 * scale)
    assert np.abs(theta - expected).max() < 1e-2 * np.abs(expected[:, -1]).max()


def test_sensors_read_the_rig_as_its_software_does(smooth_rig, path):
    ctrl = _pd()
    counts = (409600, 204800)
    loop = tlfm.rig_loop(ctrl, smooth_rig.replace(gauge_gain1=1.3, gauge_gain2=0.8,
                                                  gauge_slope1=0.02, gauge_slope2=-0.01),
                         encoder_counts=counts, gauge_on=(0.5, 0.1))
    T = np.arange(0, 1.2, DT)
    U = np.zeros((2, T.size))
    U[0], U[1] = 0.3, -0.2
    r = loop.simulate(T, U, loop.initial_state())
    nq = loop.plant.model.nq
    q = r.states[:nq]
    # Encoders: whole counts, within half a count of the hub angle.
    for i, c in enumerate(counts):
        step = 2 * math.pi / c
        reading = _channel(loop, r, f"theta[{i}]")
        np.testing.assert_allclose(reading / step, np.round(reading / step), atol=1e-6)
        assert np.all(np.abs(reading - q[i]) <= 0.5 * step * (1 + 1e-9))
    # Gauges: L/3 w''(0) from the shapes' curvature at the root, times the gain,
    # plus the slope times the gauge's own hub angle, 0 before switch-on,
    # then minus the mean of the readings before it.
    model, p = loop.plant.model, loop.plant.model.params
    n = model.n_modes
    for i, (gain, slope, L, on) in enumerate(((1.3, 0.02, p.L1, 0.5),
                                              (0.8, -0.01, p.L2, 0.1))):
        curvature = model.mode_shapes[i](0.0, derivative=2) / L ** 2
        raw = (gain * (L / 3) * (curvature @ q[2 + i * n:2 + (i + 1) * n])
               + slope * q[i])
        before = T < on - 1e-9
        expected = np.where(before, 0.0, raw - raw[before].mean())
        np.testing.assert_allclose(_channel(loop, r, f"gauge[{i}]"), expected,
                                   rtol=0, atol=1e-12 * np.abs(raw).max())
        assert np.abs(raw).max() > 1e-4          # the links do bend


def test_drives_limit_and_lag_the_current(smooth_rig, path):
    """The current limit, and a first-order lag's closed form: after a step
    command i_c from i_0, i(t_k) = i_c + (i_0 - i_c) exp(-t_k / tau)."""
    ctrl = _pd(kp=(50.0, 50.0))
    tau = (3e-3, 1e-3)
    loop = tlfm.rig_loop(ctrl, smooth_rig.replace(current_lag1=tau[0],
                                                  current_lag2=tau[1]))
    T = np.arange(0, 0.05, DT)
    U = np.zeros((2, T.size))
    U[0], U[1] = 0.5, -0.5                      # 25 A asked: the limits bind
    r = loop.simulate(T, U, loop.initial_state())
    for i, (limit, lag) in enumerate(zip((0.94, 1.2), tau)):
        cmd = _channel(loop, r, f"i_cmd[{i}]")
        np.testing.assert_array_equal(np.abs(cmd[:5]), limit)
        current = _channel(loop, r, f"i_m[{i}]")
        # Command at k applies from t_k: i_m[k] answers the commands before.
        k = np.arange(5)
        expected = np.sign(cmd[0]) * limit * (1 - np.exp(-T[k] / lag))
        np.testing.assert_allclose(current[k], expected, rtol=1e-12, atol=1e-15)


def test_an_ideal_current_source_delivers_the_last_command(smooth_rig, path):
    loop = tlfm.rig_loop(_damped_pd(), smooth_rig)
    T = np.arange(0, 0.3, DT)
    U = np.full((2, T.size), 0.05)
    r = loop.simulate(T, U, loop.initial_state())
    for i in range(2):
        cmd, current = _channel(loop, r, f"i_cmd[{i}]"), _channel(loop, r, f"i_m[{i}]")
        assert current[0] == 0.0 and np.abs(cmd).max() > 0.01
        np.testing.assert_array_equal(current[1:], cmd[:-1])


def test_a_slower_controller_holds_its_output_between_its_samples(smooth_rig, path):
    """A 10 ms controller in the 2 ms loop: its output changes only every
    fifth sample and equals a direct evaluation on the sensors' readings
    there."""
    slow = _damped_pd(dt=5 * DT)
    loop = tlfm.rig_loop(slow, smooth_rig, encoder_counts=(0, 0))
    T = np.arange(0, 0.2, DT)
    U = np.full((2, T.size), 0.05)
    r = loop.simulate(T, U, loop.initial_state())
    cmd = np.vstack([_channel(loop, r, f"i_cmd[{i}]") for i in range(2)])
    for k in range(T.size):
        if k % 5:
            np.testing.assert_array_equal(cmd[:, k], cmd[:, k - k % 5])
    # At the controller's samples: its own equations on what the loop read.
    xc = np.zeros(2)
    for k in range(0, T.size, 5):
        u = np.r_[U[:, k], _channel(loop, r, "theta[0]")[k],
                  _channel(loop, r, "theta[1]")[k]]
        y = slow.C @ xc + slow.D @ u
        np.testing.assert_allclose(cmd[:, k], np.clip(y, [-0.94, -1.2], [0.94, 1.2]),
                                   rtol=1e-12, atol=1e-15)
        xc = slow.A @ xc + slow.B @ u


def test_pythoncontrol_simulates_the_loop_as_its_fast_path(smooth_rig, monkeypatch):
    monkeypatch.setenv(_compiled.ENV_VAR, "0")
    p = smooth_rig.replace(coulomb1=0.6, coulomb2=0.1)
    loop = tlfm.rig_loop(_damped_pd(), p, gauge_on=(0.02, 0.01))
    T = np.arange(0, 0.06, DT)
    U = np.full((2, T.size), 0.1)
    fast = loop.simulate(T, U, loop.initial_state())
    slow = ct.input_output_response(loop, T, U, loop.initial_state())
    np.testing.assert_array_equal(fast.outputs, slow.outputs)
    np.testing.assert_array_equal(fast.states, slow.states)


@pytest.mark.skipif(not _compiled.enabled(), reason="compiled core off")
def test_compiled_run_equals_the_numpy_path(smooth_rig, monkeypatch):
    p = smooth_rig.replace(coulomb1=0.9, coulomb2=0.2, current_lag1=1e-3)
    loop = tlfm.rig_loop(_damped_pd(), p, gauge_on=(0.2, 0.1), gauge_quantum=1e-5)
    T = np.arange(0, 0.8, DT)
    U = np.zeros((2, T.size))
    U[0], U[1, T > 0.4] = 0.3, -0.2
    compiled = loop.simulate(T, U, loop.initial_state())
    monkeypatch.setenv(_compiled.ENV_VAR, "0")
    numpy_path = loop.simulate(T, U, loop.initial_state())
    # Same operations in the same order but for the sums of the kernels'
    # loops: a few ulps of each channel's scale per sample, grown by the
    # loop over 400 samples; a stick/slip decision that rounding flipped
    # would show as a difference of the step's size instead.
    for a, b in ((compiled.outputs, numpy_path.outputs),
                 (compiled.states, numpy_path.states)):
        scale = np.abs(b).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(a - b) <= 1e-9 * scale)


@pytest.mark.parametrize("change, message", [
    (dict(controller="not a system"), "controller must be a python-control system"),
    (dict(i_max=(0.9, -1.0)), "i_max must be > 0"),
    (dict(dt=-0.002), "dt must be > 0"),
    (dict(gauge_on=(1.0,)), "gauge_on must be a pair"),
    (dict(substeps=0), "substeps must be >= 1"),
    (dict(params="quanser"), "params must be TLFMParameters"),
])
def test_bad_arguments_are_refused_naming_them(change, message):
    kwargs = dict(controller=_pd())
    kwargs.update(change)
    with pytest.raises((TypeError, ValueError), match=message):
        tlfm.rig_loop(**kwargs)


def test_a_controller_that_reads_what_the_rig_does_not_give_is_refused():
    bad = ct.ss([], [], [], [[1.0, -1.0]], DT, inputs=["theta_ref[0]", "delta[0]"],
                outputs=["i_cmd[0]"])
    with pytest.raises(ValueError, match=r"reads \['delta\[0\]'\]"):
        tlfm.rig_loop(bad)
    odd = _pd(dt=0.003)
    with pytest.raises(ValueError, match="multiple of the loop's dt"):
        tlfm.rig_loop(odd)
