"""Signal names of DESIGN.md, python-control's ``name[i]`` convention."""

from __future__ import annotations

__all__ = ["indexed", "state_names", "JOINT_SIGNALS", "REFERENCE_SIGNALS"]


def indexed(base, count):
    """``['base[0]', ..., 'base[count-1]']``."""
    return [f"{base}[{i}]" for i in range(count)]


def state_names(n_modes, suffix=""):
    """Plant state names: theta, delta, dtheta, ddelta (each with ``suffix``)."""
    return (indexed("theta" + suffix, 2) + indexed("delta" + suffix, 2 * n_modes)
            + indexed("dtheta" + suffix, 2) + indexed("ddelta" + suffix,
                                                      2 * n_modes))


#: The reference a trajectory outputs and a tracking controller reads.
REFERENCE_SIGNALS = (indexed("theta_d", 2) + indexed("dtheta_d", 2)
                     + indexed("ddtheta_d", 2))

#: Two-element joint signals.
JOINT_SIGNALS = ("tau", "tau_d", "y_tip", "p_tip", "theta_d", "dtheta_d",
                 "ddtheta_d", "e1", "e2")
