r"""A measured run: time, references, hub angles, gauges, currents, in SI.

`Recording` holds one run as read-only arrays and knows where its moves
are; `Recording.save` writes it in the package's own format (NPZ or CSV,
see `tlfm.recordings`), which `tlfm.recordings.load` reads back exactly.
"""

from __future__ import annotations

import json
import numbers
from pathlib import Path
from typing import NamedTuple

import numpy as np
import control as ct

from .._files import atomic_write, write_text
from .._labels import HOLD_SETTLE
from .._validation import check_real
from ._checks import CHANNELS, DATA_FOLDER, channel_unit, check_signal, check_time

__all__ = ["Recording", "Move", "FORMAT", "CHANNELS"]

#: Identifier and version of the package's own file format (NPZ and CSV).
FORMAT = "tlfm-recording 1"

class Move(NamedTuple):
    """One change of a stage's reference, as `Recording.moves` finds it.

    Parameters
    ----------
    stage : int
        The stage (0 or 1) whose reference ``theta_ref[stage]`` changes.
    start : float
        Time of the last sample before it starts changing [s].
    stop : float
        Time of the first sample from which it holds its new value [s].
    origin, target : float
        The reference before and after [rad].

    Examples
    --------
    >>> from tlfm.recordings import Move
    >>> move = Move(stage=0, start=5.0, stop=5.886, origin=-0.436, target=0.436)
    >>> round(move.stop - move.start, 3)
    0.886
    """

    stage: int
    start: float
    stop: float
    origin: float
    target: float


def _read_only(arr):
    arr = np.array(arr, dtype=float)
    arr.flags.writeable = False
    return arr


def _check_locked(where, locked):
    if isinstance(locked, (str, bytes)) or not hasattr(locked, "__iter__"):
        raise TypeError(f"{where}: locked must be a tuple of stage indices, got "
                        f"{locked!r}")
    for stage in locked:
        if (isinstance(stage, bool) or not isinstance(stage, numbers.Integral)
                or stage not in (0, 1)):
            raise ValueError(f"{where}: locked must hold stage indices 0 and/or 1, "
                             f"got {tuple(locked)!r}")
    return tuple(sorted({int(s) for s in locked}))


def _rebuild(time, channels, locked, source, notes):
    return Recording(time, channels, locked=locked, source=source, notes=notes)


