"""Replay and identification against runs whose truth is known.

* A recording made by the package's own rig loop replays to itself.
* The metrics against closed forms (a first-order step's settling time, a
  second-order step's overshoot, a damped sinusoid's ringing).
* Identification recovers known parameters from synthetic recordings with
  noise, within its stated standard errors.
* Parameters save to JSON and load back; malformed input is refused.
"""

import json
import math

import numpy as np
import pytest
import control as ct

import tlfm
from tlfm.estimation.measurement import quanser_encoder_counts
from tlfm.recordings import Recording, identify, replay, replay_metrics

DT = 0.002
IN = ["theta_ref[0]", "theta_ref[1]", "theta[0]", "theta[1]", "gauge[0]"]


def _controller():
    """PD in amperes on both hubs, a rate from a filter state, and gauge 1
    fed back: a dynamic controller reading every kind of rig signal."""
    a, td = 0.8, 0.01
    A = a * np.eye(2)
    B = np.hstack([np.zeros((2, 2)), (1 - a) * np.eye(2), np.zeros((2, 1))])
    kp, kd = np.array([2.6, 1.1]), np.array([0.36, 0.15])
    C = np.diag(kd / td) * (1 - a) / (1 - a)
    D = np.hstack([np.diag(kp), -np.diag(kp + kd / td), np.array([[-3.0], [0.0]])])
    return ct.ss(A, B, C, D, DT, inputs=IN, outputs=["i_cmd[0]", "i_cmd[1]"],
                 name="pdg")


def _recording(params, T=2.0, noise=None, seed=0, gauge_on=(0.3, 0.1), n_modes=1):
    loop = tlfm.rig_loop(_controller(), params, n_modes=n_modes, gauge_on=gauge_on)
    t = np.arange(0, T, DT)
    ref = np.vstack([np.where(t > 0.4, 0.3, 0.0) + 0.1 * np.sin(3 * t),
                     np.where(t > 1.0, -0.2, 0.0)])
    made = loop.simulate(t, ref, loop.initial_state())
    channels = {n: made.outputs[k].copy() for k, n in enumerate(loop.output_labels[:10])}
    if noise:
        rng = np.random.default_rng(seed)
        for name, std in noise.items():
            for i in (0, 1):
                channels[f"{name}[{i}]"] = channels[f"{name}[{i}]"] + rng.normal(
                    0.0, std, t.size)
    return Recording(t, channels, source="synthetic")


@pytest.fixture(scope="module")
def truth():
    return tlfm.TLFMParameters.quanser_2dsfl().replace(
        Beq1=1.9, Beq2=0.3, coulomb1=0.9, coulomb2=0.2, zeta1=0.03)


def test_a_recording_made_by_the_rig_loop_replays_to_itself(truth):
    rec = _recording(truth)
    again = replay(rec, _controller(), truth, n_modes=1)
    for name, e in again.metrics.errors.items():
        assert e["rms"] == 0.0, name
    assert again.simulated.channels == rec.channels
    # A wrong parameter does not: the check can fail.
    other = replay(rec, _controller(), truth.replace(coulomb1=0.5), n_modes=1)
    assert other.metrics.errors["theta[0]"]["rms"] > 1e-4


def test_a_run_that_starts_off_zero_with_its_gauges_on_replays_to_itself(truth):
    """The gauges read their slope times the hub angle (`gauge_rows`): a run
    that starts at rest away from zero with both gauges on, each with its
    own zero, replays to itself only if the replay's zeros allow for it."""
    params = truth.replace(gauge_slope1=0.02, gauge_slope2=-0.03)
    loop = tlfm.rig_loop(_controller(), params, n_modes=1, gauge_on=(None, None))
    counts = quanser_encoder_counts(params)
    theta0 = np.array([32000 * 2 * math.pi / counts[0], -16000 * 2 * math.pi / counts[1]])
    t = np.arange(0, 1.0, DT)
    ref = theta0[:, None] + np.vstack([np.where(t > 0.2, 0.1, 0.0), 0 * t])
    # The controller's filter at rest on the hub angles (its steady state).
    x0 = loop.initial_state(theta0, controller_state=theta0, gauge_zero=(1e-3, -2e-3))
    made = loop.simulate(t, ref, x0)
    rec = Recording(t, {n: made.outputs[k] for k, n in enumerate(loop.output_labels[:10])})
    assert abs(rec["gauge[1]"][0] - (-0.03 * theta0[1] - 2e-3)) < 1e-12
    again = replay(rec, _controller(), params, n_modes=1)
    for name, e in again.metrics.errors.items():
        assert e["rms"] < 1e-12, name


