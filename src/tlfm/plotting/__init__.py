"""Figures, one module per topic (all return matplotlib figures)."""

from .paper import plot_paper_figures

__all__ = ["plot_paper_figures"]
