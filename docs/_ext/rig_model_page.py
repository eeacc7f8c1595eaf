"""The numbers, tables and figures of ``docs/rig_model.rst``.

The model against the real rig: Quanser's 2011 run replayed whole with
Quanser's controller on the data sheet (`tlfm.replay`); then, for each unit
with an identified reading (`tlfm.readings.quanser_reading`), the window of
its full-state run that the fit never saw, replayed on the data sheet, on
the unit's reading and on Quanser's lumped model
(`tlfm.recordings.replay_lumped`): the overlays, the fitted parameters with
their standard errors, the RMS errors per channel and the issue's targets,
where each unit's gauges ring (their spectra, rig and fitted model), and
what the numbers leave unexplained, in sentences written from them.

Nothing is fitted here: the readings are the package's files (made by
``benchmarks/fit_rig_readings.py``), which may change; every number and
sentence is computed from them at build time.  Seven replays, about 5 s,
and one more for each gauge whose fitted gain a missed ringing is read with.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from page_data import PageData, list_table, num, pct, short

__all__ = ["generate", "UNITS", "CHANNELS", "RATIO_TARGET", "RINGING_TARGET",
           "PEAK_TARGET"]

#: The units with an identified reading, and their labels in names.
UNITS = {"unit-2011": "u2011", "unit-2026": "u2026"}

#: The channels compared, in the order of the tables.
CHANNELS = ("theta[0]", "theta[1]", "gauge[0]", "gauge[1]", "i_m[0]", "i_m[1]")

#: The issue's targets: the fitted reading's validation RMS error at most
#: this fraction of the lumped model's on every channel, each gauge's
#: ringing frequency within this fraction of the measured, each drive's
#: peak current within this fraction of the measured.
RATIO_TARGET = 0.5
RINGING_TARGET = 0.03
PEAK_TARGET = 0.10

#: A replay's stored validation RMS error and the one computed here agree
#: to this fraction (the same replay; the margin is for another machine's
#: rounding, which a loop with encoders' counts can amplify).
AGREEMENT = 1e-3

#: The top of the band the gauges' spectra are compared in [Hz]: below the
#: loops' 35 Hz oscillation and the model's fourth mode (62 Hz).
SPECTRUM_TOP = 20.0

#: The share of the rig's gauge-1 variance in link 2's ringing band below
#: which a reading's link 1 is said to carry link 2's mode more weakly than
#: the rig's (a bullet of what remains unexplained).
COUPLING_SHARE = 0.5

#: The gauges, as the spectra figure orders them.
GAUGES = ("gauge[0]", "gauge[1]")

#: The band [Hz] in which the drives' currents are read for the loops'
#: oscillation (the rigs' line near 35 Hz), at this resolution [Hz] (a
#: stage-2 move lasts about 0.5 s: four segments of 1/8 s, half overlapping).
LINE_BAND = (25.0, 50.0)
LINE_RESOLUTION = 8.0

#: The harmonics of a motor's turn that a ripple of its gears would be
#: locked to (a harmonic drive's wave generator flexes its spline twice a
#: turn), and the share of the line above which it is said to be locked.
LOCK_HARMONICS = (1, 2, 3, 4)
LOCK_SHARE = 0.1

#: A closed-loop mode damped less than this is said to be lightly damped.
LIGHT_DAMPING = 0.1

#: A drive's peaks are said to depend on the move's direction when the mean
#: peak of its stage's moves up and that of its moves down differ by more
#: than this share of the larger.
DIRECTION_SHARE = 0.05

#: A drive's current is said to ring in `LINE_BAND` beyond the model's
#: when the rig's RMS there, during the stage's moves, exceeds the fitted
#: model's by more than this factor.
LINE_EXCESS = 2.0

_LABEL = {"theta[0]": "hub 1", "theta[1]": "hub 2", "gauge[0]": "gauge 1",
          "gauge[1]": "gauge 2", "i_m[0]": "current 1", "i_m[1]": "current 2"}


def _scale(channel):
    """Factor and unit of a channel as the page shows it (degrees, amperes)."""
    return (1.0, "A") if channel.startswith("i_") else (180 / math.pi, "deg")


def _signed_pct(fraction):
    sign = "+" if fraction >= 0 else "−"
    return f"{sign}{pct(abs(fraction), 2)}"


def _pm(value, error):
    """``value ± error`` with the error to two significant digits."""
    if not (error > 0 and math.isfinite(error)):
        return num(value, 4)
    decimals = max(1 - math.floor(math.log10(error)), 0)
    if abs(value) >= 1e4 or 0 < abs(value) < 1e-3:
        return f"{num(value, 4)} ± {num(error, 2)}"
    return (f"{value:.{decimals}f} ± {error:.{decimals}f}").replace("-", "−")


def _time(t):
    """A time of a recording [s] to the millisecond, shortest form."""
    return short(round(float(t), 3))


def _unit(text):
    return {"-": "–", "ohm": "Ω"}.get(text, text.replace("^2", "²"))


#: The mode each gauge's ringing is read in (`tlfm.recordings.ReplayMetrics.
#: ringing`): gauge 1 sees link 1's mode almost alone and is read through
#: the low-pass (None); gauge 2 sees link 1's mode beside its own link's, and
#: is read in the band of link 2's mode (1).
RINGING_MODE = {"gauge[0]": None, "gauge[1]": 1}


def ringing(metrics, channel):
    """The median ringing frequency [Hz] after the moves, (simulated, measured).

    Of the gauge's own link's mode (`RINGING_MODE`), over the moves after
    which both rang enough cycles to read one (`tlfm.free_decay`); NaN,
    NaN if none did.
    """
    return metrics.ringing(channel, RINGING_MODE[channel])


@functools.cache
def _run(call):
    # A recording's arrays are read-only: one load serves every section.
    import tlfm
    name = call.removesuffix("()")
    if not name.isidentifier():
        raise ValueError(f"a reading's run must be a call of tlfm.recordings, "
                         f"got {call!r}")
    return getattr(tlfm.recordings, name)()


# ----------------------------------------------------------------------
# The replay
# ----------------------------------------------------------------------
def _replay(data):
    """The 2011 run replayed whole on the data sheet: stable, as the rig was."""
    import tlfm
    from tlfm.controllers.quanser import QUANSER_FILTERS, QUANSER_STEP
    from tlfm.drives import QUANSER_CURRENT_LIMIT
    from tlfm.parameters import QUANSER_2DSFL

    lqr = tlfm.quanser_lqr_controller()
    data.check(math.isclose(lqr.dt, QUANSER_STEP), "Quanser's controller runs at "
               "its step")
    data["rate"] = short(1 / QUANSER_STEP)
    data["wcf"] = short(QUANSER_FILTERS["wcf"] / (2 * math.pi))
    data["wcfa"] = short(QUANSER_FILTERS["wcfa"] / (2 * math.pi))
    data["zetaf"] = short(QUANSER_FILTERS["zetaf"])
    counts = QUANSER_2DSFL["encoder_counts"]
    data["encoder_counts"] = short(counts)
    data["count_deg"] = ", ".join(
        num(360 / (counts * QUANSER_2DSFL[f"Kg{i}"]), 2) for i in (1, 2))
    data["i_max"] = " and ".join(f"{short(i)} A" for i in QUANSER_CURRENT_LIMIT)

    rec = tlfm.recordings.quanser_2011_full_state()
    data.check(all(on is not None and on > rec.time[0] for on in rec.gauge_on),
               "both gauges of the 2011 run are switched on after it starts")
    data["gauge_on"] = " and ".join(f"{short(on)} s" for on in rec.gauge_on)
    run = tlfm.replay(rec, lqr)
    data["run_length"] = num(rec.time[-1] - rec.time[0], 3)
    data["run_moves"] = str(len(rec.moves()))
    states = np.asarray(run.response.states)
    data.check(np.all(np.isfinite(states)), "the replay of the whole 2011 run "
               "stays finite")
    hub = max(float(np.abs(run.simulated[c] - run.measured[c]).max()) for c in
              ("theta[0]", "theta[1]"))
    data["run_hub_error"] = num(math.degrees(hub), 2)
    data.check(math.degrees(hub) < 5, "the replayed hubs stay within a few "
               "degrees of the measured over the whole run")
    last = max(m.stop for m in rec.moves()) - rec.time[0] + 1.0
    late = run.measured.time >= last
    held = max(float(np.abs(run.simulated[f"theta[{i}]"][late]
                            - run.measured[f"theta_ref[{i}]"][late]).max())
               for i in (0, 1))
    data["run_final"] = num(math.degrees(held), 2)
    data.check(math.degrees(held) < 2, "the replayed hubs hold near their "
               "references after the last move")
    data["run_rms"] = ", ".join(num(math.degrees(run.metrics.errors[c]["rms"]), 2)
                                for c in ("theta[0]", "theta[1]"))
    return lqr


# ----------------------------------------------------------------------
# One unit
# ----------------------------------------------------------------------
def _overlay(unit, t0, measured, runs):
    """The validation window's channels: measured and each model's."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(7.4, 6.8), sharex=True,
                             layout="constrained")
    styles = {"data sheet": {"color": "C0", "lw": 0.9},
              f"reading {unit}": {"color": "C3", "lw": 1.1},
              "Quanser's lumped model": {"color": "C2", "lw": 0.9, "ls": (0, (4, 2))}}
    t = measured.time + t0
    for ax, channel in zip(axes.ravel(), CHANNELS):
        k, unit_name = _scale(channel)
        if channel.startswith("theta["):
            ref = measured[f"theta_ref[{channel[-2]}]"]
            label = f"{_LABEL[channel]} − reference [{unit_name}]"
        else:
            ref = 0.0
            label = f"{_LABEL[channel]} [{unit_name}]"
        ax.plot(t, k * (measured[channel] - ref), color="k", lw=1.3, label="measured")
        for name, run in runs.items():
            ax.plot(t, k * (run.simulated[channel] - ref), label=name, **styles[name])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time in the run [s]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center",
               ncols=4, fontsize="small")
    fig.suptitle(f"{unit}: the validation window, {_time(t[0])}–{_time(t[-1])} s")
    return fig


