"""What the rigs' 31-36 Hz line in the drive currents is, and what it is not.

Run:  python benchmarks/line_study.py [--unit unit-2011 unit-2026]

During a stage's moves both rigs' drive currents carry a line near 31-36 Hz
(18-30 mA RMS) that the fitted readings do not replay (about 1 mA); it is
why their raw peak currents miss the issue's 10 %.  This study prints ten
tables, each a test of one explanation (about three minutes):

1. **Resonance or ripple.**  The line's frequency and level in
   quarter-second windows through each of the stage's moves, beside the
   joint's speed there: a ripple tied to the motor's angle would follow the
   speed; a mode keeps its frequency.
2. **What the current is, in the band.**  The ratio of the hub's spectrum
   to the measured current's (H1 on the hub's second difference, pooled over
   the stage's moves, divided by that difference's response), against
   ``z / C(z)``, Quanser's law from the hub to the command one sample
   earlier.  With the loop closed and nothing else exciting it in the band,
   H1 is the controller's inverse, not the arm's response: a ratio near 1
   says the current there is the law's answer to the hub's motion.
3. **A lighter drive 1.**  The validation window replayed on the reading,
   on the reading with the data sheet's drive-1 inertia (its rotor and
   fixture), on the data sheet's arm with the reading's joint friction and on
   the data sheet's own arm: each drive's current in the band during its
   stage's moves (RMS of the zero-phase band-passed current), rig against
   model, and the peaks' errors.
4. **A compliant gear, without friction.**  Quanser's linear lumped stage 1
   with the drive split into a rotor and a hub-side inertia joined by a
   spring (5 % damped), closed by the same law at 500 Hz (encoder counts,
   current limits) on the whole 2011 run: the current in the band during
   stage 1's moves, and whether the law reached its limit.
5. **A line or a broad excess.**  Each drive's current spectrum over its
   stage's moves on the whole run (Welch, 4 Hz bins, pooled over the
   moves), rig against the reading's replay: a line is a sharp peak, a
   roughness of the friction a broad excess.
6. **A compliant gear, with the joint's slips.**  Table 4's stages with
   unit 2011's joint-1 friction (Coulomb, breakaway, Stribeck, skew, viscous
   damping and torque bias) on the rotor, by the package's implicit friction
   law at four substeps a sample: the current in the band in stage 1's
   moves and out of them, and its correlation with the rig's in the moves.
   The rig's line lives in the moves (3.5 times its level out of them) and
   repeats from one like move to the next (table 7); a loop mode rung by
   the slips rings in the holds too, and at its own phase.
7. **Repeatable or not.**  The correlation of each drive's band-passed
   current between pairs of its stage's moves aligned at their starts
   (`tlfm.recordings.repeats`): like moves (same origin and target) and
   opposite ones (swapped).  A response
   to the move repeats on like moves (and changes sign on opposite ones if
   it is odd in the direction, as a linear response or a friction's is); an
   excitation unrelated to the move does not.
8. **The arm at the line.**  Hub 1 and gauge 1 in the band during stage 1's
   moves (Welch, pooled over the moves): how much each moves there, rig
   against the reading, and how coherent the two are.  A line of the drive
   alone would leave the link still; a mode of the arm moves both, together.
   Then the reading's link-1 modes, and those of the reading with its tip
   body's inertia at `LIGHT_TIP` (its link 1's second mode then in the band),
   with what drive 1's current carries there in the validation window; and
   `REFIT` refitted from each (`tlfm.identify`, on the reading's fitted
   window): whether the runs tell the two tips apart.
9. **Each drive's loop mode.**  Quanser's law, its rate read through a
   40 Hz filter, closes a mode on each drive's own inertia (drive 1's
   `DRIVE_INERTIA`, drive 2's rotor behind its gear) that a stuck joint
   does not have.  The rig's loop linearised at rest with the joints sliding
   (Coulomb friction and breakaway left out, the encoders unrounded;
   `RigLoop.linearize`, python-control's, on the package's sampled loop,
   which tests/test_rig_digital_loop.py holds against `control.c2d`): its
   modes from 15 to 60 Hz on the reading and on the data sheet's arm; the
   rig's line, the peak of each drive's current and hub in `LINE_BAND` over
   the whole run with the damping ratio its half-power width allows; and
   the drive inertia at which the loop's least damped mode in the band is
   as lightly damped as the rig's line, with that mode's frequency, and
   what the validation window's replay with that inertia carries in the
   band and how far its peak current is from the rig's.
10. **Drive 1's own balance.**  What the rig's channels alone say of drive
   1: the least-squares fit of ``K_tg i_m = J th'' + c M + F_c sign(th') +
   B th' + tau_0`` (`hub_balance`), with ``M`` the root moment that gauge 1
   reads by Quanser's calibration and the data sheet's rigidity, on the rig
   and on the reading's and the data sheet's replays of the whole run (where
   the fit should give back each model's own drive inertia and ratio of
   rigidity to gauge gain), over the stage's moves and over every sliding
   sample.  Then `BALANCE_REFIT` refitted on the reading's fitted window
   from the reading with drive 1 at the moves' balance and gauge 1's gain
   set so that the model's hub feels the rig's share of the moment: where
   the fit takes them, its cost against the reading's, and the validation
   window's peak currents and loop mode.
"""

