r"""The comparison on the real rig (``tlfm compare --rig quanser``).

`tlfm.studies.comparison` flies the laws on the paper's arm with ideal
joint torques and the true state.  Here each law runs as it would on
Quanser's 2DSFL: the rig's preset (`TLFMParameters.quanser_2dsfl`), the
paper's trajectory, gains and initial state, a digital loop at 1 kHz that
reads the rig's encoders and strain gauges (`tlfm.estimation.quanser_sensors`)
through a Kalman filter, and the joints driven through the rig's amplifiers
(`tlfm.drives.joint_drives`: the law's torque becomes a current command
within Quanser's limits, the voltage rail bounds it at speed).  Every law is
built on the rig's nominal model (`comparison_controllers`) with its own
gain rule.

Each run is reduced to its tracking error, the torques delivered and
commanded, the time each drive did not deliver its command (saturated), the
time each other limit of the data sheet was exceeded (`tlfm.drives.limit_report`:
load-shaft speed and torque, link deflection, the watchdog) and its
residual vibration.
"""

from __future__ import annotations

import functools
import math
import os
import time
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .. import _labels
from .._validation import check_choice, check_positive_pair, check_real
from ..drives import (DRIVE_KINDS, LIMIT_CHECKS, QUANSER_CURRENT_LIMIT,
                      QUANSER_VOLTAGE_LIMIT, drive_limits, limit_report)
from ..estimation import ESTIMATOR_KINDS
from ..loops import prepare_compiled
from ..metrics import hold_windows, signal
from ..scenarios import DIVERGENCE_TIP_ANGLE, REFERENCES, RIGS, rig_scenario
from ..shapers import SHAPER_KINDS
from .comparison import CONTROLLERS, comparison_controllers, run_metrics
from .montecarlo import monte_carlo
from .output import FIGURE_FORMATS, check_output_directory, run_manifest
from .rig_report import write_rig_comparison

__all__ = ["RIGS", "RIG_TITLES", "RIG_METRICS", "HOLD_METRICS", "HOLD_SETTLE", "RigStudy",
           "RigComparisonResult", "run_rig_comparison", "hold_metrics", "run_label"]

#: Their names in reports.
RIG_TITLES = _labels.RIG_TITLES

#: Metrics of a rig run: name -> (unit, meaning).
RIG_METRICS = _labels.RIG_METRICS


@functools.lru_cache(maxsize=32)
def _controller(name, rig):
    # Built once per process (workers receive the study, not the systems).
    return comparison_controllers(RIGS[rig](), names=(name,))[name]


