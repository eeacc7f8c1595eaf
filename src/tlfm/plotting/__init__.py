"""Figures, one module per topic (all return matplotlib figures)."""

from .estimation import (plot_estimation_error, plot_modal_estimates,
                         plot_tracking_comparison)
from .paper import plot_paper_figures

__all__ = [
    "plot_estimation_error",
    "plot_modal_estimates",
    "plot_paper_figures",
    "plot_tracking_comparison",
]
