"""Every plot's figure: made on the Agg canvas, and written as the bytes of a PNG, SVG or PDF file, the same bytes for the same figure.

Every plotting module hands its figure here.  No format carries a date or
the software's name (``metadata``), and SVG ids come from a fixed salt, so
that the same result gives byte-identical files.
"""

from __future__ import annotations

import io
from typing import Any

from asymrotor_cli.errors import OptionError
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

import matplotlib  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["FORMATS", "DPI", "new_figure", "figure_bytes"]

#: Resolution of every plot [dots per inch].
DPI = 120

#: The file formats a plot can be written in.
FORMATS = ("png", "svg", "pdf")
_METADATA = {
    "png": {"Software": None},
    "svg": {"Date": None, "Creator": None},
    "pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None},
}


def new_figure(size: tuple[float, float]) -> Figure:
    """A figure of ``size`` inches on the Agg canvas, constrained layout: no pyplot, no global state."""
    figure = Figure(figsize=size, dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def figure_bytes(figure: Any, fmt: str = "png") -> bytes:
    """The figure as a file of format ``fmt`` (``"png"``, ``"svg"`` or ``"pdf"``).

    Raises
    ------
    OptionError
        For another format.
    """
    if fmt not in FORMATS:
        raise OptionError(f"plot format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    buffer = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "asymrotor", "svg.fonttype": "path"}):
        figure.savefig(buffer, format=fmt, metadata=_METADATA[fmt])
    return buffer.getvalue()
