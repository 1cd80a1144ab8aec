"""Plot files: every plotting command writes PNG, SVG or PDF (``--format``), the same bytes for the same
result; the real-part plot clips no mode and marks the refined peak.

The SVG must parse as XML with an ``<svg>`` root, the PDF start with ``%PDF-``
and end with ``%%EOF``; two runs give byte-identical files (no date, no
software name, a fixed SVG id salt: outputs/figure_files.py).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from asymrotor_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
BONES = str(ROOT / "rotors" / "bones_hannam.yaml")
RPM = 30.0 / math.pi

#: (format, command arguments, plot files it writes, as name stems): each format and each kind of plot
#: module once (the format goes through one function, outputs/figure_files.py, for every plot)
COMMANDS = [
    ("svg", ["sweep", BONES, "--count", "11"], ["bones_hannam-real-part", "bones_hannam-campbell",
                                                "bones_hannam-log-decrement"]),
    ("pdf", ["sweep", BONES, "--count", "11"], ["bones_hannam-campbell"]),
    ("pdf", ["modes", BONES, "--speed-rpm", "9000", "--count", "1"], ["bones_hannam-mode1-9000rpm"]),
    ("svg", ["critical", BONES, "--undamped-only"], ["bones_hannam-critical-map"]),
]


def check_file(path: Path, fmt: str) -> None:
    data = path.read_bytes()
    if fmt == "svg":
        assert ElementTree.fromstring(data).tag.endswith("svg")
    elif fmt == "pdf":
        assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    else:
        assert data.startswith(b"\x89PNG\r\n\x1a\n")


@pytest.mark.parametrize("fmt, arguments, stems", COMMANDS, ids=[f"{c[1][0]}-{c[0]}" for c in COMMANDS])
def test_every_plot_in_the_format_asked_for_and_byte_identical(tmp_path, fmt, arguments, stems):
    runner = CliRunner()
    for run in ("a", "b"):
        done = runner.invoke(app, [*arguments, "--format", fmt, "--out", str(tmp_path / run)])
        assert done.exit_code == 0, done.stderr
    for stem in stems:
        first, second = tmp_path / "a" / f"{stem}.{fmt}", tmp_path / "b" / f"{stem}.{fmt}"
        check_file(first, fmt)
        assert first.read_bytes() == second.read_bytes(), stem
    assert not list((tmp_path / "a").glob("*.png"))


def test_the_real_part_plot_clips_no_mode_and_marks_the_refined_peak():
    """config3 over its range: every mode's real parts lie inside the y limits (symlog: linear near 0), and
    the peak marker is the threshold's refined peak (9481 rpm, 42.3 1/s: between grid speeds)."""
    from asymrotor_cli.analyses.speed_grids import default_speed_grid
    from asymrotor_cli.analyses.stability import threshold
    from asymrotor_cli.outputs.plots import real_part_figure
    from asymrotor_cli.rotorfile.loading import load_rotor

    model = load_rotor(ROOT / "rotors" / "config3.yaml")
    result = threshold(model, default_speed_grid(model))
    figure = real_part_figure(result.sweep, result.unstable_ranges, peak=(result.peak_speed, result.peak_real))
    axes = figure.axes[0]
    low, high = axes.get_ylim()
    reals = np.array([r.real_per_s for rs in result.sweep.root_sets for r in rs.roots])
    assert low < reals.min() and reals.max() < high
    assert axes.get_yscale() == "symlog"
    marker = axes.lines[result.sweep.mode_count + 1]
    assert marker.get_xdata()[0] == pytest.approx(result.peak_speed * RPM)
    assert marker.get_ydata()[0] == pytest.approx(result.peak_real)
    assert result.peak_speed * RPM not in result.sweep.speeds_rpm  # refined: not a grid speed


@pytest.mark.long  # a diameter scan, a parameter curve and a response: about 5 s
def test_the_scan_and_response_plots_draw_their_results():
    """The data behind the diameter, parameter and response plots: each curve is the result it plots."""
    from asymrotor_cli.analyses.response import forced_response, response_at
    from asymrotor_cli.analyses.scans import diameter_scan, parameter_threshold
    from asymrotor_cli.analyses.speed_grids import speed_grid
    from asymrotor_cli.model.rotor import Unbalance
    from asymrotor_cli.outputs import plots, response_plots
    from asymrotor_cli.rotorfile.document import read_rotor_document
    from asymrotor_cli.rotorfile.loading import load_rotor

    document = read_rotor_document(ROOT / "rotors" / "config1.yaml")
    scan = diameter_scan(document.data, document.path, None, np.array([0.048, 0.0572]),
                         speed_grid(8000 / RPM, 12000 / RPM, 5))
    peak_line = plots.diameter_peak_figure(scan).axes[0].lines[0]
    assert np.allclose(peak_line.get_xdata(), scan.diameters * 100) and np.allclose(peak_line.get_ydata(), scan.peak_reals)
    family = plots.diameter_family_figure(scan).axes[0].lines
    for line, point in zip(family, scan.points):
        assert np.nanmax(line.get_ydata()) == pytest.approx(point.threshold.peak_real, rel=1e-3)
    bones = read_rotor_document(ROOT / "rotors" / "bones_hannam.yaml")
    curve = parameter_threshold(bones.data, bones.path, "supports.dashpot.damping", 100.0, 500.0,
                                speed_grid(8000 / RPM, 10000 / RPM, 5), count=3)
    line = plots.parameter_figure(curve, "N*s/m", 1.0).axes[0].lines[0]
    assert np.allclose(line.get_xdata(), curve.values) and np.allclose(line.get_ydata(), curve.peak_reals)
    model = load_rotor(ROOT / "rotors" / "config4.yaml")
    centre = [s.name for s in model.stations].index("center")
    unbalance = (Unbalance(centre, 5e-5, 0.0),)
    response = forced_response(model, speed_grid(6000 / RPM, 9000 / RPM, 7), unbalances=unbalance, stations=(centre,))
    drawn = response_plots.amplitude_figure(response).axes[0].lines[0]
    assert np.allclose(drawn.get_ydata(), response.synchronous_amplitude[:, 0] * 1e6, equal_nan=True)
    twice = response_plots.twice_figure(response).axes[0].lines[0]
    assert np.allclose(twice.get_ydata(), response.twice_amplitude[:, 0] * 1e6, equal_nan=True)
    point = response_at(model, 7000 / RPM, unbalance)
    orbit = response_plots.orbit_figure(point, (centre,), ("center",)).axes[0].lines[0]
    radius = np.hypot(orbit.get_xdata(), orbit.get_ydata()) / 1e6  # um -> m
    sag, first, second = (abs(complex(v[centre])) for v in (point.sag, point.synchronous, point.twice))
    # x + i y = sag + r1 exp(i W t) + r2 exp(2 i W t): its distance from 0 stays within these bounds
    assert first - sag - second - 1e-12 <= radius.min() and radius.max() <= sag + first + second + 1e-12
    assert radius.max() - radius.min() > 0.5 * first