import argparse
import functools
import math
import warnings

import control as ct
import numpy as np
from scipy.optimize import brentq
from scipy.signal import csd, welch

import tlfm
from tlfm.analysis import natural_frequencies
from tlfm.analysis.ringing import zero_phase
from tlfm.drives import QUANSER_CURRENT_LIMIT, drive_constants, quanser_lumped_stage
from tlfm.estimation.measurement import quanser_encoder_counts
from tlfm.parameters import JOINT_FRICTION_FIELDS
from tlfm.readings import quanser_reading
from tlfm.recordings import repeats
from tlfm.sampling import coulomb_impulses

#: The band the line is read in [Hz] (as on the rig model page).
LINE_BAND = (25.0, 50.0)

#: The share of a reading's tip-body inertia that puts its link 1's second
#: mode with the hubs clamped in the line's band (table 8).
LIGHT_TIP = 0.03

#: What table 8 refits with the light tip: link 1's rigidity and damping,
#: drive 1's inertia and friction, gauge 1's gain.
REFIT = ("EI1", "zeta1", "Jh1", "gauge_gain1", "Beq1", "coulomb1")

#: What table 10 refits from drive 1's balance.
BALANCE_REFIT = ("Jh1", "gauge_gain1", "EI1", "Beq1", "coulomb1", "zeta1")

#: The inertia each drive's loop mode turns on (table 9): drive 1's hub and
#: drive 2's rotor.
DRIVE_INERTIA = ("Jh1", "Jr2")

#: The joint speeds [rad/s] the line's frequency is read at (table 1).
SPEED_BINS = ((0.1, 0.3), (0.3, 0.7), (0.7, 1.1), (1.1, 1.6))

RUNS = {"unit-2011": tlfm.recordings.quanser_2011_full_state,
        "unit-2026": tlfm.recordings.unit_2026_full_state}


@functools.cache
def reading_replay(unit):
    """The unit's reading replaying its whole run with Quanser's LQR
    (tables 5, 8 and 10 read the same replay)."""
    return tlfm.replay(RUNS[unit](), tlfm.quanser_lqr_controller(),
                       tlfm.TLFMParameters.quanser_2dsfl(reading=unit))


def own_moves(rec, drive):
    return [(m.start, m.stop) for m in rec.moves() if m.stage == drive]


def frequency_against_speed(rec, drive, window=0.25, step=0.125, band=(20.0, 70.0)):
    """``[(speed [rad/s], frequency [Hz], level [A]), ...]`` over the stage's
    moves: the largest peak of the current in ``band`` in each window, the
    RMS of the current in `LINE_BAND` there and the mean absolute joint speed
    (hub low-passed at 10 Hz)."""
    t, i_m = rec.time, rec[f"i_m[{drive}]"]
    speed = np.abs(np.gradient(zero_phase(rec[f"theta[{drive}]"], rec.dt, (0.0, 10.0)),
                               rec.dt))
    line = zero_phase(i_m, rec.dt, LINE_BAND)
    out = []
    for a, b in own_moves(rec, drive):
        for t0 in np.arange(a, b - window, step):
            inside = (t >= t0) & (t < t0 + window)
            x = i_m[inside] - np.polyval(np.polyfit(t[inside], i_m[inside], 1), t[inside])
            spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size), n=1024))
            f = np.fft.rfftfreq(1024, rec.dt)
            keep = (f > band[0]) & (f < band[1])
            out.append((float(speed[inside].mean()), float(f[keep][np.argmax(spectrum[keep])]),
                        rms(line[inside])))
    return out


