r"""The paper's simulation scenario, eqs (25)-(27), and stopping diverging runs.

`PaperScenario` holds the setup of the paper's Section 4 (Table 2, the
trajectory of eq 25, the initial state of eq 26, the gains of eq 27) and
builds its closed loop (`tlfm.loops.closed_loop`), which its ``simulate``
(the `tlfm.scenarios.Scenario` protocol) runs through `tlfm.loops.simulate_loop`.
`divergence_event` (defined in `tlfm.loops.events`) stops an integration
once the arm leaves the model's range, instead of letting an adaptive solver
follow a blow-up for minutes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._integrate import SOLVERS, StepBudgetExceeded
from .._validation import check_choice, check_positive_int, check_real, check_square_spd
from ..arm import plant as make_plant
from ..controllers import backstepping_controller
from ..controllers.base import nominal_model
from ..loops import FusedClosedLoop, closed_loop, divergence_event, simulate_loop
from ..model import TLFMModel
from ..modes import MODE_SHAPE_KINDS
from ..parameters import TLFMParameters
from ..projection import modal_projection
from ..analysis.shaping import ScheduledShaper
from ..references import continuous_sigmoid
from ..shapers import SHAPER_KINDS, shaped_trajectory
from ..trajectories import paper_trajectory, trajectory_system
from .base import RunDiverged, attach_progress

__all__ = ["paper_scenario", "PaperScenario", "divergence_event",
           "StepBudgetExceeded", "DIVERGENCE_TIP_ANGLE", "PAPER_Q0", "REFERENCES"]

#: The references a scenario can track: the paper's eq (25) from its
#: initial state (26), or Quanser's continuous sigmoid
#: (`tlfm.continuous_sigmoid`, its experiment's set-point) from rest at the
#: straight arm.
REFERENCES = ("paper", "quanser")


#: A tip deflection angle w(L)/L [rad] beyond which a simulation is stopped
#: as diverged: ten times the largest the paper scenario produces (0.045
#: rad), far outside the small-deflection range of the assumed-modes model.
DIVERGENCE_TIP_ANGLE = 0.5


# ----------------------------------------------------------------------
# The paper's scenario, eqs (25)-(27)
# ----------------------------------------------------------------------
#: q(0) of eq (26): theta1, theta2, delta11, delta12, delta21, delta22.
PAPER_Q0 = (0.01, 0.01, 0.0, 1e-4, 0.0, 1e-4)


@dataclass(frozen=True)
class PaperScenario:
    r"""The simulation of Section 4: eqs (25)-(27) with Table 2.

    Parameters
    ----------
    params : TLFMParameters, optional
        The arm; `TLFMParameters.paper` (0.145 kg payload) if None.
    c1, c2 : array_like, default diag(2, 40)
        Backstepping gains of eq (27).
    t_final : float, default 10
        Horizon [s].  The paper does not state it; its figures settle well
        before 10 s.
    n_modes : int, default 2
        Modes per link (the paper's 2).
    mode_shapes : {"clamped-free", "clamped-mass"}, default "clamped-free"
        Assumed-mode basis of the plant and of the controller's model.
    reference : {"paper", "quanser"}, default "paper"
        What the arm tracks (`REFERENCES`): eq (25) from eq (26), or
        Quanser's set-point from rest at its start.
    shaper : {"zv", "zvd", "ei", "two-hump-ei"}, optional
        With ``reference="quanser"``: each move of the set-point shaped for
        the arm's lowest mode at the elbow angle it ends at
        (`tlfm.analysis.ScheduledShaper` on ``params``, the joints clamped,
        the moves cut at the times every joint rests).
    truth_modes : int, optional
        Modes per link of the arm the laws run on (the truth), when it
        differs from the design model's ``n_modes``; None: ``n_modes``.
    truth_shapes : {"clamped-free", "clamped-mass"}, optional
        The truth's assumed-mode basis; None: ``mode_shapes``.  Laws and
        filters stay on the design model (``n_modes``, ``mode_shapes``)
        and read the truth through `tlfm.modal_projection`.

    Attributes
    ----------
    initial_state : ndarray
        Plant (truth) state at t = 0: q(0) of eq (26), zero velocities (the
        reference's start at rest with ``reference="quanser"``).
    trajectory : control.NonlinearIOSystem
        `paper_trajectory`, eq (25), or the (shaped) set-point.

    Raises
    ------
    TypeError, ValueError
        If a field has the wrong type or value (gains not symmetric positive
        definite, ``t_final`` not positive, ...).

    Examples
    --------
    >>> import tlfm
    >>> s = tlfm.paper_scenario()
    >>> s.initial_state[:6]
    array([0.01  , 0.01  , 0.    , 0.0001, 0.    , 0.0001])
    """

    params: TLFMParameters = None
    c1: object = (2.0, 40.0)
    c2: object = (2.0, 40.0)
    t_final: float = 10.0
    n_modes: int = 2
    mode_shapes: str = "clamped-free"
    reference: str = "paper"
    shaper: str = None
    truth_modes: int = None
    truth_shapes: str = None

    def __post_init__(self):
        params = TLFMParameters.paper() if self.params is None else self.params
        if not isinstance(params, TLFMParameters):
            raise TypeError(f"params must be TLFMParameters, got {params!r}")
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "c1", check_square_spd("c1", self.c1, 2))
        object.__setattr__(self, "c2", check_square_spd("c2", self.c2, 2))
        object.__setattr__(self, "t_final",
                           check_real("t_final", self.t_final, positive=True))
        object.__setattr__(self, "n_modes",
                           check_positive_int("n_modes", self.n_modes))
        check_choice("mode_shapes", self.mode_shapes, MODE_SHAPE_KINDS)
        if self.truth_modes is not None:
            object.__setattr__(self, "truth_modes",
                               check_positive_int("truth_modes", self.truth_modes))
        if self.truth_shapes is not None:
            check_choice("truth_shapes", self.truth_shapes, MODE_SHAPE_KINDS)
        check_choice("reference", self.reference, REFERENCES)
        if self.shaper is not None:
            check_choice("shaper", self.shaper, SHAPER_KINDS)
            if self.reference != "quanser":
                raise ValueError(f"shaper={self.shaper!r} shapes rest-to-rest moves: it "
                                 f"needs reference='quanser', not {self.reference!r}")

    @property
    def initial_state(self):
        """Plant state at t = 0: q(0) of eq (26), zero velocities.

        The modal entries of eq (26) are read as the coordinates of modes 1
        and 2 of each link in metres (higher modes start at zero; with one
        mode per link the second-mode entries are dropped).  A new array of
        shape (2 nq,) at each access.
        """
        n = self.n_modes
        x0 = np.zeros(2 * (2 + 2 * n))
        if self.reference != "paper":
            x0[:2] = self.trajectory.trajectory.evaluate(0.0)[0]
        else:
            x0[:2] = PAPER_Q0[:2]
            for link in range(2):
                paper_modes = PAPER_Q0[2 + 2 * link: 4 + 2 * link]
                k = min(n, 2)
                x0[2 + link * n: 2 + link * n + k] = paper_modes[:k]
        if not self.has_truth:
            return x0
        # Eq (26)'s deflection, in the design model's modes, read in the
        # truth's (the same projection, the other way).
        return modal_projection(self.design_model(), self.truth_model()) @ x0

    @property
    def has_truth(self):
        """Whether the arm (truth) has another basis than the design model."""
        return ((self.truth_modes not in (None, self.n_modes))
                or (self.truth_shapes not in (None, self.mode_shapes)))

    def design_model(self, params=None):
        """The model the laws and filters are built on.

        Parameters
        ----------
        params : TLFMParameters, optional
            The scenario's ``params`` if None.

        Returns
        -------
        TLFMModel
            ``n_modes`` per link in the ``mode_shapes`` basis.
        """
        return TLFMModel(self.params if params is None else params,
                         n_modes=self.n_modes, mode_shapes=self.mode_shapes)

    def truth_model(self, params=None):
        """The model of the arm the laws run on (`plant`'s).

        Parameters
        ----------
        params : TLFMParameters, optional
            The true arm's parameters (the nominal ``params`` if None).

        Returns
        -------
        TLFMModel
            ``truth_modes`` per link in the ``truth_shapes`` basis (each
            the design's when None): `design_model` unless the scenario
            sets them.
        """
        n_modes, mode_shapes = self._truth_basis()
        return TLFMModel(self.params if params is None else params,
                         n_modes=n_modes, mode_shapes=mode_shapes)

    def _truth_basis(self):
        # The truth's modes per link and basis: the design's unless set.
        return (self.n_modes if self.truth_modes is None else self.truth_modes,
                self.mode_shapes if self.truth_shapes is None else self.truth_shapes)

    def loop_design_model(self, controller):
        """The ``design_model=`` a loop needs for ``controller`` (or None).

        A law with a nominal model says its basis itself; one without (LQR,
        PD), built on this scenario's design model, is told it when the arm
        has another basis.

        Parameters
        ----------
        controller : control.InputOutputSystem
            The loop's controller.

        Returns
        -------
        TLFMModel or None
            `design_model` for a law without a model on an arm with
            another basis, else None.

        Examples
        --------
        >>> import tlfm
        >>> s = tlfm.paper_scenario(truth_modes=4, truth_shapes="clamped-mass")
        >>> s.loop_design_model(tlfm.lqr_controller())
        TLFMModel(n_modes=2, mode_shapes='clamped-free')
        >>> print(s.loop_design_model(s.controller()))     # its law says it
        None
        """
        if not self.has_truth:
            return None
        if nominal_model(controller) is not None:
            return None
        return self.design_model()

    @property
    def trajectory(self):
        """The reference: a new trajectory block at each access.

        `paper_trajectory` (eq 25), or `tlfm.continuous_sigmoid` with
        Quanser's defaults, shaped if ``shaper`` is set.
        """
        if self.reference == "paper":
            return paper_trajectory()
        wave = continuous_sigmoid()
        if self.shaper is None:
            return wave
        reference = wave.trajectory
        # Each move shaped apart, for the elbow angle it ends at: cut where
        # every joint rests, a quarter of the gap before each move after the
        # first (a move starts with a jump of acceleration, so not at it;
        # ShapedTrajectory checks the rest).
        starts = reference.move_starts(self.t_final)
        breaks = [b - 0.25 * (b - a) for a, b in zip(starts[:-1], starts[1:])]
        schedule = ScheduledShaper(self.params, kind=self.shaper, modes=(0,))
        return trajectory_system(shaped_trajectory(reference, schedule=schedule,
                                                   breaks=breaks))

    def replace(self, **changes):
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            New values of fields, by name; checked as at construction.

        Returns
        -------
        PaperScenario
        """
        return dataclasses.replace(self, **changes)

    def plant(self, params=None):
        """The plant of this scenario (``params`` overrides the arm).

        Parameters
        ----------
        params : TLFMParameters, optional
            The arm; the scenario's ``params`` if None.

        Returns
        -------
        TLFMPlant
            On `truth_model` (the scenario's ``n_modes`` and
            ``mode_shapes`` unless ``truth_modes``, ``truth_shapes`` say
            otherwise).
        """
        n_modes, mode_shapes = self._truth_basis()
        return make_plant(self.params if params is None else params,
                          n_modes=n_modes, mode_shapes=mode_shapes)

    def controller(self):
        """The backstepping controller on the nominal arm, gains of eq (27).

        Returns
        -------
        control.NonlinearIOSystem
        """
        return backstepping_controller(self.params, self.c1, self.c2,
                                       n_modes=self.n_modes,
                                       mode_shapes=self.mode_shapes)

    def closed_loop(self, plant_params=None, disturbance=None, noise=None,
                    fused=None, controller=None):
        """The closed loop: plant (true arm), controller (nominal), trajectory.

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            The true arm, if it differs from the nominal ``params``.
        disturbance, noise : control.InputOutputSystem, optional
            A `disturbance` block driving ``tau_d[i]`` and a
            `measurement_noise` block, see `closed_loop`.
        fused : bool, optional
            See `closed_loop`.
        controller : control.InputOutputSystem, optional
            A tracking controller (built on the nominal arm, e.g.
            `tlfm.lqr_controller`); `controller` (the paper's law with the
            scenario's gains) if None.

        Returns
        -------
        control.NonlinearIOSystem
        """
        controller = self.controller() if controller is None else controller
        return closed_loop(self.plant(plant_params), controller,
                           self.trajectory, disturbance=disturbance,
                           noise=noise, fused=fused,
                           design_model=self.loop_design_model(controller))

    def time_points(self, step=1e-3):
        """Output times from 0 to ``t_final`` every ``step`` seconds.

        Parameters
        ----------
        step : float, default 1e-3
            Spacing [s]; ``t_final / step`` is rounded to a whole number of
            intervals, so the spacing is exactly ``step`` when ``t_final``
            is a multiple of it.

        Returns
        -------
        ndarray
            From 0 to ``t_final`` inclusive.

        Raises
        ------
        TypeError, ValueError
            If ``step`` is not a positive real number, or leaves fewer than
            two intervals.
        """
        step = check_real("step", step, positive=True)
        intervals = int(round(self.t_final / step))
        if intervals < 2:
            raise ValueError(f"step must be at most t_final / 2 = "
                             f"{self.t_final / 2:g} s, got {step!r}")
        return np.linspace(0.0, self.t_final, intervals + 1)

    def simulate(self, plant_params=None, *, controller=None, disturbance=None,
                 progress=None, fused=None, noise=None, rtol=1e-8, atol=1e-10,
                 method="RK45", step=1e-3, divergence_angle=DIVERGENCE_TIP_ANGLE,
                 max_steps=None):
        """Simulate the scenario (the `tlfm.scenarios.Scenario` protocol).

        The loop is integrated by `tlfm.loops.simulate_loop` (the compiled
        integrators where every block has a kernel, else a
        `scipy.integrate` solver on the loop's own right-hand side, or
        `control.input_output_response` for a loop that is not fused),
        with `divergence_event` as its stop.

        Parameters
        ----------
        plant_params : TLFMParameters, optional
            True arm (the controller keeps the nominal ``params``).
        controller : control.InputOutputSystem, optional
            See `closed_loop`; the paper's law if None.  A law that does
            not cancel the arm's stiff joint mode needs a stiff solver
            (``method="LSODA"``).
        disturbance : control.InputOutputSystem, optional
            A `disturbance` block driving ``tau_d[i]``, see `closed_loop`.
        progress : callable, optional
            ``progress(fraction)`` with the simulated fraction of
            ``t_final`` (fused loops only), and 1 at the end.
        fused : bool, optional
            See `closed_loop`.
        noise : control.InputOutputSystem, optional
            A `measurement_noise` block, see `closed_loop`.
        rtol, atol : float, default 1e-8, 1e-10
            Solver tolerances.
        method : str, default "RK45"
            `scipy.integrate.solve_ivp` method.
        step : float, default 1e-3
            Output sampling [s].
        divergence_angle : float or None, default `DIVERGENCE_TIP_ANGLE`
            Stop, and raise `RunDiverged`, once a tip deflection angle
            exceeds it [rad] or a joint error exceeds pi: the arm has left
            the small-deflection model, and an adaptive solver would
            otherwise follow the blow-up for minutes.  None integrates on
            regardless.
        max_steps : int or None, default None
            Step budget of the run: an integration that needs more solver
            steps fails (`StepBudgetExceeded`).  None: no budget.

        Returns
        -------
        control.TimeResponseData
            At `time_points`, from `initial_state` (any other state of the
            loop starts at zero); outputs as in `closed_loop`.

        Raises
        ------
        TypeError, ValueError
            If a tolerance, ``step``, ``divergence_angle`` or ``max_steps``
            is not a positive number, or ``method`` is not a solver.
        RunDiverged
            If the loop diverges (the time and the criterion are included;
            the response up to there is its ``response``).
        RuntimeError
            If the integration fails (the solver's message is included).
        """
        check_real("rtol", rtol, positive=True)
        check_real("atol", atol, positive=True)
        check_choice("method", method, tuple(SOLVERS))
        if divergence_angle is not None:
            divergence_angle = check_real("divergence_angle", divergence_angle,
                                          positive=True)
        if max_steps is not None:
            max_steps = check_positive_int("max_steps", max_steps)
        T = self.time_points(step)
        loop = self.closed_loop(plant_params, disturbance, noise, fused, controller)
        attach_progress(loop, progress, self.t_final)
        x0 = np.zeros(loop.nstates)
        x0[:self.initial_state.size] = self.initial_state
        plant = loop.plant if isinstance(loop, FusedClosedLoop) else self.plant(plant_params)
        event = divergence_event(plant, self.trajectory, divergence_angle, max_steps)
        try:
            response = simulate_loop(loop, T, x0, method, event, rtol=rtol, atol=atol)
        except (RuntimeError, np.linalg.LinAlgError, FloatingPointError) as exc:
            # RuntimeError: the solver gave up; the others: the state left
            # the model's range (a diverging loop), detected in the model.
            raise RuntimeError(f"paper scenario integration failed: {exc}") from exc
        if response.time[-1] < T[-1]:
            raise RunDiverged(
                f"paper scenario integration failed: the loop diverged after "
                f"t = {response.time[-1]:.4g} s (a tip deflection angle above "
                f"{divergence_angle:g} rad or a joint error above pi)", response)
        if progress is not None:
            progress(1.0)
        return response


def paper_scenario(**kwargs):
    """The paper's scenario (eqs 25-27, Table 2); see `PaperScenario`.

    Parameters
    ----------
    **kwargs
        Fields of `PaperScenario` to change (``params``, ``c1``, ``c2``,
        ``t_final``, ``n_modes``, ``mode_shapes``, ``truth_modes``,
        ``truth_shapes``, ...).

    Returns
    -------
    PaperScenario

    Raises
    ------
    TypeError, ValueError
        If a field is unknown or has the wrong type or value.

    See Also
    --------
    closed_loop : The loop it builds.
    paper_output_feedback : The same scenario in sampled-data output feedback.
    tlfm.studies.reproduce_paper : The paper's runs and the check of its claims.

    Examples
    --------
    >>> import tlfm
    >>> from tlfm.metrics import signal
    >>> s = tlfm.paper_scenario(t_final=0.5)
    >>> s.t_final, s.c2.diagonal().tolist()
    (0.5, [2.0, 40.0])
    >>> r = s.simulate(step=0.01)
    >>> r.states.shape
    (12, 51)
    >>> e1 = signal(r, "e1")[:, -1]       # joint 2 (gain 40) has converged
    >>> bool(abs(e1[1]) < 1e-8)
    True
    """
    return PaperScenario(**kwargs)
