"""Design model and truth apart: laws and filters on fewer modes than the arm.

The arm (the truth) has 4 clamped-mass modes per link, the law and the
filter 2 clamped-free ones; every loop reads the arm through
`tlfm.modal_projection`.  Checked against a hand computation of what the
loop must evaluate (the law on ``P x``, the arm's own dynamics), the fused
loops against the interconnection of the same blocks, and a truth with the
design's modes against today's run.  Both paths (numpy and compiled).
"""

import warnings

import control as ct
import numpy as np
import pytest
from conftest import EPS

import tlfm
from tlfm.loops import FusedClosedLoop

pytestmark = pytest.mark.usefixtures("path")

TRUTH = {"n_modes": 4, "mode_shapes": "clamped-mass"}


def _state(plant, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros(plant.nstates)
    nq = plant.nstates // 2
    x[:2] = (0.3, -0.2)
    x[2:nq] = rng.normal(size=nq - 2) * 1e-4
    x[nq:nq + 2] = (0.5, -0.4)
    x[nq + 2:] = rng.normal(size=nq - 2) * 1e-3
    return x


@pytest.mark.parametrize("fused", [True, False])
def test_continuous_loop_evaluates_the_law_on_the_projected_state(fused):
    truth = tlfm.plant(**TRUTH)
    ctrl = tlfm.damped_backstepping_controller()
    traj = tlfm.paper_trajectory()
    loop = tlfm.closed_loop(truth, ctrl, traj, fused=fused)
    assert isinstance(loop, FusedClosedLoop) == fused
    t, x = 0.3, _state(truth)
    P = tlfm.modal_projection(truth.model, ctrl.law.model)
    reference = traj.trajectory.at(t)
    tau = ctrl.law(P @ x, np.asarray(reference))[0]
    expected = truth.dynamics(t, x, np.r_[tau, 0.0, 0.0])
    got = loop.dynamics(t, x, [0.0, 0.0])
    nq = truth.model.nq
    cond = np.linalg.cond(truth.model.mass_matrix(x[:nq]))
    bound = 1e3 * EPS * cond * np.abs(expected).max()
    assert np.abs(got - expected).max() <= bound
    # The outputs: the arm's, then the law's torque on the projection.
    y = loop.output(t, x, [0.0, 0.0])
    k = loop.output_labels.index("tau[0]")
    assert np.allclose(y[k:k + 2], tau, rtol=1e-12, atol=1e-12 * np.abs(tau).max())


def test_continuous_fused_and_interconnected_follow_the_same_trajectory():
    truth = tlfm.plant(**TRUTH)
    blocks = truth, tlfm.damped_backstepping_controller(), tlfm.paper_trajectory()
    x0 = np.zeros(truth.nstates)
    x0[:2] = 0.01
    T = np.linspace(0.0, 0.01, 11)
    kw = {"solve_ivp_method": "LSODA",
          "solve_ivp_kwargs": {"rtol": 1e-9, "atol": 1e-12}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tlfm.StiffIntegrationWarning)
        a = ct.input_output_response(tlfm.closed_loop(*blocks), T, 0, x0, **kw)
        b = ct.input_output_response(tlfm.closed_loop(*blocks, fused=False), T, 0, x0, **kw)
    # Two integrations to rtol 1e-9: a few hundred times it, globally.
    scale = np.abs(a.states).max(axis=1, keepdims=True) + 1e-9
    assert np.abs((a.states - b.states) / scale).max() <= 1e-5


def _sampled(fused, estimator=False, drive=None):
    truth = tlfm.plant(**TRUTH)
    ctrl, traj = tlfm.damped_backstepping_controller(), tlfm.paper_trajectory()
    if not estimator:
        loop = tlfm.sampled_state_feedback_loop(truth, ctrl, traj, 1e-3, fused=fused,
                                                drive=drive)
        x0 = np.zeros(truth.nstates)
    else:
        design_sensors = tlfm.sensors(dt=1e-3)
        arm_sensors = tlfm.sensors(n_modes=4, mode_shapes="clamped-mass", dt=1e-3)
        est = tlfm.kalman_estimator(None, 1e-3, design_sensors, Qn=[1e-4, 1e-4])
        loop = tlfm.output_feedback_loop(truth, ctrl, traj, est, arm_sensors,
                                         fused=fused, drive=drive)
        x0 = np.r_[np.zeros(truth.nstates), est.initial_state]
    x0[:2] = 0.01
    x0[3] = 1e-4
    return loop, x0


@pytest.mark.parametrize("estimator", [False, True])
def test_sampled_fused_and_interconnected_agree(estimator):
    T = np.arange(6) * 1e-3
    fused, x0 = _sampled(True, estimator)
    wired, _ = _sampled(False, estimator)
    assert type(fused).__name__ == "SampledLoop"
    assert (fused.projection is None) == estimator
    a = fused.simulate(T, 0.0, x0)
    b = ct.input_output_response(wired, T, 0.0, x0)
    # The same arithmetic in another order: rounding, grown over 6 samples
    # of hundreds of RK4 substeps.
    scale = np.abs(a.states).max(axis=1, keepdims=True) + 1e-12
    assert np.abs((a.states - b.states) / scale).max() <= 1e-8
    k = a.output_labels.index("tau[0]")
    j = b.output_labels.index("tau[0]")
    assert np.allclose(a.outputs[k:k + 2], b.outputs[j:j + 2], rtol=1e-8, atol=1e-10)


def test_sampled_state_feedback_law_reads_the_projection():
    loop, x0 = _sampled(True)
    r = loop.simulate(np.arange(2) * 1e-3, 0.0, x0)
    law = loop.controller.law
    P = tlfm.modal_projection(loop.plant.model, law.model)
    tau = law(P @ x0, np.asarray(loop.trajectory.trajectory.at(0.0)))[0]
    k = r.output_labels.index("tau[0]")
    assert np.allclose(r.outputs[k:k + 2, 0], tau, rtol=1e-12, atol=0)


def test_output_feedback_with_drives_on_the_truth():
    loop, x0 = _sampled(True, estimator=True,
                        drive=tlfm.joint_drives(tlfm.TLFMParameters.paper(), "current"))
    r = loop.simulate(np.arange(5) * 1e-3, 0.0, x0)
    assert np.isfinite(r.states).all()
    assert "i_m[0]" in r.output_labels


def test_a_truth_with_the_design_modes_is_todays_run():
    today = tlfm.paper_scenario(t_final=0.3)
    same = tlfm.paper_scenario(t_final=0.3, truth_modes=2, truth_shapes="clamped-free")
    assert not same.has_truth
    assert np.array_equal(today.initial_state, same.initial_state)
    a, b = today.simulate(step=0.01), same.simulate(step=0.01)
    assert np.array_equal(a.states, b.states)
    # The projected path with the identity: the law on its own evaluation
    # of the terms instead of the plant's, to the solver's tolerance.
    plant, ctrl, traj = today.plant(), today.controller(), today.trajectory
    projected = FusedClosedLoop(plant, ctrl, traj, None, None, "projected",
                                design_model=tlfm.TLFMModel())
    assert np.array_equal(projected.projection, np.eye(12))
    T = np.linspace(0.0, 0.3, 31)
    kw = {"solve_ivp_kwargs": {"rtol": 1e-10, "atol": 1e-12}}
    c = ct.input_output_response(projected, T, 0, today.initial_state, **kw)
    d = ct.input_output_response(tlfm.closed_loop(plant, ctrl, traj), T, 0,
                                 today.initial_state, **kw)
    scale = np.abs(d.states).max(axis=1, keepdims=True)
    assert np.abs((c.states - d.states) / scale).max() <= 1e-6


def test_scenario_builds_plant_on_the_truth_and_laws_on_the_design():
    s = tlfm.paper_scenario(t_final=0.05, truth_modes=4, truth_shapes="clamped-mass")
    assert s.has_truth and s.plant().n_modes == 4 and s.controller().n_modes == 2
    x0 = s.initial_state
    assert x0.size == 20
    # Eq (26)'s deflection, read back in the design model: what it was.
    back = tlfm.modal_projection(s.truth_model(), s.design_model()) @ x0
    design = tlfm.paper_scenario(t_final=0.05).initial_state
    assert np.abs(back - design).max() < 0.05 * np.abs(design).max()
    loop = s.closed_loop(controller=tlfm.lqr_controller())
    assert loop.projection.shape == (12, 20)
    run = tlfm.paper_output_feedback(scenario=s, controller=tlfm.damped_backstepping_controller())
    resp = run.simulate()
    assert resp.states.shape[0] == 20 + 12 + 144 and np.isfinite(resp.states).all()


def test_a_larger_design_than_the_arm_runs_on_the_numpy_path():
    from tlfm import _compiled
    loop = tlfm.closed_loop(tlfm.plant(n_modes=1), tlfm.damped_backstepping_controller(),
                            tlfm.paper_trajectory())
    assert loop.projection.shape == (12, 8)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        kernel = loop.compiled_kernel()
    assert kernel is None
    if _compiled.enabled():
        assert any(issubclass(w.category, tlfm.NumpyPathWarning) for w in caught)


def test_wrong_wiring_is_still_refused():
    truth, traj = tlfm.plant(**TRUTH), tlfm.paper_trajectory()
    with pytest.raises(ValueError, match="reads n_modes=2 per link but the plant"):
        tlfm.sampled_state_feedback_loop(truth, tlfm.pd_controller(), traj, 1e-3)
    with pytest.raises(TypeError, match="design_model must be a TLFMModel"):
        tlfm.closed_loop(truth, tlfm.lqr_controller(), traj, design_model="cf")
    with pytest.raises(ValueError, match="design_model=.* is not the basis"):
        tlfm.closed_loop(truth, tlfm.damped_backstepping_controller(), traj,
                         design_model=tlfm.TLFMModel(mode_shapes="clamped-mass"))
    est = tlfm.kalman_estimator(None, 1e-3, tlfm.sensors(dt=1e-3), Qn=[1e-4, 1e-4])
    # The filter's own sensors read the design model, not the arm.
    with pytest.raises(ValueError, match="sensors read"):
        tlfm.output_feedback_loop(truth, tlfm.damped_backstepping_controller(), traj, est)
    arm_sensors = tlfm.sensors(n_modes=4, mode_shapes="clamped-mass", dt=1e-3)
    with pytest.raises(ValueError, match="is not in the basis of the estimator"):
        tlfm.output_feedback_loop(
            truth, tlfm.damped_backstepping_controller(mode_shapes="clamped-mass"),
            traj, est, arm_sensors)
    with pytest.raises(ValueError, match="controller inputs must be the reference"):
        tlfm.output_feedback_loop(truth, tlfm.pd_controller(n_modes=4), traj, est,
                                  arm_sensors)


def test_bad_truth_arguments_are_refused_by_name():
    with pytest.raises(ValueError, match="truth_shapes must be one of"):
        tlfm.paper_scenario(truth_shapes="pinned")
    with pytest.raises(ValueError, match="truth_modes"):
        tlfm.paper_scenario(truth_modes=0)
    with pytest.raises(ValueError, match="mode_shapes must be one of"):
        tlfm.paper_scenario(mode_shapes="free")


def test_a_driven_truth_is_read_through_the_projection():
    # The arm behind its drives (an interconnection carrying no model of its
    # own): the loop finds the arm's model inside and projects its state.
    truth = tlfm.plant(**TRUTH)
    driven = tlfm.drives.driven_plant(truth, "current")
    ctrl, traj = tlfm.damped_backstepping_controller(), tlfm.paper_trajectory()
    loop = tlfm.closed_loop(driven, ctrl, traj)
    t, x = 0.3, _state(truth, seed=1)
    P = tlfm.modal_projection(truth.model, ctrl.law.model)
    tau = ctrl.law(P @ x, np.asarray(traj.trajectory.at(t)))[0]
    expected = driven.dynamics(t, x, np.r_[tau, 0.0, 0.0])
    got = loop.dynamics(t, x, np.zeros(loop.ninputs))
    nq = truth.model.nq
    cond = np.linalg.cond(truth.model.mass_matrix(x[:nq]))
    assert np.abs(got - expected).max() <= 1e3 * EPS * cond * np.abs(expected).max()
    # A plant with no model at all, outputting 4 modes per link: refused.
    bare = ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x,
                    states=truth.state_labels, outputs=truth.state_labels,
                    inputs=["tau[0]", "tau[1]", "tau_d[0]", "tau_d[1]"], name="bare")
    with pytest.raises(ValueError, match="plant outputs 4 per link and carries no"):
        tlfm.closed_loop(bare, ctrl, traj)
