"""tlfm.recordings: the loaders against the files read by hand, the package's
own format round trip, and every malformed file refused naming its field.

"By hand" means with `scipy.io.loadmat` directly, here, and the documented
conversion (degrees x pi / 180); a few samples are also compared with numbers
printed from the files and with the bundled README.  The gauge readings are
computed (the recorded gauges are Quanser's 2 Hz filter's output): they are
checked by re-applying that filter, written out here, and by the lattice of
the data-acquisition card they must lie on.
"""

import os
import re
import warnings

import numpy as np
import pytest
import scipy.io

import tlfm
from tlfm.recordings import (CHANNELS, DATA_FOLDER, LQG_SEQUENCE, NonUniformSamplingWarning,
                             Recording, load)

QUANSER_2011 = DATA_FOLDER / "quanser-2011-full-state"
FULL_STATE = DATA_FOLDER / "unit-2026" / "lqr_full_state.mat"
LQG = DATA_FOLDER / "unit-2026" / "lqg_stage1"
#: Converting a degree value is one multiplication: a round-off of each
#: side's last bit at most (x * pi / 180 here, x * (pi / 180) in the loader).
ULPS = 4 * np.finfo(float).eps


def raw(path, name):
    return scipy.io.loadmat(path)[name]


def rad(deg):
    return deg * np.pi / 180


# ----------------------------------------------------------------------
# Loaders against the files
# ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def rec2011():
    return tlfm.recordings.quanser_2011_full_state()


def test_quanser_set_against_the_files(rec2011):
    files = {ch: raw(QUANSER_2011 / f"data_fsf_{ch}.mat", f"data_{ch}")[:-2]
             for ch in ("th11", "th12", "th21", "th22", "Im1", "Im2")}
    # Every channel ends two samples before the files (the gauge readings
    # of the last two cannot be recovered).
    assert np.array_equal(rec2011.time, files["th11"][:, 0])
    for ch, ref, meas in (("th11", "theta_ref[0]", "theta[0]"),
                          ("th21", "theta_ref[1]", "theta[1]")):
        assert np.allclose(rec2011[ref], rad(files[ch][:, 1]), rtol=ULPS, atol=0)
        assert np.allclose(rec2011[meas], rad(files[ch][:, 2]), rtol=ULPS, atol=0)
    for ch, gauge in (("th12", "gauge_filtered[0]"), ("th22", "gauge_filtered[1]")):
        assert np.allclose(rec2011[gauge], rad(files[ch][:, 2]), rtol=ULPS, atol=0)
    # Currents need no conversion: column 1 commanded, column 2 measured.
    assert np.array_equal(rec2011["i_cmd[0]"], files["Im1"][:, 1])
    assert np.array_equal(rec2011["i_m[1]"], files["Im2"][:, 2])
    # Samples as printed from the files (10 digits): data_th11[20] =
    # [0.04, -0.2039729751, -0.0008789063] deg; data_th22[102] = [0.204, 0,
    # 0.0003188874] deg, the first non-zero filtered gauge-2 sample.
    assert rec2011.time[20] == pytest.approx(0.04, rel=1e-12)
    assert rec2011["theta_ref[0]"][20] == pytest.approx(rad(-0.2039729751), abs=rad(1e-10))
    assert rec2011["theta[0]"][20] == pytest.approx(rad(-0.0008789063), abs=rad(1e-10))
    assert rec2011["gauge_filtered[1]"][102] == pytest.approx(rad(0.0003188874),
                                                             abs=rad(1e-10))
    assert rec2011["gauge_filtered[1]"][101] == 0
    assert rec2011["theta_ref[0]"].min() == pytest.approx(rad(-25.0), rel=ULPS)


# ----------------------------------------------------------------------
# The gauge readings, recovered from Quanser's filtered channels
# ----------------------------------------------------------------------
#: Quanser's gauge filter ("Filter3" of q_2dsfl_pos_cntrl.mdl, wcfa and
#: zetaf of setup_2dsfl.m) and its step.
WCFA, ZETAF, H = 2 * np.pi * 2.0, 0.9, 0.002
#: Gauge calibration [rad/V] from Quanser's config_2dslf_sensors.m:
#: K_strain_b (1.286e-4, 1.235e-4 strain/V) x K_defl_b = 2 L / (3 T), with
#: config_2dslf.m's L1 = 0.202 m, T1 = 0.050 in, L2 = 0.20185 m, T2 = 0.035 in.
CALIBRATION = (1.286e-4 * 2 * 0.202 / (3 * 0.050 * 0.0254),
               1.235e-4 * 2 * 0.20185 / (3 * 0.035 * 0.0254))