@dataclass(frozen=True)
class RigStudy:
    """The rig comparison's settings; calling it runs one law.

    Parameters
    ----------
    rig : {"quanser"}, default "quanser"
        One of `RIGS`.
    drive : {"current", "voltage"}, default "current"
        How the joints are driven (Quanser drives the 2DSFL in current).
    i_max : float or pair of floats, default (0.94, 1.2)
        Current limits of the drives [A] (current drives), Quanser's.
    v_max : float, default 28
        The amplifiers' voltage rail [V], Quanser's.
    t_final : float, default 10
        Horizon [s], at least 3 (the residual vibration looks at t >= 3 s).
    kind : {"ekf", "kf"}, default "ekf"
        The Kalman filter feeding the laws.
    dt : float, default 1e-3
        Sample time [s] of sensors, filter and law, in `DT_RANGE`.
    seed : int, default 0
        Seed of the strain gauges' noise.
    divergence_angle : float, default DIVERGENCE_TIP_ANGLE
        A run whose tip deflection angle exceeds it [rad] has left the
        model's range: it is reported as diverged.
    controllers : tuple of str, default CONTROLLERS
        The laws to run, each one of `CONTROLLERS`.
    reference : {"paper", "quanser"}, default "paper"
        What the laws track: the paper's trajectory from its initial state,
        or Quanser's set-point from rest (`tlfm.continuous_sigmoid`, the
        rig's own experiment).  With ``"quanser"`` each run also reports
        `HOLD_METRICS`.
    shapers : tuple, default (None,)
        With ``reference="quanser"``: each law runs once per entry, its
        reference unshaped (None or ``"none"``) or shaped by that kind of
        `tlfm.shapers.SHAPER_KINDS` (see `tlfm.scenarios.PaperScenario`).
    truth_modes : int, optional
        Modes per link of the arm (the truth) when it differs from the
        laws' and the filter's model (2 clamped-free modes); see
        `tlfm.scenarios.PaperScenario`.
    truth_shapes : {"clamped-free", "clamped-mass"}, optional
        The truth's basis; the model's if None.

    Examples
    --------
    >>> from tlfm.studies.rig import RigStudy
    >>> study = RigStudy(t_final=3.0, controllers=("pd",))
    >>> study.samples()
    [{'controller': 'pd'}]
    >>> run = study({"controller": "pd"})
    >>> run["status"], run["saturated_1"] >= 0.0
    ('completed', True)
    """

    rig: str = "quanser"
    drive: str = "current"
    i_max: object = QUANSER_CURRENT_LIMIT
    v_max: float = QUANSER_VOLTAGE_LIMIT
    t_final: float = 10.0
    kind: str = "ekf"
    dt: float = 1e-3
    seed: int = 0
    divergence_angle: float = DIVERGENCE_TIP_ANGLE
    controllers: tuple = field(default=CONTROLLERS)
    reference: str = "paper"
    shapers: tuple = (None,)
    truth_modes: int = None
    truth_shapes: str = None

    def __post_init__(self):
        check_choice("rig", self.rig, tuple(RIGS))
        check_choice("drive", self.drive, DRIVE_KINDS)
        object.__setattr__(self, "i_max", tuple(
            check_positive_pair("i_max", self.i_max).tolist()))
        object.__setattr__(self, "v_max", check_real("v_max", self.v_max,
                                                     positive=True))
        check_choice("kind", self.kind, ESTIMATOR_KINDS)
        object.__setattr__(self, "t_final", check_real(
            "t_final", self.t_final, positive=True))
        if self.t_final < 3.0:
            raise ValueError("t_final must be >= 3 s (the residual vibration "
                             f"looks at t >= 3 s), got {self.t_final!r}")
        object.__setattr__(self, "divergence_angle", check_real(
            "divergence_angle", self.divergence_angle, positive=True))
        controllers = tuple(self.controllers)
        if not controllers:
            raise ValueError("controllers must name at least one law")
        for name in controllers:
            check_choice("controllers", name, CONTROLLERS)
        object.__setattr__(self, "controllers", controllers)
        check_choice("reference", self.reference, REFERENCES)
        shapers = tuple(None if k in (None, "none") else k for k in self.shapers)
        if not shapers or len(set(shapers)) != len(shapers):
            raise ValueError(f"shapers must name each variant once, got {self.shapers!r}")
        for kind in shapers:
            if kind is not None:
                check_choice("shapers", kind, SHAPER_KINDS)
        if self.reference == "paper" and shapers != (None,):
            raise ValueError(f"shapers={self.shapers!r} shape rest-to-rest moves: they "
                             f"need reference='quanser'")
        object.__setattr__(self, "shapers", shapers)
        # Every other setting (dt, seed, the truth's modes) is checked by
        # the scenario.
        self.scenario()

    @property
    def params(self):
        """The rig's parameters (`TLFMParameters`)."""
        return RIGS[self.rig]()

    def scenario(self, controller=None, shaper=None):
        """The paper's scenario on the rig, in output feedback.

        Parameters
        ----------
        controller : control.NonlinearIOSystem, optional
            The law; the scenario's backstepping law if None.
        shaper : str, optional
            The reference's shaper (one of ``shapers``).

        Returns
        -------
        OutputFeedbackScenario
            `tlfm.scenarios.rig_scenario` with the study's settings.
        """
        return rig_scenario(self.rig, self.drive, i_max=self.i_max, v_max=self.v_max,
                            t_final=self.t_final, kind=self.kind, dt=self.dt,
                            seed=self.seed, controller=controller,
                            reference=self.reference, shaper=shaper,
                            truth_modes=self.truth_modes,
                            truth_shapes=self.truth_shapes)

    def limits(self):
        """The rig's limits the runs are checked against.

        Returns
        -------
        DriveLimits
            From `tlfm.drives.drive_limits` with the study's drive and limits.
        """
        return drive_limits(self.params, self.drive, i_max=self.i_max,
                            v_max=self.v_max)

    def controller(self, name):
        """The named law on the rig's nominal model (cached per process).

        Parameters
        ----------
        name : str
            One of `CONTROLLERS`.

        Returns
        -------
        control.NonlinearIOSystem
        """
        check_choice("controller", name, CONTROLLERS)
        return _controller(name, self.rig)

    def samples(self):
        """One sample per law (and per shaper, on Quanser's reference).

        Returns
        -------
        list of dict
            ``{"controller": name}`` for each of ``controllers``; on
            Quanser's reference ``{"controller": name, "shaper": kind}`` for
            each law and each of ``shapers``.
        """
        if self.reference == "paper":
            return [{"controller": name} for name in self.controllers]
        return [{"controller": name, "shaper": kind} for name in self.controllers
                for kind in self.shapers]

    def simulate(self, controller, shaper=None):
        """Run one law on the rig: the scenario's ``simulate`` with that law.

        Parameters
        ----------
        controller : str
            One of `CONTROLLERS`.
        shaper : str, optional
            The reference's shaper (one of ``shapers``).

        Returns
        -------
        control.TimeResponseData
            At the sample instants; outputs of `output_feedback_loop` with
            the drives' signals.

        Raises
        ------
        RuntimeError
            If the arm's integration diverges (the loop says when).
        """
        return self.scenario(shaper=shaper).simulate(controller=self.controller(controller))

    def __call__(self, sample):
        """Run one sample and return its metrics.

        Parameters
        ----------
        sample : mapping
            ``{"controller": name}``, as made by `samples`.

        Returns
        -------
        dict
            ``status`` (``"completed"`` or ``"diverged"``), ``t_end`` [s],
            the metrics of `RIG_METRICS` (inf for a diverged run),
            ``limits_exceeded`` (text: every other limit met, by check and
            joint, with its time), ``limit_report`` (the
            `tlfm.drives.LimitReport`) and ``response``; a diverged run has
            ``note`` (why) instead of the last two.  On Quanser's reference
            the metrics of `HOLD_METRICS` too.
        """
        name, shaper = sample["controller"], sample.get("shaper")
        scenario = self.scenario(shaper=shaper)
        try:
            response = scenario.simulate(controller=self.controller(name))
        except RuntimeError as exc:
            return self._diverged(math.nan, str(exc))
        tip = np.abs(signal(response, "y_tip")).max(axis=0)
        beyond = np.nonzero(tip > self.divergence_angle)[0]
        if beyond.size:
            t = float(response.time[beyond[0]])
            return self._diverged(t, f"tip deflection above {self.divergence_angle:g} "
                                     f"rad at t = {t:g} s")
        s = scenario.scenario
        metrics = run_metrics(response, s.trajectory.trajectory.final_value(),
                              s.initial_state[:2])
        report = limit_report(response, self.limits())
        tau, tau_m = signal(response, "tau"), signal(response, "tau_m")
        out = {"status": "completed", "t_end": float(response.time[-1]),
               "iae": metrics["iae"],
               "max_error_after_2s": metrics["max_error_after_2s"]}
        for j in range(2):
            out[f"max_command_{j + 1}"] = float(np.abs(tau[j]).max())
            out[f"max_torque_{j + 1}"] = float(np.abs(tau_m[j]).max())
            out[f"saturated_{j + 1}"] = report.duration("saturation", j)
        out["rms_tip_after_3s"] = metrics["rms_tip_after_3s"]
        if self.reference != "paper":
            out.update(hold_metrics(response, report))
        out["limits_exceeded"] = _exceeded_text(report)
        out["limit_report"] = report
        out["response"] = response
        return out

    def _diverged(self, t_end, note):
        names = [*RIG_METRICS, *(HOLD_METRICS if self.reference != "paper" else ())]
        return {"status": "diverged", "t_end": t_end, **dict.fromkeys(names, math.inf),
                "limits_exceeded": "", "note": note}


