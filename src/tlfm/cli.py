"""The ``tlfm`` command line (also ``python -m tlfm``): it parses and calls."""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys

from ._version import __version__
from .studies.output import FIGURE_FORMATS
from .drives import DRIVE_KINDS
from .estimation import ESTIMATOR_KINDS, SENSOR_PARTS
from .modes import MODE_SHAPE_KINDS
from .scenarios import DT_RANGE
from .parameters import TLFMParameters
from .scenarios import REFERENCES
from .shapers import SHAPER_KINDS
from .studies.rig import RIGS

__all__ = ["main", "console_main", "build_parser"]


def _manifest(args):
    """The start of a command's ``run.json``: the command line as parsed."""
    from .studies.output import run_manifest
    arguments = {k: v for k, v in vars(args).items() if k not in ("func", "command")}
    return run_manifest(f"tlfm {args.command}", arguments, seed=arguments.get("seed"))


def _cmd_info(args):
    from .studies import info_text
    if args.preset == "quanser":
        if args.payload is not None:
            raise ValueError("--payload is for --preset paper; the rig's payload "
                             "is its end effector (0.157 kg)")
        params = TLFMParameters.quanser_2dsfl()
    else:
        params = TLFMParameters.paper(
            payload=0.145 if args.payload is None else args.payload)
    print(info_text(params, args.n_modes, args.mode_shapes, args.preset))
    return 0


def _cmd_reproduce(args):
    from .studies import reproduce_paper
    reproduce_paper(out=args.out, fmt=args.format, step=args.step,
                    stream=sys.stdout, manifest=_manifest(args))
    return 0


def _cmd_estimate(args):
    from .scenarios import paper_output_feedback, paper_scenario
    from .studies import estimation_report
    run = paper_output_feedback(
        scenario=paper_scenario(t_final=args.t_final), kind=args.kind,
        sensor_kind=args.sensors, dt=args.dt, seed=args.seed,
        counts_per_revolution=args.counts or None, strain_std=args.strain_std)
    estimation_report(run, out=args.out, fmt=args.format, stream=sys.stdout,
                      manifest=_manifest(args))
    return 0


def _cmd_compare(args):
    from .studies.progress import ProgressBar
    cores = os.cpu_count() or 1
    if args.rig is None:
        for name in ("drive", "t_final", "reference", "shapers"):
            if getattr(args, name) is not None:
                raise ValueError(f"--{name.replace('_', '-')} is for --rig (the paper's "
                                 "comparison runs ideal torques for 10 s)")
    elif args.samples is not None or args.seed is not None:
        raise ValueError("--samples and --seed are for the perturbed arms of the "
                         "paper's comparison; --rig runs each law once on the rig")
    if args.workers is not None and args.workers > cores:
        print(f"tlfm compare: warning: --workers {args.workers} is more than the "
              f"{cores} cores of this machine; the runs will share them",
              file=sys.stderr)
    bar = ProgressBar("tlfm compare", sys.stderr if sys.stderr.isatty() else None)
    if args.rig is not None:
        from .studies.rig import RigStudy, run_rig_comparison
        from .studies.rig_report import rig_comparison_text
        reference = args.reference or "paper"
        if args.shapers is not None and reference == "paper":
            raise ValueError("--shapers shape Quanser's set-point: they need "
                             "--reference quanser")
        shapers = args.shapers or (("none", "ei") if reference == "quanser" else ("none",))
        study = RigStudy(rig=args.rig, drive=args.drive or "current",
                         t_final=10.0 if args.t_final is None else args.t_final,
                         reference=reference, shapers=tuple(shapers),
                         truth_modes=args.truth_modes, truth_shapes=args.truth_shapes)
        result = run_rig_comparison(study, workers=args.workers, out=args.out,
                                    progress=bar.count, fmt=args.format,
                                    manifest=_manifest(args))
        text = rig_comparison_text(result)
    else:
        from .scenarios import paper_scenario
        from .studies import ComparisonStudy, comparison_text, run_comparison
        study = ComparisonStudy(scenario=paper_scenario(
            truth_modes=args.truth_modes, truth_shapes=args.truth_shapes))
        result = run_comparison(samples=50 if args.samples is None else args.samples,
                                seed=args.seed or 0, workers=args.workers, study=study,
                                out=args.out, progress=bar.count, fmt=args.format,
                                manifest=_manifest(args))
        text = comparison_text(result)
    bar.close()
    sys.stdout.write(text)
    sys.stdout.write(f"\nwritten to {os.path.abspath(args.out)}\n")
    return 0