def _parameters(data, key, reading, sheet):
    from tlfm.parameters import FIELD_INFO

    fitted = reading["parameters"]
    rows = []
    for field, error in reading["stderr"].items():
        before = getattr(sheet, field)
        if field in ("zeta1", "zeta2"):
            before = sheet.damping_ratios()[int(field[-1]) - 1]
        unit, meaning = FIELD_INFO[field]
        rows.append([f"``{field}``", meaning, num(before, 4),
                     _pm(float(fitted[field]), float(error)), _unit(unit)])
    data.table(f"params-{key}", list_table(
        ["field", "what it is", "data sheet", "fitted ± standard error", "unit"],
        rows, widths=[14, 40, 14, 22, 10], css_class="results"))


def _errors(data, key, reading, runs):
    """The RMS table and the targets; returns the findings as plain data."""
    sheet, fitted, lumped = (runs[k].metrics for k in runs)
    for c in CHANNELS:
        for stored, metrics, what in ((reading["validation_rms"], fitted, "fitted"),
                                      (reading["lumped_rms"], lumped, "lumped")):
            data.check(math.isclose(stored[c], metrics.errors[c]["rms"],
                                    rel_tol=AGREEMENT),
                       f"the {what} model's validation RMS error of {c} the "
                       f"reading's file holds is the one its replay gives")
    rows, ratios = [], {}
    for c in CHANNELS:
        k, unit = _scale(c)
        e = [m.errors[c]["rms"] for m in (sheet, fitted, lumped)]
        ratios[c] = e[1] / e[2]
        met = ratios[c] <= RATIO_TARGET
        rows.append([_LABEL[c], unit, *(num(k * v, 3) for v in e), num(ratios[c], 2),
                     "met" if met else "**not met**"])
    data.table(f"rms-{key}", list_table(
        ["channel", "unit", "data sheet", "fitted reading", "lumped model",
         "fitted / lumped", f"≤ {short(RATIO_TARGET)}"], rows,
        widths=[14, 8, 14, 14, 14, 14, 12], css_class="results"))

    rows, rings, peaks = [], {}, {}
    for c in ("gauge[0]", "gauge[1]"):
        s, m = ringing(fitted, c)
        rings[c] = (s, m)
        if math.isnan(s):
            rows.append([f"{_LABEL[c]} ringing", "Hz", "–", "–", "–",
                         pct(RINGING_TARGET, 1), "**not measurable**"])
            continue
        d = (s - m) / m
        rows.append([f"{_LABEL[c]} ringing", "Hz", num(s, 3), num(m, 3), _signed_pct(d),
                     pct(RINGING_TARGET, 1),
                     "met" if abs(d) <= RINGING_TARGET else "**not met**"])
    for c in ("i_m[0]", "i_m[1]"):
        s, m = fitted.currents[c]["peak"]
        peaks[c] = (s, m)
        d = (s - m) / m
        rows.append([f"{_LABEL[c]} peak", "A", num(s, 3), num(m, 3), _signed_pct(d),
                     pct(PEAK_TARGET, 1),
                     "met" if abs(d) <= PEAK_TARGET else "**not met**"])
    data.table(f"targets-{key}", list_table(
        ["what", "unit", "fitted reading", "measured", "difference", "target within",
         "target"], rows, widths=[18, 8, 14, 14, 14, 14, 18], css_class="results"))

    missed = {"the ratio on": [_LABEL[c] for c in CHANNELS if ratios[c] > RATIO_TARGET],
              "the ringing frequency of": [
                  _LABEL[c] for c, (s, m) in rings.items()
                  if math.isnan(s) or abs(s - m) > RINGING_TARGET * m],
              "the peak of": [_LABEL[c] for c, (s, m) in peaks.items()
                              if abs(s - m) > PEAK_TARGET * m]}
    total = len(CHANNELS) + len(rings) + len(peaks)
    met = total - sum(map(len, missed.values()))
    data[f"{key}_met"] = f"{met} of {total}"
    said = [f"{what} {_and(which)}" for what, which in missed.items() if which]
    data[f"{key}_missed"] = "; ".join(said) or "none"
    return {"ratios": ratios, "rings": rings, "peaks": peaks,
            "sheet": sheet, "fitted": fitted, "lumped": lumped}


def _holds(run, stage):
    """The mean offset from the reference [rad] of each hold of a stage.

    A hold runs from `tlfm.recordings.SETTLE_AFTER` after a move's end to
    the stage's next move (or the window's end), measured and simulated.
    """
    from tlfm.recordings import SETTLE_AFTER

    m, t = run.measured, run.measured.time
    moves = [mv for mv in m.moves() if mv.stage == stage]
    starts = [mv.start for mv in moves[1:]] + [t[-1]]
    out = []
    for mv, until in zip(moves, starts):
        w = (t >= mv.stop + SETTLE_AFTER) & (t < until)
        if w.sum() < 10:
            continue
        ref = m[f"theta_ref[{stage}]"][w]
        out.append((float(np.mean(run.simulated[f"theta[{stage}]"][w] - ref)),
                    float(np.mean(m[f"theta[{stage}]"][w] - ref))))
    return out