def low_pass(g, x0=(0.0, 0.0), wn=WCFA, zeta=ZETAF, h=H):
    """wn^2 / (s^2 + 2 zeta wn s + wn^2), Simulink's canonical form, forward
    Euler, the output from the state before the update."""
    x1, x2 = x0
    out = np.empty_like(g)
    for k, gk in enumerate(g):
        out[k] = wn**2 * x2
        x1, x2 = x1 + h * (-2 * zeta * wn * x1 - wn**2 * x2 + gk), x2 + h * x1
    return out


def lattice_spread(reading, step):
    """RMS distance of the readings from a lattice of ``step`` through the
    first one, in steps (uniformly spread values give sqrt(1/12) = 0.29)."""
    d = (reading - reading[0]) / step
    return float(np.sqrt(np.mean((d - np.round(d)) ** 2)))


RUNS = {"2011": (lambda: tlfm.recordings.quanser_2011_full_state(), 14),
        "2026 whole": (lambda: tlfm.recordings.unit_2026_full_state(whole_run=True), 16),
        "2026 last 20 s": (lambda: tlfm.recordings.unit_2026_full_state(), 16),
        "2026 lqg": (lambda: tlfm.recordings.unit_2026_lqg_sequence(), 16)}


@pytest.mark.parametrize("run", RUNS)
def test_the_gauge_filter_gives_back_the_recorded_gauge(run):
    # Quanser's filter applied to gauge[i] reproduces gauge_filtered[i]; the
    # filter's state at the first sample (rest, for the runs from 0 s) is
    # x2 = y0 / wcfa^2, x1 = (y1 - y0) / (h wcfa^2).  The recovery is exact
    # in exact arithmetic and the filter is damped, so what is left is a
    # few roundings of the largest value: 16 ulps of it.
    rec = RUNS[run][0]()
    for i in (0, 1):
        y = rec[f"gauge_filtered[{i}]"]
        x0 = ((y[1] - y[0]) / (H * WCFA**2), y[0] / WCFA**2)
        again = low_pass(rec[f"gauge[{i}]"], x0)
        assert np.max(np.abs(again - y)) <= 16 * np.finfo(float).eps * np.max(np.abs(y))


@pytest.mark.parametrize("run", RUNS)
def test_the_gauge_readings_lie_on_the_card_s_lattice(run):
    # The card reads the gauge amplifier with a 14-bit (2011) or 16-bit (2026)
    # converter over 20 V; a reading is calibration x an integer count, less
    # the bias (one constant).  The recovered readings from the switch-on on
    # lie on that lattice to < 0.01 of a step; inverting a filter of another
    # frequency spreads them uniformly (0.29 of a step).
    make, bits = RUNS[run]
    rec = make()
    for i in (0, 1):
        g = rec[f"gauge[{i}]"]
        on = int(np.argmax(g != 0)) if rec.time[0] == 0 else 0
        step = CALIBRATION[i] * 20.0 / 2**bits
        assert lattice_spread(g[on:], step) < 0.01
        y = rec[f"gauge_filtered[{i}]"][on:]
        other = low_pass_inverse(y, wn=2 * np.pi * 2.2)
        assert lattice_spread(other, step) > 0.2


def low_pass_inverse(y, wn, zeta=ZETAF, h=H):
    """Invert `low_pass` (of another frequency, for the lattice's contrast)."""
    x2 = y / wn**2
    x1 = np.diff(x2) / h
    return np.diff(x1) / h + 2 * zeta * wn * x1[:-1] + wn**2 * x2[:-2]


def test_quanser_set_matches_the_readme(rec2011):
    # Bundled README: 9719 samples at 500 Hz over 0 to 19.436 s, of which
    # the recording keeps all but the last two; references +-25 and +-10 deg;
    # peak currents 0.61 A (drive 1) and 0.82 A (drive 2).
    assert len(rec2011) == 9719 - 2 and rec2011.uniform
    assert rec2011.dt == pytest.approx(0.002, rel=1e-12)
    assert rec2011.duration == pytest.approx(19.436 - 2 * 0.002, rel=1e-12)
    assert np.max(np.abs(rec2011["theta_ref[1]"])) == pytest.approx(rad(10), rel=ULPS)
    assert round(float(np.max(np.abs(rec2011["i_m[0]"]))), 2) == 0.61
    assert round(float(np.max(np.abs(rec2011["i_m[1]"]))), 2) == 0.82
    assert rec2011.locked == () and "LICENSE" in rec2011.notes


