"""
Shaping Quanser's set-point on the rig
======================================

Quanser moves the rig's hubs with a square wave of bounded rest-to-rest
moves.  Tracked as it is, each move asks drive 2 for more than it can give
and leaves link 1 ringing after the hubs stop; shaped for the arm's lowest
mode, the same moves stay within the drives and hardly ring.

Here the damped backstepping law runs on the rig as the rig runs it
(`tlfm.RigStudy`: 1 kHz, the rig's encoders and gauges through a Kalman
filter, current drives with Quanser's limits) on Quanser's reference
(``reference="quanser"``), once as it is and once with each move shaped by an
extra-insensitive shaper designed for link 1's first mode at the elbow angle
the move ends at (``shapers=(None, "ei")``): what ``tlfm compare --rig
quanser --reference quanser --shapers none ei`` does for every law.
"""

import matplotlib.pyplot as plt
import numpy as np
import tlfm
from tlfm.drives import drive_limits
from tlfm.metrics import signal
from tlfm.plotting import plot_drive_usage

law = "backstepping-damped"
study = tlfm.RigStudy(reference="quanser", shapers=(None, "ei"), controllers=(law,),
                      t_final=5.0)
runs = {shaper or "unshaped": study({"controller": law, "shaper": shaper})
        for shaper in study.shapers}
for name, run in runs.items():
    print(f"{name:>9}: hold error {np.degrees(run['hold_error']):.3f} deg, "
          f"link 1 ringing {run['ringing_1']:.2e} rad")
    print(f"{'':>11}within limits: {bool(run['within_limits'])}")
    print(f"{'':>11}{run['limits_exceeded']}")

# %%
# What the drives delivered: unshaped, drive 2 saturates during its move
# (its torque pinned at what 1.2 A gives) and link 1 bends beyond 2 degrees
# as stage 1 sets off; shaped, neither happens.  Both runs exceed the data
# sheet's load-shaft torque rows while the arm accelerates.
limits = drive_limits(study.params)
plot_drive_usage({name: run["response"] for name, run in runs.items()}, limits,
                 title="Damped backstepping on Quanser's reference")
plt.show()

# %%
# Link 1's tip deflection and the hub errors.  The shaper delays each move
# by the shaper's length (0.55 s at 1.8 Hz), so the shaped hubs lag the
# unshaped reference; their error is measured against the shaped reference
# the law tracks.
fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7))
for name, run in runs.items():
    r = run["response"]
    error = np.degrees(signal(r, "theta_d") - signal(r, "theta"))
    axes[0].plot(r.time, error[0], label=name)
    axes[1].plot(r.time, error[1], label=name)
    axes[2].plot(r.time, np.degrees(signal(r, "y_tip")[0]), label=name)
for ax, label in zip(axes, ("hub 1 error [deg]", "hub 2 error [deg]",
                            "link 1 tip deflection [deg]")):
    ax.set_ylabel(label)
axes[2].axhline(2.0, color="k", ls=":", lw=1)
axes[2].axhline(-2.0, color="k", ls=":", lw=1)
axes[0].legend(fontsize="small")
axes[-1].set_xlabel("time [s]")
fig.tight_layout()
plt.show()

# %%
# The checks, computed here from the runs' signals rather than from the
# study's metrics: the measured currents within Quanser's limits and the
# links within 2 degrees for the shaped run; and link 1's ringing while the
# reference rests (both joints' reference rates exactly zero), cut by more
# than 80 %.
i_max = np.array(study.i_max)[:, None]
shaped, unshaped = runs["ei"]["response"], runs["unshaped"]["response"]
assert np.all(np.abs(signal(shaped, "i_m")) <= i_max * (1 + 1e-12))
assert np.all(np.abs(signal(shaped, "y_tip")) <= np.radians(2.0))
assert np.any(np.abs(signal(unshaped, "i_m")) >= i_max * (1 - 1e-9))


def resting_ringing(response):
    resting = np.all(signal(response, "dtheta_d") == 0.0, axis=0)
    return float(np.sqrt(np.mean(signal(response, "y_tip")[0][resting] ** 2)))


cut = 1 - resting_ringing(shaped) / resting_ringing(unshaped)
print(f"ringing of link 1 at rest cut by {100 * cut:.0f} %")
assert cut > 0.8
assert runs["ei"]["hold_error"] < np.radians(0.5)
