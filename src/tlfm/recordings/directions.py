r"""What a model lacks of a channel, by the direction of the moves.

A friction that differs between the directions, a steady load and a
friction level that is off all leave their mark in a drive's current, and
each a different one.  Read as the mean of the measured channel less the
simulated one:

* over the stage's moves up (target above origin), over its moves down,
  and over the run's holds (`Recording.holds`: from `SETTLE_AFTER` after
  any move of either stage, or the run's start, to the next move);
* a friction level too low in the model shows as a positive excess in the
  moves up and a negative one in the moves down (a move down draws negative
  current; more of it is a negative excess), and none in the holds;
* a steady torque missing from the model, or a friction that slides one
  way against more than the other, shows with the same sign in the moves
  both ways.

`excess_by_direction` returns the three means.  `tlfm.identify`'s fits can
start from them (``benchmarks/fit_rig_readings.py`` does, for the joints'
friction asymmetries ``coulomb_skew1``, ``coulomb_skew2``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .recording import Recording
from .replays import SETTLE_AFTER

__all__ = ["DirectionExcess", "excess_by_direction"]


class DirectionExcess(NamedTuple):
    """The mean excess of a measured channel over a simulated one.

    Parameters
    ----------
    up, down : float or None
        Over the channel's stage's moves up and its moves down (None if the
        run has no such move), in the channel's unit.
    holds : float or None
        Over the run's holds (`Recording.holds` with `SETTLE_AFTER`; None if
        the run never holds that long).

    Examples
    --------
    >>> from tlfm.recordings import DirectionExcess
    >>> DirectionExcess(up=0.017, down=0.001, holds=0.005).up
    0.017
    """

    up: float | None
    down: float | None
    holds: float | None


def excess_by_direction(measured, simulated, channel):
    r"""The mean of ``measured`` less ``simulated`` in a channel, by direction.

    Parameters
    ----------
    measured : Recording
        The run: its moves (`Recording.moves`) split it into the stage's
        moves up, its moves down and the holds.
    simulated : Recording
        The same run simulated, at the same times, the channel present: of a
        `tlfm.replay`, its ``.measured`` and ``.simulated`` (both timed from
        the run's first sample).
    channel : str
        The channel, ``"name[i]"`` with ``i`` the stage whose moves are read
        (``"i_m[0]"``: drive 1's current in joint 1's moves).

    Returns
    -------
    DirectionExcess
        The three means, in the channel's unit.

    Raises
    ------
    TypeError
        If ``measured`` or ``simulated`` is not a `Recording`.
    ValueError
        If the channel is missing from either, or the two recordings' times
        differ.

    Examples
    --------
    A model whose current lacks 20 mA in the moves up and nothing else:

    >>> import numpy as np
    >>> from tlfm.recordings import Recording, excess_by_direction
    >>> t = np.arange(0, 8, 0.01)
    >>> ref = 0.5 * np.clip(t - 1, 0, 1) - 0.5 * np.clip(t - 4, 0, 1)   # up, then down
    >>> sim = Recording(t, {"theta_ref[0]": ref, "i_m[0]": np.zeros_like(t)})
    >>> rig = Recording(t, {"theta_ref[0]": ref,
    ...                     "i_m[0]": np.where((t >= 1) & (t <= 2), 0.02, 0.0)})
    >>> e = excess_by_direction(rig, sim, "i_m[0]")
    >>> round(e.up, 12), e.down, e.holds
    (0.02, 0.0, 0.0)
    """
    for name, value in (("measured", measured), ("simulated", simulated)):
        if not isinstance(value, Recording):
            raise TypeError(f"{name} must be a Recording, got {type(value).__name__}")
    for name, value in (("measured", measured), ("simulated", simulated)):
        if channel not in value.channels:
            raise ValueError(f"channel {channel!r} is not in {name}; it has "
                             f"{', '.join(value.channels)}")
    stage = int(channel[channel.index("[") + 1:-1])    # every channel is name[i]
    t = measured.time
    if simulated.time.shape != t.shape or not np.array_equal(simulated.time, t):
        raise ValueError("simulated must have the measured recording's times "
                         f"({t.size} samples from {t[0]:g} s to {t[-1]:g} s)")
    excess = measured[channel] - simulated[channel]
    ways = {way: np.zeros(t.size, dtype=bool) for way in ("up", "down", "holds")}
    for move in measured.moves():
        if move.stage == stage:
            way = "up" if move.target > move.origin else "down"
            ways[way] |= (t >= move.start) & (t <= move.stop)
    # The run's holds as `Recording.holds` bounds them (and
    # `Recording.hold_means` samples them).
    for a, b in measured.holds(SETTLE_AFTER):
        ways["holds"] |= (t >= a) & (t < b)
    return DirectionExcess(**{k: float(excess[w].mean()) if w.any() else None
                              for k, w in ways.items()})

