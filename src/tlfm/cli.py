"""The ``tlfm`` command line (also ``python -m tlfm``)."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from . import __version__
from .analysis import natural_frequencies
from .model import TLFMModel
from .modes import MODE_SHAPE_KINDS
from .parameters import FIELD_INFO, TLFMParameters

__all__ = ["main"]


def _format_table(header, rows):
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    line = "  ".join("{:<%d}" % w for w in widths)
    out = [line.format(*header), line.format(*("-" * w for w in widths))]
    out += [line.format(*map(str, r)) for r in rows]
    return "\n".join(s.rstrip() for s in out)


def info_text(params, n_modes=2, mode_shapes="clamped-free"):
    """The report printed by ``tlfm info``.

    Parameters
    ----------
    params : TLFMParameters
    n_modes : int
    mode_shapes : str

    Returns
    -------
    str
    """
    rows = [(name, f"{value:.6g}", *FIELD_INFO[name])
            for name, value in params.as_dict().items()]
    text = [f"tlfm {__version__}: parameters", "",
            _format_table(("field", "value", "unit", "meaning"), rows), ""]
    model = TLFMModel(params, n_modes=n_modes, mode_shapes=mode_shapes)
    angles = np.array([0.0, np.pi / 2])
    freq_rows = []
    for hubs in ("free", "clamped"):
        f = natural_frequencies(model, angles, hubs=hubs)
        for k in range(f.shape[-1]):
            freq_rows.append((f"{hubs} joints", k + 1, f"{f[0, k]:.3f}", f"{f[1, k]:.3f}"))
    text += [f"Natural frequencies [Hz] of the linearised arm, {n_modes} "
             f"{mode_shapes} modes per link (no damping, no torque):", "",
             _format_table(("joints", "mode", "theta2 = 0", "theta2 = pi/2"), freq_rows)]
    return "\n".join(text)


def _cmd_info(args):
    params = TLFMParameters.paper(payload=args.payload)
    print(info_text(params, args.n_modes, args.mode_shapes))
    return 0


def _cmd_reproduce(args):
    from .reproduce import reproduce_paper
    reproduce_paper(out=args.out, fmt=args.format, step=args.step,
                    stream=sys.stdout)
    return 0


def _cmd_compare(args):
    from .comparison import compare_main
    return compare_main(args, stream=sys.stdout)


def build_parser():
    """The argument parser of ``tlfm`` (exposed for the documentation)."""
    parser = argparse.ArgumentParser(
        prog="tlfm", description="Two-link flexible manipulator toolbox for "
        "python-control.")
    parser.add_argument("--version", action="version", version=f"tlfm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    info = sub.add_parser("info", help="parameters and natural frequencies")
    info.add_argument("--payload", type=float, default=0.145,
                      help="payload mass Mp [kg] (default 0.145)")
    info.add_argument("--n-modes", type=int, default=2, help="modes per link")
    info.add_argument("--mode-shapes", choices=MODE_SHAPE_KINDS,
                      default="clamped-free")
    info.set_defaults(func=_cmd_info)

    rep = sub.add_parser("reproduce", help="reproduce the paper's Figures 2-6 "
                         "and check its claims")
    rep.add_argument("--out", default="tlfm-reproduce",
                     help="output directory (default ./tlfm-reproduce)")
    rep.add_argument("--format", choices=("png", "pdf", "svg"), default="png")
    rep.add_argument("--step", type=float, default=1e-3,
                     help="output sampling [s] (default 1e-3)")
    rep.set_defaults(func=_cmd_reproduce)

    cmp_ = sub.add_parser("compare", help="compare backstepping with PD, rigid "
                          "computed torque, sliding mode and LQR, on the "
                          "nominal arm and on perturbed arms")
    cmp_.add_argument("--samples", type=int, default=50,
                      help="number of perturbed arms (default 50)")
    cmp_.add_argument("--workers", type=int, default=None,
                      help="worker processes (default: one per core)")
    cmp_.add_argument("--seed", type=int, default=0,
                      help="seed of the perturbed arms (default 0)")
    cmp_.add_argument("--out", default="tlfm-compare",
                      help="output directory (default ./tlfm-compare)")
    cmp_.add_argument("--format", choices=("png", "pdf", "svg"), default="png")
    cmp_.set_defaults(func=_cmd_compare)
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
        Exit status.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, TypeError) as exc:
        parser.exit(2, f"tlfm {args.command}: error: {exc}\n")