def test_gauge_switch_on_times(rec2011):
    # README: the gauges read exactly 0 until 1.0 s (gauge 1) and 0.2 s
    # (gauge 2), and the filtered channels follow two samples later, at
    # 1.004 and 0.204 s.  The detected times are the first non-zero samples.
    on1, on2 = rec2011.gauge_on
    assert (on1, on2) == pytest.approx((1.0, 0.2), rel=1e-12)
    for i, on in enumerate((on1, on2)):
        for gauge, delay in (("gauge", 0), ("gauge_filtered", 2)):
            first = int(np.flatnonzero(rec2011[f"{gauge}[{i}]"])[0])
            assert rec2011.time[first] == pytest.approx(on + delay * H, rel=1e-12)
    # The hub encoders start at 0 too, but are not gauges: nothing detected
    # for a recording without gauge channels.
    hubs = Recording(rec2011.time, {"theta[0]": rec2011["theta[0]"]})
    assert hubs.gauge_on == (None, None)
    # A window after the switch-on reads from its first sample.
    assert rec2011.window(5, 6).gauge_on == (5.0, 5.0)
    # The whole 2026 run switches its gauges on at the same times.
    whole = tlfm.recordings.unit_2026_full_state(whole_run=True)
    assert whole.gauge_on == pytest.approx((on1, on2))


def test_2026_full_state_against_the_file():
    rec = tlfm.recordings.unit_2026_full_state()
    contents = scipy.io.loadmat(FULL_STATE)
    th21, im2 = contents["data_th21"][:-2], contents["data_Im2"][:-2]
    assert np.array_equal(rec.time, th21[:, 0]) and rec.time[0] == pytest.approx(82.174)
    th22 = contents["data_th22"][:-2]
    assert np.allclose(rec["gauge_filtered[1]"], rad(th22[:, 2]), rtol=ULPS, atol=0)
    assert np.allclose(rec["theta[1]"], rad(th21[:, 2]), rtol=ULPS, atol=0)
    assert np.array_equal(rec["i_cmd[1]"], im2[:, 1])
    # Printed from the file: data_th11[0] = [82.174, -25, -25.3652344].
    assert rec["theta_ref[0]"][0] == pytest.approx(rad(-25.0), rel=ULPS)
    assert rec["theta[0]"][0] == pytest.approx(rad(-25.3652344), abs=rad(1e-7))
    # The rates come from the scopes, at the same samples.
    scope = contents["stage1_X1_meas"][0, 0]
    t_scope = scope["time"].ravel()
    start = int(np.flatnonzero(t_scope == rec.time[0])[0])
    values = scope["signals"][0, 0]["values"][start:start + len(rec)]
    assert len(values) == len(rec) and t_scope[start + len(rec) + 1] == t_scope[-1]
    assert np.array_equal(rec["dtheta[0]"], values[:, 2])
    assert np.array_equal(rec["dgauge[0]"], values[:, 3])
    assert rec.channels == CHANNELS          # every channel, in the documented order


def test_2026_scope_names_are_swapped_as_documented():
    # X2_sim holds stage 2's measurement, X2_meas its reference: the whole
    # run read from the scopes equals the data_th21 arrays over their span.
    whole = tlfm.recordings.unit_2026_full_state(whole_run=True)
    th21 = raw(FULL_STATE, "data_th21")[:-2]
    part = whole.window(th21[0, 0], th21[-1, 0])
    assert np.allclose(part["theta[1]"], rad(th21[:, 2]), rtol=ULPS, atol=1e-15)
    assert np.allclose(part["theta_ref[1]"], rad(th21[:, 1]), rtol=ULPS, atol=1e-15)
    assert "i_m[0]" not in whole


def test_lqg_step_against_the_file():
    rec = tlfm.recordings.unit_2026_lqg_step(-10)
    contents = scipy.io.loadmat(LQG / "lqg_step_neg_10deg_run01.mat")
    assert np.array_equal(rec.time, contents["time"].ravel()[:-2])
    x1, x2 = contents["X1_meas"][:-2], contents["X2_sim"][:-2]
    for j, name in enumerate(("theta", "gauge_filtered", "dtheta", "dgauge")):
        assert np.array_equal(rec[f"{name}[0]"], x1[:, j])
        assert np.array_equal(rec[f"{name}[1]"], x2[:, j])
    assert np.array_equal(rec["theta_ref[0]"], contents["X1_ref"][:-2, 0])
    assert np.all(rec["theta_ref[1]"] == 0)
    # The move: from the previous file's target (+10 deg) to ref_deg = -10.
    (move,) = rec.moves()
    assert move.stage == 0 and int(contents["ref_deg"][0, 0]) == -10
    assert move.origin == pytest.approx(rad(10)) and move.target == pytest.approx(rad(-10))
    assert rec.locked == () and "not locked" in rec.notes
    assert load(LQG / "lqg_step_neg_10deg_run01.mat")["gauge_filtered[1]"][7] == x2[7, 1]