#: How long after a move's end the tracking error is judged [s].
HOLD_SETTLE = _labels.HOLD_SETTLE

#: Metrics of a run on Quanser's reference, over the holds between its
#: moves: name -> (unit, meaning).
HOLD_METRICS = _labels.HOLD_METRICS


def hold_metrics(response, report):
    """The metrics of `HOLD_METRICS` for one run on a rest-to-rest reference.

    Parameters
    ----------
    response : control.TimeResponseData
        Outputs ``theta[i]``, ``theta_d[i]``, ``dtheta_d[i]``, ``y_tip[i]``.
    report : tlfm.drives.LimitReport
        Its limit report.

    Returns
    -------
    dict
        ``{metric: float}`` in the order of `HOLD_METRICS` (NaN where the
        reference never rests).

    Examples
    --------
    >>> from tlfm.studies.rig import RigStudy, hold_metrics
    >>> study = RigStudy(t_final=3.0, controllers=("pd",), reference="quanser")
    >>> run = study({"controller": "pd"})
    >>> m = hold_metrics(run["response"], run["limit_report"])
    >>> m["hold_error"] == run["hold_error"], sorted(m)
    (True, ['hold_error', 'ringing_1', 'within_limits'])
    """
    t = response.time
    rates = signal(response, "dtheta_d")
    error = np.abs(signal(response, "theta_d") - signal(response, "theta")).max(axis=0)
    tip = signal(response, "y_tip")[0]
    settled = [(t >= a) & (t <= b) for a, b in hold_windows(t, rates, HOLD_SETTLE)]
    resting = [(t >= a) & (t <= b) for a, b in hold_windows(t, rates, 0.0)]
    within = all(report.duration(check, j) == 0.0 for check in ("saturation", "deflection")
                 for j in range(2))
    return {"hold_error": max((float(error[m].max()) for m in settled if m.any()),
                              default=math.nan),
            "ringing_1": (float(np.sqrt(np.mean(tip[np.any(resting, axis=0)] ** 2)))
                          if resting else math.nan),
            "within_limits": float(within)}


