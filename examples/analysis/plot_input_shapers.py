"""
Input shapers and the frequency they are designed for
=====================================================

An input shaper convolves a reference with a few impulses timed so that the
vibration each one starts in a mode cancels the others', but only at the
frequency it was designed for.  This example asks how far off that frequency
each classic shaper still works on the rig.

How much vibration a shaper leaves when the arm's mode is elsewhere is its
*sensitivity curve*; the band of frequency error within which it leaves less
than 5 % is its *insensitivity*.

On the Quanser rig the lowest mode (link 1 bending, with the hubs held)
moves with the elbow angle, and the model that predicts it is itself
uncertain.  The four classic shapers are designed here for that mode from
the package's modal analysis (`tlfm.design_shaper`); which of them tolerate
both?
"""

import matplotlib.pyplot as plt
import numpy as np
import tlfm
from tlfm.plotting import plot_shaper_sensitivity
from tlfm.shapers import zv_shaper, zvd_shaper

rig = tlfm.TLFMParameters.quanser_2dsfl()
kinds = ("zv", "zvd", "ei", "two-hump-ei")
shapers = {kind: tlfm.design_shaper(rig, theta2=0.0, kind=kind) for kind in kinds}
omega, damping = shapers["ei"].modes[0]
print(f"link 1's first mode at the elbow angle 0: {omega / (2 * np.pi):.3f} Hz, "
      f"damping ratio {damping:.4f}")
for kind, shaper in shapers.items():
    print(f"{shaper.label:>12}: {len(shaper.times)} impulses over "
          f"{shaper.duration:.3f} s")

# %%
# Where the mode really is
# ------------------------
# The mode's frequency over the elbow's range, from the same modal analysis
# (`tlfm.ScheduledShaper` designs a shaper at each elbow angle with it), and
# on each unit's identified reading of the preset: the spread a shaper
# designed at the elbow angle 0 on the data sheet must tolerate.
schedule = tlfm.ScheduledShaper(rig, kind="ei")
elbow = np.linspace(-np.pi / 2, np.pi / 2, 37)
ratios = [schedule.frequency(theta2)[0] / omega for theta2 in elbow]
for unit in ("unit-2011", "unit-2026"):
    reading = tlfm.TLFMParameters.quanser_2dsfl(reading=unit)
    ratios.append(tlfm.design_shaper(reading, 0.0, kind="ei").modes[0][0] / omega)
spread = (min(ratios), max(ratios))
print(f"the mode lies within {spread[0]:.3f} to {spread[1]:.3f} times the design frequency")

# %%
# The sensitivity curves
# ----------------------
# `tlfm.shaper_sensitivity` evaluates the residual vibration against the
# ratio of the actual to the design frequency, and finds the band within
# 5 %.  The shaded band is the spread above.
curves = {kind: tlfm.shaper_sensitivity(shaper, np.linspace(0.6, 1.4, 801))
          for kind, shaper in shapers.items()}
fig = plot_shaper_sensitivity(
    {c.label: (c.frequency_ratio, c.vibration) for c in curves.values()},
    bands={c.label: (c.low, c.high) for c in curves.values()},
    title="Shapers of link 1's first mode on the rig")
ax = fig.axes[0]
ax.axvspan(*spread, color="0.85", zorder=0, label="where the mode lies")
ax.legend(loc="upper center", fontsize="small")
plt.show()

covered = {kind: c.low <= spread[0] and spread[1] <= c.high for kind, c in curves.items()}
for kind, c in curves.items():
    print(f"{c.label:>12}: within 5 % from {c.low:.3f} to {c.high:.3f}; "
          f"covers the spread: {covered[kind]}")

# %%
# The zero-vibration shapers cancel the mode exactly at the design
# frequency and lose that quickly: ZV leaves more than 5 % beyond about
# +-3 %.  The extra-insensitive shapers trade a residual of 5 % at the
# design frequency for a band of +-20 % (EI) and +-36 % (two-hump EI), at
# the price of a longer delay.  The textbook's closed forms for undamped
# modes, :math:`V = |\cos(\pi r/2)|` for ZV and its square for ZVD (Singer
# and Seering 1990), check the package's residual vibration:
r = np.linspace(0.5, 1.5, 101)
for shaper, closed_form in ((zv_shaper(omega), np.abs(np.cos(np.pi * r / 2))),
                            (zvd_shaper(omega), np.cos(np.pi * r / 2) ** 2)):
    vibration = tlfm.residual_vibration(shaper, r * omega)
    assert np.allclose(vibration, closed_form, rtol=0, atol=1e-12)
# Both extra-insensitive shapers tolerate the mode's whole spread; ZV does not.
assert covered["ei"] and covered["two-hump-ei"] and not covered["zv"]
assert curves["ei"].width > 0.39 and curves["two-hump-ei"].width > 0.7
