"""Critical speeds (``asymrotor critical``; analyses.undamped_criticals and analyses.critical_speeds).

Proved here, and against what:

* undamped 1x and 2x critical speeds of the asymmetric Jeffcott rotor equal
  the closed forms sqrt(k1/m), sqrt(k2/m) and sqrt(k1 k2 / (2 m (k1 + k2)))
  (rotating-frame equations at S = 0 and S = i Omega, derived in the module
  docstring);
* without polar inertia the 1x critical speeds are the standstill natural
  frequencies (dense eigenvalues); with gyroscopic disks the transfer chain
  has its double root at S = 0 exactly at the critical speed (and not 1 %
  away), and at S = i Omega at each 2x critical speed;
* the damped peak and amplification factor of a round Jeffcott rotor with a
  dashpot: peak at omega / sqrt(1 - 2 zeta^2), AF = 1/(2 zeta) to first order;
* the API 617 separation margins; the critical-speed map; the command's
  files hold these numbers.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from builders import assert_refused, flexible_rotor, jeffcott
from typer.testing import CliRunner

from asymrotor_cli.analyses.critical_speeds import (
    critical_speed_table,
    required_separation_margin,
)
from asymrotor_cli.analyses.undamped_criticals import (
    critical_speed_map,
    undamped_critical_speeds,
    undamped_model,
)
from asymrotor_cli.cli import app
from asymrotor_cli.errors import ModelError
from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen
from asymrotor_cli.solvers.roots import find_roots

ROOT = Path(__file__).resolve().parents[1]
RPM = 30.0 / math.pi


def test_jeffcott_critical_speeds_are_the_closed_forms():
    """Asymmetric Jeffcott rotor (5 kg, k1 < k2, tests/builders.py): 1x at sqrt(k1/m) and sqrt(k2/m), 2x at
    sqrt(k1 k2 / (2 m (k1 + k2))) (S = i Omega in (k1 - m Omega^2 + m S^2)(k2 - m Omega^2 + m S^2) +
    (2 m Omega S)^2 = 0), to 1e-10 (measured 4e-16)."""
    model, k1, k2 = jeffcott()
    mass = 5.0
    found = {(c.order, round(c.speed, 6)): c for c in undamped_critical_speeds(model, 400.0)}
    expected = [(1, math.sqrt(k1 / mass)), (1, math.sqrt(k2 / mass)), (2, math.sqrt(k1 * k2 / (2 * mass * (k1 + k2))))]
    assert len(found) == 3
    for order, speed in expected:
        match = [c for c in found.values() if c.order == order and abs(c.speed - speed) <= 1e-10 * speed]
        assert len(match) == 1 and match[0].multiplicity == 1, (order, speed, found)
        assert match[0].peak_station == 1  # the disk


def test_without_polar_inertia_1x_critical_speeds_are_the_standstill_frequencies():
    """Round flexible rotor with every polar inertia removed (no gyroscopic stiffening): each 1x critical
    speed is a natural frequency at standstill (dense eigenvalues, both planes: multiplicity 2), to 1e-9."""
    model = flexible_rotor(flat_ratio=1.0, bearing_damping=0.0)
    model = dataclasses.replace(model, stations=tuple(dataclasses.replace(s, polar_inertia=0.0)
                                                      for s in model.stations))
    criticals = [c for c in undamped_critical_speeds(model, 4000.0, (1,))]
    values, _ = dense_eigen(model, 0.0)
    natural = np.unique(np.round(values.imag[(values.imag > 1.0) & (values.imag < 4000.0)], 6))
    assert len(criticals) == natural.size >= 2
    for critical, frequency in zip(criticals, natural):
        assert critical.multiplicity == 2
        assert critical.speed == pytest.approx(frequency, rel=1e-9)


@pytest.mark.long  # a root search at each of 9 critical speeds and beside each 1x one: about 4 s
def test_the_transfer_chain_has_its_root_at_zero_at_each_1x_critical_speed_and_at_i_omega_for_2x():
    """rotors/config3.yaml undamped (gyroscopic disks, flats): at each 1x critical speed the chain finds a root
    within 1e-5 x Omega of S = 0 (a double root there: its rounding is sqrt(1e-14) ~ 1e-7 relative,
    measured 7e-8 .. 4e-7), none within 1e-3 x Omega at 0.99 x that speed; at each 2x critical speed a root
    within 1e-9 x Omega of i Omega (measured 2e-12)."""
    model = load_rotor(ROOT / "rotors" / "config3.yaml")
    undamped = undamped_model(model)
    criticals = undamped_critical_speeds(model, model.speed_range[1])
    assert {c.order for c in criticals} == {1, 2}
    for critical in criticals:
        speed = critical.speed
        target = 0.0 if critical.order == 1 else 1j * speed
        gap = min(abs(r.value - target) for r in find_roots(undamped, speed).roots) / speed
        assert gap < (1e-5 if critical.order == 1 else 1e-9), (critical.order, critical.speed_rpm, gap)
        if critical.order == 1:
            away = min(abs(r.value) for r in find_roots(undamped, 0.99 * speed).roots) / speed
            assert away > 1e-3


def test_damped_peak_and_amplification_factor_of_a_round_jeffcott_rotor():
    """Round Jeffcott rotor (k1 = k2) with a dashpot at the disk, zeta = c / (2 sqrt(k m)) = 0.02: the 1x
    response peaks at omega / sqrt(1 - 2 zeta^2) (to 1e-5) and AF = 1/(2 zeta) = 25 to 1 % (measured 0.17 %; the half-power
    estimate of a single mode, exact to first order in zeta)."""
    inertia = 1e-8
    probe, k, _ = jeffcott(second_moments=(inertia, inertia))
    zeta, mass = 0.02, 5.0
    damping = 2 * zeta * math.sqrt(k * mass)
    model, _, _ = jeffcott(second_moments=(inertia, inertia), disk_damping=damping)
    omega = math.sqrt(k / mass)
    table = critical_speed_table(model, (0.5 * omega, 1.5 * omega))
    assert table.orders == (1,)  # round shaft: no 2x gravity excitation
    (row,) = table.rows
    assert row.undamped.speed == pytest.approx(omega, rel=1e-10) and row.undamped.multiplicity == 2
    assert row.peak_speed == pytest.approx(omega / math.sqrt(1 - 2 * zeta**2), rel=1e-5)  # measured 4e-7
    assert row.amplification_factor == pytest.approx(1 / (2 * zeta), rel=1e-2)


def test_api_617_separation_margins():
    """API 617 (as API 684 SP6.8.2.10 and ROSS state it): none required below AF 2.5; below the operating
    range min(16, 17 (1 - 1/(AF - 1.5))), above it min(26, 10 + 17 (1 - 1/(AF - 1.5))) per cent."""
    assert required_separation_margin(2.4, below=True) is None
    assert required_separation_margin(3.55, below=True) == pytest.approx(17 * (1 - 1 / 2.05))
    assert required_separation_margin(3.55, below=False) == pytest.approx(10 + 17 * (1 - 1 / 2.05))
    assert required_separation_margin(100.0, below=True) == 16.0
    assert required_separation_margin(100.0, below=False) == 26.0


def test_margins_are_judged_against_the_operating_range():
    """The damped Jeffcott peak at about 2500 rpm: with the operating range above it the actual margin is
    100 (N_min - Nc) / Nc and AF 25 needs 16 %; a range that contains it fails."""
    inertia = 1e-8
    _, k, _ = jeffcott(second_moments=(inertia, inertia))
    model, _, _ = jeffcott(second_moments=(inertia, inertia), disk_damping=2 * 0.02 * math.sqrt(k * 5.0))
    omega = math.sqrt(k / 5.0)
    above = critical_speed_table(model, (0.5 * omega, 1.5 * omega), operating_range=(1.3 * omega, 1.4 * omega))
    (row,) = above.rows
    assert row.actual_margin == pytest.approx(100 * (1.3 * omega - row.peak_speed) / row.peak_speed)
    assert row.required_margin == 16.0 and row.meets_margin is True
    inside = critical_speed_table(model, (0.5 * omega, 1.5 * omega), operating_range=(0.9 * omega, 1.1 * omega))
    assert inside.rows[0].meets_margin is False


def test_critical_speed_map_passes_through_the_bundled_stiffness():
    """config3's map: the middle row (the supports' own stiffness, both equal) is the undamped critical
    speeds; the first critical speed rises with stiffness; both supports are marked."""
    model = load_rotor(ROOT / "rotors" / "config3.yaml")
    top = model.speed_range[1]
    result = critical_speed_map(model, top, count=21)
    own = [k for _, k in result.bundled]
    assert own[0] == own[1] and result.stiffnesses[10] == pytest.approx(own[0], rel=1e-12)
    middle = result.speeds[10][np.isfinite(result.speeds[10])]
    assert np.allclose(middle, [c.speed for c in undamped_critical_speeds(model, top, (1,))], rtol=1e-10)
    first = result.speeds[:, 0]
    assert np.all(np.diff(first) > 0)
    # a support without stiffness of its own (Bones and Hannam's dashpot) is not stiffened: at the bearings'
    # own stiffness the map gives the principal critical speeds 8383 and 9589 rpm
    bones = load_rotor(ROOT / "rotors" / "bones_hannam.yaml")
    mapped = critical_speed_map(bones, bones.speed_range[1], count=21)
    assert [k for _, k in mapped.bundled][2] == 0.0
    assert np.allclose(mapped.speeds[10][:2], [c.speed for c in undamped_critical_speeds(bones, bones.speed_range[1])
                                              if c.order == 1], rtol=1e-10)


def test_anisotropic_supports_are_refused():
    with pytest.raises(ModelError, match="isotropic supports"):
        undamped_critical_speeds(load_rotor(ROOT / "rotors" / "generator_journal.yaml"), 500.0)


def read_rows(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(line for line in path.read_text().splitlines() if not line.startswith("#")))


def test_critical_command_writes_the_table_and_the_map(tmp_path):
    """``asymrotor critical`` on rotors/bones_hannam.yaml: the table's rows are the API's (undamped speeds to
    the 12 digits written, the damped peaks and their AF), the map CSV and the plotted lines are the map's
    speeds; --min-operating-rpm without --max is refused."""
    rotor = ROOT / "rotors" / "bones_hannam.yaml"
    runner = CliRunner()
    done = runner.invoke(app, ["critical", str(rotor), "--out", str(tmp_path), "--min-operating-rpm", "3000",
                               "--max-operating-rpm", "6000"])
    assert done.exit_code == 0, done.stderr
    model = load_rotor(rotor)
    table = critical_speed_table(model, model.speed_range, operating_range=(3000 / RPM, 6000 / RPM))
    rows = read_rows(tmp_path / "bones_hannam-critical-speeds.csv")
    assert len(rows) == len(table.rows) == 2
    for written, row in zip(rows, table.rows):
        assert float(written["undamped_rpm"]) == pytest.approx(row.undamped.speed_rpm, rel=1e-11)
        assert float(written["damped_rpm"]) == pytest.approx(row.peak_speed * RPM, rel=1e-11)
        assert float(written["amplification_factor"]) == pytest.approx(row.amplification_factor, rel=1e-11)
        assert written["meets_api_617"] == "true"
    # each principal plane excited in its own direction: both damped peaks between the two undamped criticals
    for row in rows:
        assert float(rows[0]["undamped_rpm"]) < float(row["damped_rpm"]) < float(rows[1]["undamped_rpm"])
    assert "meets" in done.stdout
    from asymrotor_cli.outputs.critical_plots import critical_map_figure

    result = critical_speed_map(model, model.speed_range[1])
    mapped = read_rows(tmp_path / "bones_hannam-critical-map.csv")
    assert len(mapped) == result.stiffnesses.size
    assert float(mapped[0]["critical_1_rpm"]) == pytest.approx(result.speeds[0, 0] * RPM, rel=1e-11)
    line = critical_map_figure(result).axes[0].lines[0]
    assert np.allclose(line.get_ydata(), result.speeds[:, 0] * RPM, equal_nan=True)
    assert (tmp_path / "bones_hannam-critical-map.png").read_bytes().startswith(b"\x89PNG")
    assert_refused(runner.invoke(app, ["critical", str(rotor), "--min-operating-rpm", "3000"]),
                   "--max-operating-rpm")


def test_ties_and_heavy_damping_do_not_decide_by_rounding_or_crash():
    """A mirror-symmetric rotor (disks at 1/4 and 3/4): both planes of each mode name the same (first) of the
    two mirror stations; a well-damped Jeffcott rotor with a low critical speed gives its row (AF about 1.3,
    below 2.5) instead of asking for negative speeds (review, session 2026-12-20)."""
    model = flexible_rotor(stations=21, disks=((0.25, 10.0), (0.75, 10.0)), bearing_damping=0.0, flat_ratio=0.9)
    criticals = [c for c in undamped_critical_speeds(model, 2000.0, (1,))]
    assert len(criticals) >= 4
    # the second mode family is antisymmetric: its largest motion is at stations 5 and 15 alike
    assert criticals[2].peak_station == criticals[3].peak_station == 5
    heavy, _, _ = jeffcott(disk_damping=700.0, second_moments=(7.85e-9, 7.85e-9))
    (row,) = critical_speed_table(heavy, (1.0, 6000.0)).rows
    assert row.amplification_factor is None or row.amplification_factor < 2.5
