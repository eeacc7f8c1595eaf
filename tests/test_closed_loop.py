"""closed_loop: the fused system against python-control's interconnect."""

import control as ct
import numpy as np
import pytest

import tlfm

KW = dict(solve_ivp_method="RK45", solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-11))


def _both(scenario, **blocks):
    plant, ctrl, traj = scenario.plant(), scenario.controller(), scenario.trajectory
    fused = tlfm.closed_loop(plant, ctrl, traj, fused=True, **blocks)
    inter = tlfm.closed_loop(plant, ctrl, traj, fused=False, **blocks)
    return fused, inter


@pytest.mark.parametrize("blocks", [
    dict(disturbance=tlfm.disturbance("sinusoid", [0.05, 0.02], frequency=1.5)),
    dict(noise=tlfm.measurement_noise(["theta", "dtheta"], std=1e-4, dt=0.01, seed=2)),
])
def test_fused_equals_interconnect_with_disturbance_or_noise(blocks, path):
    scenario = tlfm.paper_scenario(t_final=0.3)
    fused, inter = _both(scenario, **blocks)
    assert isinstance(fused, tlfm.FusedClosedLoop)
    assert fused.output_labels == inter.output_labels
    assert fused.input_labels == inter.input_labels
    assert (fused.input_labels == []) == ("disturbance" in blocks)
    assert fused.state_labels[:12] == scenario.plant().state_labels
    T = scenario.time_points(3e-3)
    a = ct.input_output_response(fused, T, 0, scenario.initial_state, **KW)
    b = ct.input_output_response(inter, T, 0, scenario.initial_state, **KW)
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=1e-6, atol=1e-9)


def test_rest_to_rest_move_is_fused_and_equals_interconnect(path):
    scenario = tlfm.paper_scenario(t_final=0.3)
    plant, ctrl = scenario.plant(), scenario.controller()
    move = tlfm.rest_to_rest_trajectory([0.0, 0.0], [0.3, -0.2], duration=0.2)
    fused = tlfm.closed_loop(plant, ctrl, move)
    assert isinstance(fused, tlfm.FusedClosedLoop)
    inter = tlfm.closed_loop(plant, ctrl, move, fused=False)
    T = scenario.time_points(3e-3)
    a = ct.input_output_response(fused, T, 0, scenario.initial_state, **KW)
    b = ct.input_output_response(inter, T, 0, scenario.initial_state, **KW)
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=1e-6, atol=1e-9)


def test_true_plant_different_from_the_nominal_model(path):
    scenario = tlfm.paper_scenario(t_final=0.3)
    true = scenario.params.replace(Mp=0.16, EI2=1.05 * scenario.params.EI2)
    plant = tlfm.plant(true)
    ctrl, traj = scenario.controller(), scenario.trajectory
    T = scenario.time_points(3e-3)
    a = ct.input_output_response(tlfm.closed_loop(plant, ctrl, traj), T, 0,
                                 scenario.initial_state, **KW)
    b = ct.input_output_response(tlfm.closed_loop(plant, ctrl, traj, fused=False), T, 0,
                                 scenario.initial_state, **KW)
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=1e-6, atol=1e-9)


def test_external_disturbance_input_and_params_override(path):
    scenario = tlfm.paper_scenario(t_final=0.3)
    fused, inter = _both(scenario)
    assert fused.input_labels == ["tau_d[0]", "tau_d[1]"]
    T = scenario.time_points(3e-3)
    U = np.zeros((2, T.size))
    U[0] = 0.05 * (T > 0.1)
    kw = dict(params={"Mp": 0.2}, **KW)
    a = ct.input_output_response(fused, T, U, scenario.initial_state, **kw)
    b = ct.input_output_response(inter, T, U, scenario.initial_state, **kw)
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=1e-6, atol=1e-9)
    # The override changed the plant only: the response differs from nominal.
    c = ct.input_output_response(fused, T, U, scenario.initial_state, **KW)
    assert np.abs(a.outputs[0] - c.outputs[0]).max() > 1e-5


def test_every_signal_is_reachable_by_name():
    loop = tlfm.paper_scenario().closed_loop(
        disturbance=tlfm.disturbance("step", 0.1),
        noise=tlfm.measurement_noise(["theta"], std=1e-4))
    for name in ["tau[0]", "tau[1]", "e1[0]", "e2[1]", "V", "theta_d[1]", "ddtheta_d[0]",
                 "y_tip[1]", "p_tip[0]", "delta[3]", "tau_d[1]", "theta_meas[0]"]:
        assert name in loop.output_labels


