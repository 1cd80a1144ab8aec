"""Transfer-matrix roots equal the dense roots on every bundled rotor.

Reference: the dense global-matrix formulation of the same lumped model
(asymrotor_cli.solvers.dense_*), which shares nothing with the transfer-matrix code
but the model.  Tolerance: a relative 1e-8 on every root (issue 2).  The speeds
include the least stable one of a coarse sweep, so unstable rotors are checked
inside their unstable range.

A bundled rotor on anisotropic supports (rotors/generator_journal.yaml) has no
time-invariant dense roots: its exponents by Hill's method are checked against
the Floquet reference of the dense model (asymrotor_cli.solvers.floquet) inside
its unstable range, every exponent to 1e-6 relative and the least stable to 1e-8,
with the same number of unstable exponents.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from asymrotor_cli.rotorfile.assembly import model_from_data
from asymrotor_cli.rotorfile.document import read_rotor_document
from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.rotorfile.parameters import set_parameter
from asymrotor_cli.solvers.root_sets import SearchRegion
from asymrotor_cli.solvers.roots import find_roots, find_roots_series

ROTORS = sorted((Path(__file__).resolve().parent.parent / "rotors").glob("*.yaml"))


def worst_gap(tmm: np.ndarray, dense: np.ndarray) -> float:
    assert len(tmm) == len(dense), (tmm, dense)
    return max((float(np.min(np.abs(tmm - v)) / max(abs(v), 1.0)) for v in dense), default=0.0)


def check_speeds(model, speeds, top):
    regions = [SearchRegion.for_speed(s, top, model.frequency_factor) for s in speeds]
    tmm = find_roots_series(model, speeds, regions=regions)
    worst = 0.0
    for result, region in zip(tmm, regions):
        assert result.complete, result.warnings
        dense = find_roots(model, result.speed, region=region, method="dense")
        worst = max(worst, worst_gap(result.values, dense.values))
    assert worst < 1e-8
    return tmm


ISOTROPIC = [p for p in ROTORS if not load_rotor(p).has_anisotropic_supports()]
ANISOTROPIC = [p for p in ROTORS if p not in ISOTROPIC]


@pytest.mark.parametrize("path", ISOTROPIC, ids=[p.stem for p in ISOTROPIC])
def test_tmm_equals_dense_on_bundled_rotor(path: Path) -> None:
    model = load_rotor(path)
    lo, hi = model.speed_range
    coarse = np.linspace(lo, hi, 25)
    sweep = find_roots_series(model, coarse, regions=[SearchRegion.for_speed(s, hi, model.frequency_factor) for s in coarse])
    least_stable = coarse[int(np.argmax([r.max_real for r in sweep]))]
    speeds = sorted({lo, 0.5 * (lo + hi), hi, float(least_stable)})
    results = check_speeds(model, speeds, hi)
    if model.reference.stable is False:
        assert max(r.max_real for r in results) > 0, "an unstable rotor was not checked inside its unstable range"


def test_tmm_equals_dense_inside_the_appendix_a_unstable_band() -> None:
    # Appendix A rotor with the dashpot below the threshold damping (1.63 lbf s/in):
    # unstable near omega_0 = 943 rad/s.
    path = Path(__file__).resolve().parent.parent / "rotors" / "bones_hannam.yaml"
    doc = read_rotor_document(path)
    model = model_from_data(set_parameter(doc.data, "supports.dashpot.damping", "1.0 lbf*s/in"), "test")
    speeds = [900.0, 943.0, 990.0]
    results = check_speeds(model, speeds, 1200.0)
    assert all(r.max_real > 0 for r in results)


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=[pytest.mark.long] if p.stem == "generator_journal" else [])
                                  for p in ANISOTROPIC])
def test_hill_equals_floquet_on_bundled_rotor(path: Path) -> None:
    from periodic_references import exponent_gaps

    from asymrotor_cli.solvers.floquet import floquet_exponents
    from asymrotor_cli.solvers.periodic_roots import exponent_count

    model = load_rotor(path)
    lo, hi = model.speed_range
    speed = lo + 0.9 * (hi - lo)  # inside the unstable range of generator_journal (4237 rpm up)
    [found] = find_roots_series(model, [speed])
    reference = floquet_exponents(model, speed)
    assert found.method == "hill" and found.complete, found.warnings
    assert np.max(exponent_gaps(found.values, reference.exponents, speed)) < 1e-6
    assert exponent_gaps(np.array([found.least_stable.value]), reference.exponents, speed)[0] < 1e-8
    assert found.max_real == pytest.approx(reference.max_real, rel=1e-8)
    unstable = exponent_count(np.array([r.value for r in found.unstable]), speed)
    assert unstable == reference.unstable_count >= 1
