"""The compiled chain serves every bundled rotor whatever kernels OpenBLAS picked (issue 12).

Under OpenBLAS's Haswell/Zen (FMA) kernels the internal field matrices used
to carry rounding residues (5e-17) where the kernel's pattern has zeros, and
the compiled chain was silently switched off for those rotors.  The fields
are now built in closed form, so the pattern holds by construction; these
tests say so under whichever OpenBLAS core type runs them.  ``.ci/run`` runs
them, with the kernel and root-accuracy modules, again with
``OPENBLAS_CORETYPE=Haswell`` and ``OPENBLAS_CORETYPE=Sandybridge``;
:func:`test_openblas_runs_the_forced_core_type` checks that such a run got
the kernels it asked for.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from asymrotor_cli.bench import openblas_cores
from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.solvers import transfer_kernel
from asymrotor_cli.solvers.transfer import chain_in_use, planned_chain, transfer_system

ROOT = Path(__file__).resolve().parents[1]
#: the bundled rotors on isotropic supports (the time-invariant chain); those on
#: anisotropic supports take Hill's chain (tests/test_hill_kernel.py)
BUNDLED = [p for p in sorted((ROOT / "rotors").glob("*.yaml")) if not load_rotor(p).has_anisotropic_supports()]

compiled_expected = pytest.mark.skipif(
    planned_chain()[0] != "compiled", reason=f"numpy chain planned: {planned_chain()[1]}"
)


@compiled_expected
@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_every_bundled_rotor_runs_the_compiled_chain(path: Path) -> None:
    model = load_rotor(path)
    low, high = model.speed_range or (0.0, 1000.0)
    for speed in (0.0, low, high, np.array([low, high])):
        system = transfer_system(model, speed)
        assert system.compiled, (path.name, speed, chain_in_use())
        assert transfer_kernel.fits_pattern(system._fields_internal), (path.name, speed)
        values = system.evaluate(np.array([1j * max(high, 100.0), -10.0 + 50.0j]),
                                 group=None if np.ndim(speed) == 0 else np.array([0, 1]))
        assert np.all(np.isfinite(values.log_abs)), (path.name, speed)


@compiled_expected
def test_the_chain_in_use_is_the_compiled_one() -> None:
    assert chain_in_use() == ("compiled", "")


def test_openblas_runs_the_forced_core_type() -> None:
    """With ``OPENBLAS_CORETYPE`` set (as ``.ci/run`` does), numpy's OpenBLAS runs that core type."""
    forced = os.environ.get("OPENBLAS_CORETYPE", "").strip()
    if not forced:
        pytest.skip("OPENBLAS_CORETYPE is not set")
    cores = dict(openblas_cores())
    assert "numpy" in cores, f"numpy's OpenBLAS not found among the loaded libraries: {cores}"
    assert cores["numpy"].lower() == forced.lower(), cores


def test_the_user_sees_which_chain_ran_and_why(tmp_path: Path) -> None:
    """With the numpy chain forced: model --json, the CSV provenance and one note on stderr say so."""
    import json
    import subprocess
    import sys

    environment = dict(os.environ, ASYMROTOR_KERNEL="numpy")
    command = [sys.executable, "-c", "from asymrotor_cli.cli import main; main()"]
    shown = subprocess.run(command + ["model", str(ROOT / "rotors" / "config3.yaml"), "--json"],
                           capture_output=True, text=True, env=environment, check=True)
    record = json.loads(shown.stdout)
    assert (record["transfer_chain"], record["transfer_chain_reason"]) == ("numpy", "ASYMROTOR_KERNEL=numpy is set")
    swept = subprocess.run(
        command + ["sweep", str(ROOT / "rotors" / "config3.yaml"), "--count", "5", "--no-plot", "--out", str(tmp_path)],
        capture_output=True, text=True, env=environment, check=True,
    )
    notes = [line for line in swept.stderr.splitlines() if "transfer chain" in line]
    assert notes == ["asymrotor: note: transfer chain: numpy, not the compiled one (ASYMROTOR_KERNEL=numpy is set); "
                     "same results, about 3x slower"], swept.stderr
    provenance = (tmp_path / "config3-sweep.csv").read_text().splitlines()
    assert "# transfer chain: numpy (ASYMROTOR_KERNEL=numpy is set)" in provenance
    default = subprocess.run(command + ["model", str(ROOT / "rotors" / "config3.yaml"), "--json"],
                             capture_output=True, text=True, env={k: v for k, v in os.environ.items()
                                                                  if k != "ASYMROTOR_KERNEL"}, check=True)
    assert json.loads(default.stdout)["transfer_chain"] == planned_chain()[0]
