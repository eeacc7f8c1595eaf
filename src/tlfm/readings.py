"""The identified readings of the Quanser rig: fitted parameters and their uncertainty.

`tlfm.TLFMParameters.quanser_2dsfl` reads the rig from its data sheet by
default; ``reading="unit-2011"`` or ``"unit-2026"`` gives instead the
parameters identified from that unit's recorded full-state LQR run
(`tlfm.identify`, by ``benchmarks/fit_rig_readings.py``), which live as
JSON files in `READINGS_FOLDER`.  `quanser_reading` returns a whole file:
the parameters, their standard errors, the windows fitted and validated on,
and the validation's RMS errors beside those of Quanser's lumped model;
`write_reading` writes one in that format.
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

from ._files import read_json, write_json
from ._validation import check_choice

__all__ = ["READINGS", "READINGS_FOLDER", "quanser_reading", "write_reading"]

#: The readings of `tlfm.TLFMParameters.quanser_2dsfl`: the data sheet, and
#: each recorded unit's identified one.
READINGS = ("data-sheet", "unit-2011", "unit-2026")

#: Where the identified readings live (one ``quanser-2dsfl-<unit>.json`` each).
READINGS_FOLDER = Path(__file__).resolve().parent / "data" / "readings"

_FORMAT = "tlfm-parameters 1"

#: What a reading's file holds beside its parameters.
_PARTS = ("stderr", "fitted_on", "validated_on", "validation_rms", "lumped_rms")


def _frozen(value):
    if isinstance(value, dict):
        return MappingProxyType({k: _frozen(v) for k, v in value.items()})
    return value


def quanser_reading(reading):
    """One identified reading of the rig, as its file holds it.

    Parameters
    ----------
    reading : {"unit-2011", "unit-2026"}
        The unit.

    Returns
    -------
    mapping
        Read-only: ``parameters`` (every field of `tlfm.TLFMParameters`),
        ``stderr`` (the standard error of each fitted field, in its unit),
        ``fitted_on`` and ``validated_on`` (``{"run": call, "window":
        [t0, t1]}``: a call of `tlfm.recordings` and the window of its
        times [s]),
        ``validation_rms`` and ``lumped_rms`` (per channel, on the
        validation window, the fitted model's and Quanser's lumped model's
        RMS errors [rad, A]).

    Raises
    ------
    ValueError
        If ``reading`` is not an identified one of `READINGS`, or its file
        is malformed.

    Examples
    --------
    >>> from tlfm.readings import quanser_reading
    >>> fit = quanser_reading("unit-2011")
    >>> fit["validated_on"]["run"]
    'quanser_2011_full_state()'
    >>> "coulomb1" in fit["stderr"]          # fitted: it has a standard error
    True
    """
    check_choice("reading", reading, READINGS[1:])
    path = READINGS_FOLDER / f"quanser-2dsfl-{reading}.json"
    whole = read_json(path, _FORMAT, "parameters")
    document = {"parameters": whole["parameters"]}
    for key in _PARTS:
        if key not in whole:
            raise ValueError(f"{path}: no {key!r} in the reading")
        document[key] = whole[key]
    return _frozen(document)


def write_reading(path, parameters, *, made_by, **parts):
    """Write a reading's file, in the format `quanser_reading` reads, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file (``quanser-2dsfl-<unit>.json`` in `READINGS_FOLDER` for a
        reading of the preset).
    parameters : TLFMParameters
        The fitted parameters.
    made_by : str
        What made the file (a script's path).
    **parts : dict
        Each of ``stderr``, ``fitted_on``, ``validated_on``,
        ``validation_rms`` and ``lumped_rms``, as `quanser_reading` returns
        them; each is required.

    Raises
    ------
    TypeError
        If ``parameters`` is not a `TLFMParameters` (has no ``as_dict``).
    ValueError
        Before anything is written: if a part is missing or unknown, or if a
        value is not finite (JSON has no NaN).

    Examples
    --------
    >>> import os, tempfile, tlfm
    >>> from tlfm.readings import quanser_reading, write_reading
    >>> fit = quanser_reading("unit-2026")
    >>> path = os.path.join(tempfile.mkdtemp(), "reading.json")
    >>> write_reading(path, tlfm.TLFMParameters.quanser_2dsfl(reading="unit-2026"),
    ...               made_by="a doctest", **{k: dict(v) for k, v in fit.items()
    ...                                      if k != "parameters"})
    >>> import json; json.load(open(path))["format"]
    'tlfm-parameters 1'
    """
    # TLFMParameters by its seam, as_dict: the parameters module reads this one.
    if not callable(getattr(parameters, "as_dict", None)):
        raise TypeError(f"parameters must be a TLFMParameters, got {parameters!r:.60}")
    missing = [k for k in _PARTS if k not in parts]
    unknown = sorted(set(parts) - set(_PARTS))
    if missing or unknown:
        raise ValueError(f"write_reading: missing parts {missing}, unknown parts "
                         f"{unknown} (a reading holds {', '.join(_PARTS)})")
    write_json(path, {"format": _FORMAT, "parameters": parameters.as_dict(),
                      **{k: parts[k] for k in _PARTS}, "made_by": str(made_by)})
