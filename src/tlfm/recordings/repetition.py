r"""How a channel repeats from one move to a like one.

A rig that runs the same move twice (Quanser's square waves run each move
once per period) answers twice.  What it does alike both times is what a
deterministic model can replay; what differs is noise, or a state the run
does not record.  `repeats` pairs every two *like* moves of a stage (the
same reference from the same origin to the same target) and reads, for a
channel, aligned at the moves' starts:

* the correlation of the two stretches (Pearson's, after removing each
  one's mean): 1 for a response that repeats exactly, near 0 for one whose
  phase is new each time (two independent noises of bandwidth :math:`B`
  over :math:`T` seconds score about :math:`\pm 1/\sqrt{2BT}`: 0.15 for
  the 25-50 Hz band over a 0.9 s move);
* the channel's peak in each, as recorded (the value of largest magnitude,
  with its sign), so that a peak's own spread from move to move is there to
  set beside a model's error.

Given a ``band``, the correlation is read of the channel band-passed there
(`tlfm.analysis.ringing.zero_phase`), so that a fast oscillation is judged
apart from the move's slow swing, which repeats anyway.

With ``pairs="opposite"`` it pairs instead each two *opposite* moves (one
from where the other ends to where it starts): a response odd in the move's
direction, as a linear loop's or a friction's is, scores -1 there, one
alike both ways +1, and one unrelated to the move near 0.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._validation import check_real
from ..analysis.ringing import zero_phase
from .recording import Move, Recording

__all__ = ["Repeat", "repeats", "LIKE_TOLERANCE"]

#: Two moves are alike if their origins and their targets agree within
#: this fraction of the step.
LIKE_TOLERANCE = 0.01

#: The fewest samples a stretch must hold to be compared.
_FEWEST = 16


class Repeat(NamedTuple):
    """Two like (or opposite) moves of a stage, and how alike a channel is through them.

    Parameters
    ----------
    first, second : Move
        The moves, in time order.
    correlation : float
        Pearson's correlation of the channel over the two stretches, aligned
        at the moves' starts (band-passed if `repeats` was given a band);
        NaN if either stretch is constant.
    peaks : pair of float
        The channel's value of largest magnitude in each stretch, as
        recorded (with its sign).

    Examples
    --------
    >>> from tlfm.recordings import Move, Repeat
    >>> a = Move(stage=0, start=5.0, stop=5.886, origin=-0.436, target=0.436)
    >>> b = Move(stage=0, start=15.0, stop=15.886, origin=-0.436, target=0.436)
    >>> r = Repeat(a, b, correlation=0.92, peaks=(0.601, 0.581))
    >>> round(abs(r.peaks[1] - r.peaks[0]) / abs(r.peaks[0]), 3)
    0.033
    """

    first: Move
    second: Move
    correlation: float
    peaks: tuple[float, float]


def _ends_match(a, b, origin, target):
    # Move a against b's stage and the ends (origin, target) given for it.
    step = abs(a.target - a.origin)
    return (a.stage == b.stage and step > 0
            and abs(a.origin - origin) <= LIKE_TOLERANCE * step
            and abs(a.target - target) <= LIKE_TOLERANCE * step)


def _alike(a, b):
    return _ends_match(a, b, b.origin, b.target)


def _opposite(a, b):
    return _ends_match(a, b, b.target, b.origin)


_PAIRS = {"like": _alike, "opposite": _opposite}


def _correlation(u, v):
    u, v = u - u.mean(), v - v.mean()
    norm = math.sqrt(float(np.dot(u, u)) * float(np.dot(v, v)))
    return float(np.dot(u, v)) / norm if norm > 0 else math.nan


def _peak(x):
    return float(x[int(np.argmax(np.abs(x)))])


def repeats(recording, channel, *, band=None, span=None, pairs="like"):
    """Each pair of like moves of a stage, and how alike a channel is through them.

    Parameters
    ----------
    recording : Recording
        A uniformly sampled run with references (`Recording.moves`).
    channel : str
        The channel to compare, one of ``recording.channels``.
    band : pair of float, optional
        Read the correlation of the channel band-passed to ``(low, high)``
        [Hz] (`tlfm.analysis.ringing.zero_phase`; ``low = 0``: low-passed);
        the whole channel if None.
    span : float, optional
        How long after each move's start to compare [s]; the shorter of the
        two moves if None.  A stretch is cut at the recording's end.
    pairs : {"like", "opposite"}, default "like"
        Which moves to pair: like ones, or opposite ones (the second from
        the first's target to its origin, within `LIKE_TOLERANCE`).

    Returns
    -------
    tuple of Repeat
        One per pair of like moves (same stage, origins and targets within
        `LIKE_TOLERANCE` of the step), or of opposite ones, in time order
        of the pairs' moves; empty if there is none.

    Raises
    ------
    TypeError
        If ``recording`` is not a `Recording`.
    ValueError
        If ``channel`` is not in the recording, the recording is not
        uniformly sampled, ``band`` is outside ``[0, Nyquist)``, ``span``
        is not positive or ``pairs`` is neither, or a pair's stretches hold
        fewer than 16 samples.

    Examples
    --------
    Quanser's 2011 run moves its first stage from -25 to +25 degrees twice,
    at 5 s and at 15 s: its hub follows alike both times, and so does the
    fast line (25-50 Hz) in its drive's current, whose peaks are 3 % apart:

    >>> import tlfm
    >>> from tlfm.recordings import repeats
    >>> rec = tlfm.recordings.quanser_2011_full_state()
    >>> hub, = [r for r in repeats(rec, "theta[0]") if r.first.stage == 0]
    >>> hub.first.start, hub.second.start, round(hub.correlation, 3)
    (5.0, 15.0, 1.0)
    >>> line, = [r for r in repeats(rec, "i_m[0]", band=(25, 50)) if r.first.stage == 0]
    >>> round(line.correlation, 2), [round(p, 3) for p in line.peaks]
    (0.93, [0.601, 0.581])

    Its moves back, from +25 to -25 degrees at 10 s, are opposite to those:
    the hub mirrors them, and the line comes back with its sign changed:

    >>> back = [r for r in repeats(rec, "theta[0]", pairs="opposite") if r.first.stage == 0]
    >>> [(r.first.start, r.second.start, round(r.correlation, 3)) for r in back]
    [(5.0, 10.0, -1.0), (10.0, 15.0, -1.0)]
    >>> [round(r.correlation, 2) for r in repeats(rec, "i_m[0]", band=(25, 50),
    ...                                           pairs="opposite") if r.first.stage == 0]
    [-0.78, -0.78]
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording must be a Recording, got "
                        f"{type(recording).__name__}")
    if channel not in recording:
        raise ValueError(f"channel {channel!r} is not in the recording; it has "
                         f"{', '.join(recording.channels)}")
    if not recording.uniform:
        raise ValueError("the recording must be uniformly sampled to align its moves")
    if span is not None:
        span = check_real("span", span)
        if not span > 0:
            raise ValueError(f"span must be positive, got {span!r}")
    if pairs not in _PAIRS:
        raise ValueError(f"pairs must be 'like' or 'opposite', got {pairs!r}")
    paired = _PAIRS[pairs]
    raw = recording[channel]
    read = raw if band is None else zero_phase(raw, recording.dt, band)
    time, dt = recording.time, recording.dt
    moves = recording.moves()
    found = []
    for i, a in enumerate(moves):
        for b in moves[i + 1:]:
            if not paired(a, b):
                continue
            length = span if span is not None else min(a.stop - a.start, b.stop - b.start)
            ka, kb = (int(np.searchsorted(time, m.start - dt / 2)) for m in (a, b))
            n = min(int(round(length / dt)) + 1, time.size - kb)
            if n < _FEWEST:
                raise ValueError(f"the moves at {a.start:g} s and {b.start:g} s leave "
                                 f"{n} samples to compare, fewer than {_FEWEST}")
            found.append(Repeat(a, b, _correlation(read[ka:ka + n], read[kb:kb + n]),
                                (_peak(raw[ka:ka + n]), _peak(raw[kb:kb + n]))))
    return tuple(found)
