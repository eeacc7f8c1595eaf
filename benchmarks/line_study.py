"""What the rigs' 31-36 Hz line in the drive currents is, and what it is not.

Run:  python benchmarks/line_study.py [--unit unit-2011 unit-2026]

During a stage's moves both rigs' drive currents carry a line near 31-36 Hz
(18-30 mA RMS) that the fitted readings do not replay (about 1 mA); it is
why their raw peak currents miss the issue's 10 %.  This study prints four
tables, each a test of one explanation (about a minute):

1. **Resonance or ripple.**  The line's frequency in quarter-second windows
   through each of the stage's moves, beside the joint's speed there: a
   ripple tied to the motor's angle would follow the speed; a mode keeps
   its frequency.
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
"""

import argparse
import math
import warnings

import control as ct
import numpy as np
from scipy.signal import csd, welch

import tlfm
from tlfm.analysis.ringing import zero_phase
from tlfm.drives import QUANSER_CURRENT_LIMIT, quanser_lumped_stage
from tlfm.estimation.measurement import quanser_encoder_counts
from tlfm.parameters import JOINT_FRICTION_FIELDS
from tlfm.readings import quanser_reading

#: The band the line is read in [Hz] (as on the rig model page).
LINE_BAND = (25.0, 50.0)

#: The joint speeds [rad/s] the line's frequency is read at (table 1).
SPEED_BINS = ((0.1, 0.3), (0.3, 0.7), (0.7, 1.1), (1.1, 1.6))

RUNS = {"unit-2011": tlfm.recordings.quanser_2011_full_state,
        "unit-2026": tlfm.recordings.unit_2026_full_state}


def own_moves(rec, drive):
    return [(m.start, m.stop) for m in rec.moves() if m.stage == drive]


def frequency_against_speed(rec, drive, window=0.25, step=0.125, band=(20.0, 70.0)):
    """``[(speed [rad/s], frequency [Hz]), ...]`` over the stage's moves: the
    largest peak of the current in ``band`` in each window and the mean
    absolute joint speed there (hub low-passed at 10 Hz)."""
    t, i_m = rec.time, rec[f"i_m[{drive}]"]
    speed = np.abs(np.gradient(zero_phase(rec[f"theta[{drive}]"], rec.dt, (0.0, 10.0)),
                               rec.dt))
    out = []
    for a, b in own_moves(rec, drive):
        for t0 in np.arange(a, b - window, step):
            inside = (t >= t0) & (t < t0 + window)
            x = i_m[inside] - np.polyval(np.polyfit(t[inside], i_m[inside], 1), t[inside])
            spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size), n=1024))
            f = np.fft.rfftfreq(1024, rec.dt)
            keep = (f > band[0]) & (f < band[1])
            out.append((float(speed[inside].mean()), float(f[keep][np.argmax(spectrum[keep])])))
    return out


def echo_ratio(rec, law, drive, resolution=4.0, band=(16.0, 47.0), coherence=0.85):
    """``[(frequency, |H1 / (z/C)|, phase [deg]), ...]`` where the coherence of
    the current and the hub's second difference is at least ``coherence``."""
    segment = 2 ** math.ceil(math.log2(1.0 / (resolution * rec.dt)))
    options = dict(fs=1.0 / rec.dt, window="hann", nperseg=segment,
                   noverlap=segment // 2, detrend="linear")
    sii = sia = saa = 0.0
    for a, b in own_moves(rec, drive):
        inside = (rec.time >= a) & (rec.time <= b)
        th, i = rec[f"theta[{drive}]"][inside], rec[f"i_m[{drive}]"][inside][1:-1]
        acc = th[2:] - 2 * th[1:-1] + th[:-2]
        if i.size < segment:
            continue
        n = 1 + (i.size - segment) // (segment // 2)
        f, p = welch(i, **options)
        sii, sia = sii + n * p, sia + n * csd(i, acc, **options)[1]
        saa = saa + n * welch(acc, **options)[1]
    h = sia / sii / (-4.0 * np.sin(np.pi * f * rec.dt) ** 2 + (f == 0))
    gamma = np.abs(sia) ** 2 / (sii * saa)
    c = law[f"i_cmd[{drive}]", f"theta[{drive}]"]
    out = []
    for k in np.flatnonzero((f >= band[0]) & (f <= band[1]) & (gamma >= coherence)):
        z = np.exp(2j * np.pi * f[k] * rec.dt)
        q = h[k] / (z / complex(np.squeeze(c(z))))
        out.append((float(f[k]), float(abs(q)), float(np.degrees(np.angle(q)))))
    return out


def line_rms(rec, drive, spans):
    """RMS of the drive's current in `LINE_BAND` over ``spans`` [A]."""
    y = zero_phase(rec[f"i_m[{drive}]"], rec.dt, LINE_BAND)
    inside = np.zeros(rec.time.size, dtype=bool)
    for a, b in spans:
        inside |= (rec.time >= a) & (rec.time <= b)
    return float(np.sqrt(np.mean(y[inside] ** 2)))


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


def compliant_stage(rotor, hub, stiffness, damping_ratio=0.05):
    """Quanser's lumped stage 1 with its drive split: states the rotor's,
    the hub's and the link's deflection angles, then their rates; the
    encoder reads the rotor."""
    # The lumped model's numbers, read from its matrices with a unit drive
    # inertia: A[2] = [0, Ks, -B1, B2], A[3, 1] = -(1 + J2) Ks / J2, B[2] = ktg.
    lumped = quanser_lumped_stage(1, J1=1.0)
    A, B = np.asarray(lumped.A), np.asarray(lumped.B)
    Ks, B1, B2, ktg = A[2, 1], -A[2, 2], A[2, 3], B[2, 0]
    J2 = Ks / (-A[3, 1] - Ks)
    c = 2 * damping_ratio * math.sqrt(stiffness * rotor * hub / (rotor + hub))
    M = np.array([[rotor, 0, 0], [0, hub, 0], [0, J2, J2]])
    K = np.array([[stiffness, -stiffness, 0], [-stiffness, stiffness, -Ks], [0, 0, Ks]])
    C = np.array([[B1 + c, -c, 0], [-c, c, -B2], [0, 0, B2]])
    Mi = np.linalg.inv(M)
    Ac = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ C]])
    Bc = np.concatenate([np.zeros(3), Mi @ np.array([ktg, 0.0, 0.0])])
    return Ac, Bc