def _current_line(run):
    """Each drive's current in `LINE_BAND`, during its own stage's moves and
    in the holds: ``{channel: {"moves": (rig, model), "holds": (rig, model),
    "frequency": rig's}}``, each the RMS [A] over the spans (the mean of
    their variances in the band, `tlfm.recordings.spectrum`), the frequency
    the median of the rig's peaks [Hz]."""
    from tlfm.recordings import SETTLE_AFTER, spectrum

    moves = run.measured.moves()
    ends = [m.start for m in moves[1:]] + [float(run.measured.time[-1])]
    # A span must hold two of the spectrum's segments, each the power of two
    # of samples at or above 1 / LINE_RESOLUTION, so under twice that.
    holds = [(m.stop + SETTLE_AFTER, end) for m, end in zip(moves, ends)
             if end - m.stop - SETTLE_AFTER >= 4 / LINE_RESOLUTION]

    def spectra(rec, c, spans):
        return [spectrum(rec.window(a, b), c, resolution=LINE_RESOLUTION) for a, b in spans]

    def rms(parts):
        return math.sqrt(np.mean([p.power(LINE_BAND) for p in parts]))
    out = {}
    for c in ("i_m[0]", "i_m[1]"):
        own = [(m.start, m.stop) for m in moves if m.stage == int(c[-2])]
        rig_moves = spectra(run.measured, c, own)
        out[c] = {"moves": (rms(rig_moves), rms(spectra(run.simulated, c, own))),
                  "holds": tuple(rms(spectra(rec, c, holds))
                                 for rec in (run.measured, run.simulated)),
                  "frequency": float(np.median([p.peak(LINE_BAND) for p in rig_moves])),
                  "locked": _locked_share(run.measured, int(c[-2]), own)}
    return out


def _lighter_drives(part, lqr, params, sheet, sheet_run, lumped_rms):
    """The drives' currents in `LINE_BAND` on three arms whose drive 1 is the
    data sheet's (its rotor and fixture, 0.0635 kg m^2): the reading with
    that inertia, the data sheet's arm ``sheet`` with the reading's joint
    friction (`tlfm.parameters.JOINT_FRICTION_FIELDS`), and the data sheet's
    own arm, whose joints have only viscous friction (``sheet_run``, its
    replay of ``part``).  ``{"drive": ..., "friction": ..., "sheet": ...}``,
    each ``{"line": `_current_line`, "ratios": {channel: RMS error / the
    lumped model's}}`` over the validation window."""
    import tlfm
    from tlfm.parameters import JOINT_FRICTION_FIELDS

    runs = {"drive": tlfm.replay(part, lqr, params.replace(Jh1=sheet.Jh1)),
            "friction": tlfm.replay(part, lqr, sheet.replace(
                **{f: getattr(params, f) for f in JOINT_FRICTION_FIELDS})),
            "sheet": sheet_run}
    return {key: {"line": _current_line(run),
                  "ratios": {c: run.metrics.errors[c]["rms"] / lumped_rms[c]
                             for c in CHANNELS}}
            for key, run in runs.items()}


def _locked_share(rec, drive, spans):
    """The largest share of the rig's current in `LINE_BAND` during the
    spans that a harmonic of its motor's turn explains (a least-squares fit
    of sin and cos of n K_g theta, n in `LOCK_HARMONICS`): a ripple of the
    gears, locked to the motor's angle, would show as a large share."""
    from tlfm.analysis.ringing import zero_phase
    from tlfm.parameters import TLFMParameters

    gear = getattr(TLFMParameters.quanser_2dsfl(), f"Kg{drive + 1}")
    line = zero_phase(rec[f"i_m[{drive}]"], rec.dt, LINE_BAND)
    inside = np.zeros(rec.time.size, dtype=bool)
    for a, b in spans:
        inside |= (rec.time >= a) & (rec.time <= b)
    y, angle = line[inside], rec[f"theta[{drive}]"][inside]
    shares = []
    for n in LOCK_HARMONICS:
        basis = np.column_stack([np.sin(n * gear * angle), np.cos(n * gear * angle)])
        fit, *_ = np.linalg.lstsq(basis, y, rcond=None)
        shares.append(1.0 - float(np.sum((y - basis @ fit) ** 2) / np.sum(y * y)))
    return max(shares)


def _like_moves(rec, sim, drive):
    """What of drive's current repeats through like moves of its stage (the
    same move from the same origin to the same target) over a whole run, the
    rig's ``rec`` and the model's ``sim`` of it: ``{"line": correlations of
    the rig's line in `LINE_BAND`, "noise": what independent noises in that
    band score over the shortest move, 1/sqrt(2 B T), "opposite": the rig's
    line's correlations between opposite moves (the same move back),
    "spread": the largest difference of the rig's raw peaks of like moves
    (share of the larger), "up" and "down": (rig, model) mean peak [A] of the
    moves each way}``, or None without like moves."""
    from tlfm.recordings import repeats

    c = f"i_m[{drive}]"

    def own(found):
        return [r for r in found if r.first.stage == drive]
    rig, model = own(repeats(rec, c)), own(repeats(sim, c))
    if not rig:
        return None
    if len(model) != len(rig):
        raise ValueError(f"the model's run of {c} pairs {len(model)} like moves, the "
                         f"rig's {len(rig)}: not the same references")
    shortest = min(r.first.stop - r.first.start for r in rig)
    out = {"line": [r.correlation for r in own(repeats(rec, c, band=LINE_BAND))],
           "opposite": [r.correlation for r in own(repeats(rec, c, band=LINE_BAND,
                                                           pairs="opposite"))],
           "noise": 1 / math.sqrt(2 * (LINE_BAND[1] - LINE_BAND[0]) * shortest),
           "spread": max(abs(abs(a) - abs(b)) / max(abs(a), abs(b))
                         for r in rig for a, b in [r.peaks])}
    for way, up in (("up", True), ("down", False)):
        pairs = [(r, m) for r, m in zip(rig, model) if (r.first.target > r.first.origin) == up]
        out[way] = tuple(float(np.mean([abs(p) for x in side for p in x.peaks]))
                         for side in zip(*pairs)) if pairs else None
    return out


@functools.cache
def _loop_modes(J1=(None, None)):
    """The least damped mode in `LINE_BAND` of each stage of Quanser's lumped
    model closed by Quanser's full-state LQR (linear: no counts, no limits),
    with the drives' inertias ``J1`` (Quanser's where None): ``[(frequency
    [Hz], damping ratio), ...]`` per stage, or None for a stage without one."""
    import control as ct

    import tlfm
    from tlfm.drives import quanser_lumped_stage

    out = []
    for i in (0, 1):
        law = tlfm.quanser_lqr_controller(stages=(i,))
        stage = ct.c2d(quanser_lumped_stage(i + 1, J1=J1[i]), law.dt, "zoh")
        # what the rig reads of the stage: its hub and its link's deflection
        read = ct.ss(stage.A, stage.B, np.eye(4)[:2], np.zeros((2, 1)), law.dt,
                     inputs=[f"i_cmd[{i}]"], outputs=[f"theta[{i}]", f"gauge[{i}]"])
        loop = ct.interconnect([read, law], inputs=[f"theta_ref[{i}]"],
                               outputs=[f"theta[{i}]"], check_unused=False)
        s = np.log(np.linalg.eigvals(np.asarray(loop.A)).astype(complex)) / law.dt
        f, zeta = np.abs(s) / (2 * np.pi), -s.real / np.abs(s)
        inside = (s.imag > 0) & (f >= LINE_BAND[0]) & (f <= LINE_BAND[1])
        out.append(min(zip(zeta[inside], f[inside]))[::-1] if inside.any() else None)
    return out