def rate_filter(y, dt=0.002, wc=2 * np.pi * 40, zeta=0.9):
    """wc^2 s / (s^2 + 2 zeta wc s + wc^2) by forward Euler, no feedthrough."""
    x1 = x2 = 0.0
    out = np.empty_like(y)
    for k, yk in enumerate(y):
        out[k] = wc**2 * x2
        x1, x2 = x1 + dt * x2, x2 + dt * (-wc**2 * x1 - 2 * zeta * wc * x2 + yk)
    return out


def test_recorded_rates_are_what_the_notes_say():
    # Hub rate: Quanser's 40 Hz filter of the hub angle (its start-up from
    # another initial state dies out within 0.2 s at 226 rad/s); gauge rate:
    # the forward difference of the filtered gauge (the 2 Hz derivative
    # filter shares the low-pass's state).
    rec = tlfm.recordings.unit_2026_lqg_step(20)
    hub = rec["theta[0]"]
    settled = rec.time > 0.4
    filtered = rate_filter(hub - hub[0])
    assert np.allclose(filtered[settled], rec["dtheta[0]"][settled], rtol=0, atol=1e-12)
    forward = np.diff(rec["gauge_filtered[1]"]) / rec.dt
    assert np.allclose(forward, rec["dgauge[1]"][:-1], rtol=1e-9, atol=1e-12)


def test_the_sequence_joins_the_step_files():
    # The run is joined before the readings are recovered: only its last two
    # samples go, and within each file the readings (from the filtered
    # gauge two samples ahead) are those of the file alone.
    seq = tlfm.recordings.unit_2026_lqg_sequence()
    assert len(seq) == 10 * 2000 - 2 and seq.uniform and seq.dt == pytest.approx(0.002)
    for k, (target, run) in enumerate(LQG_SEQUENCE):
        part = tlfm.recordings.unit_2026_lqg_step(target, run=run)
        assert len(part) == 2000 - 2
        inside = slice(2000 * k, 2000 * k + len(part))
        assert np.allclose(seq.time[inside], part.time + 4 * k, rtol=0, atol=1e-12)
        for name in ("gauge_filtered[0]", "theta[1]"):
            assert np.array_equal(seq[name][inside], part[name])
        # The recovery differences terms of y / (h^2 wcfa^2), some 30 rad,
        # whose rounding (ulp 4e-15 rad) may fall differently in the two
        # evaluations: 1e-13 rad bounds it.
        assert np.allclose(seq["gauge[0]"][inside], part["gauge[0]"], rtol=0, atol=1e-13)
    targets = [m.target for m in seq.moves()]
    assert np.allclose(np.rad2deg(targets), [a for a, _ in LQG_SEQUENCE[1:]], atol=1e-9)


def test_every_listed_run_loads():
    namespace = vars(tlfm.recordings)
    for call, description in tlfm.recordings.available().items():
        rec = eval(call, dict(namespace))
        assert isinstance(rec, Recording) and rec.dt == pytest.approx(0.002), call
        assert description and "\n" not in description


def test_lqg_step_choices_are_checked():
    with pytest.raises(ValueError, match="amplitude_deg must be one of"):
        tlfm.recordings.unit_2026_lqg_step(15)
    with pytest.raises(ValueError, match="run must be one of"):
        tlfm.recordings.unit_2026_lqg_step(5, run=2)
    with pytest.raises(TypeError, match="amplitude_deg must be an integer"):
        tlfm.recordings.unit_2026_lqg_step(5.0)


def test_controllers_against_the_file():
    ctrl = tlfm.recordings.unit_2026_controllers()
    contents = scipy.io.loadmat(DATA_FOLDER / "unit-2026" / "controllers.mat")
    lqg = contents["lqg"][0, 0]
    for field in ("Ad", "Bd", "C_POS", "L", "K"):
        assert np.array_equal(ctrl.lqg[field], lqg[field])
    assert ctrl.lqg["umax"] == float(lqg["umax"][0, 0]) == 0.6
    assert ctrl.ts_ctrl == 0.01 and ctrl.mpc["Np"] == 40
    assert np.array_equal(ctrl.hinf["B"], contents["hinf"][0, 0]["B"])
    assert np.array_equal(ctrl.c_tip, [[1, 1, 0, 0]]) and ctrl.lqg_ss["B"].shape == (4, 8)
    assert not ctrl.lqg["K"].flags.writeable


