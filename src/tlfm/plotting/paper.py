"""The paper's Figures 2-6 (filled in by the reproduction)."""

__all__ = ["plot_paper_figures"]


def plot_paper_figures(runs):
    """Placeholder replaced by the reproduction code."""
    raise NotImplementedError
