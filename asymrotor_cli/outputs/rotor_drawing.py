"""The rotor drawn on a matplotlib axes: shaft outline, disks and bearings (used by the mode plots and the report).

Each field is drawn at the diameter of the round shaft of its larger second
moment, a station as a disk where its mass and polar inertia are those of a
thin disk wider than the shaft beside it, and each support as a triangle
under its station.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.patches import Rectangle  # noqa: E402

__all__ = [
    "DISK_FACTOR",
    "outline_diameters",
    "disk_diameters",
    "draw_rotor",
]

#: A station is drawn as a disk when the diameter of the thin disk of its mass
#: and polar inertia, sqrt(8 Jp / m), exceeds the shaft beside it by this factor.
DISK_FACTOR = 1.2


def outline_diameters(model: Any) -> np.ndarray:
    """Diameter drawn for each field: the round shaft of its larger second moment, shape (N-1,) [m]."""
    return np.array([(64.0 * max(f.second_moment_xi, f.second_moment_eta) / math.pi) ** 0.25 for f in model.fields])


def disk_diameters(model: Any) -> np.ndarray:
    """Diameter of the disk drawn at each station, 0 where none is drawn, shape (N,) [m].

    ``sqrt(8 Jp / m)``, the thin disk of the station's mass and polar
    inertia, where it is wider than :data:`DISK_FACTOR` times the shaft
    beside the station (a station of lumped shaft mass alone has about the
    shaft's own diameter).
    """
    shaft = outline_diameters(model)
    drawn = np.zeros(model.station_count)
    for i, station in enumerate(model.stations):
        if station.mass <= 0 or station.polar_inertia <= 0:
            continue
        beside = [shaft[j] for j in (i - 1, i) if 0 <= j < shaft.size]
        diameter = math.sqrt(8.0 * station.polar_inertia / station.mass)
        if beside and diameter > DISK_FACTOR * max(beside):
            drawn[i] = diameter
    return drawn


def draw_rotor(axes: Any, model: Any, *, labels: bool = False) -> None:
    """Draw the rotor on ``axes`` in metres (z along x, diameter along y).

    Parameters
    ----------
    axes : matplotlib.axes.Axes
        Where to draw; its limits are set to frame the rotor.
    model : RotorModel
        The rotor.
    labels : bool
        Name the supports and disks.
    """
    z = np.array([s.axial_position for s in model.stations])
    shaft = outline_diameters(model)
    if shaft.size:
        radius = np.append(shaft, shaft[-1]) / 2  # field i spans z[i]..z[i+1]
        axes.fill_between(z, -radius, radius, step="post", facecolor="0.82", edgecolor="0.4", lw=0.7)
    disks = disk_diameters(model)
    length = float(z[-1] - z[0]) if z.size > 1 else 1.0
    length = length or 1.0
    for i in np.flatnonzero(disks):
        width = 0.015 * length
        axes.add_patch(Rectangle((z[i] - width / 2, -disks[i] / 2), width, disks[i], facecolor="0.35",
                                 edgecolor="0.2", lw=0.6))
        if labels:
            axes.annotate(model.stations[i].name, (z[i], disks[i] / 2), textcoords="offset points", xytext=(0, 3),
                          ha="center", fontsize="x-small")
    tallest = max(float(shaft.max(initial=0.0)), float(disks.max(initial=0.0))) or 0.01 * length
    for support in model.supports:
        i = support.station_index
        below = -max(shaft[max(i - 1, 0)], shaft[min(i, shaft.size - 1)]) / 2 if shaft.size else 0.0
        axes.plot([z[i]], [below - 0.08 * tallest], marker="^", ms=9, color="tab:green", ls="none")
        if labels:
            axes.annotate(support.name, (z[i], below - 0.08 * tallest), textcoords="offset points", xytext=(0, -14),
                          ha="center", fontsize="x-small", color="tab:green")
    axes.set_xlim(z[0] - 0.02 * length, z[-1] + 0.02 * length)
    axes.set_ylim(-0.75 * tallest, 0.6 * tallest)
