"""
A law on fewer modes than the arm
=================================

A law is designed on a few assumed modes per link; the real arm has
infinitely many.  Here the laws keep their 2 clamped-free modes per link
while the arm they drive has 4 clamped-mass modes, and the question is
whether they still track it or excite the modes they leave out (spillover).

`tlfm.modal_projection` says how a law reads the arm: the joints as they
are, and each link's deflection projected onto the law's own shapes by
least squares.  `tlfm.paper_scenario` with ``truth_modes`` and
``truth_shapes`` builds the arm on the truth and every law on the design
model, and the loops insert the projection between them.
"""

import matplotlib.pyplot as plt
import numpy as np
import tlfm
from scipy.integrate import simpson
from tlfm.metrics import signal
from tlfm.studies.comparison import ComparisonStudy

truth = tlfm.TLFMModel(n_modes=4, mode_shapes="clamped-mass")
design = tlfm.TLFMModel(n_modes=2, mode_shapes="clamped-free")
P = tlfm.modal_projection(truth, design)
print("link 1's modes as the law reads them (rows: the law's modes):")
print(P[2:4, 2:6].round(3))

# %%
# What the law sees of each mode
# ------------------------------
# Each of the arm's modes of link 1, and the part of it the law's two
# shapes can hold.  Link 1 carries hub 2 and link 2 at its tip, which the
# clamped-mass shapes include and the clamped-free ones do not, so no mode
# of the arm is one of the law's: the first three lie almost within the
# span of the law's two shapes, and the fourth, mostly outside it, is still
# read as a third of the law's first mode.
xi = np.linspace(0.0, 1.0, 2001)
arm_shapes, law_shapes = truth.mode_shapes[0](xi), design.mode_shapes[0](xi)
Q = P[2:4, 2:6]
fig, axes = plt.subplots(1, 4, sharey=True, figsize=(9, 2.8))
for k, ax in enumerate(axes):
    ax.plot(xi, arm_shapes[:, k], label="the arm's mode")
    ax.plot(xi, law_shapes @ Q[:, k], "--", label="as the law reads it")
    ax.set_title(f"mode {k + 1}")
    ax.set_xlabel(r"$\xi = x / L_1$")
axes[0].set_ylabel("shape")
axes[0].legend(fontsize="small")
fig.tight_layout()
plt.show()

# %%
# The projection is a least-squares fit in the design shapes' own inner
# product (for clamped-free shapes, the link's distributed mass): what is
# left of each mode is orthogonal to both of the law's shapes.  Checked
# here by Simpson's rule on 2001 points, not by the package's quadrature:
for k in range(4):
    residual = arm_shapes[:, k] - law_shapes @ Q[:, k]
    for j in range(2):
        inner = simpson(residual * law_shapes[:, j], x=xi)
        assert abs(inner) < 1e-8 * simpson(arm_shapes[:, k] ** 2, x=xi)

# %%
# The laws on the arm
# -------------------
# Damped backstepping and LQR, each designed on 2 clamped-free modes, on the
# paper's scenario (the comparison study's solver settings), on the arm of
# their own model and on the 4-mode clamped-mass arm.
runs = {}
for law in ("backstepping-damped", "lqr"):
    for modes, shapes in ((2, "clamped-free"), (4, "clamped-mass")):
        scenario = tlfm.paper_scenario(t_final=5.0, truth_modes=modes,
                                       truth_shapes=shapes)
        study = ComparisonStudy(scenario=scenario, controllers=(law,))
        runs[law, modes] = study.simulate(law)

fig, ax = plt.subplots(figsize=(7, 3.5))
for (law, modes), (response, diverged) in runs.items():
    error = np.abs(signal(response, "theta_d") - response.states[:2]).max(axis=0)
    label = f"{law}, arm of {modes} modes" + (" (diverged)" if diverged else "")
    ax.semilogy(response.time, np.maximum(error, 1e-9), label=label)
ax.set_xlabel("t [s]")
ax.set_ylabel("largest joint error [rad]")
ax.legend(fontsize="small")
fig.tight_layout()
plt.show()

# %%
# LQR's gains act on the modal coordinates it was designed for; on the
# 4-mode arm they feed the modes it leaves out, and within about a second
# link 1 bends beyond the model's range: spillover (Balas 1978).  Damped
# backstepping tracks the 4-mode arm as it tracks its own model.
def error_after(response, t0=3.0):
    """The largest joint error from t0 on (None if the run stopped before)."""
    late = response.time >= t0
    if not late.any():
        return None
    return np.abs(signal(response, "theta_d") - response.states[:2])[:, late].max()


for (law, modes), (response, diverged) in runs.items():
    error = error_after(response)
    tail = "-" if error is None else f"{error:.2e} rad after 3 s"
    print(f"{law:>20}, {modes} modes: diverged {diverged}, {tail}")


assert runs["lqr", 4][1] and not runs["lqr", 2][1]
assert not runs["backstepping-damped", 4][1]
assert (error_after(runs["backstepping-damped", 4][0])
        < 2 * error_after(runs["backstepping-damped", 2][0]))
