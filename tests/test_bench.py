"""The benchmark script keeps working (issue 5): its quick mode runs end to end.

Times are not asserted (benchmarks are scripts, not timed tests); what is
checked is that every figure is produced and that the sweeps it times are
certified complete and agree with the dense formulation, as the full run
reports them.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_quick_benchmark_runs_and_reports_every_figure(tmp_path: Path) -> None:
    page = tmp_path / "performance.md"
    result = subprocess.run(
        [sys.executable, "-m", "asymrotor_cli.bench", "--quick", "--write", str(page)],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
        env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
    )
    assert result.returncode == 0, result.stderr
    text = page.read_text()
    for heading in ("## 1. Sweep", "## 2. One eigen-solve", "## 3. Start-up", "## 4. Peak", "## 5. `asymrotor diameter-scan"):
        assert heading in text, heading
    rows = re.findall(r"^\| (as in the file \(1 cm\)|3 cm) \| (\d+) \|.*\| (\d+) \| ([0-9.e+-]+) \|$", text, re.M)
    assert len(rows) == 2, text
    for _, stations, not_certified, gap in rows:
        assert int(stations) > 30
        assert int(not_certified) == 0
        assert float(gap) < 1e-8  # tmm against dense on the same model (the 1e-8)
