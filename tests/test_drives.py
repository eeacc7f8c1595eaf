"""Drive blocks against the DC motor's closed forms, and composed with the arm."""

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import tlfm
from tlfm.drives import (DriveLimits, LimitInterval, current_drive, driven_plant,
                         drive_limits, limit_report, quanser_lumped_stage,
                         torque_to_current, torque_to_voltage, voltage_drive)
from tlfm.metrics import signal


@pytest.fixture(scope="module")
def rig():
    return tlfm.TLFMParameters.quanser_2dsfl()


@pytest.fixture(scope="module", params=["quanser", "paper"])
def motors(request):
    """The rig's drive constants, and the paper's (with eta_m != 1)."""
    if request.param == "paper":
        return tlfm.TLFMParameters.paper()
    return tlfm.TLFMParameters.quanser_2dsfl()


def _ktg(p):
    # eta_g eta_m Kt Kg, Quanser's Ktg, written out per joint.
    return np.array([p.eta_g1 * p.eta_m1 * p.Kt1 * p.Kg1,
                     p.eta_g2 * p.eta_m2 * p.Kt2 * p.Kg2])


def _out(sys, u):
    return dict(zip(sys.output_labels, sys.output(0.0, [], u)))


# ----------------------------------------------------------------------
# Static maps
# ----------------------------------------------------------------------
def test_current_drive_torque_current_limit_and_voltage_rail(motors):
    rig = motors
    drive = current_drive(rig, i_max=(0.9, 1.1), v_max=20.0)
    k = _ktg(rig)
    # Within the limits: tau = Ktg i, v = Rm i + Km Kg w.
    y = _out(drive, [0.5, -0.3, 0.4, -2.0])
    assert (y["tau[0]"], y["tau[1]"]) == (k[0] * 0.5, k[1] * -0.3)
    assert y["v_m[0]"] == pytest.approx(rig.Rm1 * 0.5 + rig.Km1 * rig.Kg1 * 0.4)
    assert (y["sat[0]"], y["sat[1]"]) == (0.0, 0.0)
    # Beyond the current limit: clipped, flagged.
    y = _out(drive, [3.0, -5.0, 0.0, 0.0])
    assert (y["i_m[0]"], y["i_m[1]"]) == (0.9, -1.1)
    assert (y["sat[0]"], y["sat[1]"]) == (1.0, 1.0)
    # At speed the rail bounds the current: i = (V - Km Kg w) / Rm.
    w = 1.2
    y = _out(drive, [0.9, 0.0, w, 0.0])
    assert rig.Rm1 * 0.9 + rig.Km1 * rig.Kg1 * w > 20.0
    assert y["v_m[0]"] == 20.0 and y["sat[0]"] == 1.0
    assert y["i_m[0]"] == pytest.approx((20.0 - rig.Km1 * rig.Kg1 * w) / rig.Rm1)
    assert y["tau[0]"] == pytest.approx(k[0] * y["i_m[0]"])
    # An ideal current source has no rail and no rate input.
    ideal = current_drive(rig, v_max=None)
    assert ideal.input_labels == ["i_cmd[0]", "i_cmd[1]"]
    assert "v_m[0]" not in ideal.output_labels


def test_voltage_motor_at_stall_and_at_no_load_gives_its_constants(motors):
    """A bench test of the block: stall current and torque give Rm and Kt,
    the no-load speed gives Km, exactly."""
    rig = motors
    drive = voltage_drive(rig)
    for v in (5.0, 17.0):
        y = _out(drive, [v, v, 0.0, 0.0])                  # stall
        for j, (Rm, Kt, Kg, eta) in enumerate(
                [(rig.Rm1, rig.Kt1, rig.Kg1, rig.eta_g1 * rig.eta_m1),
                 (rig.Rm2, rig.Kt2, rig.Kg2, rig.eta_g2 * rig.eta_m2)]):
            i = y[f"i_m[{j}]"]
            assert v / i == pytest.approx(Rm, rel=1e-15)
            assert y[f"tau[{j}]"] / (eta * Kg * i) == pytest.approx(Kt, rel=1e-15)
        for j, (Km, Kg) in enumerate([(rig.Km1, rig.Kg1), (rig.Km2, rig.Kg2)]):
            def torque(w):
                u = np.zeros(4)
                u[j], u[2 + j] = v, w
                return drive.output(0.0, [], u)[j]
            w0 = brentq(torque, 0.0, 100.0, xtol=1e-15, rtol=1e-15)
            assert v / (Kg * w0) == pytest.approx(Km, rel=1e-13)


