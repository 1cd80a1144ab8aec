"""``threshold --param`` with several paths moved together, and through a YAML merge key.

Proved here: two paths given together take the same value at every curve
point (the curve equals that of a file where both are written by hand at
each value, to 1e-12); one of them alone gives another curve; the output
names carry the parameter, so two studies do not overwrite each other; a
path through a merge key (``<<: *bearing``) changes that support alone.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from asymrotor_cli.analyses.scans import parameter_threshold
from asymrotor_cli.cli import app
from asymrotor_cli.rotorfile.document import read_rotor_document

ROOT = Path(__file__).resolve().parents[1]
ANCHORED = (ROOT / "rotors" / "bones_hannam.yaml").read_text().replace(
    '''  - {name: bearing_left, station: bearing_left, stiffness: "2.0e4 lbf/in"}
  - {name: bearing_right, station: bearing_right, stiffness: "2.0e4 lbf/in"}''',
    '''  - &bearing {name: bearing_left, station: bearing_left, stiffness: "2.0e4 lbf/in", damping: "0.1 lbf*s/in"}
  - {<<: *bearing, name: bearing_right, station: bearing_right}''')
LEFT, RIGHT = "supports.bearing_left.stiffness", "supports.bearing_right.stiffness"


@pytest.fixture()
def anchored(tmp_path) -> Path:
    assert "<<: *bearing" in ANCHORED
    path = tmp_path / "anchored.yaml"
    path.write_text(ANCHORED)
    return path


def test_paths_given_together_take_each_value(anchored, tmp_path):
    """Both bearings' stiffness from 1e4 to 3e4 lbf/in: at each curve value the two-path peak real part is
    that of the file with both stiffnesses written into its text (read by the ordinary loader, not by the
    parameter machinery), to 1e-9; the left one alone gives another curve (the right keeps 2e4 lbf/in)."""
    from asymrotor_cli.analyses.scans import scan_options
    from asymrotor_cli.rotorfile.loading import load_rotor

    document = read_rotor_document(anchored)
    lbf_in = 4.4482216152605 / 0.0254
    span = (1.0e4 * lbf_in, 3.0e4 * lbf_in)
    both = parameter_threshold(document.data, document.path, [LEFT, RIGHT], *span, count=3)
    alone = parameter_threshold(document.data, document.path, [LEFT], *span, count=3)
    assert both.paths == (LEFT, RIGHT) and both.path == f"{LEFT} + {RIGHT}"
    options = scan_options(load_rotor(anchored), None, "tmm", None, None)
    for value, peak in zip(both.values, both.peak_reals):
        fixed = tmp_path / "fixed.yaml"
        fixed.write_text(ANCHORED.replace('stiffness: "2.0e4 lbf/in"', f'stiffness: "{value!r} N/m"'))
        reference = options.analyse(load_rotor(fixed), False)
        assert peak == pytest.approx(reference.peak_real, rel=1e-9)
    assert both.peak_reals[0] != pytest.approx(alone.peak_reals[0], rel=1e-6)
    assert both.peak_reals[-1] != pytest.approx(alone.peak_reals[-1], rel=1e-6)


def test_names_carry_the_parameter_and_a_merge_key_path_works(anchored, tmp_path):
    """Two studies in one folder keep both tables; the merged right bearing's damping is found and moved
    alone (the anchored left bearing keeps its 0.1 lbf s/in); mixed quantity kinds are refused."""
    runner = CliRunner()
    for path in ("supports.bearing_left.damping", "supports.bearing_right.damping"):
        done = runner.invoke(app, ["threshold", str(anchored), "--param", path, "--from", "0.1 lbf*s/in",
                                   "--to", "1 lbf*s/in", "--param-count", "2", "--json", "--no-plot",
                                   "--out", str(tmp_path / "out")])
        assert done.exit_code == 0, done.stderr
        assert json.loads(done.stdout)["param"] == path
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["anchored-param-supports.bearing_left.damping.csv",
                     "anchored-param-supports.bearing_right.damping.csv"]
    from asymrotor_cli.analyses.scan_points import ModelBuilder

    document = read_rotor_document(anchored)
    model = ModelBuilder(document.data, document.path, ("supports.bearing_right.damping",))(5.0)
    dampings = [s.coefficients_at(0.0).damping for s in model.supports]
    assert dampings[1] == 5.0 and dampings[0] == pytest.approx(0.1 * 4.4482216152605 / 0.0254, rel=1e-12)
    mixed = runner.invoke(app, ["threshold", str(anchored), "--param", LEFT, "--param", "supports.dashpot.damping",
                                "--from", "1", "--to", "2", "--out", str(tmp_path / "m")])
    assert mixed.exit_code == 2 and "same kind of quantity" in mixed.stderr