def _unit_section(data, unit, lqr, sheet):
    import tlfm
    from tlfm.readings import quanser_reading

    key = UNITS[unit]
    reading = quanser_reading(unit)
    fit_on, check_on = reading["fitted_on"], reading["validated_on"]
    data.check(fit_on["run"] == check_on["run"], f"{unit} is fitted and validated "
               "on one run")
    f0, f1 = fit_on["window"]
    v0, v1 = check_on["window"]
    data.check(f1 <= v0 + 1e-9, f"{unit}'s validation window follows the fitted one")
    data[f"{key}_run"] = f"`tlfm.recordings.{check_on['run'].removesuffix('()')}`"
    data[f"{key}_fit"] = f"{_time(f0)}–{_time(f1)}"
    data[f"{key}_check"] = f"{_time(v0)}–{_time(v1)}"
    data[f"{key}_free"] = ", ".join(f"``{f}``" for f in reading["stderr"])
    part = _run(check_on["run"]).window(v0, v1)
    params = tlfm.TLFMParameters.quanser_2dsfl(reading=unit)
    runs = {"data sheet": tlfm.replay(part, lqr),
            f"reading {unit}": tlfm.replay(part, lqr, params),
            "Quanser's lumped model": tlfm.recordings.replay_lumped(part, lqr)}
    data.figure(f"overlay-{key}", _overlay(unit, v0, runs["data sheet"].measured, runs))
    _parameters(data, key, reading, sheet)
    found = _errors(data, key, reading, runs)
    found["holds"] = [_holds(runs[f"reading {unit}"], stage) for stage in (0, 1)]
    found["peak_times"] = {c: _peak_time(runs[f"reading {unit}"], c)
                           for c in ("i_m[0]", "i_m[1]")}
    found["line"] = _current_line(runs[f"reading {unit}"])
    found["lighter"] = _lighter_drives(part, lqr, params, sheet, runs["data sheet"],
                                       reading["lumped_rms"])
    whole = _run(check_on["run"])
    run = tlfm.replay(whole, lqr, params)
    found["like"] = {c: _like_moves(whole, run.simulated, int(c[-2]))
                     for c in ("i_m[0]", "i_m[1]")}
    found["excess"] = {c: tlfm.recordings.excess_by_direction(run.measured, run.simulated, c)
                       for c in ("i_m[0]", "i_m[1]")}
    found["free"] = tuple(reading["stderr"])
    found["params"] = params
    found["replay"] = lambda p: tlfm.replay(part, lqr, p).metrics
    found["spectra"] = _spectra(data, unit, runs)
    return found


def _spectra(data, unit, runs):
    """Each gauge's spectrum on the rig, on the data sheet and on the fitted
    reading; the model's ringing bands of links 1 and 2 with stage 2
    straight; the reading's third mode with the hubs clamped, and its modes
    in `LINE_BAND`."""
    import tlfm

    fitted = runs[f"reading {unit}"]
    model = fitted.loop.plant.model
    bands = tlfm.recordings.hold_bands(model)((0.0, 0.0))
    data.check(bands is not None, f"{unit}'s model parts its modes' ringing bands "
               "with stage 2 straight")
    modes = tlfm.modal_analysis(model, theta2=0.0, hubs="clamped")
    sides = (("rig", fitted.measured), ("model", fitted.simulated),
             ("sheet", runs["data sheet"].simulated))
    return {side: {c: tlfm.recordings.spectrum(rec, c) for c in GAUGES}
            for side, rec in sides} | {
        "band": (float(bands[0][1]), SPECTRUM_TOP),
        "link2": (float(bands[1][0]), float(bands[1][1])),
        "third": float(modes.frequency[2]),
        "line_modes": [float(f) for f in modes.frequency
                       if LINE_BAND[0] <= f <= LINE_BAND[1]]}


def _spectra_figure(found):
    """The gauges' spectra of each unit's validation window, rig and model."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(found), 2, figsize=(7.4, 5.6), sharex=True,
                             layout="constrained", squeeze=False)
    k = math.degrees(1) ** 2
    for row, (unit, f) in zip(axes, found.items()):
        sp = f["spectra"]
        for ax, c in zip(row, GAUGES):
            shown = []
            for side, style in (("rig", {"color": "k", "lw": 1.3, "label": "measured"}),
                                ("sheet", {"color": "C0", "lw": 0.9,
                                           "label": "data sheet"}),
                                ("model", {"color": "C3", "lw": 1.1,
                                           "label": "the unit's fitted reading"})):
                s = sp[side][c]
                inside = s.frequency <= SPECTRUM_TOP
                ax.semilogy(s.frequency[inside], k * s.density[inside], **style)
                shown.append(k * s.density[inside])
            shown = np.concatenate(shown)
            ax.set_ylim(shown[shown > 0].min() / 3, 3 * shown.max())
            ax.axvline(sp["third"], color="C3", ls=":", lw=1,
                       label="the reading's third mode, hubs clamped")
            ax.axvspan(0, sp["band"][0], color="0.9", zorder=0)
            ax.set_xlim(0, SPECTRUM_TOP)
            ax.set_title(f"{unit}, {_LABEL[c]}", fontsize="medium")
            ax.set_ylabel("[deg²/Hz]")
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center",
               ncols=2, fontsize="small")
    return fig


def _link2_share(sp, side):
    """Gauge 1's variance in link 2's ringing band, ``side`` over the rig."""
    return (sp[side]["gauge[0]"].power(sp["link2"])
            / sp["rig"]["gauge[0]"].power(sp["link2"]))


def _gauge_at_line(f):
    """Where the rig's gauge 1 peaks in `LINE_BAND` in a unit's findings ``f``:
    ``(peak [Hz], the rig's variance in the band over the fitted reading's,
    drive 1's line [Hz], whether the peak lies within half the line's
    resolution of it)``."""
    sp = f["spectra"]
    rig, model = sp["rig"]["gauge[0]"], sp["model"]["gauge[0]"]
    peak, line = rig.peak(LINE_BAND), f["line"]["i_m[0]"]["frequency"]
    return (peak, rig.power(LINE_BAND) / model.power(LINE_BAND), line,
            abs(peak - line) <= LINE_RESOLUTION / 2)


def _line_band_sentence(found):
    """Where the rig's gauge 1 peaks in `LINE_BAND`, beside drive 1's line and
    the fitted reading's modes there (a sentence).  The rig's link 1 is said
    to ring at the line only where its peak lies within half the line's
    resolution (`LINE_RESOLUTION`) of drive 1's line."""
    said, at_line, apart, with_modes = [], [], [], []
    for unit, f in found.items():
        peak, ratio, line, near = _gauge_at_line(f)
        said.append(f"on {unit} at {num(peak, 3)} Hz, with {num(ratio, 2)} times the "
                    f"fitted reading's variance in the band (drive 1's line at "
                    f"{num(line, 3)} Hz)")
        modes = f["spectra"]["line_modes"]
        if modes:
            with_modes.append(f"on {unit} at " + _and(f"{num(x, 3)} Hz" for x in modes))
        else:
            (at_line if near else apart).append(unit)
    modes = []
    if at_line:
        modes.append(f"on {_and(at_line)} the fitted reading has no mode there with the "
                     "hubs clamped: the rig's link 1 rings at the drives' line (within "
                     f"the line's {short(LINE_RESOLUTION)} Hz resolution), the model's "
                     "does not")
    if apart:
        modes.append(f"on {_and(apart)} the fitted reading has no mode there with the "
                     "hubs clamped, and the rig's gauge 1 peaks away from drive 1's line")
    if with_modes:
        modes.append("the fitted reading's modes there with the hubs clamped lie "
                     + "; ".join(with_modes))
    return (f"  From {short(LINE_BAND[0])} to {short(LINE_BAND[1])} Hz, where the "
            "drives' currents carry their line, the rig's gauge 1 peaks "
            + "; ".join(said) + "; " + "; and ".join(modes) + ".")