def test_voltage_saturates_at_the_rail(rig):
    drive = voltage_drive(rig, v_max=28.0)
    y = _out(drive, [40.0, -28.0, 0.0, 0.0])
    assert (y["v_m[0]"], y["v_m[1]"]) == (28.0, -28.0)
    assert (y["sat[0]"], y["sat[1]"]) == (1.0, 1.0)
    assert y["tau[0]"] == pytest.approx(_ktg(rig)[0] * 28.0 / rig.Rm1)
    assert _out(drive, [27.9, 0.0, 0.0, 0.0])["sat[0]"] == 0.0


@pytest.mark.parametrize("kind", ["current", "voltage"])
def test_converter_then_drive_delivers_the_torque_command(motors, kind):
    rig = motors
    rng = np.random.default_rng(4)
    if kind == "current":
        convert, drive = torque_to_current(rig), current_drive(rig, v_max=None)
    else:
        convert, drive = torque_to_voltage(rig), voltage_drive(rig)
    limits = drive_limits(rig, kind)
    for _ in range(20):
        tau = rng.uniform(-0.9, 0.9, 2) * limits.torque_available
        rate = rng.uniform(-0.3, 0.3, 2)
        command = convert.output(0.0, [], np.r_[tau, rate] if kind == "voltage" else tau)
        u = command if kind == "current" else np.r_[command, rate]
        y = _out(drive, u)
        np.testing.assert_allclose([y["tau[0]"], y["tau[1]"]], tau, rtol=1e-12)
        assert y["sat[0]"] == y["sat[1]"] == 0.0
    # A command beyond the drive: the converter saturates it, the drive
    # flags it and delivers its most.
    tau = 3 * limits.torque_available
    command = convert.output(0.0, [], np.r_[tau, 0.0, 0.0] if kind == "voltage" else tau)
    y = _out(drive, command if kind == "current" else np.r_[command, 0.0, 0.0])
    np.testing.assert_allclose([y["tau[0]"], y["tau[1]"]], limits.torque_available,
                               rtol=1e-14)
    assert y["sat[0]"] == y["sat[1]"] == 1.0


# ----------------------------------------------------------------------
# Dynamics: time constants and steady states on an inertia
# ----------------------------------------------------------------------
def _inertia(J, B):
    """Two joints as rigid inertias with viscous friction: J w' = tau - B w."""
    J, B = np.asarray(J), np.asarray(B)
    return ct.nlsys(lambda t, x, u, p: (u - B * x) / J, lambda t, x, u, p: x,
                    inputs=["tau[0]", "tau[1]"], outputs=["dtheta[0]", "dtheta[1]"],
                    states=2, name="inertia")


