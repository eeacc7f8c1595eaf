"""Reading order of the example gallery.

sphinx-gallery sorts the examples of a gallery with a key it builds from the
examples' folder (``within_subsection_order``).  The gallery follows the
site: the open-loop arm (the model), the paper's closed loop and its
perturbations (the controller, the reproduction), the linear analysis, the
estimation and output feedback, and the comparison of controllers.  The
examples named in `READING_ORDER` come first, in that order; any other
example follows, by file name, so that a new example appears without an edit
here.
"""

__all__ = ["ExampleOrder", "READING_ORDER"]

READING_ORDER = (
    # The model.
    "plot_open_loop_pulse.py",
    "plot_energy_conservation.py",
    # The controller and the paper's scenario.
    "plot_paper_tracking.py",
    "plot_claims_table.py",
    "plot_interconnect_by_hand.py",
    "plot_disturbance_rejection.py",
    "plot_measurement_noise.py",
    # Analysis.
    "plot_mode_shapes.py",
    "plot_collocated_vs_tip.py",
    # Estimation.
    "plot_kalman_modes.py",
    "plot_output_feedback.py",
    # Comparison.
    "plot_controller_comparison.py",
    "plot_robustness.py",
)


class ExampleOrder:
    """Sort key: position in `READING_ORDER`, then file name.

    Parameters
    ----------
    src_dir : str
        The gallery's source folder (required by sphinx-gallery, unused).
    """

    def __init__(self, src_dir):
        self.src_dir = src_dir

    def __call__(self, filename):
        """The key of one example file name."""
        if filename in READING_ORDER:
            return (0, READING_ORDER.index(filename), filename)
        return (1, 0, filename)

    def __repr__(self):
        # sphinx-gallery shows the key in its configuration summary.
        return "ExampleOrder"