def _spectra_text(data, found):
    """Where the gauges peak above link 1's ringing: the sentences, the
    checks, and the bullet of what remains unexplained (None if the
    readings' link 1 carries link 2's mode as the rig's does)."""
    peaks, shares, thirds = [], [], []
    model_share = {u: _link2_share(f["spectra"], "model") for u, f in found.items()}
    for unit, f in found.items():
        sp = f["spectra"]
        band = sp["band"]
        rig1, rig2 = (sp["rig"][c].peak(band) for c in GAUGES)
        mod1, mod2 = (sp["model"][c].peak(band) for c in GAUGES)
        peaks.append(f"on {unit} at {num(rig1, 3)} Hz, its gauge 2 at {num(rig2, 3)} "
                     f"Hz (the fitted reading's: {num(mod1, 3)} and {num(mod2, 3)} Hz)")
        lo, hi = sp["link2"]
        shares.append(f"on {unit} ({num(lo, 3)}–{num(hi, 3)} Hz) "
                      f"{num(model_share[unit], 2)} of the rig's on the fitted "
                      f"reading and {num(_link2_share(sp, 'sheet'), 2)} on the data sheet")
        third = sp["third"]
        ratio = sp["model"]["gauge[0]"].at(third) / sp["rig"]["gauge[0]"].at(third)
        thirds.append(f"on {unit} at {num(third, 3)} Hz, where the reading's gauge 1 "
                      f"has {num(ratio, 2)} times the rig's density")
    resolution = found[next(iter(found))]["spectra"]["rig"]["gauge[0]"].resolution
    lo = _and([f"{num(f['spectra']['band'][0], 3)} Hz on {u}" for u, f in found.items()])
    data.table("spectra", (
        f"Above link 1's ringing band (from {lo} to {short(SPECTRUM_TOP)} Hz, in "
        f"bins of {num(resolution, 3)} Hz), the rig's gauge 1 peaks "
        + "; ".join(peaks) + ".  In link 2's ringing band, gauge 1's variance is "
        + "; ".join(shares) + ": how much of link 2's mode link 1 carries.  The "
        "fitted reading's third mode with the hubs clamped (`tlfm.modal_analysis`) "
        "lies " + "; ".join(thirds) + "." + _line_band_sentence(found) + "\n"))
    low = [u for u, share in model_share.items() if share < COUPLING_SHARE]
    if not low:
        return None
    return (f"**Link 2's mode in link 1.**  On {_and(low)} the fitted reading's gauge 1 "
            f"carries less than {short(COUPLING_SHARE)} of the rig's variance in link "
            "2's ringing band (see "
            "where the gauges ring, above): the model couples the two stages at link "
            "1's tip more weakly than the rig.")


# ----------------------------------------------------------------------
# The gauges at rest
# ----------------------------------------------------------------------
def _gauges_at_rest(data):
    """Each unit's gauges in the holds of its whole run, by their joint's
    angle, the slope those readings give (`Recording.gauge_slopes`) and the
    fitted one."""
    import tlfm
    from tlfm.readings import quanser_reading

    gains = tlfm.controllers.quanser_lqr_gains()
    data.check(abs(gains[0, 1]) > gains[0, 0] > 0, "Quanser's law weighs gauge 1 more "
               "than hub 1")
    data["k_gauge1"] = num(gains[0, 1], 3).replace("-", "−")
    data["k_hub1"] = num(gains[0, 0], 3)
    rows = []
    for unit in UNITS:
        reading = quanser_reading(unit)
        rec = _run(reading["fitted_on"]["run"])
        slopes = rec.gauge_slopes()
        for i in (0, 1):
            by_angle = {}
            # Each hold's mean reading and reference, from the gauge's switch-on.
            gauges = rec.hold_means(f"gauge[{i}]")
            refs = rec.hold_means(f"theta_ref[{i}]", since=rec.gauge_on[i])
            for ref, gauge in zip(refs, gauges):
                if not math.isnan(gauge):
                    by_angle.setdefault(round(math.degrees(ref)), []).append(gauge)
            data.check(len(by_angle) >= 2, f"{unit}'s gauge {i + 1} holds at two "
                       "angles or more")
            held = "; ".join(f"{ref:+d}°: ".replace("-", "−") + ", ".join(_deg(g) for g in values)
                             for ref, values in sorted(by_angle.items()))
            field = f"gauge_slope{i + 1}"
            fitted = (_pm(float(reading["parameters"][field]),
                          float(reading["stderr"][field]))
                      if field in reading["stderr"] else "not fitted")
            rows.append([unit, f"gauge {i + 1}", f"joint {i + 1}", held,
                         num(slopes[i], 3), fitted])
    data.table("gauges-at-rest", list_table(
        ["unit", "gauge", "at the angle of", "mean reading in each hold",
         "slope of the holds [rad/rad]", "fitted ± standard error [rad/rad]"],
        rows, widths=[12, 10, 12, 40, 14, 18], css_class="results"))


# ----------------------------------------------------------------------
# What remains unexplained, from the numbers
# ----------------------------------------------------------------------
def _deg(x):
    return f"{num(math.degrees(x), 2)}°"


def _and(words):
    words = list(words)
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


#: A hold's offset the model misses by more than this [rad] is unexplained.
HOLD_TOLERANCE = math.radians(0.05)


def _peak_time(run, channel):
    """When the simulated and the measured peak of a current come [s], the
    time since the last move's start then (of either stage), and the
    current at that start [A]."""
    out = []
    starts = np.array([m.start for m in run.measured.moves()])
    for rec in (run.simulated, run.measured):
        k = int(np.argmax(np.abs(rec[channel])))
        t = rec.time[k]
        before = starts[starts <= t]
        if not before.size:
            out.append((float(t), math.nan, math.nan))
            continue
        start = int(np.searchsorted(rec.time, before.max()))
        out.append((float(t), float(t - before.max()), float(rec[channel][start])))
    return out


