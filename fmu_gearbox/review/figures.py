"""What every review and sweep picture shares: the Agg backend, one style, units written the way
the CLI prints them, legends beside the data, PNG output (to a file or as bytes for the report)."""

from __future__ import annotations

import io
from pathlib import Path

from ..outputs import output_file

DPI = 120
# one colour per planet (colour-blind safe, Okabe-Ito), the same in every figure
PLANET_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
KIND_COLOURS = {"rotational": "#0072B2", "translational": "#D55E00", "planet": "#009E73", "mixed": "#777777",
                # the 3-D model's kinds take their planar counterparts' colours (modal.KIND_3D)
                "rotational-axial": "#0072B2", "translational-tilting": "#D55E00"}
# display unit and factor per logged unit: TE and displacements in um as `review summary` prints them
DISPLAY = {"m": ("µm", 1e6), "1": ("–", 1.0), "": ("–", 1.0), "N.m": ("N·m", 1.0), "rad/s2": ("rad/s²", 1.0),
           "m/s2": ("m/s²", 1.0)}


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
                         "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": DPI})
    return plt


def display_unit(unit: str) -> tuple[str, float]:
    """(unit as shown, factor from the logged SI value)."""
    return DISPLAY.get(unit or "", (unit or "–", 1.0))


def axis_label(quantity: str, unit: str) -> str:
    shown, _ = display_unit(unit)
    return f"{quantity} [{shown}]"


def legend_outside(ax, extra=(), **kw):
    """The legend to the right of the axes, never on the data (returned; None without entries).
    ``extra``: legend-only handles (artists not on the axes) after the axes' own entries."""
    handles, labels = ax.get_legend_handles_labels()
    handles, labels = handles + list(extra), labels + [h.get_label() for h in extra]
    if handles:
        return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                         frameon=False, **kw)
    return None


def save(fig, png: str | Path | None, what: str = "--png"):
    """Write the figure to ``png`` (returns the path) or, with None, return the PNG bytes."""
    plt = pyplot()
    if png is None:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight")
        plt.close(fig)
        return buf.getvalue()
    path = output_file(png, what, (".png",))
    fig.savefig(path, dpi=DPI, format="png", bbox_inches="tight")
    plt.close(fig)
    return path
