"""Figures (matplotlib), kept apart from computation."""

from .overlay import plot_overlay
from .synthesis import plot_contacts, plot_contour, plot_errors, plot_synthesis

__all__ = ["plot_contacts", "plot_contour", "plot_errors", "plot_synthesis", "plot_overlay",
           "save_figure"]


def save_figure(figure, path, *, dpi: int = 120) -> None:
    """Save a figure whole (temporary file, then rename); the format follows the suffix."""
    import os

    from ..io.atomic import atomic_path

    suffix = os.path.splitext(os.fspath(path))[1] or ".png"
    with atomic_path(path, suffix=suffix) as tmp:
        figure.savefig(tmp, dpi=dpi)