def _cmd_replay(args):
    from .studies.rig_fit import parse_recording, read_params, replay_report, rig_controller
    controller = rig_controller(args.controller)
    params = read_params(args.params, args.reading)
    recording = parse_recording(args.recording)
    run = replay_report(recording, controller, params, args.out, fmt=args.format,
                        manifest=_manifest(args))
    sys.stdout.write(run.metrics.table() + "\n")
    sys.stdout.write(f"\nwritten to {os.path.abspath(args.out)}\n")
    return 0


def _cmd_identify(args):
    from .recordings import DEFAULT_FREE
    from .studies.progress import ProgressBar
    from .studies.rig_fit import (identify_report, parse_recording, read_params,
                                  rig_controller)
    controller = rig_controller(args.controller)
    params = read_params(args.params, args.reading)
    runs = [(parse_recording(r), controller) for r in args.recording]
    checks = [(parse_recording(r), controller) for r in args.validate]
    free = DEFAULT_FREE if args.free is None else tuple(args.free.split(","))
    stream = sys.stderr if sys.stderr.isatty() else None
    if stream is not None:
        def progress(evaluations, cost):
            stream.write(f"\rtlfm identify: {evaluations} evaluations, cost {cost:.4g}")
            stream.flush()
    else:
        progress = None
    fit = identify_report(runs, free, params, args.out, validation=checks,
                          workers=args.workers, fmt=args.format, progress=progress,
                          manifest=_manifest(args))
    if stream is not None:
        stream.write("\n")
    sys.stdout.write(fit.report + "\n")
    sys.stdout.write(f"\nwritten to {os.path.abspath(args.out)}\n")
    return 0


# ----------------------------------------------------------------------
# Argument types: each refuses a bad value at parse time, naming the range.
# ----------------------------------------------------------------------
def _number(kind, low=None, high=None, unit="", why=""):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"must be {'an integer' if kind is int else 'a number'}, got "
                f"{text!r}") from None
        if not math.isfinite(value) or (low is not None and value < low) or (
                high is not None and value > high):
            span = (f"in [{low:g}, {high:g}]" if high is not None else f">= {low:g}")
            raise argparse.ArgumentTypeError(
                f"must be {span}{unit}{why}, got {text}")
        return value
    return parse


def _output_directory(text):
    from .studies.output import check_output_directory
    try:
        check_output_directory(text, what="")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _sensor_kind(text):
    from .estimation.measurement import parse_sensor_kind
    try:
        parse_sensor_kind(text)
    except (TypeError, ValueError) as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


class _DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    # The defaults in the help, except None: an option whose default depends
    # on another says so in its own help.
    def _get_help_string(self, action):
        if action.default is None:
            return action.help
        return super()._get_help_string(action)


