"""
A reference the rig can follow
==============================

Before a run on the real arm, ask whether the reference can stay within the
rig's limits at all: a law that tracks it exactly needs at least the torque
the rigid arm needs along it.  If it cannot, run it slower.

`tlfm.check_reference` computes that torque,
the rate and a quasi-static estimate of the links' deflection along the
reference, against the limits `tlfm.limit_report` checks after a run;
`tlfm.scale_to_limits` finds how much slower the reference must run, and
`tlfm.time_scaled` runs it that much slower.
"""

import matplotlib.pyplot as plt
import numpy as np
import tlfm
from tlfm.analysis import reference_torques
from tlfm.drives import drive_limits

rig = tlfm.TLFMParameters.quanser_2dsfl()
paper = tlfm.paper_trajectory()
check = tlfm.check_reference(paper, rig)
print(check.table())

# %%
# The paper's reference asks for 2.7 and 2.9 times the load-shaft torques of
# the data sheet (the torques that bend each link by 2 degrees).  Stretched
# in time by the factor the check reports, it asks for no more than them:
k = tlfm.scale_to_limits(paper, rig)
slow = tlfm.time_scaled(paper, k)
print(f"stretch: k = {k:.3f}")
print(tlfm.check_reference(slow, rig).table())

# %%
# The torques along both, against each joint's load-shaft limit; the
# stretched reference is drawn against the original's time :math:`t/k`.
limits = drive_limits(rig)
t = np.linspace(0.0, 10.0, 2001)
fast, stretched = reference_torques(paper, rig, t), reference_torques(slow, rig, k * t)
fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
for joint, ax in enumerate(axes):
    ax.plot(t, fast[joint], label="paper's reference")
    ax.plot(t, stretched[joint], label=f"{k:.2f} times slower")
    for sign in (1, -1):
        ax.axhline(sign * limits.torque[joint], color="k", ls=":", lw=1)
    ax.set_ylabel(f"rigid-arm torque {joint + 1} [N m]")
axes[0].legend(fontsize="small")
axes[-1].set_xlabel("time of the paper's reference, t/k [s]")
fig.suptitle("What the reference asks of the joints")
fig.tight_layout()
plt.show()

# %%
# Why a stretch works: on a horizontal arm the rigid-arm torque is
# :math:`N(\theta_d)\ddot\theta_d + h(\theta_d, \dot\theta_d) +
# B\dot\theta_d`.  Slowing by :math:`k` keeps the path, divides the rates by
# :math:`k` and the accelerations by :math:`k^2`; the inertial and the
# Coriolis terms scale by :math:`1/k^2`, the joint damping by :math:`1/k`.
# Without joint damping every torque is exactly :math:`1/k^2` of the
# original's, a check independent of how the package splits the torque:
undamped = rig.replace(Beq1=0.0, Beq2=0.0)
ratio = reference_torques(slow, undamped, k * t) / reference_torques(paper, undamped, t)
finite = np.abs(reference_torques(paper, undamped, t)) > 1e-6
assert np.allclose(ratio[finite], 1 / k**2, rtol=1e-9)
# With the damping, the stretched reference keeps within every limit.
assert tlfm.check_reference(slow, rig).within and not check.within