def pooled_spectra(pairs, dt, resolution=4.0):
    """Welch's auto and cross spectra of ``pairs`` of equal-length stretches
    ``(x, y)``, averaged over all their segments (Hann segments of about
    ``1 / resolution`` s overlapping by half, each detrended): ``f, Sxx, Syy,
    Sxy`` [unit^2/Hz].  Stretches shorter than a segment are left out."""
    segment = 2 ** math.ceil(math.log2(1.0 / (resolution * dt)))
    options = dict(fs=1.0 / dt, window="hann", nperseg=segment,
                   noverlap=segment // 2, detrend="linear")
    sxx = syy = sxy = 0.0
    total = 0
    for x, y in pairs:
        if x.size < segment:
            continue
        n = 1 + (x.size - segment) // (segment // 2)
        f, p = welch(x, **options)
        sxx, syy = sxx + n * p, syy + n * welch(y, **options)[1]
        sxy = sxy + n * csd(x, y, **options)[1]
        total += n
    return f, sxx / total, syy / total, sxy / total


def echo_ratio(rec, law, drive, resolution=4.0, band=(16.0, 47.0), coherence=0.85):
    """``[(frequency, |H1 / (z/C)|, phase [deg]), ...]`` where the coherence of
    the current and the hub's second difference is at least ``coherence``."""
    pairs = []
    for a, b in own_moves(rec, drive):
        inside = (rec.time >= a) & (rec.time <= b)
        th, i = rec[f"theta[{drive}]"][inside], rec[f"i_m[{drive}]"][inside][1:-1]
        pairs.append((i, th[2:] - 2 * th[1:-1] + th[:-2]))
    f, sii, saa, sia = pooled_spectra(pairs, rec.dt, resolution)
    h = sia / sii / (-4.0 * np.sin(np.pi * f * rec.dt) ** 2 + (f == 0))
    gamma = np.abs(sia) ** 2 / (sii * saa)
    c = law[f"i_cmd[{drive}]", f"theta[{drive}]"]
    out = []
    for k in np.flatnonzero((f >= band[0]) & (f <= band[1]) & (gamma >= coherence)):
        z = np.exp(2j * np.pi * f[k] * rec.dt)
        q = h[k] / (z / complex(np.squeeze(c(z))))
        out.append((float(f[k]), float(abs(q)), float(np.degrees(np.angle(q)))))
    return out


def link_at_line(run, band=(25.0, 45.0)):
    """Hub 1 and gauge 1 in ``band`` during stage 1's moves (the gauge on),
    rig and model: ``{side: (hub RMS, gauge RMS [rad], median coherence)}``."""
    out = {}
    on = run.measured.gauge_on[0]
    for side, rec in (("rig", run.measured), ("model", run.simulated)):
        pairs = []
        for a, b in own_moves(run.measured, 0):
            inside = (rec.time >= max(a, on or a)) & (rec.time <= b)
            pairs.append((rec["theta[0]"][inside], rec["gauge[0]"][inside]))
        f, shh, sgg, shg = pooled_spectra(pairs, rec.dt)
        keep = (f >= band[0]) & (f <= band[1])
        df = f[1] - f[0]
        out[side] = (math.sqrt(np.sum(shh[keep]) * df), math.sqrt(np.sum(sgg[keep]) * df),
                     float(np.median(np.abs(shg[keep]) ** 2 / (shh[keep] * sgg[keep]))))
    return out


def loop_modes(params, law, band=(15.0, 60.0)):
    """The modes of Quanser's loop on ``params`` with both joints sliding:
    ``[(frequency [Hz], damping ratio), ...]`` in ``band``, by frequency.

    Sliding, the Coulomb friction is a constant torque: it and the
    breakaway are left out of the linearisation, as are the encoders'
    counts (the loop is linearised at rest, where a rounding has no slope).
    """
    sliding = params.replace(coulomb1=0.0, coulomb2=0.0, stiction1=0.0, stiction2=0.0)
    loop = tlfm.rig_loop(law, sliding, encoder_counts=(0, 0))
    z = np.linalg.eigvals(loop.linearize(loop.initial_state(), np.zeros(2)).A)
    # the controller's deadbeat poles (z = 0) and the states that hold
    # (z = 1: the gauges' bias sums) are no modes
    s = np.log(z[(z != 0) & (z != 1)].astype(complex)) / loop.dt
    f, zeta = np.abs(s) / (2 * np.pi), -s.real / np.abs(s)
    keep = (s.imag > 0) & (f >= band[0]) & (f <= band[1])
    return sorted(zip(f[keep].tolist(), zeta[keep].tolist()))


def least_damped(params, law, band=LINE_BAND):
    """The loop's least damped mode in ``band``: ``(frequency, damping ratio)``,
    ``(nan, inf)`` if it has none there."""
    modes = loop_modes(params, law, band)
    return min(modes, key=lambda mode: mode[1]) if modes else (math.nan, math.inf)


def line_peak(rec, channel, band=LINE_BAND, resolution=0.25):
    """The highest peak of ``channel``'s spectrum over the whole run in
    ``band`` and the damping ratio its half-power width allows:
    ``(frequency [Hz], width / (2 frequency))``.  A resonance's width is
    ``2 zeta f``; anything else that widens the peak (the line's frequency
    moving, the spectrum's own resolution) makes this an upper bound."""
    spec = tlfm.recordings.spectrum(rec, channel, resolution=resolution)
    f, p = spec.frequency, spec.density
    inside = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    k = inside[np.argmax(p[inside])]
    half = p[k] / 2
    lo = k - np.argmax(p[k::-1] <= half)          # the first bins at or below half
    hi = k + np.argmax(p[k:] <= half)
    f_lo = np.interp(half, (p[lo], p[lo + 1]), (f[lo], f[lo + 1]))
    f_hi = np.interp(half, (p[hi], p[hi - 1]), (f[hi], f[hi - 1]))
    return float(f[k]), float((f_hi - f_lo) / (2 * f[k]))


def matching_inertia(params, law, field, zeta, lightest=0.05, steps=40):
    """The value of ``field`` (a drive's inertia), below the reading's and
    at least ``lightest`` times it, at which the loop's least damped mode in
    `LINE_BAND` has the damping ratio ``zeta``: ``(value, frequency [Hz])``,
    the heaviest such value, or None if there is none."""
    def excess(value):
        return least_damped(params.replace(**{field: value}), law)[1] - zeta

    values = getattr(params, field) * np.geomspace(1.0, lightest, steps)
    signs = [excess(v) > 0 for v in values]
    for k in range(1, steps):
        if signs[k - 1] and not signs[k]:
            value = brentq(excess, values[k], values[k - 1], xtol=1e-6 * values[k])
            return value, least_damped(params.replace(**{field: value}), law)[0]
    return None


def hub_balance(rec, cut=8.0, min_speed=0.05, moves_only=True):
    """Drive 1's torque balance read from a run's channels alone:
    ``(J, c, F_c, B, tau_0)``, the least-squares fit of

        K_tg i_m = J th'' + c M + F_c sign(th') + B th' + tau_0

    over the samples where the joint turns faster than ``min_speed``
    [rad/s] (in stage 1's moves if ``moves_only``; the gauge on), every
    signal low-passed at ``cut`` Hz, with the data sheet's torque constant
    ``K_tg`` and ``M = EI_1 3 g / L_1`` the root moment gauge 1's reading
    ``g`` gives with Quanser's calibration and the data sheet's rigidity: a
    drive inertia, how much of that moment the hub feels (-1 where the
    calibration and rigidity are the rig's), the sliding friction, the
    viscous friction and a steady torque.  The links' inertia is in ``M``.
    """
    sheet = tlfm.TLFMParameters.quanser_2dsfl()
    ktg = drive_constants(sheet.as_dict())[0][0]
    band = (0.0, cut)
    theta = zero_phase(rec["theta[0]"], rec.dt, band)
    speed = np.gradient(theta, rec.dt)
    moment = sheet.EI1 * 3.0 / sheet.L1 * zero_phase(rec["gauge[0]"], rec.dt, band)
    use = (np.abs(speed) > min_speed) & (rec.time > (rec.gauge_on[0] or -math.inf))
    if moves_only:
        use &= in_moves(rec, 0)
    X = np.column_stack([np.gradient(speed, rec.dt), moment, np.sign(speed), speed,
                         np.ones_like(speed)])
    y = ktg * zero_phase(rec["i_m[0]"], rec.dt, band)
    return tuple(np.linalg.lstsq(X[use], y[use], rcond=None)[0].tolist())


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def within(time, spans):
    """Where ``time`` lies in any of ``spans`` ``[(start, stop), ...]``."""
    inside = np.zeros(time.size, dtype=bool)
    for a, b in spans:
        inside |= (time >= a) & (time <= b)
    return inside


def line_rms(rec, drive, spans):
    """RMS of the drive's current in `LINE_BAND` over ``spans`` [A]."""
    y = zero_phase(rec[f"i_m[{drive}]"], rec.dt, LINE_BAND)
    return rms(y[within(rec.time, spans)])


def lighter_drives(unit, law):
    reading = quanser_reading(unit)
    v0, v1 = reading["validated_on"]["window"]
    part = RUNS[unit]().window(v0, v1)
    fitted = tlfm.TLFMParameters.quanser_2dsfl(reading=unit)
    sheet = tlfm.TLFMParameters.quanser_2dsfl()
    arms = {"reading": fitted,
            "reading, data sheet's Jh1": fitted.replace(Jh1=sheet.Jh1),
            "data sheet + reading's friction":
                sheet.replace(**{f: getattr(fitted, f) for f in JOINT_FRICTION_FIELDS}),
            "data sheet": sheet}
    rows = []
    for name, arm in arms.items():
        run = tlfm.replay(part, law, arm)
        row = [name]
        for d in (0, 1):
            spans = own_moves(run.measured, d)
            s, m = run.metrics.currents[f"i_m[{d}]"]["peak"]
            row += [line_rms(run.measured, d, spans) * 1e3,
                    line_rms(run.simulated, d, spans) * 1e3, (s - m) / m * 100]
        rows.append(row)
    return rows


def compliant_stage(rotor, hub, stiffness, damping_ratio=0.05, joint_damping=None):
    """Quanser's lumped stage 1 with its drive split: states the rotor's,
    the hub's and the link's deflection angles, then their rates; the
    encoder reads the rotor.  Returns the continuous model's A, its column
    for the current and its column for a torque on the rotor, and the mass
    matrix.  ``joint_damping`` replaces the lumped model's viscous B1."""
    # The lumped model's numbers, read from its matrices with a unit drive
    # inertia: A[2] = [0, Ks, -B1, B2], A[3, 1] = -(1 + J2) Ks / J2, B[2] = ktg.
    lumped = quanser_lumped_stage(1, J1=1.0)
    A, B = np.asarray(lumped.A), np.asarray(lumped.B)
    Ks, B1, B2, ktg = A[2, 1], -A[2, 2], A[2, 3], B[2, 0]
    B1 = B1 if joint_damping is None else joint_damping
    J2 = Ks / (-A[3, 1] - Ks)
    c = 2 * damping_ratio * math.sqrt(stiffness * rotor * hub / (rotor + hub))
    M = np.array([[rotor, 0, 0], [0, hub, 0], [0, J2, J2]])
    K = np.array([[stiffness, -stiffness, 0], [-stiffness, stiffness, -Ks], [0, 0, Ks]])
    C = np.array([[B1 + c, -c, 0], [-c, c, -B2], [0, 0, B2]])
    Mi = np.linalg.inv(M)
    Ac = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ C]])
    on_rotor = np.concatenate([np.zeros(3), Mi @ np.array([1.0, 0.0, 0.0])])
    return Ac, ktg * on_rotor, on_rotor, M