def test_step_metrics_against_closed_forms():
    t = np.arange(0, 6, DT)
    ref = np.where(t >= 1.0, 1.0, 0.0)
    tau = 0.2
    first = np.where(t >= 1.0, 1 - np.exp(-(t - 1.0) / tau), 0.0)
    zeta, wn = 0.3, 8.0
    wd = wn * math.sqrt(1 - zeta ** 2)
    s = np.clip(t - 1.0, 0, None)
    second = np.where(t >= 1.0, 1 - np.exp(-zeta * wn * s) * (
        np.cos(wd * s) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * s)), 0.0)
    common = {"theta_ref[0]": ref, "theta_ref[1]": 0 * t}
    measured = Recording(t, {**common, "theta[0]": first, "theta[1]": 0 * t})
    simulated = Recording(t, {**common, "theta[0]": second, "theta[1]": 0 * t})
    m = replay_metrics(measured, simulated)
    (step,) = m.steps
    # First order: within 2 % after ln(50) tau; no overshoot.
    assert step["measured"]["settling"] == pytest.approx(tau * math.log(50), abs=DT)
    assert step["measured"]["overshoot"] == 0.0
    # Second order: overshoot exp(-zeta pi / sqrt(1 - zeta^2)).
    assert step["simulated"]["overshoot"] == pytest.approx(
        math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)), rel=1e-3)
    rms = np.sqrt(np.mean((second - first) ** 2))
    assert m.errors["theta[0]"]["rms"] == pytest.approx(rms, rel=1e-12)


def test_gauge_ringing_after_a_move_against_a_damped_sinusoid():
    t = np.arange(0, 6, DT)
    ref = np.where(t >= 1.0, 0.2, 0.0)
    f, zeta = 1.85, 0.02
    w = 2 * np.pi * f / math.sqrt(1 - zeta ** 2)
    ring = np.where(t >= 1.0, 0.01 * np.exp(-zeta * w * (t - 1.0))
                    * np.cos(2 * np.pi * f * (t - 1.0)), 0.0)
    rec = Recording(t, {"theta_ref[0]": ref, "theta_ref[1]": 0 * t, "theta[0]": ref,
                        "theta[1]": 0 * t, "gauge[0]": ring})
    m = replay_metrics(rec, rec)
    (entry,) = m.gauges["gauge[0]"]["ringing"]
    assert entry["measured"]["frequency"] == pytest.approx(f, rel=2e-3)
    assert entry["measured"]["damping"] == pytest.approx(zeta, rel=5e-2)
    assert m.gauges["gauge[0]"]["peak"] == (0.01, 0.01)


def test_current_peaks_raw_and_through_the_low_pass_against_closed_forms():
    # A 1 Hz move's current of 0.5 A with a 35 Hz line of 0.05 A on the
    # measured side: the raw peak holds the line, the low-passed one (a
    # 4th-order Butterworth at 10 Hz, forward and backward: the line falls by
    # 1 / (1 + 3.5^8), the move by 1 / (1 + 0.1^8)) only the move.
    t = np.arange(0, 3, 0.002)
    move = 0.5 * np.sin(2 * np.pi * t)
    line = 0.05 * np.sin(2 * np.pi * 35 * t + 0.3)
    measured = Recording(t, {"i_m[0]": move + line})
    simulated = Recording(t, {"i_m[0]": move})
    c = replay_metrics(measured, simulated).currents["i_m[0]"]
    assert c["peak"][0] == pytest.approx(0.5, rel=1e-4)
    assert c["peak"][1] == pytest.approx(np.abs(move + line).max(), rel=1e-12)
    assert c["peak"][1] > 0.53
    for peak in c["peak_low_passed"]:
        assert peak == pytest.approx(0.5, abs=2e-3)


@pytest.mark.parametrize("step", [None, 0.05])
def test_identification_recovers_known_parameters_within_its_standard_errors(truth, step):
    """Noise as the rig's instruments have it (an encoder count is 1.5e-5
    rad; the gauges and currents a few times their resolution); with the
    default Jacobian step and a larger one."""
    noise = {"theta": 3e-5, "gauge": 2e-4, "i_m": 5e-3}
    rec = _recording(truth, noise=noise, seed=3)
    start = truth.replace(Beq1=3.0, coulomb1=0.5, zeta1=0.01)
    steps = {} if step is None else {"jacobian_step": step}
    fit = identify([(rec, _controller())], free=["Beq1", "coulomb1", "zeta1"],
                   params=start, n_modes=1, workers=1, **steps)
    for name in fit.free:
        error = getattr(fit.params, name) - getattr(truth, name)
        assert abs(error) <= 3 * fit.stderr[name], (name, error, fit.stderr[name])
        assert fit.stderr[name] < 0.1 * abs(getattr(truth, name))
    assert fit.correlation.shape == (3, 3)
    np.testing.assert_allclose(np.diag(fit.correlation), 1.0)
    for c, before in fit.residuals["start"][0].items():
        assert fit.residuals["fit"][0][c] <= before + 1e-12


