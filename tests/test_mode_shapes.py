"""Mode shapes (``asymrotor modes``, :func:`asymrotor_cli.analyses.mode_shapes.mode_shapes`).

What is proved here, and against what:

* the transfer chain's shapes are the dense formulation's eigenvectors, to
  1e-8 (an independent formulation of the same model);
* on a uniform pinned-pinned shaft the shapes at the stations are the
  closed form ``sin(n pi z / L)`` in both planes, to the support's
  flexibility, and the lowest natural frequencies are the Euler-Bernoulli
  closed form to the discretisation error;
* a round rotor's forward modes whirl wholly forward at every station,
  its backward ones wholly backward (isotropic rotor: circular modes);
* the normalisation, the order of the modes and the phase reference do not
  depend on rounding;
* the command writes a table and plots whose data are these shapes.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from builders import (
    STEEL_E,
    STEEL_G,
    STEEL_RHO,
    assert_refused,
    flexible_rotor,
    support,
)
from typer.testing import CliRunner

from asymrotor_cli.analyses.mode_shapes import mode_shapes
from asymrotor_cli.cli import app
from asymrotor_cli.errors import ModelError, OptionError
from asymrotor_cli.model.rotor import Field, RotorModel, Station
from asymrotor_cli.rotorfile.loading import load_rotor

ROOT = Path(__file__).resolve().parents[1]
RPM = 30.0 / math.pi


def uniform_pinned_shaft(stations: int = 21, length: float = 1.0, diameter: float = 0.05, ratio: float = 0.8,
                         rigidity: float = 1e12) -> RotorModel:
    """A uniform shaft on two pins: equal cells, half cells at the ends (shaft mass and rotary inertia lumped).

    Every field has the principal second moments ``ratio I`` and ``I`` along
    xi and eta (aligned), shear on.  The pins are supports ``rigidity`` times
    ``E I / L^3`` stiff.  A chain of equal cells with pinned ends has node
    displacements exactly ``sin(n pi z / L)`` (the antisymmetric extension
    about a pin is the same periodic chain), so the shapes test the chain,
    not a discretisation.
    """
    area = math.pi * diameter**2 / 4
    inertia = math.pi * diameter**4 / 64
    cell = length / (stations - 1)
    z = np.linspace(0.0, length, stations)
    rows = []
    for i in range(stations):
        share = 0.5 if i in (0, stations - 1) else 1.0
        jt = share * STEEL_RHO * inertia * cell
        rows.append(Station(f"s{i}", float(z[i]), share * STEEL_RHO * area * cell, jt, 2 * jt))
    fields = tuple(Field(cell, STEEL_E, STEEL_G, area, ratio * inertia, inertia, 0.9) for _ in range(stations - 1))
    pin = rigidity * STEEL_E * inertia / length**3
    return RotorModel(tuple(rows), fields, (support("left", 0, stiffness=pin), support("right", stations - 1, stiffness=pin)))


def sine_residual(translations: np.ndarray, z: np.ndarray, order: int) -> float:
    """Relative distance of the shape from ``sin(order pi z / L) (a, b)`` with the best complex a, b."""
    sine = np.sin(order * math.pi * z / z[-1])
    sine /= np.linalg.norm(sine)
    return float(np.linalg.norm(translations - np.outer(sine, sine @ translations)) / np.linalg.norm(translations))


# --------------------------------------------------------------------------
# against an independent formulation and closed forms
# --------------------------------------------------------------------------


def test_chain_shapes_equal_the_dense_eigenvectors():
    """rotors/config1.yaml at 6000 rpm (109 stations), the 6 least stable modes: the transfer chain's
    normalised translations, slopes and forward shares equal those of the dense eigenvectors to 1e-8
    (measured: 3e-10), and the modes come in the same order with the same roots.  The middle station
    is a node of the antisymmetric modes (moves 1e-15 of the largest in the chain, 8e-11 in the dense
    vectors): no forward share there in either (before the floor: 0.47 apart)."""
    model = load_rotor(ROOT / "rotors" / "config1.yaml")
    speed = 6000 / RPM
    chain = mode_shapes(model, speed, 6)
    dense = mode_shapes(model, speed, 6, method="dense")
    assert chain.complete and len(chain.modes) == len(dense.modes) == 6
    for a, b in zip(chain.modes, dense.modes):
        assert abs(a.root.value - b.root.value) <= 1e-9 * abs(b.root.value)
        assert np.max(np.abs(a.translations - b.translations)) < 1e-8
        assert np.max(np.abs(a.slopes - b.slopes)) < 1e-8 * np.max(np.abs(b.slopes))
        moving = np.isfinite(b.forward_shares)
        assert np.array_equal(moving, np.isfinite(a.forward_shares)) and np.count_nonzero(~moving) <= 2
        assert np.max(np.abs(a.forward_shares - b.forward_shares)[moving]) < 1e-8


@pytest.mark.parametrize("rpm", [0.0, 3000.0, 20000.0])
def test_pinned_shaft_shapes_are_sines(rpm):
    """Uniform pinned-pinned shaft (21 stations, flats ratio 0.8): the 6 lowest modes are n = 1, 1, 2, 2, 3, 3
    (one per plane; undamped, so lowest frequency first), each within 1e-8 of sin(n pi z / L) in both
    planes (measured 2e-11 .. 4e-10: the residual is the pins' flexibility, 1e-12 of the shaft's
    stiffness times the mode's curvature)."""
    model = uniform_pinned_shaft()
    z = np.array([s.axial_position for s in model.stations])
    result = mode_shapes(model, rpm / RPM, 6)
    assert result.complete
    orders = []
    for mode in result.modes:
        residuals = {n: sine_residual(mode.translations, z, n) for n in range(1, 8)}
        order = min(residuals, key=residuals.get)
        orders.append(order)
        assert residuals[order] < 1e-8, (mode.root.value, residuals)
    assert orders == [1, 1, 2, 2, 3, 3]


def test_pinned_shaft_first_frequencies_are_the_closed_form():
    """At standstill the first mode of each plane is the Euler-Bernoulli pinned-pinned beam,
    f = (pi / 2 L^2) sqrt(E I / (rho A)) (Timoshenko's Vibration Problems in Engineering), to 0.5 %: the
    lumped model with 20 cells, shear and rotary inertia lies 0.2-0.3 % below it (measured)."""
    length, diameter, ratio = 1.0, 0.05, 0.8
    model = uniform_pinned_shaft(length=length, diameter=diameter, ratio=ratio)
    result = mode_shapes(model, 0.0, 2)
    base = math.pi / (2 * length**2) * math.sqrt(STEEL_E * diameter**2 / 16 / STEEL_RHO)
    soft, stiff = (mode.root.whirl_frequency_hz for mode in result.modes)
    assert soft == pytest.approx(base * math.sqrt(ratio), rel=5e-3) and soft < base * math.sqrt(ratio)
    assert stiff == pytest.approx(base, rel=5e-3) and stiff < base
    # standstill, aligned flats: the soft mode moves along xi only, the stiff one along eta only
    assert np.max(result.modes[0].amplitudes[:, 1]) < 1e-8
    assert np.max(result.modes[1].amplitudes[:, 0]) < 1e-8


def test_round_rotor_modes_whirl_one_way_at_every_station():
    """A round rotor on isotropic supports has circular modes: forward share 1 (forward whirl) or 0
    (backward) at every station, to 1e-9, and |xi*| = |eta*| everywhere."""
    model = flexible_rotor(flat_ratio=1.0)
    result = mode_shapes(model, 6000 / RPM, 6)
    whirls = set()
    for mode in result.modes:
        expected = 1.0 if mode.root.whirl == "forward" else 0.0
        whirls.add(mode.root.whirl)
        moving = np.isfinite(mode.forward_shares)
        assert np.count_nonzero(moving) >= model.station_count - 1
        assert np.max(np.abs(mode.forward_shares[moving] - expected)) < 1e-9
        assert np.max(np.abs(mode.amplitudes[:, 0] - mode.amplitudes[:, 1])) < 1e-9
    assert whirls == {"forward", "backward"}


# --------------------------------------------------------------------------
# normalisation and order
# --------------------------------------------------------------------------


def test_normalisation_is_largest_amplitude_one_with_a_fixed_reference():
    """The largest amplitude is 1; the reference (phase 0) is the first component within 1e-6 of it, so a
    circular whirl takes xi, not whichever plane rounding made larger; phases lie in (-180, 180]."""
    model = flexible_rotor(flat_ratio=1.0)
    for mode in mode_shapes(model, 6000 / RPM, 4).modes:
        moduli = mode.amplitudes.ravel()
        assert moduli.max() == pytest.approx(1.0, abs=1e-15)
        first = int(np.flatnonzero(moduli >= (1 - 1e-6) * moduli.max())[0])
        assert first % 2 == 0  # a xi component: round rotor, |xi*| = |eta*|
        assert mode.phases_deg.ravel()[first] == 0.0
        assert np.all(mode.phases_deg > -180.0) and np.all(mode.phases_deg <= 180.0)


def test_least_stable_first_and_the_unstable_mode_leads():
    """config3 at 9000 rpm (inside its band, docs/validation.md): mode 1 is the unstable root of the
    search (largest real part, positive) and the log decrements increase; on the undamped pinned shaft
    (every root neutral) the order is by frequency, not by the rounding of zero log decrements."""
    model = load_rotor(ROOT / "rotors" / "config3.yaml")
    result = mode_shapes(model, 9000 / RPM, 5)
    assert result.modes[0].root.real_per_s == result.root_set.max_real > 0
    decrements = [m.root.log_decrement for m in result.modes]
    assert decrements == sorted(decrements)
    undamped = mode_shapes(uniform_pinned_shaft(), 3000 / RPM, 6)
    frequencies = [abs(m.root.whirl_frequency) for m in undamped.modes]
    assert frequencies == sorted(frequencies)


def test_refusals():
    model = flexible_rotor()
    with pytest.raises(OptionError, match="positive integer"):
        mode_shapes(model, 100.0, 0)
    with pytest.raises(OptionError, match="'tmm' or 'dense'"):
        mode_shapes(model, 100.0, 2, method="floquet")
    anisotropic = load_rotor(ROOT / "rotors" / "generator_journal.yaml")
    with pytest.raises(ModelError, match="isotropic supports"):
        mode_shapes(anisotropic, 3000 / RPM, 2)


# --------------------------------------------------------------------------
# the command and the data behind its outputs
# --------------------------------------------------------------------------


def read_rows(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(line for line in path.read_text().splitlines() if not line.startswith("#")))


def test_modes_command_writes_the_shapes_it_computed(tmp_path):
    """``asymrotor modes`` on config3 at 9000 rpm: the CSV holds, per mode and station, the API's
    amplitudes and phases (to the 12 digits written); one PNG per mode whose plotted lines are Re(xi*),
    Re(eta*) of the same shapes; the summary names the unstable mode first."""
    rotor = ROOT / "rotors" / "config3.yaml"
    result = CliRunner().invoke(app, ["modes", str(rotor), "--speed-rpm", "9000", "--count", "3",
                                      "--out", str(tmp_path)])
    assert result.exit_code == 0, result.stderr
    table = tmp_path / "config3-modes-9000rpm.csv"
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == [f"config3-mode{k}-9000rpm.png" for k in (1, 2, 3)]
    assert all((tmp_path / name).read_bytes().startswith(b"\x89PNG") for name in pngs)
    model = load_rotor(rotor)
    shapes = mode_shapes(model, 9000 / RPM, 3)
    rows = read_rows(table)
    assert len(rows) == 3 * model.station_count
    for row in rows:
        mode = shapes.modes[int(row["mode"]) - 1]
        i = [s.name for s in model.stations].index(row["station"])
        assert float(row["xi_amplitude"]) == pytest.approx(mode.amplitudes[i, 0], abs=1e-11)
        assert float(row["eta_amplitude"]) == pytest.approx(mode.amplitudes[i, 1], abs=1e-11)
        assert float(row["xi_phase_deg"]) == pytest.approx(mode.phases_deg[i, 0], abs=1e-8)
        assert float(row["forward_share"]) == pytest.approx(mode.forward_shares[i], abs=1e-11, nan_ok=True)
        assert float(row["log_decrement"]) == pytest.approx(mode.root.log_decrement, rel=1e-11)
    first = result.stdout.splitlines()[2].split()
    assert first[0] == "1" and float(first[5]) > 0  # real part of mode 1: the unstable root

    from asymrotor_cli.outputs.mode_plots import mode_shape_figure

    figure = mode_shape_figure(shapes, 0)
    xi_line, eta_line = figure.axes[0].lines[:2]
    assert np.allclose(xi_line.get_xdata(), shapes.axial_positions)
    assert np.allclose(xi_line.get_ydata(), shapes.modes[0].translations[:, 0].real, atol=1e-15)
    assert np.allclose(eta_line.get_ydata(), shapes.modes[0].translations[:, 1].real, atol=1e-15)


def test_modes_json_and_refusals(tmp_path):
    runner = CliRunner()
    rotor = ROOT / "rotors" / "config3.yaml"
    done = runner.invoke(app, ["modes", str(rotor), "--speed-rpm", "3000", "--count", "2", "--json",
                               "--no-plot", "--out", str(tmp_path)])
    assert done.exit_code == 0, done.stderr
    import json

    record = json.loads(done.stdout)
    assert record["complete"] and len(record["modes"]) == 2
    assert max(max(s["xi_amplitude"], s["eta_amplitude"]) for s in record["modes"][0]["stations"]) == 1.0
    assert not list(tmp_path.glob("*.png"))
    assert_refused(runner.invoke(app, ["modes", str(rotor), "--speed-rpm", "3000", "--count", "0"]),
                   "--count must be between 1 and 50")
    assert_refused(runner.invoke(app, ["modes", str(rotor), "--speed-rpm", "-5"]), "--speed-rpm")
    generator = ROOT / "rotors" / "generator_journal.yaml"
    line = assert_refused(runner.invoke(app, ["modes", str(generator), "--speed-rpm", "3000",
                                              "--out", str(tmp_path / "g")]), "isotropic supports")
    assert not (tmp_path / "g").exists() or not any((tmp_path / "g").iterdir()), line


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-q"]))


def test_a_double_root_is_one_mode_with_its_multiplicity():
    """A round rotor at standstill has each natural frequency twice (both planes): ``modes`` lists it once,
    multiplicity 2, and the next mode is the next frequency (before: the same shape twice)."""
    result = mode_shapes(flexible_rotor(flat_ratio=1.0, bearing_damping=0.0), 0.0, 3, frequency_factor=8.0)
    frequencies = [m.root.whirl_frequency_hz for m in result.modes]
    assert [m.multiplicity for m in result.modes] == [2, 2, 2]
    assert frequencies == sorted(frequencies) and len(set(np.round(frequencies, 6))) == 3
