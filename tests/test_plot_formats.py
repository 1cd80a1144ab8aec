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

#: (command arguments, plot files it writes, as name stems)
COMMANDS = [
    (["sweep", BONES, "--count", "11"], ["bones_hannam-real-part", "bones_hannam-campbell",
                                         "bones_hannam-log-decrement"]),
    (["modes", BONES, "--speed-rpm", "9000", "--count", "1"], ["bones_hannam-mode1-9000rpm"]),
    (["critical", BONES, "--undamped-only"], ["bones_hannam-critical-map"]),
]


def check_file(path: Path, fmt: str) -> None:
    data = path.read_bytes()
    if fmt == "svg":
        assert ElementTree.fromstring(data).tag.endswith("svg")
    elif fmt == "pdf":
        assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    else:
        assert data.startswith(b"\x89PNG\r\n\x1a\n")


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
@pytest.mark.parametrize("arguments, stems", COMMANDS, ids=[c[0][0] for c in COMMANDS])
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