def test_voltage_drive_time_constant_and_steady_state(rig):
    J, B = np.array([0.2, 0.01]), np.array([0.5, 0.05])
    drive = voltage_drive(rig)
    loop = ct.interconnect([drive, _inertia(J, B)], inplist=["v_cmd[0]", "v_cmd[1]"],
                           outlist=["dtheta[0]", "dtheta[1]", "i_m[0]"], check_unused=False)
    k = _ktg(rig)
    emf = np.array([rig.Km1 * rig.Kg1, rig.Km2 * rig.Kg2])
    rm = np.array([rig.Rm1, rig.Rm2])
    v = np.array([12.0, 6.0])
    time_constant = J * rm / (k * emf + B * rm)
    steady = k * v / (k * emf + B * rm)
    # python-control's linearisation has the pole -1/T ...
    poles = np.sort(np.linalg.eigvals(ct.linearize(loop, [0, 0], [0, 0]).A))
    np.testing.assert_allclose(poles, np.sort(-1 / time_constant), rtol=1e-9)
    # ... and the step response is the first-order closed form.
    T = np.linspace(0, 5 * time_constant.max(), 401)
    resp = ct.input_output_response(loop, T, np.outer(v, np.ones_like(T)),
                                    solve_ivp_method="LSODA",
                                    solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    expected = steady[:, None] * (1 - np.exp(-T / time_constant[:, None]))
    np.testing.assert_allclose(resp.outputs[:2], expected, atol=1e-7 * steady.max())
    # The current draw at start is the stall current v / Rm.
    assert resp.outputs[2][0] == pytest.approx(v[0] / rig.Rm1)


def test_current_drive_time_constant_and_rail_limited_speed(rig):
    J, B = np.array([0.2, 0.01]), np.array([2.0, 0.5])
    k = _ktg(rig)
    # An ideal current source: w = Ktg i / B (1 - exp(-t B / J)).
    ideal = ct.interconnect([current_drive(rig, v_max=None), _inertia(J, B)],
                            inplist=["i_cmd[0]", "i_cmd[1]"],
                            outlist=["dtheta[0]", "dtheta[1]"], check_unused=False)
    i = np.array([0.2, 0.5])
    T = np.linspace(0, 5 * (J / B).max(), 201)
    resp = ct.input_output_response(ideal, T, np.outer(i, np.ones_like(T)),
                                    solve_ivp_method="LSODA",
                                    solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    expected = (k * i / B)[:, None] * (1 - np.exp(-T * (B / J)[:, None]))
    np.testing.assert_allclose(resp.outputs, expected, atol=1e-7)
    # With the rail and little friction the speed ends where the rail
    # voltage, less the back-EMF, still drives the friction torque:
    # Ktg (V - Km Kg w) / Rm = B w.
    B = np.array([0.1, 0.01])
    railed = ct.interconnect([current_drive(rig, v_max=28.0), _inertia(J, B)],
                             inplist=["i_cmd[0]", "i_cmd[1]"],
                             outlist=["dtheta[0]", "dtheta[1]", "sat[0]"],
                             check_unused=False)
    emf = np.array([rig.Km1 * rig.Kg1, rig.Km2 * rig.Kg2])
    rm = np.array([rig.Rm1, rig.Rm2])
    w_rail = k * 28.0 / (k * emf + B * rm)
    i = np.array([0.93, 1.19])                              # within the limits
    assert np.all(k * i / B > w_rail)                       # the rail binds
    T = np.linspace(0, 3.0, 301)
    resp = ct.input_output_response(railed, T, np.outer(i, np.ones_like(T)),
                                    solve_ivp_method="LSODA",
                                    solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
    np.testing.assert_allclose(resp.outputs[:2, -1], w_rail, rtol=1e-6)
    assert resp.outputs[2, -1] == 1.0 and resp.outputs[2, 0] == 0.0
    # Quanser's maximum load-shaft speed is the zero-current end of this.
    assert drive_limits(rig).speed == pytest.approx(28.0 / emf)


# ----------------------------------------------------------------------
# Composition with the arm
# ----------------------------------------------------------------------
def test_voltage_drive_turns_the_arm_at_its_steady_speed(rig):
    """Implicit interconnection by signal name; a constant voltage on joint 1
    spins the arm at Ktg V / (Ktg Km Kg + Rm Beq1); 0 V on joint 2 brakes
    its relative motion (the motor's short circuit).  Strong structural
    damping settles the links' ringing, which the steady state does not
    depend on."""
    rig = rig.replace(zeta=0.3)
    arm = tlfm.plant(rig)
    drive = voltage_drive(rig)
    system = ct.interconnect([drive, arm], inplist=["v_cmd[0]", "v_cmd[1]"],
                             outlist=["dtheta[0]", "dtheta[1]", "tau[0]", "sat[0]"],
                             check_unused=False)
    assert system.nstates == arm.nstates
    k = _ktg(rig)
    v = 10.0
    steady = k[0] * v / (k[0] * rig.Km1 * rig.Kg1 + rig.Rm1 * rig.Beq1)
    T = np.linspace(0, 3.0, 151)
    resp = ct.input_output_response(system, T, [v * np.ones_like(T), 0 * T],
                                    solve_ivp_method="LSODA",
                                    solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))
    assert resp.outputs[0, -1] == pytest.approx(steady, rel=1e-4)
    assert abs(resp.outputs[1, -1]) < 1e-4 * steady
    assert resp.outputs[2, -1] == pytest.approx(rig.Beq1 * steady, rel=1e-3)
    assert not resp.outputs[3].any()


def test_driven_plant_delivers_the_command_and_reports_saturation(rig):
    arm = tlfm.plant(rig, n_modes=1)
    for kind in ("current", "voltage"):
        system = driven_plant(arm, kind)
        assert system.input_labels == ["tau[0]", "tau[1]", "tau_d[0]", "tau_d[1]"]
        assert system.state_labels == arm.state_labels
        T = np.linspace(0, 0.3, 61)
        command = np.array([np.full_like(T, 0.5), 0.2 * np.sin(20 * T), 0 * T, 0 * T])
        resp = ct.input_output_response(system, T, command, solve_ivp_method="LSODA",
                                        solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))
        np.testing.assert_allclose(signal(resp, "tau_m"), command[:2], atol=1e-12)
        assert not signal(resp, "sat").any()
    # Far beyond the drive: it delivers its most and says so.
    system = driven_plant(arm, "current", v_max=None)
    T = np.linspace(0, 0.2, 21)
    resp = ct.input_output_response(system, T, [20 + 0 * T, 0 * T, 0 * T, 0 * T],
                                    solve_ivp_method="LSODA")
    np.testing.assert_allclose(signal(resp, "tau_m")[0], _ktg(rig)[0] * 0.94)
    assert signal(resp, "sat")[0].all() and not signal(resp, "sat")[1].any()
    report = limit_report(resp, drive_limits(rig))
    assert report.intervals["saturation", 0] == (LimitInterval(0.0, 0.2, 20.0),)
    assert report.duration("saturation", 1) == 0.0


def test_closed_loop_through_the_drive_tracks_like_the_ideal_torque(rig):
    """A PD law through an unsaturated current drive gives the response of
    the same law with ideal torques."""
    arm = tlfm.plant(rig, n_modes=1)
    law = tlfm.pd_controller(rig, n_modes=1)
    T = np.linspace(0, 1.0, 101)
    x0 = np.zeros(arm.nstates)
    runs = []
    for plant in (arm, driven_plant(arm, "current", v_max=None)):
        loop = tlfm.closed_loop(plant, law, tlfm.paper_trajectory(), fused=False)
        runs.append(ct.input_output_response(
            loop, T, 0.0, x0, solve_ivp_method="LSODA",
            solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-11)))
    np.testing.assert_allclose(signal(runs[1], "theta"), signal(runs[0], "theta"),
                               atol=1e-7)
    np.testing.assert_allclose(signal(runs[1], "tau_m"), signal(runs[1], "tau"),
                               atol=1e-12)


