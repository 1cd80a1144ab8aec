"""The benchmark script keeps working (issue 5): its quick mode runs end to end.

Times are not asserted (benchmarks are scripts, not timed tests); what is
checked is that every figure is produced and that the sweeps it times are
certified complete and agree with the dense formulation, as the full run
reports them; that it names the transfer chain it timed and the OpenBLAS
core type, and that it fails when the compiled chain was expected but the
numpy chain ran (issue 12: the compiled chain was silently off under
OpenBLAS's Haswell/Zen kernels, and the figures would have been the numpy
chain's).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from asymrotor_cli.bench import ChainMismatch, check_chain, expected_chain

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.long
def test_quick_benchmark_runs_and_reports_every_figure(tmp_path: Path) -> None:
    page = tmp_path / "performance.md"
    result = subprocess.run(
        [sys.executable, "-m", "asymrotor_cli.bench", "--quick", "--write", str(page)],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
        env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
    )
    assert result.returncode == 0, result.stderr
    text = page.read_text()
    chain = expected_chain()[0]
    assert f"bench: timing the {chain} transfer chain" in result.stderr
    assert re.search(rf"^Transfer chain timed: {chain}\b", text, re.M), text
    core = re.search(r"^OpenBLAS core type .*: (.+)\.$", text, re.M)
    assert core and "unknown" not in core.group(1), text
    assert text in result.stdout  # the page is printed too
    for heading in ("## 1. Sweep", "## 2. One eigen-solve", "## 3. Start-up", "## 4. Peak", "## 5. `asymrotor diameter-scan",
                    "## 7. Anisotropic bearings: Hill's method"):
        assert heading in text, heading
    # section 7: Hill's sweep certified at every speed, its ratio to the isotropic sweep printed
    hill = re.search(r"^\| (\d+) \| ([\d, ]+) \| (\d+) \| ([0-9.]+) \| ([0-9.]+) \| \*\*([0-9.]+)\*\* \| not timed", text, re.M)
    assert hill, text
    assert int(hill.group(3)) == 0 and float(hill.group(6)) == pytest.approx(float(hill.group(5)) / float(hill.group(4)), rel=0.05)
    rows = re.findall(r"^\| (as in the file \(1 cm\)|3 cm) \| (\d+) \|.*\| (\d+) \| ([0-9.e+-]+) \|$", text, re.M)
    assert len(rows) == 2, text
    for _, stations, not_certified, gap in rows:
        assert int(stations) > 30
        assert int(not_certified) == 0
        assert float(gap) < 1e-8  # tmm against dense on the same model (the 1e-8)


def _bench(arguments: list[str], environment: dict[str, str] | None = None, force_numpy: bool = False):
    """``python -m asymrotor_cli.bench ARGUMENTS``; ``force_numpy`` switches the compiled chain off from inside."""
    code = "import sys; from asymrotor_cli.bench import main; raise SystemExit(main(sys.argv[1:]))"
    if force_numpy:
        code = "from asymrotor_cli.solvers import transfer_kernel; transfer_kernel._UNAVAILABLE_REASON = 'forced by the test'; " + code
    return subprocess.run([sys.executable, "-c", code, *arguments], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env={**os.environ, **(environment or {})})


def test_check_chain_names_the_chain_and_the_openblas_core() -> None:
    result = _bench(["--check-chain"])
    assert result.returncode == 0, result.stderr
    line = re.fullmatch(r"Transfer chain: (\w+).*; OpenBLAS core: (\S+) \((.+)\)\n", result.stdout)
    assert line, result.stdout
    assert line.group(1) == expected_chain()[0]
    assert "numpy" in line.group(3)  # numpy's own OpenBLAS, not only scipy's


def test_check_chain_with_the_numpy_chain_asked_for() -> None:
    result = _bench(["--check-chain"], {"ASYMROTOR_KERNEL": "numpy"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("Transfer chain: numpy (ASYMROTOR_KERNEL=numpy is set)"), result.stdout


@pytest.mark.skipif(expected_chain()[0] != "compiled", reason="numba not importable or ASYMROTOR_KERNEL=numpy")
@pytest.mark.parametrize("arguments", [["--check-chain"], ["--quick"]], ids=["check-chain", "quick"])
def test_fails_when_the_compiled_chain_was_expected_but_not_used(arguments: list[str], tmp_path: Path) -> None:
    page = tmp_path / "performance.md"
    result = _bench([*arguments, "--write", str(page)] if "--quick" in arguments else arguments, force_numpy=True)
    assert result.returncode == 1, (result.stdout, result.stderr)
    assert "bench: FAILED" in result.stderr and "compiled transfer chain was expected" in result.stderr, result.stderr
    assert "forced by the test" in result.stderr
    assert not page.exists()  # no figures of the wrong chain


def test_check_chain_refuses_the_compiled_chain_where_numpy_was_to_run() -> None:
    check_chain("numpy", ("numpy", "ASYMROTOR_KERNEL=numpy is set"), "here")
    check_chain("compiled", ("compiled", ""), "here")
    with pytest.raises(ChainMismatch, match="numpy transfer chain was expected but the compiled chain ran"):
        check_chain("numpy", ("compiled", ""), "figure 6")