def rotor_friction(params, mass):
    """``after(x, before, h)``: a compliant stage 1's state after a step's
    friction impulse on its rotor, by the package's implicit law
    (`tlfm.sampling.coulomb_impulses`) with joint 1's Coulomb, breakaway,
    Stribeck and skew levels of ``params``, as `tlfm.sampling.coulomb_projection`
    applies it to the arm's joints (the rotor stuck is left at rest exactly)."""
    m = tlfm.TLFMModel(params).matrices
    z = np.linalg.solve(mass, [1.0, 0.0, 0.0])       # rates per unit impulse on the rotor
    W, joint1 = np.diag([z[0], 1.0]), np.array([1.0, 0.0])

    def after(x, before, h):
        rate = np.array([before[3], 0.0])
        limit = h * m.sliding_friction(rate) * joint1
        hold = limit
        if m.has_stiction and before[3] == 0.0:
            hold = h * m.static_friction * joint1
        p = coulomb_impulses(W, np.array([x[3], 0.0]), limit, hold, m.friction_skew)[0]
        out = x.copy()
        out[3:] -= z * p
        out[:3] -= 0.5 * h * z * p
        if abs(out[3]) <= 1e-12 * abs(x[3]):
            out[3] = 0.0
        return out
    return after


def compliant_replay(rec, law, rotor, total, stiffness, friction=None, substeps=4):
    """Stage 1's drive current (a `Recording` with ``i_m[0]``) and whether the
    law hit its limit.  Without ``friction`` (`TLFMParameters` whose joint-1
    friction, viscous damping and torque bias act on the rotor) the stage is
    linear and steps once a sample; with it, ``substeps`` times."""
    steps = 1 if friction is None else substeps
    h = rec.dt / steps
    Ac, Bc, on_rotor, M = compliant_stage(
        rotor, total - rotor, stiffness,
        joint_damping=None if friction is None else friction.Beq1)
    one = ct.c2d(ct.ss(Ac, np.column_stack([Bc, on_rotor]), np.eye(6), 0), h, "zoh")
    two = ct.c2d(quanser_lumped_stage(2), rec.dt, "zoh")
    A1, B1 = np.asarray(one.A), np.asarray(one.B)
    A2, B2 = np.asarray(two.A), np.asarray(two.B)[:, 0]
    bias = 0.0 if friction is None else friction.torque_bias1
    after = None if friction is None else rotor_friction(friction, M)
    quantum = 2 * np.pi / np.array(quanser_encoder_counts(tlfm.TLFMParameters.quanser_2dsfl()))
    limits = QUANSER_CURRENT_LIMIT
    on = rec.gauge_on
    x1 = np.zeros(6)
    x1[:2] = rec["theta[0]"][0]
    x2 = np.array([rec["theta[1]"][0], 0.0, 0.0, 0.0])
    Ac_, Bc_, Cc, Dc = (np.asarray(m) for m in (law.A, law.B, law.C, law.D))
    xc = np.zeros(Ac_.shape[0])
    current = np.zeros(rec.time.size)
    hit = False
    for k, t in enumerate(rec.time):
        signals = {"theta_ref[0]": rec["theta_ref[0]"][k],
                   "theta_ref[1]": rec["theta_ref[1]"][k],
                   "theta[0]": quantum[0] * np.round(x1[0] / quantum[0]),
                   "theta[1]": quantum[1] * np.round(x2[0] / quantum[1]),
                   "gauge[0]": 0.0 if on[0] is not None and t < on[0] else x1[2],
                   "gauge[1]": 0.0 if on[1] is not None and t < on[1] else x2[1]}
        u = np.array([signals[s] for s in law.input_labels])
        y = Cc @ xc + Dc @ u
        xc = Ac_ @ xc + Bc_ @ u
        i1, i2 = (float(np.clip(y[law.output_labels.index(f"i_cmd[{i}]")],
                                -limits[i], limits[i])) for i in (0, 1))
        hit |= abs(i1) >= limits[0]
        current[k] = i1
        for _ in range(steps):
            before, x1 = x1, A1 @ x1 + B1 @ (i1, bias)
            if after is not None:
                x1 = after(x1, before, h)
        x2 = A2 @ x2 + B2 * i2
    return tlfm.recordings.Recording(rec.time, {"i_m[0]": current}), hit


