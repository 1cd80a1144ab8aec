"""The Campbell diagram's data and plots (:mod:`asymrotor_cli.analyses.campbell`, ``sweep``'s figures).

Proved here, and against what:

* an undamped asymmetric Jeffcott rotor's forward mode locks onto the 1x
  line at the lower principal critical speed sqrt(k1/m) and leaves it at
  the upper one sqrt(k2/m) (closed form), to the grid;
* a round rotor's forward 1x crossings are where the forward whirl
  frequency equals the running speed (checked by a root search at the
  located speed, to the interpolation error);
* the diagram holds a fixed set of modes: every root below the stated
  frequency limit at every speed, nothing above it;
* the figures draw exactly these data, unstable roots above the others.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from builders import flexible_rotor, jeffcott

from asymrotor_cli.analyses.campbell import campbell_data
from asymrotor_cli.analyses.speed_grids import speed_grid
from asymrotor_cli.analyses.stability import sweep
from asymrotor_cli.solvers.roots import find_roots

RPM = 30.0 / math.pi


def test_jeffcott_locks_on_1x_between_the_principal_critical_speeds():
    """Undamped asymmetric Jeffcott rotor (tests/builders.py: k1, k2 closed form, 5 kg): the forward mode
    meets the 1x line ("locks") at the first grid speed at or above sqrt(k1/m) and leaves it ("unlocks")
    at the last grid speed at or below sqrt(k2/m); no other 1x event of a forward mode in between."""
    model, k1, k2 = jeffcott()
    w1, w2 = math.sqrt(k1 / 5.0), math.sqrt(k2 / 5.0)
    speeds = speed_grid(0.8 * w1, 1.2 * w2, 61)
    step = speeds[1] - speeds[0]
    data = campbell_data(sweep(model, speeds))
    forward = [c for c in data.critical_speeds if c.order == 1 and c.whirl == "forward"]
    locks = [c for c in forward if c.event == "locks"]
    unlocks = [c for c in forward if c.event == "unlocks"]
    assert len(locks) == 1 and len(unlocks) == 1, forward
    assert w1 <= locks[0].speed < w1 + step
    assert w2 - step < unlocks[0].speed <= w2
    assert not [c for c in forward if w1 + step < c.speed < w2 - step]


def test_round_rotor_1x_crossings_are_where_the_forward_whirl_equals_the_speed():
    """Round flexible rotor (tests/builders.py, flats ratio 1): at each forward 1x crossing the search
    finds a forward root whose whirl frequency equals the located speed to 2e-3 (linear interpolation
    over a 1/80 grid step)."""
    model = flexible_rotor(flat_ratio=1.0)
    speeds = speed_grid(100.0, 3500.0, 81)
    data = campbell_data(sweep(model, speeds))
    crossings = [c for c in data.critical_speeds if c.order == 1 and c.whirl == "forward"]
    assert crossings and all(c.event == "crosses" for c in crossings)
    for c in crossings:
        roots = find_roots(model, c.speed).roots
        gaps = [abs(r.whirl_frequency - c.speed) / c.speed for r in roots if r.whirl == "forward"]
        assert min(gaps) < 2e-3, (c, gaps)


def test_the_diagram_holds_every_root_below_the_limit_and_none_above():
    """Round rotor over 100-3500 rad/s: at every speed the curves hold exactly the roots whose whirl
    frequency is below the limit (frequency factor x top speed); the search found more above it at some
    speed (the filter matters), and the number of modes below it is the same at every speed."""
    model = flexible_rotor(flat_ratio=1.0)
    result = sweep(model, speed_grid(100.0, 3500.0, 41))
    data = campbell_data(result)
    assert data.frequency_limit == pytest.approx(result.frequency_factor * 3500.0, rel=1e-12)
    above = 0
    counts = []
    for speed, root_set in zip(result.speeds, result.root_sets):
        below = sorted(r.whirl_frequency for r in root_set.roots if abs(r.whirl_frequency) <= data.frequency_limit)
        above += len(root_set.roots) - len(below)
        drawn = sorted(float(c.whirl_frequencies[list(c.speeds).index(speed)]) for c in data.curves
                       if speed in c.speeds)
        assert drawn == below
        counts.append(len(below))
    assert above > 0
    assert len(set(counts)) == 1, counts


def test_the_figures_draw_the_data_with_unstable_roots_on_top():
    """An asymmetric Jeffcott rotor inside its band: the Campbell figure's unstable collection holds
    exactly the unstable points, drawn above the stable ones; the critical-speed markers are the located
    speeds; the log-decrement figure's curves are the modes' log decrements."""
    from asymrotor_cli.outputs.campbell_plots import (
        campbell_figure,
        log_decrement_figure,
    )

    model, k1, k2 = jeffcott(disk_damping=5.0)
    w1, w2 = math.sqrt(k1 / 5.0), math.sqrt(k2 / 5.0)
    data = campbell_data(sweep(model, speed_grid(0.8 * w1, 1.2 * w2, 31)))
    unstable = np.concatenate([np.column_stack([c.speeds[c.unstable] * RPM, c.frequencies_hz[c.unstable]])
                               for c in data.curves])
    assert unstable.shape[0] >= 3
    figure = campbell_figure(data)
    stable_forward, stable_backward, drawn_unstable, critical = figure.axes[0].collections[:4]
    assert np.allclose(np.asarray(drawn_unstable.get_offsets()), unstable)
    assert drawn_unstable.get_zorder() > max(stable_forward.get_zorder(), stable_backward.get_zorder())
    assert np.allclose(np.asarray(critical.get_offsets()),
                       [(c.speed_rpm, c.frequency_hz) for c in data.critical_speeds])
    assert figure.axes[0].get_ylim()[1] == pytest.approx(data.frequency_limit_hz)
    curves = log_decrement_figure(data).axes[0].lines[: len(data.curves)]
    for line, curve in zip(curves, data.curves):
        assert np.allclose(line.get_xdata(), curve.speeds * RPM)
        assert np.allclose(line.get_ydata(), curve.log_decrements, equal_nan=True)
    assert min(np.nanmin(c.log_decrements) for c in data.curves) < 0  # the unstable mode's decrement is drawn


@pytest.mark.long  # Hill's method over 11 speeds: about 17 s
def test_a_periodic_sweep_draws_and_crosses_the_3x_and_4x_lines_too():
    """rotors/generator_journal.yaml (journal bearings: Hill's method): the diagram has the 1x to 4x lines
    and finds critical speeds on each; a time-invariant sweep keeps 1x and 2x."""
    from asymrotor_cli.outputs.campbell_plots import campbell_figure
    from asymrotor_cli.rotorfile.loading import load_rotor

    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    model = load_rotor(root / "rotors" / "generator_journal.yaml")
    data = campbell_data(sweep(model, speed_grid(60.0, 600.0, 11)))
    assert data.orders == (1, 2, 3, 4)
    assert {c.order for c in data.critical_speeds} == {1, 2, 3, 4}
    lines = [line for line in campbell_figure(data).axes[0].lines if len(line.get_xdata()) == 11]
    slopes = sorted(round(float(np.polyfit(line.get_xdata(), line.get_ydata(), 1)[0]) * 60, 9) for line in lines[:4])
    assert slopes == [1.0, 2.0, 3.0, 4.0]
    model, _, _ = jeffcott()
    assert campbell_data(sweep(model, speed_grid(200.0, 300.0, 5))).orders == (1, 2)