def build_parser():
    """The argument parser of ``tlfm`` (exposed for the documentation).

    Every flag shows its default in ``--help``; bad values, including an
    output directory that cannot be written, are refused before any work
    (exit code 2).

    Returns
    -------
    argparse.ArgumentParser
    """
    from .studies.reproduce_report import STEP_RANGE

    formatter = _DefaultsFormatter
    parser = argparse.ArgumentParser(
        prog="tlfm", description="Two-link flexible manipulator toolbox for "
        "python-control.", formatter_class=formatter)
    parser.add_argument("--version", action="version", version=f"tlfm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name, text, func):
        cmd = sub.add_parser(name, help=text, description=text,
                             formatter_class=formatter)
        cmd.set_defaults(func=func)
        return cmd

    def outputs(cmd, default):
        cmd.add_argument("--out", type=_output_directory, default=default,
                         help="output directory: created if needed, its files "
                         "replaced as one set when the run is done")
        cmd.add_argument("--format", choices=FIGURE_FORMATS, default="png",
                         help="figure format")

    info = command("info", "parameters, natural frequencies, and the modes and "
                   "tip zeros at the final configuration", _cmd_info)
    info.add_argument("--preset", choices=("paper", "quanser"), default="paper",
                      help="the paper's Table 2 or Quanser's 2DSFL rig")
    info.add_argument("--payload", type=_number(float, 0.0, unit=" kg"),
                      default=None, help="payload mass Mp [kg] of the paper "
                      "preset (default: 0.145)")
    info.add_argument("--n-modes", type=_number(int, 1, 10), default=2,
                      help="assumed modes per link, 1 to 10")
    info.add_argument("--mode-shapes", choices=MODE_SHAPE_KINDS,
                      default="clamped-free", help="assumed-mode basis")

    rep = command("reproduce", "reproduce the paper's Figures 2-6 and check its "
                  "claims", _cmd_reproduce)
    outputs(rep, "tlfm-reproduce")
    rep.add_argument("--step", default=1e-3, type=_number(
        float, *STEP_RANGE, unit=" s", why=" (the claims need at least 1000 "
        "samples over 10 s)"), help=f"output sampling [s], in [{STEP_RANGE[0]:g}, "
        f"{STEP_RANGE[1]:g}]")

    est = command("estimate", "the paper scenario in sampled-data output feedback "
                  "with a Kalman filter", _cmd_estimate)
    outputs(est, "tlfm-estimate")
    est.add_argument("--kind", choices=ESTIMATOR_KINDS, default="ekf",
                     help="extended or linear Kalman filter")
    est.add_argument("--sensors", type=_sensor_kind, default="encoders+strain",
                     help="sensor groups joined by '+': " + ", ".join(SENSOR_PARTS))
    est.add_argument("--dt", type=_number(float, *DT_RANGE, unit=" s"),
                     default=1e-3, help=f"sample time [s], in [{DT_RANGE[0]:g}, "
                     f"{DT_RANGE[1]:g}]")
    est.add_argument("--t-final", type=_number(float, 0.05, 100.0, unit=" s"),
                     default=10.0, help="horizon [s], in [0.05, 100]")
    est.add_argument("--seed", type=_number(int, 0), default=0,
                     help="seed of the sensor noise, >= 0")
    est.add_argument("--counts", type=_number(int, 0), default=4096,
                     help="encoder counts per revolution, 0 for no quantisation")
    est.add_argument("--strain-std", type=_number(float, 0.0, unit=" rad"),
                     default=2e-4, help="strain-gauge noise [rad], >= 0")

    cmp_ = command("compare", "compare the backstepping laws with PD, rigid "
                   "computed torque, sliding mode and LQR: on the nominal and "
                   "perturbed arms with ideal torques or, with --rig, on the "
                   "real rig through its sensors and drives", _cmd_compare)
    outputs(cmp_, "tlfm-compare")
    cmp_.add_argument("--samples", type=_number(int, 0), default=None,
                      help="number of perturbed arms, >= 0 (default: 50; not "
                      "with --rig)")
    cmp_.add_argument("--workers", type=_number(int, 1), default=None,
                      help="worker processes, >= 1 (default: one per core, "
                      "with --rig at most one per law)")
    cmp_.add_argument("--seed", type=_number(int, 0), default=None,
                      help="seed of the perturbed arms, >= 0 (default: 0; not "
                      "with --rig)")
    cmp_.add_argument("--rig", choices=tuple(RIGS), default=None,
                      help="run each law on this rig's preset, at 1 kHz through "
                      "its encoders, strain gauges, an EKF and its drives, and "
                      "report saturation and limits")
    cmp_.add_argument("--drive", choices=DRIVE_KINDS, default=None,
                      help="with --rig: how the joints are driven (default: current)")
    cmp_.add_argument("--t-final", type=_number(float, 3.0, 100.0, unit=" s"),
                      default=None, help="with --rig: horizon [s], in [3, 100] "
                      "(default: 10)")
    cmp_.add_argument("--reference", choices=REFERENCES, default=None,
                      help="with --rig: the paper's trajectory, or Quanser's set-point "
                      "from rest (default: paper)")
    cmp_.add_argument("--shapers", nargs="+", choices=("none", *SHAPER_KINDS),
                      default=None, help="with --reference quanser: run each law "
                      "once per shaper of its set-point, 'none' unshaped (default: "
                      "none ei)")
    cmp_.add_argument("--truth-modes", type=_number(int, 1, 10), default=None,
                      help="modes per link of the arm the laws run on (the truth), "
                      "in [1, 10]; laws and filter keep their model's 2 clamped-free "
                      "modes and read the arm by projection (default: 2)")
    cmp_.add_argument("--truth-shapes", choices=MODE_SHAPE_KINDS, default=None,
                      help="the truth's assumed-mode basis (default: clamped-free)")
    from .readings import READINGS
    from .recordings import DEFAULT_FREE
    from .studies.rig_fit import CONTROLLERS, RECORDINGS

    def rig_run(cmd, many):
        cmd.add_argument("recording", nargs="+" if many else None,
                         help="a bundled run (" + ", ".join(RECORDINGS) + ") or a "
                         "recording file, optionally with a window NAME:T0-T1 [s]")
        cmd.add_argument("--controller", choices=CONTROLLERS, default="quanser-lqr",
                         help="the controller the run used")
        cmd.add_argument("--params", default=None,
                         help="parameters file (TLFMParameters.save) of the arm "
                         "(default: the rig's data sheet)")
        cmd.add_argument("--reading", choices=READINGS[1:], default=None,
                         help="an identified reading of the rig instead of --params")

    rpl = command("replay", "simulate a recorded run of the rig with its "
                  "controller and compare it with the measurements", _cmd_replay)
    rig_run(rpl, many=False)
    outputs(rpl, "tlfm-replay")
    idf = command("identify", "fit parameters of the arm to recorded runs "
                  "(output error) and validate them on others", _cmd_identify)
    rig_run(idf, many=True)
    outputs(idf, "tlfm-identify")
    idf.add_argument("--free", default=None,
                     help="comma-separated fields to fit (default: "
                     + ",".join(DEFAULT_FREE) + ")")
    idf.add_argument("--validate", nargs="*", default=[],
                     help="runs replayed with the fitted parameters only")
    idf.add_argument("--workers", type=_number(int, 1), default=None,
                     help="worker processes, >= 1 (default: one per core)")
    return parser


def main(argv=None):
    """Run the ``tlfm`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (``sys.argv[1:]`` if None).

    Returns
    -------
    int
        Exit status: 0, 2 for a bad argument (one line on standard error,
        before any work), 130 when interrupted (Ctrl-C).  An interrupted
        command leaves its output directory either as it was or holding the
        whole new set, and says which.
    """
    return _run(argv)


def console_main():
    """The ``tlfm`` console script and ``python -m tlfm``: `main`, then exit.

    Once the command's work is done, Ctrl-C is ignored: the interpreter
    restores the default SIGINT action while it shuts down, and an
    interruption then would kill the process by signal after its output was
    already written, with no word said.
    """
    sys.exit(_run(None, when_done=_ignore_interrupts))


def _ignore_interrupts():
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run(argv, when_done=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    before = _output_set_identity(args)
    try:
        status = args.func(args)
        if when_done is not None:
            when_done()
        return status
    except (ValueError, TypeError) as exc:
        parser.exit(2, f"tlfm {args.command}: error: {exc}\n")
    except KeyboardInterrupt:
        if _output_set_identity(args) in (before, None):
            said = "no output was written"
        else:
            said = f"its output was already written to {args.out}"
        print(f"\ntlfm {args.command}: interrupted; {said}", file=sys.stderr)
        return 130


def _output_set_identity(args):
    """Which file the command's ``out/run.json`` is (None if there is none).

    A set is moved into place whole with a new manifest, so a changed
    identity means that this run's set is the one in place.
    """
    out = getattr(args, "out", None)
    if out is None:
        return None
    try:
        st = os.stat(os.path.join(out, "run.json"))
    except OSError:
        return None
    return (st.st_dev, st.st_ino, st.st_mtime_ns)