def _hub_holds(found, stage):
    hub, parts, worst = stage + 1, [], 0.0
    for unit, f in found.items():
        if not f["holds"][stage]:
            continue
        sim, meas = np.array(f["holds"][stage]).T
        worst = max(worst, float(np.abs(sim - meas).max()))
        parts.append(f"on {unit} the rig's hub {hub} held {_and(map(_deg, meas))} from "
                     f"its reference in the window's holds, the fitted model "
                     f"{_and(map(_deg, sim))}")
    if not parts or worst <= HOLD_TOLERANCE:
        return None
    channel = f"theta[{stage}]"
    ratios = [f"{num(f['ratios'][channel], 2)} on {u}" for u, f in found.items()]
    worse = [u for u, f in found.items() if f["ratios"][channel] > 1]
    if worse:
        ratios[-1] += (f": on {_and(worse)} Quanser's lumped model, which has no "
                       f"friction but its viscous damping, follows hub {hub} better")
    sticking = [u for u, f in found.items() if f"stiction{hub}" in f["free"]]
    if sticking:
        farther = [u for u, f in found.items() if f["holds"][stage] and u in sticking
                   and np.abs(np.array(f["holds"][stage])[:, 0]).mean()
                   > np.abs(np.array(f["holds"][stage])[:, 1]).mean()]
        curved = [u for u in sticking if getattr(found[u]["params"],
                                                 f"stribeck_speed{hub}") > 0]
        levels = []
        for u, f in found.items():
            q = f["params"]
            coulomb = f"{num(getattr(q, f'coulomb{hub}'), 2)} N m Coulomb"
            if u not in sticking:
                # Its fit left the breakaway at the Coulomb level, and so
                # dropped it (benchmarks/fit_rig_readings.py).
                levels.append(f"{coulomb} and no breakaway above it on {u}")
                continue
            speed = getattr(q, f"stribeck_speed{hub}")
            levels.append(f"{num(getattr(q, f'stiction{hub}'), 2)} N m breakaway "
                          f"against {coulomb}"
                          + (f", the one falling to the other over "
                             f"{num(speed, 2)} rad/s" if speed > 0 else "")
                          + f" on {u}")
        missing = ("a backlash, or a friction with a state of its own (the "
                   "pre-sliding of a bristle model), would make it, and the model "
                   "has neither" if curved else
                   "a friction that falls from its breakaway level over a range of "
                   "slow rates (a Stribeck curve), or a backlash, would make it, and "
                   "the model has neither")
        why = ("Its friction is viscous, Coulomb and breakaway (fitted "
               + _and(levels) + "), and a hub so braked stops where its torque "
               "first falls below the breakaway level and, once it slips, is "
               "braked by the level of its rate"
               + (f"; on {_and(farther)} the fitted hub stops farther from its "
                  "reference than the rig's" if farther else "")
               + ": where the rig's hub stops is not set by the friction's levels "
               "alone, as " + missing + ".")
    else:
        why = ("Its friction is viscous and Coulomb, and a hub so braked stops "
               "where its torque falls below the Coulomb level; the rig's hub stops "
               "elsewhere, as a stiction above the Coulomb friction, or a backlash, "
               "would make it, and the fitted reading has neither.")
    return (f"**Hub {hub} where it stops.**  Between moves " + "; ".join(parts)
            + f": the model misses a hold by up to {_deg(worst)}.  " + why
            + f"  Hub {hub}'s ratio fitted / lumped is " + _and(ratios) + ".")


def _read(metrics, channel, which):
    """The ringing frequencies [Hz] read after the moves, of one side."""
    entries = metrics.gauges[channel]["ringing"]
    mode = RINGING_MODE[channel]
    if mode is not None:
        entries = [r["modes"][mode] for r in entries if len(r.get("modes", ())) > mode]
    return [r[which]["frequency"] for r in entries if r[which]["frequency"] is not None]


def _ringing_bullet(found, c):
    off = {u: (s, m) for u, f in found.items() for s, m in [f["rings"][c]]
           if math.isnan(s) or abs(s - m) > RINGING_TARGET * m}
    if not off:
        return None
    link = int(c[-2]) + 1
    said = []
    for u, (s, m) in off.items():
        if not math.isnan(s):
            word = "below" if s < m else "above"
            said.append(f"on {u} the fitted model rings at {num(s, 3)} Hz, "
                        f"{pct(abs(s - m) / m, 2)} {word} the measured {num(m, 3)} Hz")
            continue
        sim = _read(found[u]["fitted"], c, "simulated")
        meas = _read(found[u]["fitted"], c, "measured")
        sides = [name for name, got in (("the fitted model", sim), ("the rig", meas))
                 if not got]
        said.append(f"on {u} no move is followed by two cycles of ringing on both "
                    f"sides ({_and(sides)} "
                    f"{'rings' if len(sides) == 1 else 'ring'} fewer than two "
                    "cycles to read after every move)" if sides else
                    f"on {u} no move is followed by two cycles of ringing on both "
                    "sides")
    measured = [u for u, (s, _) in off.items() if not math.isnan(s)]
    fixed = [u for u in measured if f"EI{link}" not in found[u]["free"]]
    fitted = [u for u in measured if f"EI{link}" in found[u]["free"]]
    why = []
    if fixed:
        sheet = []
        for u in fixed:
            s, m = ringing(found[u]["sheet"], c)
            if not math.isnan(s):
                sheet.append(f"on {u} {num(s, 3)} Hz ({_signed_pct((s - m) / m)})")
        why.append(f"``EI{link}`` is not among the fitted fields of {_and(fixed)}, "
                   "so there the link keeps the data sheet's stiffness"
                   + (", with which the data sheet's arm, without the fitted "
                      "friction, damping and gauges, rings " + _and(sheet)
                      + ": what moves the frequency is among what the fit "
                      "changed around the link" if sheet else ""))
    if fitted:
        why.append(f"``EI{link}`` is fitted on {_and(fitted)}, and the fit, which "
                   "weighs the hubs, the gauges and the currents together over the "
                   "whole fitted window, traded the ringing's frequency for their "
                   "RMS errors")
    gain = _gauge_gain_finding(found, measured, c)
    return (f"**Link {link}'s ringing.**  The target is {pct(RINGING_TARGET, 1)}: "
            + "; ".join(said) + (": " + "; ".join(why) if why else "") + "."
            + (f"  {gain}" if gain else ""))


def _gauge_gain_finding(found, units, c):
    """What the fitted gauge's gain does to its link's ringing: the reading
    replayed with that gain at 1, where it is fitted and the link rings off."""
    import tlfm

    link = int(c[-2]) + 1
    name = f"gauge_gain{link}"
    said = []
    for u in units:
        if name not in found[u]["free"]:
            continue
        gain = getattr(found[u]["params"], name)
        s, m = found[u]["rings"][c]
        s1, _ = ringing(found[u]["replay"](found[u]["params"].replace(**{name: 1.0})), c)
        if math.isnan(s1) or not abs(s1 - m) < abs(s - m):
            continue
        said.append(f"on {u}, with ``{name}`` at 1 instead of its fitted "
                    f"{num(gain, 3)} and every other field as fitted, link {link} rings "
                    f"at {num(s1, 3)} Hz ({_signed_pct((s1 - m) / m)})")
    if not said:
        return None
    k = tlfm.controllers.quanser_lqr_gains()[link - 1, 1]
    return ("The fitted gauge's gain moves it: " + "; ".join(said) + ".  Quanser's "
            f"controller commands drive {link} from what gauge {link} reads, times "
            f"{num(k, 3).replace('-', '−')} A per radian, so a gauge that reads more "
            f"stiffens link {link}'s mode in the loop, and the rig's loop, which ran "
            "with the rig's gauge, rings nearer the model's at a gain of 1.  The fit "
            "wants the gain for how far the gauge swings: at a given frequency a link "
            "deflects by a set amount per hub acceleration (with a tip mass, its "
            "length times the acceleration over the frequency squared), so, as far "
            "as the rest of the model holds, what the rig's gauge reads beyond the "
            "model's deflection is not a calibration that its loop sees: the rig's "
            "link swings further than the model's, driven harder than the model "
            "drives it.")


def _heavier_drive(off, c):
    """Where the lumped loop's mode goes with each reading's drive-1 inertia
    (a clause; empty for drive 2, whose inertia the readings keep)."""
    if c != "i_m[0]":
        return ""
    from tlfm.parameters import TLFMParameters

    sheet = TLFMParameters.quanser_2dsfl().Jh1
    said = []
    for u, f in off.items():
        J = f["params"].Jh1
        mode = _loop_modes((J, None))[0]
        line = f["line"][c]["frequency"]
        # A mode at the line's frequency replays it only if it lasts: its
        # envelope falls to 1/e within 1 / (2 pi zeta) cycles.
        where = ("none in the band" if mode is None else
                 f"{num(mode[0], 3)} Hz damped {pct(mode[1], 2)}"
                 + (f", within a bin of the rig's line, but falling to 1/e within "
                    f"{num(1 / (2 * math.pi * mode[1]), 2)} cycles where the rig's line "
                    "lasts through the move" if abs(mode[0] - line) <= LINE_RESOLUTION
                    else ""))
        said.append(f"with {u}'s fitted drive-1 inertia, {num(J / sheet, 2)} times the "
                    f"data sheet's: {where}")
    return " (" + "; ".join(said) + ")"