# ----------------------------------------------------------------------
# The Recording object
# ----------------------------------------------------------------------
def test_recording_is_read_only(rec2011):
    with pytest.raises(ValueError):
        rec2011["theta[0]"][0] = 1.0
    with pytest.raises(ValueError):
        rec2011.time[0] = 1.0
    with pytest.raises(AttributeError):
        rec2011.locked = (1,)
    with pytest.raises(KeyError, match="i_m\\[3\\]"):
        rec2011["i_m[3]"]


def test_window_moves_and_response(rec2011):
    part = rec2011.window(4.0, 6.0)
    assert part.time[0] == pytest.approx(4.0) and part.time[-1] == pytest.approx(6.0)
    assert np.array_equal(part["gauge[1]"], rec2011["gauge[1]"][(rec2011.time >= 4.0)
                                                                 & (rec2011.time <= 6.0)])
    moves = rec2011.moves()
    # README: stage 1 moves at 0, 5, 10, 15 s; stage 2 at 2.5, 7.5, 12.5, 17.5 s.
    assert [round(m.start, 3) for m in moves if m.stage == 0] == [0, 5, 10, 15]
    assert [round(m.start, 3) for m in moves if m.stage == 1] == [2.5, 7.5, 12.5, 17.5]
    response = rec2011.to_response()
    assert response.output_labels == list(rec2011.channels)
    assert np.array_equal(response.outputs[2], rec2011["theta[0]"])
    with pytest.raises(ValueError, match="holds 0 sample"):
        rec2011.window(30, 40)
    # Holds: from half a second after each move's end to the next move's
    # start, the moves of the two stages 2.5 s apart.
    holds = rec2011.holds()
    assert len(holds) == len(moves)
    for (start, stop), before, after in zip(holds, moves, moves[1:] + (None,)):
        assert start == pytest.approx(before.stop + tlfm.recordings.SETTLE_AFTER)
        assert stop == (after.start if after else rec2011.time[-1])
    with pytest.raises(ValueError, match="settle must be >= 0"):
        rec2011.holds(settle=-1.0)


def test_gauge_slopes_against_each_hold_s_mean(rec2011):
    """Gauge 1 of the 2011 run, held at hub 1's -25 and +25 degrees: the
    slope is the difference of the holds' mean readings over that of their
    mean angles (two angles: the line through two clusters)."""
    t, hub, gauge = rec2011.time, rec2011["theta[0]"], rec2011["gauge[0]"]
    sides = {}
    for a, b in rec2011.holds():
        w = (t >= a) & (t < b) & (t >= rec2011.gauge_on[0])
        sides.setdefault(np.sign(hub[w].mean()), []).append((hub[w].mean(),
                                                             gauge[w].mean()))
    (lo, hi) = (np.mean(sides[-1.0], axis=0), np.mean(sides[1.0], axis=0))
    # Equal numbers of holds at each angle: the line passes the two means.
    assert len(sides[-1.0]) == len(sides[1.0])
    expected = (hi[1] - lo[1]) / (hi[0] - lo[0])
    slope = rec2011.gauge_slopes()[0]
    assert slope == pytest.approx(expected, rel=0.05)
    assert -0.005 < slope < -0.002     # about -0.18 deg of reading over 50 deg


# ----------------------------------------------------------------------
# Save and load: the package's own format
# ----------------------------------------------------------------------
def synthetic():
    rng = np.random.default_rng(7)
    t = 1000.0 + np.arange(200) * 0.002
    values = {n: rng.standard_normal(200) * 10.0 ** rng.integers(-300, 300, 200)
              for n in ("theta_ref[1]", "gauge[0]", "i_m[1]")}
    values["gauge[0]"][:3] = 0.0
    return Recording(t, values, locked=(1,), source="synthetic, é",
                     notes="line one\nline two, with \"quotes\" and , commas")


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
@pytest.mark.parametrize("make", [synthetic, tlfm.recordings.unit_2026_full_state])
def test_round_trip_is_exact(tmp_path, suffix, make):
    rec = make()
    path = rec.save(tmp_path / f"run{suffix}")
    back = load(path)
    assert back.channels == rec.channels and np.array_equal(back.time, rec.time)
    for name in rec.channels:
        assert np.array_equal(back[name], rec[name]), name
    assert (back.locked, back.source, back.notes) == (rec.locked, rec.source, rec.notes)
    assert back.dt == rec.dt and back.gauge_on == rec.gauge_on
    assert sorted(os.listdir(tmp_path)) == [f"run{suffix}"]     # no temporary left


