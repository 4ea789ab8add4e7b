"""What every figure writer shares: matplotlib on the Agg backend, and one way to write a figure."""
from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["pyplot", "save_figure", "DPI"]

#: Resolution of every PNG servotraj writes.
DPI = 110


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (imported on first use: planning never pays for it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: Path, dpi: int = DPI, **savefig_kwargs: Any) -> Path:
    """Lay out, write and close ``fig``; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi, **savefig_kwargs)
    plt.close(fig)
    return Path(path)