def test_mismatched_blocks_raise():
    plant = tlfm.plant(n_modes=3)
    ctrl = tlfm.backstepping_controller(n_modes=2)
    # A law without a model on another number of modes: names alone would
    # connect link 1's third mode where it expects link 2's first.
    with pytest.raises(ValueError, match="reads n_modes=2 per link but the plant "
                                         "has n_modes=3"):
        tlfm.closed_loop(plant, tlfm.pd_controller(n_modes=2), tlfm.paper_trajectory())
    reads_speed = ct.nlsys(None, lambda t, x, u, p: np.zeros(2), inputs=["speed"],
                           outputs=["tau[0]", "tau[1]"])
    with pytest.raises(ValueError, match=r"controller inputs \['speed'\] are not plant"):
        tlfm.closed_loop(tlfm.plant(), reads_speed, tlfm.paper_trajectory())
    with pytest.raises(TypeError, match="plant must be a python-control system"):
        tlfm.closed_loop("arm", ctrl, tlfm.paper_trajectory())
    noise = tlfm.measurement_noise(["theta"], std=1e-3)
    with pytest.raises(ValueError, match="fused=True, but the controller is not a tlfm.TrackingController"):
        tlfm.closed_loop(tlfm.plant(), ct.nlsys(None, lambda t, x, u, p: u[:7],
                                                inputs=ctrl.input_labels,
                                                outputs=ctrl.output_labels),
                         tlfm.paper_trajectory(), noise=noise, fused=True)


def test_scenario_values_are_checked():
    with pytest.raises(ValueError, match="t_final must be > 0"):
        tlfm.paper_scenario(t_final=0.0)
    with pytest.raises(ValueError, match="c1 must be positive definite"):
        tlfm.paper_scenario(c1=(2.0, -1.0))
    with pytest.raises(TypeError, match="params must be TLFMParameters"):
        tlfm.paper_scenario(params={"Mp": 0.1})
    with pytest.raises(ValueError, match="n_modes must be >= 1"):
        tlfm.paper_scenario(n_modes=0)
    with pytest.raises(ValueError, match="rtol must be > 0"):
        tlfm.paper_scenario(t_final=0.1).simulate(rtol=0.0)


def test_initial_state_reads_equation_26(path):
    s = tlfm.paper_scenario()
    np.testing.assert_array_equal(s.initial_state,
                                  [0.01, 0.01, 0, 1e-4, 0, 1e-4] + [0] * 6)
    three = tlfm.paper_scenario(n_modes=3).initial_state
    np.testing.assert_array_equal(three[:8], [0.01, 0.01, 0, 1e-4, 0, 0, 1e-4, 0])


def test_failed_integration_says_so():
    # A softer link 1 destabilises the loop (5 % is enough, see
    # test_controller; 20 % diverges within 0.1 s rather than after 5 s of
    # growing oscillation): the integration fails, and the error says which
    # scenario and why.
    s = tlfm.paper_scenario(t_final=6.0)
    true = s.params.replace(EI1=0.8 * s.params.EI1)
    with pytest.raises(RuntimeError, match="paper scenario integration failed: the loop "
                                           "diverged after"):
        s.simulate(plant_params=true, step=1e-2, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("build", [
    lambda p, c, t, **kw: tlfm.closed_loop(p, c, t, **kw),
    lambda p, c, t, **kw: tlfm.sampled_state_feedback_loop(p, c, t, 1e-3, **kw),
], ids=["continuous", "sampled"])
def test_loops_name_the_block_without_its_ports(build):
    plant, ctrl = tlfm.plant(), tlfm.backstepping_controller()
    reference = tlfm.paper_trajectory()
    wrong = ct.nlsys(None, lambda t, x, u, p: np.zeros(2), inputs=0,
                     outputs=["a", "b"], name="wrong")
    with pytest.raises(ValueError, match=r"trajectory must output \['theta_d\[0\]'"):
        build(plant, ctrl, wrong)
    with pytest.raises(ValueError, match="disturbance must output tau_d"):
        build(plant, ctrl, reference, disturbance=wrong)
