"""Writing matplotlib figures: one place for the file side of every picture mantra draws."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def save_figure(fig: Any, path: str | Path, dpi: int = 110, **savefig: Any) -> Path:
    """Write ``fig`` to ``path`` (parent folders created), close it, return the path.

    ``savefig`` goes to :meth:`matplotlib.figure.Figure.savefig` (e.g.
    ``bbox_inches="tight"``); layout (``tight_layout``) is the caller's."""
    import matplotlib.pyplot as plt

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=dpi, **savefig)
    plt.close(fig)
    return p