def in_moves(rec, drive):
    """Where ``rec``'s time lies in the stage's moves."""
    return within(rec.time, own_moves(rec, drive))


def move_spectra(run, drive, resolution=4.0):
    """Frequencies [Hz] and the rig's and model's current densities [A^2/Hz],
    pooled over the stage's moves."""
    out = []
    for rec in (run.measured, run.simulated):
        pairs = []
        for a, b in own_moves(run.measured, drive):
            x = rec[f"i_m[{drive}]"][(rec.time >= a) & (rec.time <= b)]
            pairs.append((x, x))
        f, sxx, _, _ = pooled_spectra(pairs, rec.dt, resolution)
        out.append(sxx)
    return f, out[0], out[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--unit", nargs="+", choices=sorted(RUNS), default=sorted(RUNS))
    args = parser.parse_args()
    warnings.simplefilter("ignore", tlfm.NumpyPathWarning)
    law = tlfm.quanser_lqr_controller()

    print("1. the line's frequency and level against the joint's speed, in the stage's moves")
    for unit in args.unit:
        rec = RUNS[unit]()
        for d in (0, 1):
            pairs = frequency_against_speed(rec, d)
            # a ripple's frequency would scale with the speed across the bins
            cells = []
            for lo, hi in SPEED_BINS:
                f = [f for v, f, _ in pairs if lo <= v < hi]
                level = [x for v, _, x in pairs if lo <= v < hi]
                cells.append(f"{lo:.1f}-{hi:.1f} rad/s: {np.median(f):.0f} Hz "
                             f"{np.median(level) * 1e3:.0f} mA ({len(f)})"
                             if f else f"{lo:.1f}-{hi:.1f} rad/s: -")
            print(f"   {unit} drive {d + 1}: median peak and level (windows) at "
                  + "; ".join(cells))

    print("\n2. |H1 / (z/C)| and its phase where the coherence is >= 0.85, 16-47 Hz")
    for unit in args.unit:
        rec = RUNS[unit]()
        for d in (0, 1):
            rows = echo_ratio(rec, law, d)
            print(f"   {unit} drive {d + 1}: " + "  ".join(
                f"{f:.0f} Hz {m:.2f}/{p:+.0f}°" for f, m, p in rows))

    print("\n3. the drives' current in the band during their stage's moves [mA RMS] "
          "and peak errors [%], validation windows")
    print(f"   {'unit':10s} {'arm':34s} {'rig 1':>6s} {'model 1':>8s} {'peak 1':>7s} "
          f"{'rig 2':>6s} {'model 2':>8s} {'peak 2':>7s}")
    for unit in args.unit:
        for row in lighter_drives(unit, law):
            print(f"   {unit:10s} {row[0]:34s} " + " ".join(
                f"{v:{w}.1f}" for v, w in zip(row[1:], (6, 8, 7, 6, 8, 7))))

    print("\n4. Quanser's lumped stage 1 with a compliant gear, no friction, whole 2011 "
          "run: current in the band during stage 1's moves [mA RMS] (* = at the limit)")
    rec = RUNS["unit-2011"]()
    rotors = (0.0628, 0.094, 0.126)
    stiffness = (300.0, 1000.0, 2000.0, 5000.0)
    print(f"   {'total':>6s} {'rotor':>6s} " + " ".join(f"{k:>8.0f}" for k in stiffness))
    for total in (0.168, 0.278):
        for rotor in rotors:
            cells = []
            for k in stiffness:
                sim, hit = compliant_replay(rec, law, rotor, total, k)
                band = line_rms(sim, 0, own_moves(rec, 0))
                cells.append(f"{band * 1e3:7.1f}{'*' if hit else ' '}")
            print(f"   {total:6.3f} {rotor:6.3f} " + " ".join(cells))
    print(f"   rig: {line_rms(rec, 0, own_moves(rec, 0)) * 1e3:.1f} mA")

    print("\n6. the same stage with unit 2011's joint-1 friction on its rotor (and its "
          "viscous damping and torque bias), whole 2011 run: current in the band "
          "[mA RMS] during stage 1's moves / out of them, and its correlation with "
          "the rig's in the moves (* = at the limit)")
    friction = tlfm.TLFMParameters.quanser_2dsfl(reading="unit-2011")
    moving = in_moves(rec, 0)
    rig = zero_phase(rec["i_m[0]"], rec.dt, LINE_BAND)
    print(f"   {'total':>6s} {'rotor':>6s} " + " ".join(f"{k:>18.0f}" for k in stiffness))
    for total in (0.168, 0.278):
        for rotor in rotors:
            cells = []
            for k in stiffness:
                sim, hit = compliant_replay(rec, law, rotor, total, k, friction=friction)
                line = zero_phase(sim["i_m[0]"], rec.dt, LINE_BAND)
                r = np.corrcoef(rig[moving], line[moving])[0, 1]
                cells.append(f"{rms(line[moving]) * 1e3:6.1f}/{rms(line[~moving]) * 1e3:5.1f}"
                             f" {r:+5.2f}{'*' if hit else ' '}")
            print(f"   {total:6.3f} {rotor:6.3f} " + " ".join(cells))
    print(f"   rig: {rms(rig[moving]) * 1e3:.1f}/{rms(rig[~moving]) * 1e3:.1f} mA")

    print("\n5. each drive's current over its stage's moves, whole runs: "
          "rig / reading [mA per root Hz]")
    for unit in args.unit:
        run = reading_replay(unit)
        for d in (0, 1):
            f, rig, model = move_spectra(run, d)
            keep = (f >= 12) & (f <= 48)
            print(f"   {unit} drive {d + 1}: " + " ".join(
                f"{x:.0f}:{math.sqrt(a) * 1e3:.1f}/{math.sqrt(b) * 1e3:.1f}"
                for x, a, b in zip(f[keep], rig[keep], model[keep])))

    print("\n7. correlation of each drive's current in the band between its stage's "
          "moves, aligned at their starts: like moves (same origin and target) / "
          "opposite ones (swapped)")
    for unit in args.unit:
        rec = RUNS[unit]()
        for d in (0, 1):
            like, opposite = ([r.correlation for r in repeats(rec, f"i_m[{d}]", band=LINE_BAND,
                                                              pairs=pairs)
                               if r.first.stage == d] for pairs in ("like", "opposite"))
            print(f"   {unit} drive {d + 1}: like " + " ".join(f"{r:+.2f}" for r in like)
                  + " / opposite " + " ".join(f"{r:+.2f}" for r in opposite))

    print("\n8. hub 1 and gauge 1 from 25 to 45 Hz during stage 1's moves, whole runs: "
          "RMS [urad] and their median coherence, rig / reading")
    for unit in args.unit:
        run = reading_replay(unit)
        got = link_at_line(run)
        print(f"   {unit}: " + " | ".join(
            f"{side}: hub {h * 1e6:6.1f}, gauge {g * 1e6:6.1f}, coherence {c:.2f}"
            for side, (h, g, c) in got.items()))
    print("   the reading's link-1 modes with the hubs clamped [Hz], and with its tip "
          f"body's inertia Jt1 at {LIGHT_TIP:.0%}: those modes and drive 1's current in "
          "the band during stage 1's moves [mA RMS], validation windows; then "
          f"{', '.join(REFIT)} refitted on the fitted window from the reading and "
          "from its light tip: the cost, and the refit light tip's modes and line")
    for unit in args.unit:
        reading = quanser_reading(unit)
        fitted = tlfm.TLFMParameters.quanser_2dsfl(reading=unit)
        light = fitted.replace(Jt1=LIGHT_TIP * fitted.Jt1)
        v0, v1 = reading["validated_on"]["window"]
        f0, f1 = reading["fitted_on"]["window"]
        part, fit_part = RUNS[unit]().window(v0, v1), RUNS[unit]().window(f0, f1)
        refits = [tlfm.identify([(fit_part, law)], free=REFIT, params=arm, workers=2)
                  for arm in (fitted, light)]
        cells = []
        for arm in (fitted, light, refits[1].params):
            # the replays' arm: two clamped-mass modes per link
            model = tlfm.TLFMModel(arm, n_modes=2, mode_shapes="clamped-mass")
            modes = natural_frequencies(model, 0.0, hubs="clamped")
            run = tlfm.replay(part, law, arm)
            spans = own_moves(run.measured, 0)
            cells.append(" ".join(f"{x:.1f}" for x in modes[:4])
                         + f"; line {line_rms(run.simulated, 0, spans) * 1e3:.1f}")
        print(f"   {unit}: reading {cells[0]} | light tip {cells[1]} | rig's line "
              f"{line_rms(run.measured, 0, spans) * 1e3:.1f}")
        print(f"   {unit}: refit cost from the reading {refits[0].optimizer.cost:.4f}, from "
              f"the light tip {refits[1].optimizer.cost:.4f}; refit light tip {cells[2]}")

    print("\n9. the loop's modes with the joints sliding, 15-60 Hz [Hz/damping ratio]; the "
          "rig's line (peak and the damping its half-power width allows, whole runs); "
          "the drive inertia at which the loop's least damped mode in the band is as "
          "lightly damped as the rig's current line, and the validation window replayed "
          "with it: the drive's current in the band in its stage's moves, its peak's error")
    sheet = tlfm.TLFMParameters.quanser_2dsfl()

    def listed(modes):
        return " ".join(f"{f:.1f}/{z:.3f}" for f, z in modes)

    print("   data sheet's arm: " + listed(loop_modes(sheet, law)))
    for unit in args.unit:
        rec, fitted = RUNS[unit](), tlfm.TLFMParameters.quanser_2dsfl(reading=unit)
        v0, v1 = quanser_reading(unit)["validated_on"]["window"]
        part = rec.window(v0, v1)
        print(f"   {unit} reading: " + listed(loop_modes(fitted, law)))
        for d, field in enumerate(DRIVE_INERTIA):
            peaks = {name: line_peak(rec, f"{name}[{d}]") for name in ("i_m", "theta")}
            cells = [f"{name} {f:.1f} Hz/{z:.3f}" for name, (f, z) in peaks.items()]
            match = matching_inertia(fitted, law, field, peaks["i_m"][1])
            found = "none"
            if match is not None:
                run = tlfm.replay(part, law, fitted.replace(**{field: match[0]}))
                spans = own_moves(run.measured, d)
                s, m = run.metrics.currents[f"i_m[{d}]"]["peak"]
                found = (f"{field} {match[0]:.4f} (reading {getattr(fitted, field):.4f}, "
                         f"data sheet {getattr(sheet, field):.4f}) at {match[1]:.1f} Hz: "
                         f"line {line_rms(run.simulated, d, spans) * 1e3:.1f} mA (rig "
                         f"{line_rms(run.measured, d, spans) * 1e3:.1f}), peak "
                         f"{(s - m) / m * 100:+.1f} %")
            print(f"   {unit} drive {d + 1}: rig " + ", ".join(cells) + f"; {found}")

    print("\n10. drive 1's torque balance from each run's channels (`hub_balance`), whole "
          "runs: its inertia J [kg m^2] and the share c of gauge 1's moment it feels, "
          "over stage 1's moves faster than 0.05 rad/s and over every sample faster "
          "than 0.02 rad/s; rig / the reading's replay / the data sheet's replay; "
          f"then {', '.join(BALANCE_REFIT)} refitted from the reading and from its "
          "balance")
    for unit in args.unit:
        rec, fitted = RUNS[unit](), tlfm.TLFMParameters.quanser_2dsfl(reading=unit)
        runs = {"rig": rec, "reading": reading_replay(unit).simulated,
                "data sheet": tlfm.replay(rec, law, sheet).simulated}
        balances = {}
        for what, options in (("moves", {}),
                              ("sliding", dict(min_speed=0.02, moves_only=False))):
            balances[what] = {name: hub_balance(run, **options) for name, run in runs.items()}
            print(f"   {unit} {what:8s}: " + " | ".join(
                f"{name} J {J:.3f} c {c:+.2f}" for name, (J, c, *_) in balances[what].items()))
        print(f"   {unit} the models' own: reading Jh1 {fitted.Jh1:.3f}, c "
              f"{-fitted.EI1 / fitted.gauge_gain1 / sheet.EI1:+.2f}; data sheet Jh1 "
              f"{sheet.Jh1:.3f}, c -1")
        reading = quanser_reading(unit)
        f0, f1 = reading["fitted_on"]["window"]
        v0, v1 = reading["validated_on"]["window"]
        J, c, *_ = balances["moves"]["rig"]
        # the gain at which the model's hub feels -c times the data sheet's moment
        start = fitted.replace(Jh1=J, gauge_gain1=fitted.EI1 / (-c * sheet.EI1))
        cells = []
        for name, arm in (("reading", fitted), ("balance", start)):
            fit = tlfm.identify([(rec.window(f0, f1), law)], free=BALANCE_REFIT,
                                params=arm, workers=2)
            run = tlfm.replay(rec.window(v0, v1), law, fit.params)
            peaks = [(s - m) / m * 100 for s, m in
                     (run.metrics.currents[f"i_m[{d}]"]["peak"] for d in (0, 1))]
            f, z = least_damped(fit.params, law)
            cells.append(f"from the {name} (Jh1 {arm.Jh1:.3f}, gauge_gain1 "
                         f"{arm.gauge_gain1:.2f}): Jh1 {fit.params.Jh1:.3f}, gauge_gain1 "
                         f"{fit.params.gauge_gain1:.2f}, cost {fit.optimizer.cost:.4f}, "
                         f"peaks {peaks[0]:+.1f} {peaks[1]:+.1f} %, loop {f:.1f} Hz/{z:.3f}")
        print(f"   {unit} refit " + " | ".join(cells))


if __name__ == "__main__":
    main()