def compliant_replay(rec, law, rotor, total, stiffness):
    """(line RMS during stage 1's moves [A], whether the law hit its limit)."""
    Ac, Bc = compliant_stage(rotor, total - rotor, stiffness)
    one = ct.c2d(ct.ss(Ac, Bc[:, None], np.eye(6), 0), rec.dt, "zoh")
    two = ct.c2d(quanser_lumped_stage(2), rec.dt, "zoh")
    A1, B1 = np.asarray(one.A), np.asarray(one.B)[:, 0]
    A2, B2 = np.asarray(two.A), np.asarray(two.B)[:, 0]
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
        x1, x2 = A1 @ x1 + B1 * i1, A2 @ x2 + B2 * i2
    sim = tlfm.recordings.Recording(rec.time, {"i_m[0]": current})
    return line_rms(sim, 0, own_moves(rec, 0)), hit


def move_spectra(run, drive, resolution=4.0):
    """Frequencies [Hz] and the rig's and model's current densities [A^2/Hz],
    pooled over the stage's moves."""
    segment = 2 ** math.ceil(math.log2(1.0 / (resolution * run.measured.dt)))
    out = []
    for rec in (run.measured, run.simulated):
        total, count = 0.0, 0
        for a, b in own_moves(run.measured, drive):
            inside = (rec.time >= a) & (rec.time <= b)
            if inside.sum() < segment:
                continue
            f, p = welch(rec[f"i_m[{drive}]"][inside], fs=1.0 / rec.dt, nperseg=segment,
                         detrend="linear")
            total, count = total + p, count + 1
        out.append(total / count)
    return f, out[0], out[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--unit", nargs="+", choices=sorted(RUNS), default=sorted(RUNS))
    args = parser.parse_args()
    warnings.simplefilter("ignore", tlfm.NumpyPathWarning)
    law = tlfm.quanser_lqr_controller()

    print("1. the line's frequency against the joint's speed, in the stage's moves")
    for unit in args.unit:
        rec = RUNS[unit]()
        for d in (0, 1):
            pairs = frequency_against_speed(rec, d)
            # a ripple's frequency would scale with the speed across the bins
            cells = []
            for lo, hi in SPEED_BINS:
                f = [f for v, f in pairs if lo <= v < hi]
                cells.append(f"{lo:.1f}-{hi:.1f} rad/s: {np.median(f):.0f} Hz ({len(f)})"
                             if f else f"{lo:.1f}-{hi:.1f} rad/s: -")
            print(f"   {unit} drive {d + 1}: median peak (windows) at " + "; ".join(cells))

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
                rms, hit = compliant_replay(rec, law, rotor, total, k)
                cells.append(f"{rms * 1e3:7.1f}{'*' if hit else ' '}")
            print(f"   {total:6.3f} {rotor:6.3f} " + " ".join(cells))
    print(f"   rig: {line_rms(rec, 0, own_moves(rec, 0)) * 1e3:.1f} mA")

    print("\n5. each drive's current over its stage's moves, whole runs: "
          "rig / reading [mA per root Hz]")
    for unit in args.unit:
        run = tlfm.replay(RUNS[unit](), law, tlfm.TLFMParameters.quanser_2dsfl(reading=unit))
        for d in (0, 1):
            f, rig, model = move_spectra(run, d)
            keep = (f >= 12) & (f <= 48)
            print(f"   {unit} drive {d + 1}: " + " ".join(
                f"{x:.0f}:{math.sqrt(a) * 1e3:.1f}/{math.sqrt(b) * 1e3:.1f}"
                for x, a, b in zip(f[keep], rig[keep], model[keep])))


if __name__ == "__main__":
    main()