# ----------------------------------------------------------------------
# The limit report
# ----------------------------------------------------------------------
def test_limit_report_finds_known_intervals(rig):
    limits = drive_limits(rig)
    t = np.linspace(0, 2.4, 2401)
    w = limits.speed[0] * 1.5 * np.sin(np.pi * t / 2)      # one hump above
    crossing = 2 / np.pi * np.arcsin(1 / 1.5)               # closed form
    signals = {"dtheta[0]": w, "dtheta[1]": 0 * t,
               "y_tip[0]": 0 * t, "y_tip[1]": np.where(t > 1.4, 0.1, 0.0)}
    report = limit_report(signals, limits, t=t)
    (speed,) = report.intervals["speed", 0]
    assert speed.start == pytest.approx(crossing, abs=report.resolution)
    assert speed.stop == pytest.approx(2 - crossing, abs=report.resolution)
    # The bounds are halfway between the samples either side of a crossing.
    above = np.nonzero(np.abs(w) > limits.speed[0])[0]
    assert speed.start == pytest.approx(0.5 * (t[above[0] - 1] + t[above[0]]), abs=1e-15)
    assert speed.stop == pytest.approx(0.5 * (t[above[-1]] + t[above[-1] + 1]), abs=1e-15)
    assert speed.peak == pytest.approx(1.5 * limits.speed[0])
    # 0.1 rad is above the 2 deg deflection limit, below link 2's watchdog.
    assert report.duration("deflection", 1) == pytest.approx(1.0, abs=1e-3)
    assert report.intervals["watchdog", 1] == ()
    assert ("torque", 0) not in report.intervals           # no tau_m given
    assert report.exceeded
    text = report.table()
    assert "speed" in text and "deflection" in text


