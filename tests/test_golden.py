"""Golden-file regression of the sweeps of every bundled rotor file (rotors/*.yaml).

These tests pin the solver against itself, apart from the literature checks
(ROSS practice): a coarse sweep of each bundled rotor over its own analysis
range must give the same roots as the stored file ``tests/golden/<stem>.json``.

Tolerance: every root within ``1e-7 * max(|S|, 1)`` of its golden value (S in
1/s), whirl frequencies likewise, and the same number of roots, the same
certified completeness and the same argument-principle zero count.  That is
tight enough to catch any change of the physics or of the lumping, loose
enough for round-off (the roots are converged to about 1e-12 relative).

To regenerate after an intended change::

    python scripts/regenerate_golden.py
    git diff --stat tests/golden     # review the diff; say in the commit why the roots moved
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
import regenerate_golden  # noqa: E402

ROTOR_FILES = sorted((ROOT / "rotors").glob("*.yaml"))
RELATIVE = 1e-7
FRACTION_TOLERANCE = 1e-6


def test_every_bundled_rotor_has_a_golden_file() -> None:
    stems = {p.stem for p in ROTOR_FILES}
    golden = {p.stem for p in regenerate_golden.GOLDEN.glob("*.json")}
    assert stems, "no bundled rotor files found"
    assert stems == golden, (
        f"golden files out of date: missing {sorted(stems - golden)}, stale {sorted(golden - stems)}; "
        "run `python scripts/regenerate_golden.py` and review the diff"
    )


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=[pytest.mark.long] if p.stem == "generator_journal" else [])
                                  for p in ROTOR_FILES])
def test_sweep_matches_golden_file(path: Path) -> None:
    golden_path = regenerate_golden.GOLDEN / f"{path.stem}.json"
    if not golden_path.exists():
        pytest.fail(f"no golden file {golden_path.name}; run `python scripts/regenerate_golden.py`")
    golden = json.loads(golden_path.read_text())
    current = regenerate_golden.golden_record(path)
    assert current["rotor"] == golden["rotor"]
    assert len(current["speeds"]) == len(golden["speeds"])
    for new, old in zip(current["speeds"], golden["speeds"]):
        where = f"{path.name} at {old['speed_rpm']:.6g} rpm"
        assert new["speed_rad_s"] == pytest.approx(old["speed_rad_s"], rel=1e-12), where
        assert new["complete"] == old["complete"], where
        assert new["zero_count"] == old["zero_count"], where
        assert len(new["roots"]) == len(old["roots"]), f"{where}: number of roots changed"
        values = np.array([complex(r["real_per_s"], r["imag_rotating_rad_per_s"]) for r in new["roots"]])
        for root in old["roots"]:
            s = complex(root["real_per_s"], root["imag_rotating_rad_per_s"])
            scale = max(abs(s), 1.0)
            k = int(np.argmin(np.abs(values - s)))
            assert abs(values[k] - s) <= RELATIVE * scale, f"{where}: root {s} moved to {values[k]}"
            match = new["roots"][k]
            assert abs(match["whirl_frequency_rad_s"] - root["whirl_frequency_rad_s"]) <= RELATIVE * max(
                abs(root["whirl_frequency_rad_s"]), 1.0
            ), f"{where}: whirl frequency of root {s}"
            assert abs(match["forward_fraction"] - root["forward_fraction"]) <= FRACTION_TOLERANCE, (
                f"{where}: forward fraction of root {s}"
            )