def test_csv_layout(tmp_path):
    rec = tlfm.recordings.unit_2026_lqg_step(5)
    lines = (rec.save(tmp_path / "run.csv")).read_text().splitlines()
    assert lines[0] == "# tlfm-recording 1"
    assert lines[2].startswith("time [s],theta_ref[0] [rad],theta_ref[1] [rad],")
    assert "dtheta[0] [rad/s]" in lines[2] and len(lines) == 3 + len(rec)


def test_save_is_atomic(tmp_path, monkeypatch):
    rec = synthetic()
    path = rec.save(tmp_path / "run.npz")
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(OSError, match="disk full"):
        rec.save(path)
    assert path.read_bytes() == before and sorted(os.listdir(tmp_path)) == ["run.npz"]
    with pytest.raises(ValueError, match=r"\.npz or \.csv"):
        rec.save(tmp_path / "run.txt")


# ----------------------------------------------------------------------
# Malformed input, refused naming the file and the field
# ----------------------------------------------------------------------
def quanser_set(folder, n=50, **change):
    """A small valid Quanser set in ``folder``; ``change`` replaces arrays."""
    folder.mkdir(exist_ok=True)
    t = np.arange(n) * 0.002
    for ch in ("th11", "th12", "th21", "th22", "Im1", "Im2"):
        arr = change.get(ch, np.column_stack([t, np.ones(n), np.linspace(0, 1, n)]))
        if arr is not None:
            scipy.io.savemat(folder / f"data_x_{ch}.mat", {f"data_{ch}": arr})
    return folder


def test_a_small_set_loads(tmp_path):
    rec = load(quanser_set(tmp_path / "set"))
    # 50 samples, the last two dropped with the gauge readings they lack.
    assert len(rec) == 48 and rec["i_m[0]"][-1] == pytest.approx(47 / 49, rel=ULPS)
    assert rec["theta[1]"][-1] == pytest.approx(47 / 49 * np.pi / 180, rel=ULPS)


def good(n=50):
    t = np.arange(n) * 0.002
    return np.column_stack([t, np.ones(n), np.linspace(0, 1, n)])


def bad_time():
    arr = good()
    arr[10, 0] = arr[9, 0]
    return arr


def nan_in(column):
    arr = good()
    arr[5, column] = np.nan
    return arr


@pytest.mark.parametrize("change, file, field", [
    ({"Im2": None}, "set", "data_x_Im2.mat"),                     # missing channel
    ({"th12": good()[:, :2]}, "data_x_th12.mat", "data_th12 must have shape (n, 3)"),
    ({"th21": good(49)}, "data_x_th21.mat", "data_th21 has 49 samples"),
    ({"th11": bad_time()}, "data_x_th11.mat", "data_th11[:, 0] must be strictly incr"),
    ({"th22": nan_in(2)}, "data_x_th22.mat", "data_th22[:, 2] must be finite"),
    ({"Im1": np.where(good() == good()[3, 2], np.inf, good())}, "data_x_Im1.mat",
     "data_Im1[:, 2] must be finite"),
    ({"Im1": good() + [[0.001, 0, 0]]}, "data_x_Im1.mat", "data_Im1[:, 0] (time) differs"),
])
def test_malformed_quanser_sets(tmp_path, change, file, field):
    folder = quanser_set(tmp_path / "set", **change)
    with pytest.raises(ValueError) as info:
        load(folder)
    message = str(info.value)
    assert (str(folder / file) if file != "set" else str(folder)) in message
    assert field in message