def test_drive_limits_follow_the_data_sheet(rig):
    assert _ktg(rig) == pytest.approx([8.925, 0.87])        # Quanser's Ktg
    limits = drive_limits(rig)
    # Quanser's W1_MAX = V_MAX / Km1 / Kg1 = 2.35 rad/s; T_MAX = Ks x 2 deg
    # with Ks = E w t^3 / (4 L) = 40.0 and 6.9 N m/rad.
    assert limits.speed[0] == pytest.approx(2.35, abs=5e-3)
    assert limits.torque == pytest.approx(np.array([40.0, 6.86]) * np.pi / 90,
                                          rel=2e-3)
    assert limits.torque_available == pytest.approx([0.94 * 8.925, 1.2 * 0.87])
    stall = drive_limits(rig, "voltage").torque_available
    assert stall == pytest.approx(_ktg(rig) * 28.0 / np.array([rig.Rm1, rig.Rm2]))
    assert limits.watchdog == pytest.approx(np.radians([5.0, 7.5]))


def test_quanser_lumped_stage_is_its_two_inertia_model():
    q = tlfm.parameters.QUANSER_2DSFL
    J1 = q["Kg1"] ** 2 * q["Jm1"] + q["J1fix"]
    J2, Ks = q["J12"], 22.0
    sys = quanser_lumped_stage(1, Ks=Ks)
    # Newton on the two inertias (no damping on the link, B12 = 0):
    # J1 th'' = Ktg i - B11 th' + Ks a;  J2 (th'' + a'') = -Ks a.
    k = 0.75 * q["Km1"] * q["Kg1"]
    M = np.array([[J1, 0.0], [J2, J2]])
    Kq = np.array([[0.0, -Ks], [0.0, Ks]])
    Cq = np.array([[q["B11"], 0.0], [0.0, 0.0]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(M, Kq), -np.linalg.solve(M, Cq)]])
    np.testing.assert_allclose(sys.A, A, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(sys.B[2:, 0], np.linalg.solve(M, [k, 0.0]), rtol=1e-13)
    # The drive clamped, the link rings at sqrt(Ks / J12): 1.81 Hz.
    assert np.sqrt(-sys.A[3, 1] - sys.A[2, 1]) / (2 * np.pi) == pytest.approx(1.81, abs=5e-3)
    # The strips' stiffness by default: Ks1 = E w t^3 / (4 L) = 40.0.
    assert quanser_lumped_stage(1).A[2, 1] * J1 == pytest.approx(40.0, abs=0.05)
    # Another drive inertia: the same equations with it.
    heavy = quanser_lumped_stage(1, Ks=Ks, J1=2 * J1)
    M[0, 0] = 2 * J1
    np.testing.assert_allclose(heavy.A[2:], np.block([-np.linalg.solve(M, Kq),
                                                      -np.linalg.solve(M, Cq)]),
                               rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(heavy.B[2:, 0], np.linalg.solve(M, [k, 0.0]), rtol=1e-13)
    with pytest.raises(ValueError, match="J1"):
        quanser_lumped_stage(1, J1=0.0)


def test_bad_arguments_raise(rig):
    with pytest.raises(ValueError, match="i_max must be a positive scalar"):
        current_drive(rig, i_max=-1.0)
    with pytest.raises(ValueError, match="i_max must be a positive scalar"):
        torque_to_current(rig, i_max=(1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match="v_max must be > 0"):
        voltage_drive(rig, v_max=0.0)
    with pytest.raises(TypeError, match="v_max must be a real number"):
        torque_to_voltage(rig, v_max=None)
    with pytest.raises(TypeError, match="params must be a TLFMParameters"):
        current_drive({"Kt1": 1.0})
    with pytest.raises(ValueError, match="drive must be one of"):
        driven_plant(tlfm.plant(rig, n_modes=1), "pwm")
    with pytest.raises(TypeError, match="plant must be a tlfm.plant"):
        driven_plant(voltage_drive(rig))
    with pytest.raises(TypeError, match="limits must be DriveLimits"):
        limit_report({"sat[0]": [0, 1]}, {"speed": 1.0}, t=[0, 1])
    with pytest.raises(ValueError, match="t is required"):
        limit_report({"sat[0]": [0, 1]}, drive_limits(rig))
    with pytest.raises(ValueError, match="none of the signals"):
        limit_report({"x[0]": [0, 1]}, drive_limits(rig), t=[0, 1])
    with pytest.raises(ValueError, match="stage must be one of"):
        quanser_lumped_stage(3)
    assert isinstance(drive_limits(rig), DriveLimits)