def _lighter_sentence(off, c):
    """What the drives' currents carry in `LINE_BAND` with drive 1 as light as
    the data sheet's (a sentence)."""
    drive = int(c[-2]) + 1
    said, rings, slips, less = [], [], [], []
    for u, f in off.items():
        rig, model = f["line"][c]["moves"]
        light, sheet, bare = (f["lighter"][k]["line"][c]["moves"][1]
                              for k in ("drive", "friction", "sheet"))
        said.append(f"on {u} {num(light * 1e3, 2)} mA on the reading with the data "
                    f"sheet's drive-1 inertia and {num(sheet * 1e3, 2)} mA on the data "
                    f"sheet's arm with the reading's joint friction, {num(bare * 1e3, 2)} "
                    f"mA without it (the rig's {num(rig * 1e3, 2)} mA, the reading's "
                    f"{num(model * 1e3, 2)})")
        rings.append(max(light, sheet) > rig / 2)
        # the friction makes the difference on the same light arm
        slips.append(sheet > 2 * bare)
        less.append(light < rig)
    start = (f"With drive 1 as light as the data sheet's (its rotor and fixture), "
             f"drive {drive}'s current carries there " + "; ".join(said))
    if not any(rings):
        return start + f": a lighter drive 1 does not ring drive {drive} there."
    if drive != 1 or not all(rings):
        return start + "."
    costs = []
    for u, f in off.items():
        costs.append(f"from {num(f['ratios'][c], 2)} to "
                     f"{num(f['lighter']['drive']['ratios'][c], 2)} on {u}")
    cause = ("the joints' slips, as the readings fit them, ring the loop of a drive that "
             "light" if all(slips) else "the loop of a drive that light rings")
    return (start + f": {cause}, where the readings' heavier drive 1 damps it.  With "
            "only that inertia changed, a reading rings "
            + ("less than" if all(less) else "as much as") + " the rig, and its "
            "drive-1 current's RMS ratio to the lumped model's goes " + _and(costs) + ".")


def _line_cause(off, c):
    """Where the rig's line rings beyond the model's, what could make it (a
    sentence; empty if nowhere)."""
    from tlfm.estimation.measurement import quanser_encoder_counts
    from tlfm.parameters import TLFMParameters

    faster = [u for u, f in off.items()
              if f["line"][c]["moves"][0] > LINE_EXCESS * f["line"][c]["moves"][1]]
    if not faster:
        return ""
    drive = int(c[-2]) + 1
    mode = _loop_modes()[drive - 1]
    if mode is not None and mode[1] < LIGHT_DAMPING:
        loop = (f"Quanser's lumped model of stage {drive}, closed by the same "
                f"controller, has a mode at {num(mode[0], 3)} Hz damped "
                f"{pct(mode[1], 2)}, which a roughness of the gears' friction "
                "would excite" + _heavier_drive(off, c))
    else:
        loop = ("the loop has no lightly damped mode of its own there "
                f"on Quanser's lumped model of stage {drive}"
                + (f" (its mode there is damped {pct(mode[1], 2)})"
                   if mode is not None else ""))
    counts = quanser_encoder_counts(TLFMParameters.quanser_2dsfl())
    # Where link 1 itself rings at drive 1's line and the reading has no mode
    # there, the mode the model lacks is the link's; what excites it is open.
    link = {u: _gauge_at_line(off[u]) for u in faster
            if drive == 1 and "spectra" in off[u] and not off[u]["spectra"]["line_modes"]}
    link = {u: g for u, g in link.items() if g[3] and g[1] > LINE_EXCESS}
    ringing = ""
    if link:
        ringing = ("  So does the rig's link 1: its gauge 1 peaks " + _and(
            f"at {num(g[0], 3)} Hz on {u}, with {num(g[1], 2)} times the fitted reading's "
            "variance in the band" for u, g in link.items())
            + " (where the gauges ring, above), where the fitted reading has no mode: "
            "the rig's link 1 rings at the line, the model's has no mode to.")
    question = ("What excites it in the moves, these runs do not tell" if link
                else "What the moves excite there and the model lacks, these runs do "
                "not tell")
    return (f"  On {_and(faster)} the rig's loop rings there while the "
            f"stage moves, more than {short(LINE_EXCESS)} times the model's." + ringing
            + f"  {question}: {loop}, and a compliance of the gears would sit inside the "
            f"loop (the encoders count the motors' turns, {_and(f'{n:,}' for n in counts)} "
            "per joint revolution).")


def _lock_sentence(off, c):
    """Whether the rig's line is locked to the motor's angle (a sentence)."""
    shares = {u: f["line"][c]["locked"] for u, f in off.items()}
    free = [u for u, share in shares.items() if share < LOCK_SHARE]
    if not free:
        return ""
    return (f"  Sines of {_and(map(str, LOCK_HARMONICS))} times the motor's angle "
            "explain at most " + _and(f"{pct(shares[u], 2)} of it on {u}" for u in free)
            + ": it is not locked to the motor's turn, as a ripple of its gears would be.")


def _repeat_sentence(off, c):
    """Whether the rig's line and raw peaks come back with each like move (a
    sentence; empty without like moves)."""
    like = {u: f["like"][c] for u, f in off.items() if f["like"][c] is not None}
    if not like:
        return ""
    drive = int(c[-2]) + 1

    def span(values):
        lo, hi = min(values), max(values)
        return num(lo, 2) if round(lo, 2) == round(hi, 2) else f"{num(lo, 2)}–{num(hi, 2)}"
    noise = max(x["noise"] for x in like.values())
    said = _and(f"{span(x['line'])} on {u}" for u, x in like.items())
    spread = _and(f"{pct(x['spread'], 2)} on {u}" for u, x in like.items())
    alike = all(min(x["line"]) > 3 * x["noise"] for x in like.values())
    return (f"  Yet it comes back with each like move (stage {drive}'s move from the "
            "same origin to the same target, which the rig runs once a period): over "
            f"the whole run, the line correlates between like moves at {said}, where "
            f"independent noises in that band would score about ±{num(noise, 2)} "
            "over a move"
            + (": it is the loop's deterministic answer to the move, not noise, and a "
               "model with the rig's loop dynamics there would replay it" if alike else "")
            + "." + _opposite_clause(like)
            + f"  The rig's raw peaks repeat as well: like moves' peaks differ by at "
            f"most {spread}, against the target's {pct(PEAK_TARGET, 1)}.")


def _opposite_clause(like):
    """How the rig's line correlates between opposite moves, per unit (a
    sentence; empty without opposite moves): a sign is claimed only where
    every pair's correlation lies beyond three times the noise's."""
    said = []
    for u, x in like.items():
        values, noise = x["opposite"], x["noise"]
        if not values:
            continue
        lo, hi = min(values), max(values)
        at = (f"at {num(lo, 2)}" if round(lo, 2) == round(hi, 2)
              else f"from {num(lo, 2)} to {num(hi, 2)}")
        if hi < -3 * noise:
            way = ("changing sign: odd in the move's direction, as a linear loop's answer "
                   "or a friction's is")
        elif lo > 3 * noise:
            way = "keeping its sign: alike both ways"
        else:
            way = "with no sign of its own"
        said.append(f"{at} on {u}, {way}")
    if not said:
        return ""
    return ("  Between opposite moves (the same move back) it correlates "
            + "; and ".join(said) + ".")