def test_malformed_mat_files(tmp_path):
    folder = quanser_set(tmp_path / "set")
    scipy.io.savemat(folder / "data_x_th12.mat", {"other": good()})
    with pytest.raises(ValueError, match=r"data_x_th12\.mat: missing variable 'data_th12'"):
        load(folder / "data_x_th11.mat")
    scipy.io.savemat(folder / "data_x_th12.mat", {"data_th12": np.array(["a", "b"])})
    with pytest.raises(TypeError, match="data_th12 must be a numeric array"):
        load(folder)
    (tmp_path / "junk.mat").write_bytes(b"not a MAT file at all" * 10)
    with pytest.raises(ValueError, match=r"junk\.mat: not a MATLAB v5 file"):
        load(tmp_path / "junk.mat")
    scipy.io.savemat(tmp_path / "other.mat", {"velocity": good()})
    with pytest.raises(ValueError, match=r"other\.mat: not a recording tlfm reads"):
        load(tmp_path / "other.mat")
    with pytest.raises(ValueError, match="unknown format"):
        load(_touch(tmp_path / "run.txt"))
    with pytest.raises(FileNotFoundError):
        load(tmp_path / "absent.mat")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match=r"empty: no Quanser data_<prefix>_<channel>"):
        load(tmp_path / "empty")
    quanser_set(tmp_path / "empty")
    scipy.io.savemat(tmp_path / "empty" / "data_y_th11.mat", {"data_th11": good()})
    with pytest.raises(ValueError, match=r"several Quanser sets \(x, y\)"):
        load(tmp_path / "empty")


def _touch(path):
    path.write_text("")
    return path


def test_malformed_2026_files(tmp_path):
    contents = scipy.io.loadmat(LQG / "lqg_step_5deg_run01.mat")
    short = dict(contents, X1_meas=contents["X1_meas"][:-1])
    scipy.io.savemat(tmp_path / "a.mat", {k: v for k, v in short.items()
                                          if not k.startswith("__")})
    with pytest.raises(ValueError, match=r"a\.mat: X1_meas must have shape \(2000, 4\)"):
        load(tmp_path / "a.mat")
    drop = {k: v for k, v in contents.items() if not k.startswith("__") and k != "X1_ref"}
    scipy.io.savemat(tmp_path / "b.mat", drop)
    with pytest.raises(ValueError, match=r"b\.mat: missing variable 'X1_ref'"):
        load(tmp_path / "b.mat")
    fields = {k: v for k, v in contents.items() if not k.startswith("__")}
    scipy.io.savemat(tmp_path / "d.mat", dict(fields, sample_rate_Hz=1000))
    with pytest.raises(ValueError, match=r"d\.mat: sample_rate_Hz says 1000 Hz"):
        load(tmp_path / "d.mat")
    full = {f"data_{ch}": good() for ch in ("th11", "th12", "th21", "th22", "Im1")}
    scipy.io.savemat(tmp_path / "c.mat", full)
    with pytest.raises(ValueError, match=r"c\.mat: missing variable 'data_Im2'"):
        load(tmp_path / "c.mat")


def saved(tmp_path, suffix="npz"):
    return synthetic().save(tmp_path / f"run.{suffix}")


def rewrite_npz(path, **change):
    with np.load(path) as archive:
        arrays = {k: archive[k] for k in archive.files}
    arrays.update(change)
    arrays = {k: v for k, v in arrays.items() if v is not None}
    np.savez(path, **arrays)
    return path


def test_malformed_npz(tmp_path):
    path = saved(tmp_path)
    n = len(synthetic())
    cases = [
        ({"theta[7]": np.zeros(n)}, r"unknown channel\(s\) \['theta\[7\]'\]"),
        ({"time": None}, "missing field 'time'"),
        ({"__meta__": None}, "missing field '__meta__'"),
        ({"gauge[0]": np.zeros(n - 1)}, r"gauge\[0\] has 199 samples where time has 200"),
        ({"i_m[1]": np.full(n, np.nan)}, r"i_m\[1\] must be finite"),
        ({"i_m[1]": np.zeros((n, 2))}, r"i_m\[1\] must be 1-D"),
        ({"time": np.arange(n)[::-1] * 0.002}, "time must be strictly increasing"),
        ({"__meta__": np.array("{}")}, "metadata field 'format'"),
    ]
    for change, match in cases:
        path = saved(tmp_path)
        rewrite_npz(path, **change)
        with pytest.raises(ValueError, match=match) as info:
            load(path)
        assert str(path) in str(info.value)
    meta = str(np.load(saved(tmp_path))["__meta__"]).replace('"i_m[1]": "A"',
                                                            '"i_m[1]": "mA"')
    rewrite_npz(path, __meta__=np.array(meta))
    with pytest.raises(ValueError, match=r"i_m\[1\] must be in A, the file says 'mA'"):
        load(path)
    (tmp_path / "zip.npz").write_bytes(b"garbage")
    with pytest.raises(ValueError, match=r"zip\.npz: not an NPZ archive"):
        load(tmp_path / "zip.npz")