def run_label(sample):
    """A run's name in tables: its law, and its shaper if it has one.

    Parameters
    ----------
    sample : mapping
        ``{"controller": name}`` or with ``"shaper"``.

    Returns
    -------
    str
        ``"lqr"``, ``"lqr"`` for an unshaped run on Quanser's reference,
        ``"lqr + ei"`` for a shaped one.

    Examples
    --------
    >>> from tlfm.studies.rig import run_label
    >>> run_label({"controller": "lqr"}), run_label({"controller": "lqr", "shaper": "ei"})
    ('lqr', 'lqr + ei')
    """
    shaper = sample.get("shaper")
    return sample["controller"] if shaper is None else f"{sample['controller']} + {shaper}"


def _exceeded_text(report):
    """Every limit but saturation met in a run, as ``"torque 2: 9.1 s"``."""
    parts = []
    for check in LIMIT_CHECKS:
        if check == "saturation":
            continue
        for joint in range(2):
            if report.intervals.get((check, joint)):
                parts.append(f"{check} {joint + 1}: "
                             f"{report.duration(check, joint):.3g} s")
    return "; ".join(parts) if parts else "none"


class RigComparisonResult:
    """The runs of a rig comparison, as tables and responses.

    Parameters
    ----------
    study : RigStudy
        The settings that ran.
    runs : MonteCarloResult
        One run per law, in the study's order.
    elapsed : float
        Wall time [s].
    workers : str
        Where the runs ran.

    Attributes
    ----------
    study, runs, elapsed, workers
        As given.

    Examples
    --------
    >>> from tlfm.studies.rig import RigStudy, run_rig_comparison
    >>> result = run_rig_comparison(RigStudy(t_final=3.0, controllers=("pd",)),
    ...                             workers=1)
    >>> result
    RigComparisonResult(rig='quanser', drive='current', laws=1)
    >>> result.saturating()        # Quanser's amplifiers are large enough
    {}
    """

    def __init__(self, study, runs, elapsed, workers):
        self.study, self.runs = study, runs
        self.elapsed, self.workers = elapsed, workers

    def __repr__(self):
        return (f"RigComparisonResult(rig={self.study.rig!r}, "
                f"drive={self.study.drive!r}, laws={len(self.runs)})")

    def table(self):
        """One row per law: its status, `RIG_METRICS` and the limits exceeded.

        Returns
        -------
        list of dict
            ``controller``, ``status``, ``t_end``, the metrics,
            ``limits_exceeded``; a law whose run failed has status
            ``"failed"`` and its error as ``note``.
        """
        rows = []
        for sample, value, error in zip(self.runs.samples, self.runs.values,
                                        self.runs.errors):
            row = {"controller": run_label(sample)}
            if "shaper" in sample:
                row["shaper"] = sample["shaper"] or "none"
            if value is None:
                row.update({"status": "failed", "note": error})
            else:
                row.update({k: v for k, v in value.items()
                            if k not in ("response", "limit_report")})
            rows.append(row)
        return rows

    def responses(self):
        """The completed runs' responses.

        Returns
        -------
        dict
            ``{controller: control.TimeResponseData}``.
        """
        return {run_label(s): v["response"] for s, v in
                zip(self.runs.samples, self.runs.values)
                if v is not None and "response" in v}

    def limit_reports(self):
        """The completed runs' limit reports.

        Returns
        -------
        dict
            ``{controller: LimitReport}``.
        """
        return {run_label(s): v["limit_report"] for s, v in
                zip(self.runs.samples, self.runs.values)
                if v is not None and "limit_report" in v}

    def saturating(self):
        """The laws that saturated a drive, with the time per drive.

        Returns
        -------
        dict
            ``{controller: (seconds on drive 1, seconds on drive 2)}`` for
            the completed runs with a saturation time above zero.
        """
        return {r["controller"]: (r["saturated_1"], r["saturated_2"])
                for r in self.table() if r["status"] == "completed"
                and (r["saturated_1"] > 0 or r["saturated_2"] > 0)}


