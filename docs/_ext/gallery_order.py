"""Reading order of the example gallery.

sphinx-gallery sorts the examples of a gallery with a key it builds from the
examples' folder (``within_subsection_order``).  The gallery reads best from
the open-loop arm to the closed loop and its perturbations, so the examples
named in `READING_ORDER` come first, in that order; any other example follows,
by file name, so that a new example appears without an edit here.
"""

__all__ = ["ExampleOrder", "READING_ORDER"]

READING_ORDER = (
    "plot_open_loop_pulse.py",
    "plot_energy_conservation.py",
    "plot_paper_tracking.py",
    "plot_interconnect_by_hand.py",
    "plot_disturbance_rejection.py",
    "plot_measurement_noise.py",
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