def test_malformed_csv(tmp_path):
    lines = saved(tmp_path, "csv").read_text().splitlines()
    cases = [
        (["# something else"] + lines[1:], "line 1 must be '# tlfm-recording 1'"),
        (lines[:1] + ["# not json"] + lines[2:], "metadata is not JSON"),
        (lines[:2] + [lines[2].replace("gauge[0] [rad]", "gauge[0] [deg]")] + lines[3:],
         r"gauge\[0\] must be in rad, the file says 'deg'"),
        (lines[:2] + [lines[2].replace("gauge[0]", "gage[0]")] + lines[3:],
         r"unknown channel\(s\) \['gage\[0\]'\]"),
        (lines[:2] + [lines[2].replace("gauge[0] [rad]", "gauge[0]")] + lines[3:],
         "must read 'name \\[unit\\]'"),
        (lines[:5] + [lines[5].rsplit(",", 1)[0]] + lines[6:], "the data rows"),
        (lines[:5] + [",".join(lines[5].split(",")[:2] + ["nan"]
                               + lines[5].split(",")[3:])] + lines[6:],
         "must be finite"),
        (lines[:4] + [lines[5], lines[4]] + lines[6:], "time must be strictly increasing"),
        (lines[:2] + [",".join(reversed(lines[2].split(",")))] + lines[3:],
         "first column must be 'time"),
    ]
    for k, (text, match) in enumerate(cases):
        path = tmp_path / f"bad{k}.csv"
        path.write_text("\n".join(text) + "\n")
        with pytest.raises(ValueError, match=match) as info:
            load(path)
        assert str(path) in str(info.value)


@pytest.mark.parametrize("time, channels, kwargs, match", [
    (np.arange(3.0), {"theta[2]": np.zeros(3)}, {}, "unknown channel"),
    (np.arange(3.0), {}, {}, "one channel at the least"),
    (np.arange(3.0), {"theta[0]": np.zeros(4)}, {}, "has 4 samples where time has 3"),
    (np.arange(3.0), {"theta[0]": np.zeros((3, 1))}, {}, "must be 1-D"),
    (np.array([0.0, 2.0, 1.0]), {"theta[0]": np.zeros(3)}, {}, "strictly increasing"),
    (np.array([0.0, 1.0, np.inf]), {"theta[0]": np.zeros(3)}, {}, "time must be finite"),
    (np.arange(3.0), {"i_m[0]": [0, np.nan, 0]}, {}, r"i_m\[0\] must be finite"),
    (np.arange(3.0), {"theta[0]": ["a", "b", "c"]}, {}, "array of real numbers"),
    (np.r_[0.0, 1.0, 3.0, 4.0], {"theta[0]": np.zeros(4)}, {}, "not sampled at one rate"),
    (np.arange(3.0), {"theta[0]": np.zeros(3)}, {"locked": (2,)}, "stage indices"),
    (np.arange(3.0), {"theta[0]": np.zeros(3)}, {"locked": 1}, "tuple of stage indices"),
    (np.arange(1.0), {"theta[0]": np.zeros(1)}, {}, "2 samples at the least"),
])
def test_malformed_recordings(time, channels, kwargs, match):
    with pytest.raises((TypeError, ValueError), match=match) as info:
        Recording(time, channels, source="my-run", **kwargs)
    assert "my-run" in str(info.value)


def test_jitter_is_reported_and_gaps_refused():
    t = np.arange(100) * 0.002
    jitter = t + np.r_[0, 0.01 * 0.002 * np.sin(np.arange(98)), 0]
    with pytest.warns(NonUniformSamplingWarning, match="run.csv: time is sampled with jitter"):
        rec = Recording(jitter, {"theta[0]": np.zeros(100)}, source="run.csv")
    assert not rec.uniform and rec.dt == pytest.approx(0.002)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Recording(t + 82.174, {"theta[0]": np.zeros(100)}).uniform
    with pytest.raises(ValueError, match=re.escape("not sampled at one rate")):
        Recording(np.delete(t, 50), {"theta[0]": np.zeros(99)})


def test_a_recording_is_named_by_its_place_in_the_data_folder(rec2011, tmp_path):
    assert rec2011.name == "quanser-2011-full-state"
    assert tlfm.recordings.unit_2026_full_state().name == "unit-2026/lqr_full_state.mat"
    t = np.arange(0, 0.1, 0.002)
    path = tmp_path / "mine.npz"
    Recording(t, {"theta[0]": 0 * t}, source=str(path)).save(path)
    assert tlfm.recordings.load(path).name == tlfm.recordings.load(path).source != ""
    assert Recording(t, {"theta[0]": 0 * t}).name == ""
