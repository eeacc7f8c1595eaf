"""Figures, one module per topic (all return matplotlib figures)."""

from .comparison import (plot_comparison_overlay, plot_robustness_boxplots,
                         plot_robustness_sweep)
from .paper import plot_paper_figures

__all__ = ["plot_paper_figures", "plot_comparison_overlay",
           "plot_robustness_boxplots", "plot_robustness_sweep"]