def test_parameters_save_and_load(tmp_path, truth):
    path = tmp_path / "rig.json"
    truth.save(path)
    assert tlfm.TLFMParameters.load(path) == truth
    data = json.loads(path.read_text())
    data["parameters"]["Beq"] = 1.0
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"rig.json: params: unknown parameter 'Beq'"):
        tlfm.TLFMParameters.load(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not a tlfm-parameters 1 file"):
        tlfm.TLFMParameters.load(path)


@pytest.mark.parametrize("call, message", [
    (lambda rec: replay("rec", _controller()), "recording must be a tlfm.recordings"),
    (lambda rec: replay(Recording(rec.time, {"theta[0]": rec["theta[0]"]}), _controller()),
     "lacks"),
    (lambda rec: identify([(rec, _controller())], free=["Beq9"]),
     "free: unknown parameter 'Beq9'"),
    (lambda rec: identify([(rec, _controller())], free=["L1"]), "have no bounds"),
    (lambda rec: identify([(rec, _controller())], free=["Beq1"],
                          params=tlfm.TLFMParameters.quanser_2dsfl().replace(Beq1=30.0)),
     "outside its bounds"),
    (lambda rec: identify([rec], free=["Beq1"]), "must be a .recording, controller. pair"),
    (lambda rec: identify([(rec, _controller())], free=["Beq1"], jacobian_step=0.0),
     "jacobian_step must be > 0, got 0.0"),
    (lambda rec: identify([(rec, _controller())], free=["Beq1"], jacobian_step=0.7),
     "jacobian_step must be <= 0.5, got 0.7"),
    (lambda rec: identify([], free=["Beq1"]), "one .recording, controller. pair"),
])
def test_bad_arguments_are_refused_before_any_replay(call, message, truth):
    rec = _recording(truth, T=0.1)
    with pytest.raises((TypeError, ValueError), match=message):
        call(rec)


def test_the_lumped_baseline_is_python_control_s_sampled_loop():
    # replay_lumped against the same loop built by python-control: each
    # stage's lumped model sampled by control.c2d, a static law in
    # feedback by control.feedback, no clipping (a small step) and no
    # gauge switch.  The only difference is the encoders' rounding, half a
    # count per reading, which the loop's gain carries into the hub a few
    # counts at most.
    import control as ct
    from tlfm.drives import quanser_lumped_stage
    from tlfm.recordings import replay_lumped
    dt = 0.002
    t = np.arange(0, 1.0, dt)
    ref = np.where(t > 0.05, 0.02, 0.0)
    law = ct.ss([], [], [], [[1.5, -1.5, 0, 0], [0, 0, 1.0, -1.0]], dt,
                inputs=["theta_ref[0]", "theta[0]", "theta_ref[1]", "theta[1]"],
                outputs=["i_cmd[0]", "i_cmd[1]"])
    rec = Recording(t, {"theta_ref[0]": ref, "theta_ref[1]": -ref,
                        "theta[0]": 0 * t, "theta[1]": 0 * t})
    run = replay_lumped(rec, law)
    for stage, gain, r in ((0, 1.5, ref), (1, 1.0, -ref)):
        plant = ct.c2d(quanser_lumped_stage(stage + 1), dt, "zoh")[0, 0]
        loop = ct.feedback(gain * plant, 1)
        want = ct.forced_response(loop, T=t, U=r).outputs
        count = 2 * np.pi / (4096 * (100, 50)[stage])
        assert np.abs(run.simulated[f"theta[{stage}]"] - want).max() < 10 * count
        assert np.abs(want).max() > 100 * count          # the step moved it


def test_a_field_the_runs_do_not_move_has_an_infinite_standard_error(truth):
    """A breakaway level below the Coulomb one acts nowhere (the joint
    breaks away at max(stiction, coulomb)), so its Jacobian column is all
    zeros: the runs do not identify it.  Its standard error is infinite and
    its correlations NaN, and the other field's standard error is the one
    it has fitted alone: the two fits end within a tenth of a standard
    error of each other (the optimiser's tolerance), where the standard
    error, inflated for the residuals' correlation, differs by about 1e-3.

    Defects: one unidentified field making every standard error infinite
    (a singular J^T J), the others read from the wrong block."""
    rec = _recording(truth, noise={"theta": 3e-5, "gauge": 2e-4, "i_m": 5e-3}, seed=5)
    start = truth.replace(Beq1=3.0, stiction2=0.25 * truth.coulomb2)
    alone = identify([(rec, _controller())], free=["Beq1"], params=start, n_modes=1,
                     workers=1)
    both = identify([(rec, _controller())], free=["Beq1", "stiction2"], params=start,
                    n_modes=1, workers=1)
    assert both.stderr["stiction2"] == math.inf
    assert math.isfinite(both.stderr["Beq1"])
    assert abs(both.params.Beq1 - alone.params.Beq1) < 0.1 * alone.stderr["Beq1"]
    assert both.stderr["Beq1"] == pytest.approx(alone.stderr["Beq1"], rel=1e-2)
    assert np.isnan(both.correlation[1]).all() and np.isnan(both.correlation[:, 1]).all()
    assert both.correlation[0, 0] == pytest.approx(1.0)