class Recording:
    r"""One measured (or simulated) run of the arm, in SI units.

    Parameters
    ----------
    time : array_like, shape (n,)
        Sample times [s], strictly increasing, two at the least.
    channels : dict
        ``{name: values}``, each of shape ``(n,)``; names from `CHANNELS`:

        ``theta_ref[i]``
            reference of joint ``i`` [rad];
        ``theta[i]``
            hub (joint) angle ``i`` as the encoder reads it [rad];
        ``gauge[i]``
            what the strain gauge at the root of link ``i`` reads,
            calibrated as a deflection angle [rad];
        ``gauge_filtered[i]``
            that reading through the rig's gauge filter, as Quanser's
            scopes record it [rad] (see `tlfm.recordings`);
        ``dtheta[i]``, ``dgauge[i]``
            the rates the rig recorded [rad/s] (filtered estimates, not
            true derivatives: see each run's notes);
        ``i_cmd[i]``, ``i_m[i]``
            commanded and measured motor current of drive ``i`` [A].
    locked : tuple of int, default ()
        Stages held during the run (``(1,)``: stage 2 locked).
    source : str, default ""
        Where the data come from (the file it was read from); it names
        the recording in error messages.
    notes : str, default ""
        What the run is, how the channels were converted, its surprises.

    Raises
    ------
    TypeError, ValueError
        If a channel name is unknown, a channel is not a finite 1-D array
        as long as ``time``, ``time`` is not strictly increasing or not at
        one rate (steps more than `JITTER_LIMIT` off their mean), or
        ``locked`` is not a set of stage indices.  Steps off by more than
        rounding (`UNIFORM_TOLERANCE`) but within the limit give a
        `tlfm.recordings.NonUniformSamplingWarning` and ``uniform = False``.

    Notes
    -----
    The arrays are read-only and the object cannot be changed.  A gauge
    that reads exactly 0 from the first sample on is taken as switched
    off until its first non-zero sample: `gauge_on` holds that sample's
    time for each stage (the first time if the gauge reads from the start,
    None if it never does or has no channel).

    Examples
    --------
    >>> import numpy as np
    >>> from tlfm.recordings import Recording
    >>> t = np.arange(0, 1, 0.002)
    >>> rec = Recording(t, {"theta[0]": np.sin(t), "gauge[0]": np.where(t < 0.2, 0, 0.01)})
    >>> rec.channels, rec.dt
    (('theta[0]', 'gauge[0]'), 0.002)
    >>> rec.gauge_on
    (0.2, None)
    >>> rec.window(0.5, 0.6).time[[0, -1]]
    array([0.5, 0.6])
    """

    __slots__ = ("_time", "_dt", "_uniform", "_data", "_locked", "_source",
                 "_notes", "_gauge_on")

    def __init__(self, time, channels, *, locked=(), source="", notes=""):
        if not isinstance(source, str) or not isinstance(notes, str):
            raise TypeError(f"source and notes must be strings, got {source!r} and "
                            f"{type(notes).__name__}")
        where = source or "Recording"
        if not hasattr(channels, "items"):
            raise TypeError(f"{where}: channels must be a dict of name: values, got "
                            f"{type(channels).__name__}")
        unknown = [n for n in channels if n not in CHANNELS]
        if unknown:
            raise ValueError(f"{where}: unknown channel(s) {unknown}; known: "
                             f"{', '.join(CHANNELS)}")
        if not channels:
            raise ValueError(f"{where}: a recording needs one channel at the least")
        t, dt, uniform = check_time(where, "time", time)
        data = {n: _read_only(check_signal(where, n, channels[n], len(t)))
                for n in CHANNELS if n in channels}
        set_ = object.__setattr__
        set_(self, "_time", _read_only(t))
        set_(self, "_dt", dt)
        set_(self, "_uniform", uniform)
        set_(self, "_data", data)
        set_(self, "_locked", _check_locked(where, locked))
        set_(self, "_source", source)
        set_(self, "_notes", notes)
        set_(self, "_gauge_on", tuple(self._switch_on(i) for i in (0, 1)))

    def __setattr__(self, name, value):
        raise AttributeError(f"a Recording cannot be changed (setting {name!r})")

    def __reduce__(self):
        # Pickled by its arguments (worker processes of a fit receive it):
        # the default would set the read-only slots one by one.
        return (_rebuild, (np.array(self._time), {n: np.array(v) for n, v in
                                                  self._data.items()},
                           self._locked, self._source, self._notes))

    def _switch_on(self, stage):
        gauge = self._data.get(f"gauge[{stage}]")
        if gauge is None:
            return None
        live = np.flatnonzero(gauge != 0)
        return float(self._time[live[0]]) if len(live) else None

    # ------------------------------------------------------------------
    @property
    def time(self):
        """Sample times [s] (read-only)."""
        return self._time

    @property
    def dt(self):
        """Sample time [s]: the mean step ``(t[-1] - t[0]) / (n - 1)``."""
        return self._dt

    @property
    def uniform(self):
        """True if every step equals `dt` to rounding (`UNIFORM_TOLERANCE`)."""
        return self._uniform

    @property
    def name(self):
        """What reports call the recording (its source, shortened).

        A bundled run's source relative to `DATA_FOLDER`
        (``"quanser-2011-full-state"``), another's as given, ``""``
        without a source.
        """
        if not self.source:
            return ""
        try:
            return Path(self.source).resolve().relative_to(DATA_FOLDER).as_posix()
        except ValueError:
            return self.source

    @property
    def duration(self):
        """``time[-1] - time[0]`` [s]."""
        return float(self._time[-1] - self._time[0])

    @property
    def channels(self):
        """Names of the channels present, in the order of `CHANNELS`."""
        return tuple(self._data)

    @property
    def locked(self):
        """Stages held during the run (sorted tuple of 0 and/or 1)."""
        return self._locked

    @property
    def source(self):
        """Where the data come from."""
        return self._source

    @property
    def notes(self):
        """What the run is and how it was read."""
        return self._notes

    @property
    def gauge_on(self):
        """Time [s] each gauge starts reading (None: never, or no gauge)."""
        return self._gauge_on

    def __getitem__(self, name):
        try:
            return self._data[name]
        except (KeyError, TypeError):
            raise KeyError(f"{name!r} is not a channel of this recording; it has "
                           f"{', '.join(self._data)}") from None

    def __contains__(self, name):
        return name in self._data

    def __len__(self):
        return len(self._time)

    def __repr__(self):
        where = f" from {self._source!r}" if self._source else ""
        return (f"<Recording{where}: {len(self)} samples, {self.duration:g} s at "
                f"dt={self._dt:g} s, channels {list(self._data)}, locked "
                f"{self._locked}>")

    # ------------------------------------------------------------------
    def window(self, t0, t1):
        """The samples with ``t0 <= time <= t1``, as a new recording.

        Parameters
        ----------
        t0, t1 : float
            Window [s], ``t0 < t1``.

        Returns
        -------
        Recording
            Same channels, source, notes and locked stages; `gauge_on` is
            that of the window's own samples.

        Raises
        ------
        ValueError
            If ``t0 >= t1`` or the window holds fewer than two samples.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording
        >>> rec = Recording(np.arange(5.0), {"theta[0]": np.arange(5.0) ** 2})
        >>> rec.window(1, 3)["theta[0]"]
        array([1., 4., 9.])
        """
        t0, t1 = check_real("t0", t0), check_real("t1", t1)
        if not t0 < t1:
            raise ValueError(f"the window needs t0 < t1, got t0={t0!r}, t1={t1!r}")
        keep = (self._time >= t0) & (self._time <= t1)
        if keep.sum() < 2:
            raise ValueError(f"the window [{t0!r}, {t1!r}] s holds {int(keep.sum())} "
                             f"sample(s) of a run from {self._time[0]!r} to "
                             f"{self._time[-1]!r} s; two needed")
        return Recording(self._time[keep], {n: v[keep] for n, v in self._data.items()},
                         locked=self._locked, source=self._source, notes=self._notes)

    def moves(self):
        """The changes of each stage's reference, in time order.

        Returns
        -------
        tuple of Move
            ``(stage, start, stop, origin, target)``: from the last sample
            before ``theta_ref[stage]`` starts changing to the first sample
            from which it holds its new value; empty without references.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording
        >>> t = np.arange(10.0)
        >>> rec = Recording(t, {"theta_ref[0]": np.clip(t - 3, 0, 2)})
        >>> rec.moves()
        (Move(stage=0, start=3.0, stop=5.0, origin=0.0, target=2.0),)
        """
        found = []
        for stage in (0, 1):
            ref = self._data.get(f"theta_ref[{stage}]")
            if ref is None:
                continue
            changing = np.r_[False, np.diff(ref) != 0, False].astype(int)
            edges = np.flatnonzero(np.diff(changing))
            for a, b in zip(edges[::2], edges[1::2]):
                found.append(Move(stage, float(self._time[a]), float(self._time[b]),
                                  float(ref[a]), float(ref[b])))
        return tuple(sorted(found, key=lambda m: (m.start, m.stage)))

    def holds(self, settle=HOLD_SETTLE):
        """The stretches where both stages hold still on their references.

        Parameters
        ----------
        settle : float, default `tlfm.recordings.SETTLE_AFTER`
            How long after a move's end a hold begins [s], >= 0.

        Returns
        -------
        tuple of (float, float)
            ``(start, stop)`` [s]: from ``settle`` after the end of the
            moves before to the start of the next move (or the run's end),
            with no stage moving between; the run's start counts as the end
            of a move.  Empty without references.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording
        >>> t = np.arange(12.0)
        >>> rec = Recording(t, {"theta_ref[0]": np.clip(t - 3, 0, 2),
        ...                     "theta_ref[1]": np.clip(t - 8, 0, 1)})
        >>> rec.holds(settle=1.0)
        ((1.0, 3.0), (6.0, 8.0), (10.0, 11.0))
        """
        settle = check_real("settle", settle, nonnegative=True)
        if not any(f"theta_ref[{i}]" in self._data for i in (0, 1)):
            return ()
        found, ready = [], float(self._time[0]) + settle
        for move in self.moves():
            if move.start > ready:
                found.append((ready, move.start))
            ready = max(ready, move.stop + settle)
        if float(self._time[-1]) > ready:
            found.append((ready, float(self._time[-1])))
        return tuple(found)

    def hold_means(self, name, settle=HOLD_SETTLE, since=None):
        """The mean of a channel over each of the run's `holds`.

        Parameters
        ----------
        name : str
            A channel of the recording.
        settle : float, default `tlfm.recordings.SETTLE_AFTER`
            As `holds`.
        since : float, optional
            Average only the samples from this time on [s]; for a gauge's
            channel, its switch-on (`gauge_on`) by default, since it reads 0
            before.

        Returns
        -------
        ndarray, shape (len(holds),)
            NaN for a hold without a sample from ``since`` on.

        Raises
        ------
        KeyError
            If ``name`` is not a channel of the recording.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording
        >>> t = np.arange(12.0)
        >>> rec = Recording(t, {"theta_ref[0]": np.clip(t - 3, 0, 2),
        ...                     "i_m[0]": t.copy()})
        >>> rec.holds(settle=1.0), rec.hold_means("i_m[0]", settle=1.0).tolist()
        (((1.0, 3.0), (6.0, 11.0)), [1.5, 8.0])
        """
        values = self[name]
        if since is None and name.startswith("gauge["):
            since = self.gauge_on[int(name[len("gauge[")])]
        start = -np.inf if since is None else since
        means = []
        for a, b in self.holds(settle):
            window = (self._time >= max(a, start)) & (self._time < b)
            means.append(values[window].mean() if window.any() else np.nan)
        return np.array(means)

    def gauge_slopes(self, settle=HOLD_SETTLE):
        """What each gauge reads at rest per radian of its joint's angle.

        The slope of the least-squares line through the holds' mean
        readings of ``gauge[i]`` against their mean ``theta[i]``
        (`hold_means`): a lab's first look at a static reading that a level,
        free arm, whose links are straight at rest, cannot give
        (`tlfm.TLFMParameters` ``gauge_slope1``, ``gauge_slope2``).

        Parameters
        ----------
        settle : float, default `tlfm.recordings.SETTLE_AFTER`
            As `holds`.

        Returns
        -------
        tuple of float
            One per gauge [rad/rad]; NaN for a gauge the run lacks or whose
            holds are at fewer than two angles.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording
        >>> t = np.arange(0.0, 10.0, 0.5)
        >>> ref = np.where(t < 5, -0.4, 0.4)
        >>> rec = Recording(t, {"theta_ref[0]": ref, "theta[0]": ref,
        ...                     "gauge[0]": 1e-3 - 3e-3 * ref})
        >>> [round(s, 6) for s in rec.gauge_slopes()]
        [-0.003, nan]
        """
        slopes = []
        for i in (0, 1):
            if f"theta[{i}]" not in self._data or f"gauge[{i}]" not in self._data:
                slopes.append(float("nan"))
                continue
            # Both over the holds' samples from the gauge's switch-on.
            gauge = self.hold_means(f"gauge[{i}]", settle)
            angle = self.hold_means(f"theta[{i}]", settle, since=self.gauge_on[i])
            read = ~np.isnan(gauge)
            spread = angle[read] - angle[read].mean()
            if read.sum() < 2 or not spread.any():
                slopes.append(float("nan"))
                continue
            slopes.append(float(spread @ (gauge[read] - gauge[read].mean())
                                / (spread @ spread)))
        return tuple(slopes)

    def to_response(self):
        """The channels as a python-control time response (for plotting).

        Returns
        -------
        control.TimeResponseData
            Outputs the channels (labels `channels`), time `time`.

        Examples
        --------
        >>> import numpy as np
        >>> from tlfm.recordings import Recording
        >>> rec = Recording(np.arange(3.0), {"theta[0]": [0, 1, 2], "i_m[0]": [0, 0, 1]})
        >>> response = rec.to_response()
        >>> response.output_labels, response.outputs.shape
        (['theta[0]', 'i_m[0]'], (2, 3))
        """
        return ct.TimeResponseData(
            self._time, np.array(list(self._data.values())), issiso=False,
            output_labels=list(self._data), title=self._source or "recording",
            sysname="recording", plot_inputs=False)

    # ------------------------------------------------------------------
    def _meta(self):
        return {"format": FORMAT, "source": self._source, "notes": self._notes,
                "locked": list(self._locked),
                "units": {n: channel_unit(n) for n in ("time",) + self.channels}}

    def save(self, path):
        """Write the recording to ``path`` (``.npz`` or ``.csv``), atomically.

        The content goes to a temporary file in the same folder, which then
        replaces ``path`` (`os.replace`), so a reader never sees half a file.
        `tlfm.recordings.load` reads it back exactly.

        Parameters
        ----------
        path : str or os.PathLike
            Ending in ``.npz`` (compressed NumPy arrays) or ``.csv`` (text,
            the format's header, then one row per sample).

        Returns
        -------
        pathlib.Path
            The path written.

        Raises
        ------
        ValueError
            If the extension is neither ``.npz`` nor ``.csv``, or the folder
            does not exist.

        Examples
        --------
        >>> import numpy as np, tempfile, os
        >>> from tlfm.recordings import Recording, load
        >>> rec = Recording(np.arange(3.0) / 500, {"theta[0]": [0.0, 0.1, 0.2]})
        >>> with tempfile.TemporaryDirectory() as folder:
        ...     back = load(rec.save(os.path.join(folder, "run.csv")))
        >>> np.array_equal(back["theta[0]"], rec["theta[0]"])
        True
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".npz", ".csv"):
            raise ValueError(f"path must end in .npz or .csv, got {str(path)!r}")
        if not path.parent.is_dir():
            raise ValueError(f"path: the folder {str(path.parent)!r} does not exist")
        meta = json.dumps(self._meta(), ensure_ascii=True)
        if suffix == ".npz":
            arrays = {"time": self._time, **self._data,
                      "__meta__": np.array(meta)}

            def write(tmp):
                with open(tmp, "wb") as fh:
                    np.savez_compressed(fh, **arrays)
            atomic_write(path, write)
        else:
            columns = ("time",) + self.channels
            header = ",".join(f"{n} [{channel_unit(n)}]" for n in columns)
            table = np.column_stack([self._time] + list(self._data.values()))
            # repr of a Python float is the shortest string that reads back
            # to the same double: the CSV round trip is exact.
            rows = "\n".join(",".join(map(repr, row)) for row in table.tolist())
            write_text(path, f"# {FORMAT}\n# {meta}\n{header}\n{rows}\n")
        return path