def run_rig_comparison(study=None, *, workers=None, executor=None, out=None,
                       progress=None, fmt="png", manifest=None):
    """Run every law on the rig (what ``tlfm compare --rig quanser`` does).

    Parameters
    ----------
    study : RigStudy, optional
        Settings; `RigStudy` defaults (Quanser's rig, current drives, 10 s)
        if None.
    workers : int, optional
        Processes of the default pool (see `monte_carlo`); ignored with an
        ``executor``.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where the runs go (see `monte_carlo`), used and left open.
    out : str or os.PathLike, optional
        If given, the report is written there
        (`tlfm.studies.rig_report.write_rig_comparison`).
    progress : callable, optional
        ``progress(done, total)``.
    fmt : {"png", "pdf", "svg"}, default "png"
        Format of the figures written to ``out``.
    manifest : dict, optional
        The start of ``out``'s ``run.json``; this call's own if None.

    Returns
    -------
    RigComparisonResult

    Raises
    ------
    TypeError, ValueError
        If ``study``, ``fmt`` or ``out`` is invalid: checked before the runs.

    See Also
    --------
    run_comparison : The same laws on the paper's arm, ideal torques.
    tlfm.quanser_output_feedback : One law's run on the rig.

    Examples
    --------
    >>> from tlfm.studies.rig import RigStudy, run_rig_comparison
    >>> result = run_rig_comparison(RigStudy(t_final=3.0, controllers=("lqr",)),
    ...                             workers=1)
    >>> result.table()[0]["status"]
    'completed'
    """
    study = RigStudy() if study is None else study
    if not isinstance(study, RigStudy):
        raise TypeError(f"study must be a RigStudy, got {study!r}")
    if out is not None:
        check_choice("fmt", fmt, FIGURE_FORMATS)
        out = check_output_directory(out)
        if manifest is None:
            manifest = run_manifest("tlfm.studies.rig.run_rig_comparison",
                                    {"study": repr(study), "out": out, "fmt": fmt},
                                    seed=study.seed)
    samples = study.samples()
    if executor is not None:
        workers, where = None, f"executor {type(executor).__name__}"
    else:
        count = workers or min(len(samples), os.cpu_count() or 1)
        workers = count
        where = f"{count} worker process{'es' if count > 1 else ''}"
    prepare_compiled()
    start = time.perf_counter()
    runs = monte_carlo(study, samples, executor, workers=workers, progress=progress)
    result = RigComparisonResult(study, runs, time.perf_counter() - start, where)
    if out is not None:
        write_rig_comparison(result, out, fmt, manifest)
    return result

