r"""The arm over one sample of a digital loop: RK4 substeps, compiled or not.

`ArmStepper` is what the sampled loops (`tlfm.loops.sampled`,
`tlfm.loops.rig`) call between two samples: the continuous arm under a
held torque (or a current drive's torque relaxing to its command), with a
disturbance block evaluated at the stage times, integrated by
`tlfm.sampling.rk4`, and the joints' friction (Coulomb and breakaway)
applied exactly, as an impulse after each step (`tlfm.sampling.coulomb_projection`).  It runs
the compiled kernel (`tlfm.loops.bridge.arm_kernel`) when the core is
enabled, the same arithmetic on numpy otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _compiled
from ..sampling import coulomb_projection, rk4
from .bridge import arm_kernel

__all__ = ["ArmStepper"]


class ArmStepper:
    """One sample of the arm of a plant, for a loop's parameters.

    Parameters
    ----------
    plant : TLFMPlant
        The arm (``model_for(params)`` gives the model of a simulation).
    disturbance : control.NonlinearIOSystem or None
        A `tlfm.disturbance` block acting on the continuous arm; None when
        the held torque includes the disturbance.
    h : float
        The RK4 step [s].
    substeps : int
        RK4 steps per sample.
    drive : JointDrives, optional
        Drives whose delivered torque follows the joint rates (the back-EMF,
        `tlfm.drives.JointDrives.deliver`); the held input is then the drive
        command followed by ``tau_d``, and the sample runs on the numpy
        path.

    Examples
    --------
    >>> import numpy as np, tlfm
    >>> from tlfm.loops.stepping import ArmStepper
    >>> arm = tlfm.plant()
    >>> step = ArmStepper(arm, None, 1.25e-4, 8)
    >>> x = step(0.0, np.zeros(12), np.array([0.1, 0.0]), arm.params)
    >>> bool(x[6] > 0)                    # joint 1 accelerated
    True
    """

    def __init__(self, plant, disturbance, h, substeps, drive=None):
        self.plant, self.h, self.substeps, self.drive = plant, h, substeps, drive
        self._force = None if disturbance is None else disturbance.signal.at
        self._signal = None if disturbance is None else disturbance.signal
        self._kernel = (None, None)
        self._nq = plant.model.nq

    def compiled_kernel(self, model):
        """The compiled arm of ``model`` (built once per model), or None.

        Parameters
        ----------
        model : TLFMModel
            The arm of a simulation (``plant.model_for(params)``).

        Returns
        -------
        tlfm._compiled.sampled.ArmKernel or None
            None when the compiled core is disabled, the disturbance has no
            kernel, or the drives' torque follows the joint rates.
        """
        if not _compiled.enabled() or self.drive is not None:
            return None
        last, kernel = self._kernel
        if model is not last:
            kernel = arm_kernel(model, self._signal)
            self._kernel = (model, kernel)
        return kernel

    def __call__(self, t, x, torque, params, start=None, lag=None):
        """The arm's state one sample after ``(t, x)``.

        Parameters
        ----------
        t : float
            The sample's time [s].
        x : ndarray, shape (2 nq,)
            The arm's state there.
        torque : ndarray, shape (2,)
            The joint torque held over the sample [N m] (with the
            disturbance inputs when there is no disturbance block), or the
            torque a drive relaxes to.
        params : mapping
            The simulation's parameters (for the plant's model).
        start, lag : ndarray, shape (2,), optional
            The drive's torque at ``t`` and its time constants [s] (0: the
            torque is ``torque`` at once).

        Returns
        -------
        ndarray, shape (2 nq,)

        Raises
        ------
        numpy.linalg.LinAlgError
            If a mass matrix is not positive definite (a diverged state).
        """
        model = self.plant.model_for(params)
        if _compiled.enabled() and self.drive is None:
            kernel = self.compiled_kernel(model)
            if kernel is not None:
                return kernel(t, x, torque, self.h, self.substeps, start, lag)
        return self._numpy_step(model, t, x, torque, start, lag)

    def _numpy_step(self, model, t, x, torque, start, lag):
        nq, h, force = self._nq, self.h, self._force
        smooth = model.frictionless()
        relaxing = lag is not None and any(v > 0.0 for v in lag)
        if relaxing:
            start = np.asarray(start, dtype=float)
            decay = [(lambda s: 0.0) if v <= 0.0 else
                     (lambda s, v=v: math.exp(-(s - t) / v)) for v in lag]

        deliver = None if self.drive is None else self.drive.deliver

        def rhs(s, xs, held, arm):
            tau = held
            if deliver is not None:
                tau = deliver(held[:2], xs[nq:nq + 2])[0] + held[2:]
            elif relaxing:
                tau = held + (start - held) * np.array([decay[0](s), decay[1](s)])
            if force is not None:
                tau = tau + force(s)
            return np.concatenate((xs[nq:], arm.accelerations(xs, tau)))

        after = None
        if model is not smooth:
            def after(xs, before):
                return coulomb_projection(model, xs, h, before)
        return rk4(rhs, t, x, np.asarray(torque, dtype=float), smooth, h,
                   self.substeps, after_step=after)