def _direction_sentence(off, c):
    """Where the rig's peaks depend on the move's direction and the model's
    do not (a sentence; empty if nowhere)."""
    def differ(up, down):
        return abs(up - down) / max(up, down)
    said, units = [], []
    for u, f in off.items():
        x = f["like"][c]
        if x is None or x["up"] is None or x["down"] is None:
            continue
        (rig_up, model_up), (rig_down, model_down) = x["up"], x["down"]
        rig, model = differ(rig_up, rig_down), differ(model_up, model_down)
        if rig > DIRECTION_SHARE and model < rig / 2:
            units.append(u)
            said.append(f"on {u} {num(rig_up, 3)} A in the moves up and "
                        f"{num(rig_down, 3)} A in the moves down, {pct(rig, 2)} apart "
                        f"(the model's {num(model_up, 3)} and {num(model_down, 3)} A, "
                        f"{pct(model, 2)})")
    if not said:
        return ""
    from tlfm.drives import drive_constants

    drive = int(c[-2]) + 1
    excess = []
    for u in units:
        f, x = off[u], off[u]["excess"][c]
        if None in x:
            continue
        bias = getattr(f["params"], f"torque_bias{drive}")
        skew = getattr(f["params"], f"coulomb_skew{drive}")
        ktg = drive_constants(f["params"].as_dict())[0][drive - 1]
        fitted = (f"the fitted asymmetry of joint {drive}'s friction, {num(skew, 2)}, "
                  f"makes it {pct(1 + skew, 2)} of its level forward and "
                  f"{pct(1 - skew, 2)} backward; " if f"coulomb_skew{drive}" in f["free"]
                  else "")
        # A move down draws negative current: more of it is a negative excess.
        excess.append(f"{num(x.up * 1e3, 2)} mA in its moves up and "
                      f"{num(-x.down * 1e3, 2)} mA in its moves down on {u} (and "
                      f"{num(x.holds * 1e3, 2)} mA in the positive sense in the "
                      f"holds; {fitted}the fitted steady torque on joint {drive}, "
                      f"{num(bias, 2)} N m, is {num(abs(bias) / ktg * 1e3, 2)} mA of "
                      "its current)")
    return ("  The rig's peaks depend on the move's direction, the model's far less: "
            + "; ".join(said) + "."
            + (f"  Over the whole run, the rig's drive {drive} draws on average, beyond "
               "the model's current and in magnitude, " + "; ".join(excess)
               + ".  A friction level the model lacks would show in magnitude alike "
               "in the moves both ways; a steady torque, or a friction stronger one "
               "way than the other, adds the same signed current to the moves both "
               "ways, so more in magnitude one way and less the other "
               "(`tlfm.recordings.excess_by_direction`)." if excess else ""))


def _peak_bullet(found, c):
    off = {u: f for u, f in found.items() for s, m in [f["peaks"][c]]
           if abs(s - m) > PEAK_TARGET * m}
    if not off:
        return None
    drive = int(c[-2]) + 1
    said = []
    for u, f in off.items():
        s, m = f["peaks"][c]
        (_, ds, i0s), (_, dm, i0m) = f["peak_times"][c]
        said.append(f"on {u} {num(s, 3)} A against the rig's {num(m, 3)} A "
                    f"({_signed_pct((s - m) / m)}), the rig's {num(dm, 2)} s and the "
                    f"model's {num(ds, 2)} s after a move began, from "
                    f"{num(i0m, 2)} A (rig) and {num(i0s, 2)} A (model) at the move's "
                    f"start: a swing of {num(abs(m - i0m), 3)} A on the rig, "
                    f"{num(abs(s - i0s), 3)} A in the model")
    from tlfm.recordings.replays import RINGING_CUTOFF

    low = {u: f["fitted"].currents[c]["peak_low_passed"] for u, f in off.items()}
    inside = all(abs(s - m) <= PEAK_TARGET * m for s, m in low.values())
    filtered = (f"  Through the {short(RINGING_CUTOFF)} Hz low-pass that the gauges' "
                "ringing is read through, the peaks are "
                + "; ".join(f"on {u} {num(s, 3)} A against {num(m, 3)} A "
                            f"({_signed_pct((s - m) / m)})" for u, (s, m) in low.items())
                + (f": what the model misses of the peak is in what the current does "
                   f"faster than {short(RINGING_CUTOFF)} Hz" if inside else "") + ".")
    lines = []
    for u, f in off.items():
        line = f["line"][c]
        (rig, model), (rig_hold, _) = line["moves"], line["holds"]
        lines.append(f"on {u} {num(rig * 1e3, 2)} mA RMS near {num(line['frequency'], 2)} Hz "
                     f"(the fitted model's {num(model * 1e3, 2)} mA; "
                     f"{num(rig_hold * 1e3, 2)} mA in the holds)")
    oscillation = (f"Between {short(LINE_BAND[0])} and {short(LINE_BAND[1])} Hz, "
                   f"drive {drive}'s current during stage {drive}'s moves carries "
                   + "; ".join(lines) + "." + _line_cause(off, c))
    lighter = _lighter_sentence(off, c)
    # One sub-bullet per finding, so that each can be read on its own.
    parts = [filtered, oscillation, lighter, _lock_sentence(off, c), _repeat_sentence(off, c),
             _direction_sentence(off, c),
             f"Quanser's controller commands drive {drive} from hub {drive}'s error, "
             f"gauge {drive}'s filtered reading and their rates, so its peak carries "
             f"the link's swing as well as the hub's error, and it starts from what "
             f"the drive held before the move: where the model stops hub {drive} in "
             "the hold before moves its peak even when the move's swing is right."]
    return (f"**Drive {drive}'s peak current.**  The fitted model's peak is "
            + "; ".join(said) + f" (the target is {pct(PEAK_TARGET, 1)})."
            + "".join(f"\n\n  * {p.strip()}" for p in parts if p.strip()))


def _unexplained(data, found, coupling):
    bullets = [_hub_holds(found, stage) for stage in (0, 1)]
    bullets += [_ringing_bullet(found, c) for c in ("gauge[0]", "gauge[1]")]
    bullets += [_peak_bullet(found, c) for c in ("i_m[0]", "i_m[1]")]
    bullets.append(coupling)
    for u, f in found.items():
        other = [_LABEL[c] for c in CHANNELS if f["ratios"][c] > RATIO_TARGET]
        if other:
            bullets.append(f"**{u}: the ratio target.**  The fitted reading's RMS "
                           f"error is more than {short(RATIO_TARGET)} times the "
                           f"lumped model's on {_and(other)}.")
    bullets = [b for b in bullets if b is not None]
    if not bullets:
        bullets.append("**Nothing the targets measure.**  The fitted readings meet "
                       "every target on both units, and the hubs hold where the "
                       f"rig's do within {_deg(HOLD_TOLERANCE)}.")
    data.table("unexplained", "\n\n".join(f"* {b}" for b in bullets) + "\n")


def generate(srcdir):
    """Compute and write the page's data into ``srcdir/generated/rig_model``."""
    import tlfm

    data = PageData("rig_model")
    lqr = _replay(data)
    sheet = tlfm.TLFMParameters.quanser_2dsfl()
    _gauges_at_rest(data)
    found = {unit: _unit_section(data, unit, lqr, sheet) for unit in UNITS}
    data["ratio_target"] = short(RATIO_TARGET)
    data["ringing_target"] = pct(RINGING_TARGET, 1)
    data["peak_target"] = pct(PEAK_TARGET, 1)
    data.figure("spectra", _spectra_figure(found))
    _unexplained(data, found, _spectra_text(data, found))
    data.write(srcdir)
