r"""Whether a reference can keep the rig within its limits, before a run.

Along a reference the *rigid arm* (the model with its links held straight,
:math:`q = (\theta_d, 0)`, :math:`\dot q = (\dot\theta_d, 0)`) needs the
joint torques of eq (3),

.. math::

    \tau = N_{\theta\theta}(\theta_d)\,\ddot\theta_d + h_\theta(\theta_d,
    \dot\theta_d) + B\,\dot\theta_d ,

the ones a law that tracked the reference exactly would command.  The same
motion loads the links: held in quasi-static balance (:math:`\ddot\delta =
\dot\delta = 0`, the inertial load met by the links' stiffness alone), the
modal rows of eq (3) give the *estimate*

.. math::

    \delta_{qs} = -K_\delta^{-1}\big(N_{\delta\theta}(\theta_d)\,
    \ddot\theta_d + h_\delta(\theta_d, \dot\theta_d) + D_{\delta\theta}
    \dot\theta_d\big), \qquad y_{tip,qs} = C\,(\theta_d, \delta_{qs}),

the tip deflection angles (eq 2) the links would show if they followed the
load without vibrating.  It leaves out the links' own vibration: a load
that steps (the corners of a trapezoidal move) makes an undamped mode
overshoot its static deflection by up to 100 %.  Every term is the model's
own (`tlfm.TLFMModel.mass_and_forces`, ``damping_matrix``,
``stiffness_matrix``, ``tip_deflection_matrix``).

`check_reference` compares, per joint, the peaks along the reference with
the limits that `tlfm.drives.limit_report` checks after a run
(`REFERENCE_CHECKS`, the same names): the reference's rate against the
drive's speed, the rigid-arm torque against what the drive delivers
(:math:`K_{tg} I_{max}`) and against the data sheet's torque limit
:math:`K_s \cdot 2^\circ`, and the quasi-static deflection against
:math:`2^\circ`.

Time scaling
------------
On the horizontal arm the stretched reference :math:`r(t/k)` needs, at
time :math:`k t`,

.. math:: \tau_k = \frac{P(t)}{k^2} + \frac{V(t)}{k}, \qquad
          P = N\ddot\theta_d + h, \quad V = B\dot\theta_d ,

because :math:`N` depends on the angles only and :math:`h` is quadratic in
the rates; the joint damping :math:`V` scales as :math:`1/k`, so the pure
:math:`1/k^2` holds only without it.  The deflection estimate splits alike,
and the rate scales as :math:`1/k`.  `scale_to_limits` solves
:math:`|P u^2 + V u| = L` (:math:`u = 1/k`) in closed form at every sample
and takes the first crossing from :math:`u = 0`: the smallest :math:`k \ge
1` for which this stretch and every slower one stay within the limits at
the samples.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .._tables import format_table
from .._validation import as_float_array, check_positive_pair
from ..drives import DriveLimits, drive_limits
from ..model import TLFMModel
from ..parameters import TLFMParameters
from ..references import TimeScaledTrajectory, as_trajectory

__all__ = ["REFERENCE_CHECKS", "ReferenceCheck", "check_reference",
           "reference_deflections", "reference_torques", "scale_to_limits"]

#: The checks of `check_reference`, named as in `tlfm.drives.LIMIT_CHECKS`:
#: name -> (attribute of `tlfm.drives.DriveLimits`, unit, what is compared with it).
REFERENCE_CHECKS = MappingProxyType({
    "speed": ("speed", "rad/s", "reference rate"),
    "saturation": ("torque_available", "N m", "rigid-arm torque vs what the "
                   "drive delivers"),
    "torque": ("torque", "N m", "rigid-arm torque vs Ks x 2 deg"),
    "deflection": ("deflection", "rad", "quasi-static tip deflection "
                   "(estimate)"),
})

#: Sample times when none are given: 10 s every 1 ms (the paper's run).
DEFAULT_TIMES = (0.0, 10.0, 10001)

#: Relative lengthening of the stretch `scale_to_limits` returns, so that
#: the stretched reference checks within its limits despite rounding.
SCALE_MARGIN = 1e-10

#: Width of the notes under `ReferenceCheck.table` [characters].
TABLE_WIDTH = 80


def _model(arm):
    if isinstance(arm, TLFMModel):
        return arm
    if isinstance(arm, TLFMParameters):
        return TLFMModel(arm)
    raise TypeError(f"arm must be TLFMParameters or a TLFMModel, got {arm!r}")


def _times(t, traj):
    if t is None:
        # A stretched reference is sampled over the same part of the
        # reference as the one it stretches: 0 to 10 k s.
        start, stop, n = DEFAULT_TIMES
        k = traj.k if isinstance(traj, TimeScaledTrajectory) else 1.0
        return np.linspace(start * k, stop * k, n)
    t = as_float_array("t", t)
    if t.ndim != 1 or t.size < 1:
        raise ValueError(f"t must be a 1-D array of sample times, got shape {t.shape}")
    return t


def _loads(reference, arm, t):
    """The reference (3, 2, n) and the rigid arm's loads at the samples:
    ``{check: (P, V)}``, each (2, n), the parts that scale as 1/k^2 and 1/k."""
    traj = as_trajectory(reference)
    model = _model(arm)
    t = _times(t, traj)
    ref = np.asarray(traj.evaluate(t), dtype=float)
    if not np.isfinite(ref).all():
        raise ValueError("the reference is not finite at every sample of t")
    theta, rate, accel = ref
    nq = model.nq
    x = np.zeros((t.size, 2 * nq))
    x[:, :2], x[:, nq:nq + 2] = theta.T, rate.T
    N, g = model.mass_and_forces(x)
    # Generalised force of the rigid motion (q'' = (theta_d'', 0)), and its
    # viscous part D q' (joint damping, and any coupling into the modes).
    force = np.einsum("njk,kn->nj", N[:, :, :2], accel) + g
    viscous = rate.T @ model.damping_matrix()[:, :2].T
    inertial = force - viscous
    stiffness = model.stiffness_matrix()[2:, 2:]
    tips = model.tip_deflection_matrix[:, 2:]

    def tip(load):
        return tips @ -np.linalg.solve(stiffness, load[:, 2:].T)

    torque = (inertial[:, :2].T, viscous[:, :2].T)
    return model, t, ref, {
        "speed": (np.zeros_like(rate), rate), "saturation": torque,
        "torque": torque, "deflection": (tip(inertial), tip(viscous))}


def reference_torques(reference, arm, t=None):
    r"""The rigid-arm joint torques along a reference [N m].

    :math:`\tau = N_{\theta\theta}\ddot\theta_d + h_\theta + B\dot\theta_d`
    at :math:`q = (\theta_d, 0)` (module documentation): what a law that
    tracked the reference exactly would command.

    Parameters
    ----------
    reference : Trajectory or TrajectoryBlock
        E.g. what `tlfm.continuous_sigmoid` returns.
    arm : TLFMParameters or TLFMModel
        The arm (a model of 2 modes per link if parameters).
    t : array_like, optional
        Sample times [s]; 0 to 10 s every 1 ms if None
        (0 to 10 k s for a `tlfm.time_scaled` reference).

    Returns
    -------
    ndarray, shape (2, len(t))

    Raises
    ------
    TypeError
        If ``reference`` or ``arm`` is of the wrong type.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.analysis import reference_torques
    >>> tau = reference_torques(tlfm.paper_trajectory(), tlfm.TLFMParameters(), [0.0])
    >>> tau[:, 0].round(3)       # the paper's reference starts at 1 rad/s
    array([3.812, 0.692])
    """
    _, _, _, loads = _loads(reference, arm, t)
    P, V = loads["torque"]
    return P + V


def reference_deflections(reference, arm, t=None):
    r"""The quasi-static tip deflection angles along a reference [rad] (an estimate).

    :math:`y_{tip,qs}` of the module documentation: each link's deflection
    if it met the rigid motion's inertial load with its stiffness alone,
    without vibrating.

    Parameters
    ----------
    reference : Trajectory or TrajectoryBlock
        The reference.
    arm : TLFMParameters or TLFMModel
        The arm (a model of 2 modes per link if parameters).
    t : array_like, optional
        Sample times [s]; 0 to 10 s every 1 ms if None
        (0 to 10 k s for a `tlfm.time_scaled` reference).

    Returns
    -------
    ndarray, shape (2, len(t))

    Raises
    ------
    TypeError
        If ``reference`` or ``arm`` is of the wrong type.

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> from tlfm.analysis import reference_deflections
    >>> y = reference_deflections(tlfm.continuous_sigmoid(),
    ...                           tlfm.TLFMParameters.quanser_2dsfl())
    >>> np.degrees(np.abs(y).max(axis=1)).round(2)     # within 2 deg
    array([1.38, 0.56])
    """
    _, _, _, loads = _loads(reference, arm, t)
    P, V = loads["deflection"]
    return P + V


def _first_crossing(P, V, L):
    """Smallest u > 0 with |P u^2 + V u| = L at any sample (inf if none)."""
    first = np.full(P.shape, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for c in (L, -L):
            # P u^2 + V u - c = 0; the stable pair of roots q / P, -c / q.
            disc = V * V + 4.0 * P * c
            q = -0.5 * (V + np.copysign(np.sqrt(np.where(disc >= 0, disc, 0.0)), V))
            for u in (q / P, -c / q):
                ok = (disc >= 0) & np.isfinite(u) & (u > 0)
                first = np.where(ok, np.minimum(first, u), first)
    return float(first.min()) if first.size else math.inf


def _limits(limits, model):
    if limits is None:
        return drive_limits(model.params)
    if isinstance(limits, DriveLimits):
        return limits
    return check_positive_pair("limits", limits)


def _scale(loads, limits, checks):
    u = math.inf
    for check in checks:
        P, V = loads[check]
        bound = (limits if not isinstance(limits, DriveLimits)
                 else getattr(limits, REFERENCE_CHECKS[check][0]))
        for joint in range(2):
            u = min(u, _first_crossing(P[joint], V[joint], bound[joint]))
    # The crossing is exact in real arithmetic; the stretched reference's
    # peak, evaluated again, can land an ulp above the limit.  A stretch
    # longer by SCALE_MARGIN (a thousand times any rounding of the loads,
    # a millionth of a microsecond per second of motion) keeps it within.
    return max(1.0, (1.0 + SCALE_MARGIN) / u)


def scale_to_limits(reference, arm, limits=None, t=None, *, checks=None):
    r"""The smallest time stretch :math:`k \ge 1` that keeps a reference within limits.

    With `tlfm.drives.DriveLimits`, :math:`r(t/k)` keeps, at every sample, the checks
    of `REFERENCE_CHECKS` within their limits (the rate, the rigid-arm
    torque against both torque limits, the quasi-static deflection); with a
    pair of torques, the rigid-arm torque within them.  The joint damping
    is kept exactly (:math:`\tau_k = P/k^2 + V/k`, module documentation);
    :math:`k` is found in closed form, and every slower stretch stays within
    too.  The peaks are taken at the samples ``t`` (mapped to :math:`k t`
    by the stretch): between samples they can exceed the limit by the
    change of the signal over half a sample spacing.

    Parameters
    ----------
    reference : Trajectory or TrajectoryBlock
        The reference to stretch (`tlfm.time_scaled`).
    arm : TLFMParameters or TLFMModel
        The arm.
    limits : DriveLimits or array_like of 2 floats, optional
        `tlfm.drive_limits` of the arm (current drives) if None; or the
        torque limit of each joint [N m], > 0.
    t : array_like, optional
        Sample times of the reference [s]; 0 to 10 s every 1 ms if None
        (0 to 10 k s for a `tlfm.time_scaled` reference).
    checks : sequence of str, optional
        With `DriveLimits`, the checks to meet (all of `REFERENCE_CHECKS`
        if None).

    Returns
    -------
    float
        :math:`k`; 1 if the reference is within the limits already.

    Raises
    ------
    TypeError
        If ``reference`` or ``arm`` is of the wrong type.
    ValueError
        If a torque limit is not positive, or ``checks`` names an unknown
        check or comes with torque limits.

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> from tlfm.analysis import reference_torques, scale_to_limits
    >>> arm = tlfm.TLFMParameters.quanser_2dsfl().replace(Beq1=0.0, Beq2=0.0)
    >>> ref = tlfm.paper_trajectory()
    >>> k = scale_to_limits(ref, arm, [0.1, 0.01])   # no joint damping: 1/k^2
    >>> t = np.linspace(0.0, 10.0, 10001)
    >>> peak = abs(reference_torques(ref, arm, t)).max(axis=1)
    >>> bool(np.isclose(k, np.sqrt(max(peak / [0.1, 0.01]))))
    True
    >>> slow = tlfm.time_scaled(ref, k)              # its samples are k t
    >>> abs(reference_torques(slow, arm, k * t)).max(axis=1).round(6)
    array([0.1     , 0.006685])
    """
    model = _model(arm)
    limits = _limits(limits, model)
    if checks is None:
        checks = tuple(REFERENCE_CHECKS) if isinstance(limits, DriveLimits) else ("torque",)
    elif not isinstance(limits, DriveLimits):
        raise ValueError("checks is only for DriveLimits; torque limits check the torque")
    checks = tuple(checks)
    unknown = [c for c in checks if c not in REFERENCE_CHECKS]
    if unknown or not checks:
        raise ValueError(f"checks must name some of {list(REFERENCE_CHECKS)}, "
                         f"got {list(checks)!r}")
    _, _, _, loads = _loads(reference, model, t)
    return _scale(loads, limits, checks)


@dataclass(frozen=True)
class ReferenceCheck:
    """Whether a reference keeps the rig within its limits: the peaks, per joint.

    Create it with `check_reference`.

    Parameters
    ----------
    limits : DriveLimits
        The limits checked.
    peaks : dict
        ``{(check, joint): float}``, the largest magnitude along the
        reference of each quantity of `REFERENCE_CHECKS`, joints 0 and 1.
    times : dict
        ``{(check, joint): float}``, when each peak occurs [s].
    scale : float
        The stretch :math:`k \\ge 1` that brings every check within
        (`scale_to_limits`); 1 if within already.
    t_span : tuple of float
        First and last sample time [s].
    resolution : float
        Half the largest sample spacing [s].
    initial_rate : ndarray, shape (2,)
        The reference's rate at the first sample [rad/s]: an arm at rest
        starts behind a reference that does not start at rest, a transient
        that this check, which assumes exact tracking, does not see.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.analysis import check_reference
    >>> check = check_reference(tlfm.paper_trajectory(),
    ...                         tlfm.TLFMParameters.quanser_2dsfl())
    >>> check.within, check.exceeded
    (False, (('torque', 0), ('torque', 1)))
    >>> round(check.scale, 3), check.initial_rate.round(3)
    (2.965, array([1.013, 0.477]))
    """

    limits: DriveLimits
    peaks: dict
    times: dict
    scale: float
    t_span: tuple
    resolution: float
    initial_rate: np.ndarray

    def limit(self, check, joint):
        """The limit of one check of one joint.

        Parameters
        ----------
        check : str
            One of `REFERENCE_CHECKS`.
        joint : {0, 1}
            The joint.

        Returns
        -------
        float
        """
        return float(getattr(self.limits, REFERENCE_CHECKS[check][0])[joint])

    @property
    def exceeded(self):
        """The ``(check, joint)`` whose peak is above its limit (tuple)."""
        return tuple(key for key, peak in self.peaks.items()
                     if peak > self.limit(*key))

    @property
    def within(self):
        """Whether every peak is within its limit (bool)."""
        return not self.exceeded

    def table(self):
        """The check as a text table, one row per check and joint.

        Returns
        -------
        str
        """
        header = ("check", "joint", "limit", "unit", "peak", "at [s]",
                  "peak/limit", "within")
        rows = []
        for (check, joint), peak in self.peaks.items():
            limit = self.limit(check, joint)
            rows.append((check, joint + 1, f"{limit:.4g}", REFERENCE_CHECKS[check][1],
                         f"{peak:.4g}", f"{self.times[check, joint]:.4g}",
                         f"{peak / limit:.3g}", "yes" if peak <= limit else "NO"))
        notes = [
            "rigid-arm torque: N(theta_d) ddtheta_d + h(theta_d, dtheta_d) + "
            "B dtheta_d with straight links;",
            "deflection: quasi-static estimate -K^-1 (inertial load of the modes), "
            "without the links' vibration, which a load step (a trapezoidal "
            "reference) can double;",
            f"peaks at the samples of {self.t_span[0]:.4g} to "
            f"{self.t_span[1]:.4g} s, spacing up to {2 * self.resolution:.2g} s;",
            f"stretch in time by k = {self.scale:.4g} to stay within: "
            "tlfm.time_scaled"]
        if np.any(self.initial_rate != 0):
            rates = ", ".join(f"{r:.4g}" for r in self.initial_rate)
            notes[-1] += ";"
            notes.append(f"the reference starts at dtheta_d = ({rates}) rad/s: an "
                         "arm at rest starts behind it, a transient not checked here")
        # One parenthesis of notes, in lines a terminal shows whole.
        text = textwrap.wrap("(" + " ".join(notes) + ")", width=TABLE_WIDTH,
                             break_long_words=False, break_on_hyphens=False,
                             subsequent_indent=" ")
        return "\n".join(format_table(header, rows) + text)


def check_reference(reference, arm, limits=None, t=None):
    r"""Whether a reference can keep the rig within its limits, before a run.

    Per joint, the peak along the reference of (`REFERENCE_CHECKS`): the
    rate against the drive's speed limit, the rigid-arm torque against what
    the drive delivers (:math:`K_{tg} I_{max}`) and against the data
    sheet's :math:`K_s \cdot 2^\circ`, and the quasi-static deflection
    estimate against :math:`2^\circ` (module documentation).  These are
    the quantities `tlfm.drives.limit_report` checks after a run, taken as
    if the law tracked the reference exactly with straight links.

    Parameters
    ----------
    reference : Trajectory or TrajectoryBlock
        E.g. what `tlfm.continuous_sigmoid` returns.
    arm : TLFMParameters or TLFMModel
        The arm.
    limits : DriveLimits, optional
        `tlfm.drive_limits` of the arm (current drives) if None.
    t : array_like, optional
        Sample times [s]; 0 to 10 s every 1 ms if None
        (0 to 10 k s for a `tlfm.time_scaled` reference).

    Returns
    -------
    ReferenceCheck

    Raises
    ------
    TypeError
        If an argument is of the wrong type.

    See Also
    --------
    scale_to_limits : The stretch that brings a reference within.
    tlfm.drives.limit_report : The same limits, checked on a run.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.analysis import check_reference
    >>> rig = tlfm.TLFMParameters.quanser_2dsfl()
    >>> check = check_reference(tlfm.continuous_sigmoid(), rig)
    >>> print(check.table())                          # doctest: +ELLIPSIS
    check       joint  limit    unit   peak      at [s]  peak/limit  within
    ----------  -----  -------  -----  --------  ------  ----------  ------
    speed       1      2.353    rad/s  1.97      5.443   0.837       yes
    speed       2      24.14    rad/s  1.32      7.764   0.0547      yes
    saturation  1      8.389    N m    8.917     5.442   1.06        NO
    saturation  2      1.044    N m    2.031     7.764   1.95        NO
    torque      1      1.395    N m    8.917     5.442   6.39        NO
    torque      2      0.2394   N m    2.031     7.764   8.48        NO
    deflection  1      0.03491  rad    0.02415   5.443   0.692       yes
    deflection  2      0.03491  rad    0.009855  5.443   0.282       yes
    (rigid-arm torque: ...
     s; stretch in time by k = 8.297 to stay within: tlfm.time_scaled)

    Quanser's own reference needs more torque than the rig's drives
    deliver on this preset: its joint damping alone, ``Beq1`` = 4 N m s/rad
    at the peak rate of 1.97 rad/s, is 7.9 N m.  Without it the reference is
    within every limit:

    >>> check_reference(tlfm.continuous_sigmoid(), rig.replace(Beq1=0.0, Beq2=0.0)).within
    True
    """
    model = _model(arm)
    limits = drive_limits(model.params) if limits is None else limits
    if not isinstance(limits, DriveLimits):
        raise TypeError(f"limits must be DriveLimits (from tlfm.drive_limits), "
                        f"got {limits!r}")
    _, t, ref, loads = _loads(reference, model, t)
    peaks, times = {}, {}
    for check in REFERENCE_CHECKS:
        P, V = loads[check]
        magnitude = np.abs(P + V)
        for joint in range(2):
            k = int(np.argmax(magnitude[joint]))
            peaks[check, joint] = float(magnitude[joint, k])
            times[check, joint] = float(t[k])
    spacing = float(np.diff(t).max()) if t.size > 1 else 0.0
    return ReferenceCheck(limits, peaks, times, _scale(loads, limits, REFERENCE_CHECKS),
                          (float(t[0]), float(t[-1])), 0.5 * spacing, ref[1, :, 0].copy())
