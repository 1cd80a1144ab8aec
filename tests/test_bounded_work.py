"""Bounded work for extreme input (issue 19): every quantity that sets the work has an upper bound,
checked before the work starts, with one line naming the cause and exit status 2.

Before: flats 1e-9 m across, supports of 1e-29 N/m or a 1e29 kg mass ran 2-7 minutes, reached
5.7 GB and ended in MemoryError or OverflowError tracebacks; ``speed_count: 100000`` in a file
passed the command line's limit of 20000; ``diameter-scan --count`` and ``--param-count`` were
unbounded; 10,000 explicit stations were accepted.  The limits are in
:mod:`asymrotor_cli.model.limits`.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from builders import assert_refused
from typer.testing import CliRunner

from asymrotor_cli.cli.app import app
from asymrotor_cli.model import limits

ROOT = Path(__file__).resolve().parent.parent
CONFIG3 = (ROOT / "rotors" / "config3.yaml").read_text()


def _run(*args: str):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("old, new, where", [
    ('across_flats: "4.48 cm"', 'across_flats: "1e-9 m"', "sections[2]"),
    ('stiffness: "4.0716e+07 N/m"', 'stiffness: "1e-29 N/m"', "supports[0].stiffness"),
    ('mass: "15.709 kg"', 'mass: "1e29 kg"', "stations[6].mass"),
    ('elastic_modulus: "206.8 GPa"', 'elastic_modulus: "1e29 Pa"', "supports[0].stiffness"),
])
def test_ill_posed_scales_are_refused_at_once_naming_the_value(tmp_path, old, new, where) -> None:
    """config3 with one value made absurd: more than MAX_SCALE_RATIO = 1/eps from the rest."""
    rotor = tmp_path / "extreme.yaml"
    rotor.write_text(CONFIG3.replace(old, new))
    started = time.monotonic()
    line = assert_refused(_run("threshold", rotor, "--out", tmp_path / "out"), f": {where}:", "ill-posed")
    assert re.match(rf"asymrotor: error: {re.escape(str(rotor))}:\d+: ", line), line
    assert time.monotonic() - started < 10.0
    assert not (tmp_path / "out").exists()


def test_real_rotors_are_far_inside_the_scale_limit() -> None:
    from asymrotor_cli.rotorfile.loading import load_rotor

    for path in sorted((ROOT / "rotors").glob("*.yaml")):
        load_rotor(path)  # raises RotorFileError if refused
    assert limits.MAX_SCALE_RATIO == 1e16


def test_a_speed_count_in_the_file_has_the_command_line_limit(tmp_path) -> None:
    rotor = tmp_path / "r.yaml"
    rotor.write_text(CONFIG3.replace("speed_count: 41", "speed_count: 100000"))
    assert_refused(_run("sweep", rotor, "--out", tmp_path / "out"), "analysis.speed_count",
             f"from 2 to {limits.MAX_SPEED_COUNT}")
    assert_refused(_run("sweep", ROOT / "rotors" / "config3.yaml", "--count", limits.MAX_SPEED_COUNT + 1,
                  "--out", tmp_path / "out"), "--count", f"at most {limits.MAX_SPEED_COUNT}")


def test_scan_counts_are_bounded(tmp_path) -> None:
    rotor = ROOT / "rotors" / "config3.yaml"
    too_many = str(limits.MAX_SCAN_VALUES + 1)
    assert_refused(_run("diameter-scan", rotor, "--from", "5 cm", "--to", "6 cm", "--count", too_many,
                  "--out", tmp_path / "out"), "--count", f"at most {limits.MAX_SCAN_VALUES}")
    assert_refused(_run("threshold", rotor, "--param", "supports.bearing_left.damping", "--from", "1e4 N*s/m",
                  "--to", "3e4 N*s/m", "--param-count", too_many, "--out", tmp_path / "out"),
             "--param-count", f"at most {limits.MAX_SCAN_VALUES}")
    assert not (tmp_path / "out").exists()


def test_explicit_stations_have_the_refinement_limit(tmp_path) -> None:
    count = limits.MAX_STATIONS + 1
    lines = ["name: many", "materials: {steel: {elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}}",
             "stations:", *(f"  - {{name: s{i}, z: {i} mm}}" for i in range(count)),
             f"sections: [{{name: a, from: s0, to: s{count - 1}, material: steel, shape: {{type: circle, diameter: 5 cm}}}}]",
             f"supports: [{{name: b, station: s0, stiffness: 1e7 N/m}}, {{name: c, station: s{count - 1}, stiffness: 1e7 N/m}}]"]
    rotor = tmp_path / "many.yaml"
    rotor.write_text("\n".join(lines) + "\n")
    assert_refused(_run("model", rotor), ":4: stations:", f"at most {limits.MAX_STATIONS} entries", f"got {count}")


def test_a_search_region_with_too_many_roots_isassert_refused(tmp_path, monkeypatch) -> None:
    """The bound on the zeros a region may hold (4000), shown with a lower one: config3 at 9000 rpm holds 24."""
    from asymrotor_cli.solvers import zero_search

    monkeypatch.setattr(zero_search, "MAX_REGION_ZEROS", 10)
    assert_refused(_run("eig", ROOT / "rotors" / "config3.yaml", "--speed-rpm", "9000"),
             "the search region at 9000 rpm holds", "more than the 10")


def test_the_dense_formulation_says_when_it_is_ill_conditioned(tmp_path) -> None:
    """Issue 19: on very soft supports ``--method dense`` returned wrong roots marked complete.

    config3 on undamped supports of 0.1 N/m, at standstill: the shaft is
    about 1e9 times stiffer, so the lowest modes are the rigid rotor bouncing
    and rocking on the springs, ``w^2`` the eigenvalues of ``K = k sum_i
    [[1, d_i], [d_i, d_i^2]]`` against ``diag(m, J)`` (total mass m, transverse
    inertia J about the centre of mass, supports at d_i from it), exact to
    the ratio of the stiffnesses.  The transfer matrices give them to 1e-8;
    the dense formulation's condensation loses them to about 1e-2 and now
    says so (incomplete, exit 1), checking each root in the determinant.
    """
    import numpy as np

    from asymrotor_cli.rotorfile.loading import load_rotor
    from asymrotor_cli.solvers.roots import find_roots

    rotor = tmp_path / "soft.yaml"
    rotor.write_text(CONFIG3.replace('stiffness: "4.0716e+07 N/m"', 'stiffness: "0.1 N/m"')
                     .replace('damping: "27944 N s/m"', 'damping: "0 N s/m"'))
    model = load_rotor(rotor)
    z = np.array([s.axial_position for s in model.stations])
    m = np.array([s.mass for s in model.stations])
    centre = float(np.sum(m * z) / np.sum(m))
    inertia = float(np.sum([s.transverse_inertia for s in model.stations]) + np.sum(m * (z - centre) ** 2))
    d = np.array([z[s.station_index] - centre for s in model.supports])
    stiffness = 0.1 * np.array([[d.size, d.sum()], [d.sum(), (d**2).sum()]])
    expected = np.sqrt(np.linalg.eigvals(np.linalg.solve(np.diag([m.sum(), inertia]), stiffness)).real)
    found = find_roots(model, 0.0)
    assert found.complete
    low = np.sort(found.values.imag[found.values.imag < 1.0])
    assert low.size == 4  # bounce and rock, each in both planes (a rigid rotor does not see the flats)
    np.testing.assert_allclose(low, np.repeat(np.sort(expected), 2), rtol=1e-8)
    dense = _run("eig", rotor, "--speed-rpm", "0", "--method", "dense")
    assert dense.exit_code == 1, dense.stderr
    assert "search INCOMPLETE" in dense.stdout
    assert "the dense formulation is ill-conditioned here" in dense.stderr
