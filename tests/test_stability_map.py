"""Stability maps (``asymrotor map``, :mod:`asymrotor_cli.analyses.stability_map`).

Proved here, and against what:

* on the Bones and Hannam rotor (dashpot damping against the stiffer plane's
  second moment) the boundary the map draws is the closed-form threshold
  damping ``c* = sqrt(m) (sqrt(k2) - sqrt(k1))`` (equivalently the paper's
  eq. A-1, tests/test_analyses.py), to 1e-3 (measured 5e-5);
* paths given together on one axis move together: both halves of a split
  shaft moved at once give the one-section rotor's map, one half alone does
  not;
* the results do not depend on the number of worker processes;
* the command's table and plot hold the map's numbers.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from builders import assert_refused
from typer.testing import CliRunner

from asymrotor_cli.analyses.stability_map import stability_map
from asymrotor_cli.cli import app
from asymrotor_cli.errors import OptionError
from asymrotor_cli.rotorfile.document import read_rotor_document

ROOT = Path(__file__).resolve().parents[1]
ROTOR = ROOT / "rotors" / "bones_hannam.yaml"
LBF_S_PER_IN = 4.4482216152605 / 0.0254
IN4 = 0.0254**4
DAMPING = "supports.dashpot.damping"
MOMENT = "sections.shaft.shape.second_moment_eta"


def threshold_damping(second_moment_eta: float) -> float:
    """Closed-form threshold damping [N s/m] of rotors/bones_hannam.yaml with I_eta = ``second_moment_eta``.

    The disk's stiffness in each principal plane is the shaft's 48 E I / L^3 in series with the two
    bearings (2 kb); c* = sqrt(m) (sqrt(k2) - sqrt(k1)) (S = 0 in the rotating-frame equations).
    """
    modulus = 30e6 * 6894.757293168
    span = 20 * 0.0254
    bearings = 2 * 2.0e4 * 4.4482216152605 / 0.0254
    mass = 0.0129530 * 4.4482216152605 / 0.0254

    def stiffness(moment: float) -> float:
        return 1.0 / (1.0 / bearings + span**3 / (48 * modulus * moment))

    return math.sqrt(mass) * (math.sqrt(stiffness(second_moment_eta)) - math.sqrt(stiffness(0.0739063 * IN4)))


@pytest.fixture(scope="module")
def document():
    return read_rotor_document(ROTOR)


def test_the_boundary_is_the_closed_form_threshold_damping(document):
    """Dashpot 0.5 to 2.5 lbf s/in (5 values) against I_eta 0.09 to 0.12 in^4 (3 values): each row crosses
    zero once, at c*(I_eta) to 1e-3; the points left of it are unstable, those right of it stable."""
    result = stability_map(document.data, document.path, [DAMPING], (0.5 * LBF_S_PER_IN, 2.5 * LBF_S_PER_IN),
                           [MOMENT], (0.09 * IN4, 0.12 * IN4), x_count=5, y_count=3)
    crossings = result.row_crossings()
    assert len(crossings) == 3
    for (damping, moment), y in zip(crossings, result.y_values):
        assert moment == y
        assert damping == pytest.approx(threshold_damping(moment), rel=1e-3)
        row = list(result.y_values).index(y)
        for x, stable in zip(result.x_values, result.stable[row]):
            assert stable is bool(x > damping), (x, damping, stable)
    assert result.complete and np.all(np.isfinite(result.least_log_decrements))


@pytest.mark.long  # three maps: about 4 s
def test_paths_on_one_axis_move_together(tmp_path):
    """The shaft split into two sections: moving both halves' I_eta together gives the one-section rotor's
    map (the same model) to 1e-9; moving one half only gives another map."""
    text = ROTOR.read_text()
    split = text.replace(
        "  - name: shaft\n    from: bearing_left\n    to: bearing_right\n",
        "  - name: left\n    from: bearing_left\n    to: disk\n",
    )
    section = split[split.index("  - name: left"):split.index("supports:")]
    split = split.replace(section, section + section.replace("name: left", "name: right")
                          .replace("from: bearing_left", "from: disk").replace("to: disk", "to: bearing_right"))
    path = tmp_path / "split.yaml"
    path.write_text(split)
    split_document = read_rotor_document(path)
    whole_document = read_rotor_document(ROTOR)
    x_range, y_range = (1.0 * LBF_S_PER_IN, 2.0 * LBF_S_PER_IN), (0.10 * IN4, 0.11 * IN4)
    whole = stability_map(whole_document.data, whole_document.path, [DAMPING], x_range, [MOMENT], y_range,
                          x_count=2, y_count=2)
    together = stability_map(split_document.data, split_document.path, [DAMPING], x_range,
                             ["sections.left.shape.second_moment_eta", "sections.right.shape.second_moment_eta"],
                             y_range, x_count=2, y_count=2)
    alone = stability_map(split_document.data, split_document.path, [DAMPING], x_range,
                          ["sections.left.shape.second_moment_eta"], y_range, x_count=2, y_count=2)
    assert np.allclose(together.peak_reals, whole.peak_reals, rtol=1e-9, atol=1e-9)
    assert not np.allclose(alone.peak_reals, whole.peak_reals, rtol=1e-3)


@pytest.mark.long  # two maps, one in worker processes: about 4 s
def test_workers_do_not_change_the_map(document):
    args = (document.data, document.path, [DAMPING], (0.8 * LBF_S_PER_IN, 1.6 * LBF_S_PER_IN), [MOMENT],
            (0.09 * IN4, 0.11 * IN4))
    one = stability_map(*args, x_count=3, y_count=3, workers=1)
    two = stability_map(*args, x_count=3, y_count=3, workers=2)
    assert np.array_equal(one.peak_reals, two.peak_reals)
    assert np.array_equal(one.least_log_decrements, two.least_log_decrements, equal_nan=True)


def test_refusals(document):
    with pytest.raises(OptionError, match="both axes"):
        stability_map(document.data, document.path, [DAMPING], (1.0, 2.0), [DAMPING], (1.0, 2.0))
    with pytest.raises(OptionError, match="at least 2"):
        stability_map(document.data, document.path, [DAMPING], (1.0, 2.0), [MOMENT], (1e-8, 2e-8), x_count=1)


def test_map_command_writes_the_map(tmp_path):
    """``asymrotor map`` on the same plane: the CSV rows (x fastest) are the API's values in the units given,
    the plotted mesh holds the peak real parts, the summary lists the boundary; mixed quantity kinds on
    one axis are refused."""
    runner = CliRunner()
    args = ["map", str(ROTOR), "--x", DAMPING, "--x-from", "0.5 lbf*s/in", "--x-to", "2.5 lbf*s/in",
            "--x-count", "3", "--y", MOMENT, "--y-from", "0.09 in^4", "--y-to", "0.11 in^4", "--y-count", "2",
            "--out", str(tmp_path), "--jobs", "1"]
    done = runner.invoke(app, args)
    assert done.exit_code == 0, done.stderr
    document = read_rotor_document(ROTOR)
    result = stability_map(document.data, document.path, [DAMPING], (0.5 * LBF_S_PER_IN, 2.5 * LBF_S_PER_IN),
                           [MOMENT], (0.09 * IN4, 0.11 * IN4), x_count=3, y_count=2)
    lines = (tmp_path / "bones_hannam-map.csv").read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert len(rows) == 6
    for k, row in enumerate(rows):
        i, j = divmod(k, 3)
        assert float(row["x_value"]) == pytest.approx(result.x_values[j] / LBF_S_PER_IN, rel=1e-11)
        assert float(row["y_value"]) == pytest.approx(result.y_values[i] / IN4, rel=1e-11)
        assert float(row["peak_real_per_s"]) == pytest.approx(result.peak_reals[i, j], rel=1e-11)
        assert row["stable"] == {True: "true", False: "false", None: ""}[result.stable[i, j]]
    assert "stability boundary" in done.stdout and "lbf*s/in" in done.stdout
    from asymrotor_cli.outputs.map_plots import stability_map_figure

    mesh = stability_map_figure(result).axes[0].collections[0]
    assert np.allclose(np.asarray(mesh.get_array()).reshape(2, 3), result.peak_reals)
    assert (tmp_path / "bones_hannam-map.png").read_bytes().startswith(b"\x89PNG")
    mixed = runner.invoke(app, ["map", str(ROTOR), "--x", DAMPING, "--x", MOMENT, "--x-from", "1 lbf*s/in",
                                "--x-to", "2 lbf*s/in", "--y", "supports.bearing_left.stiffness", "--y-from",
                                "1e4 lbf/in", "--y-to", "2e4 lbf/in", "--out", str(tmp_path / "m")])
    assert_refused(mixed, "same kind of quantity")
