"""Environment faults: a read-only install with no writable home (issue 19).

numba keeps the compiled kernels beside the sources, in NUMBA_CACHE_DIR or in
the user's cache folder; with none of them writable it refused the kernels'
``cache=True`` and every solving command died with a RuntimeError traceback.
Now the kernels are compiled in memory with one note, and matplotlib gets a
temporary configuration folder without printing about it.

Two reproducers: numba with no cache locator at all (its
``NUMBA_CACHE_LOCATOR_CLASSES`` set to the zip-file locator only: what it
meets on a read-only install without a home; runs anywhere), and the real thing, the
CLI as the unprivileged user ``nobody`` with HOME unset against this
checkout (run where root can drop to ``nobody`` with an interpreter and a
checkout ``nobody`` can read).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTE = ("asymrotor: note: the compiled kernels cannot be cached (the install is read-only and there is no "
        "writable cache folder: set NUMBA_CACHE_DIR to one); they are compiled in memory, on every run")

#: numba's own setting for where caches may go: only inside zip files, so nowhere for this
#: checkout, which is what numba meets on a read-only install without a home.
NO_LOCATOR = {"NUMBA_CACHE_LOCATOR_CLASSES": "ZipCacheLocator"}


def _command(_out: Path) -> list[str]:
    return ["eig", str(ROOT / "rotors" / "config3.yaml"), "--speed-rpm", "9000", "--json"]


@pytest.mark.long
def test_no_cache_locator_compiles_in_memory_with_one_note(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "ASYMROTOR_KERNEL")}
    blocked = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", *_command(tmp_path)],
                             capture_output=True, text=True, timeout=600, env={**env, **NO_LOCATOR}, cwd=tmp_path)
    normal = subprocess.run([sys.executable, "-m", "asymrotor_cli.cli", *_command(tmp_path)],
                            capture_output=True, text=True, timeout=600, env=env, cwd=tmp_path)
    assert blocked.returncode == 0, blocked.stderr
    assert "Traceback" not in blocked.stderr
    assert blocked.stderr.strip().splitlines() == [NOTE]
    assert blocked.stdout == normal.stdout  # the same kernel, only not cached


def _as_nobody() -> tuple[list[str], dict[str, str]] | None:
    """(command prefix, environment) that runs this checkout's CLI as ``nobody``, or None where that cannot be."""
    if os.geteuid() != 0 or shutil.which("setpriv") is None:
        return None
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = sysconfig.get_paths()["purelib"]
    prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": f"{site}{os.pathsep}{ROOT}", "LANG": "C.UTF-8"}
    for interpreter in (os.path.realpath(sys.executable), f"/usr/bin/{version}", f"/usr/local/bin/{version}"):
        if not os.path.exists(interpreter):
            continue
        probe = subprocess.run([*prefix, interpreter, "-c", "import asymrotor_cli.cli, numba, scipy, matplotlib"],
                               capture_output=True, text=True, timeout=120, env=env, cwd="/")
        if probe.returncode == 0:
            return [*prefix, interpreter, "-m", "asymrotor_cli.cli"], env
    return None


@pytest.mark.long
def test_a_read_only_install_run_by_an_unprivileged_user_without_home_works() -> None:
    runner = _as_nobody()
    if runner is None:
        pytest.skip("cannot run this checkout as the unprivileged user nobody here")
    prefix, env = runner
    out = Path(tempfile.mkdtemp(prefix="asymrotor-nobody-"))
    out.chmod(0o777)
    try:
        # a sweep: the kernel, the rotor file layer and the plots (matplotlib's config folder)
        args = ["sweep", str(ROOT / "rotors" / "config3.yaml"), "--count", "3", "--out", str(out / "o")]
        result = subprocess.run([*prefix, *args], capture_output=True, text=True, timeout=600, env=env, cwd=out)
        assert result.returncode == 0, result.stderr
        assert "Traceback" not in result.stderr
        assert result.stderr.strip().splitlines() == [NOTE], result.stderr
        assert (out / "o" / "config3-sweep.csv").stat().st_size > 0
    finally:
        shutil.rmtree(out, ignore_errors=True)


def test_an_output_folder_nobody_may_not_reach_is_refused_in_one_line_before_the_work() -> None:
    """Issue 19: ``--out`` behind a directory the user cannot search gave a traceback after the work."""
    runner = _as_nobody()
    if runner is None:
        pytest.skip("cannot run this checkout as the unprivileged user nobody here")
    prefix, env = runner
    locked = Path(tempfile.mkdtemp(prefix="asymrotor-locked-"))  # root's, mode 0700
    try:
        args = ["sweep", str(ROOT / "rotors" / "config3.yaml"), "--out", str(locked / "inner" / "out")]
        result = subprocess.run([*prefix, *args], capture_output=True, text=True, timeout=600, env=env, cwd="/")
        assert result.returncode == 2, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("asymrotor: error: --out"), result.stderr
        assert "no permission" in lines[0] and result.stdout == ""
    finally:
        shutil.rmtree(locked, ignore_errors=True)


def test_pint_caches_its_registry_in_the_users_cache_folder(tmp_path: Path) -> None:
    """Issue 18: pint's registry cached the standard way (cache_folder, XDG_CACHE_HOME respected)."""
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    code = "from asymrotor_cli.rotorfile.units import to_si; print(to_si('3 mil', 'length'))"
    for _ in range(2):  # the first run writes the cache, the second reads it
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
        assert result.returncode == 0 and result.stderr == "", result.stderr
        assert float(result.stdout) == pytest.approx(7.62e-5, rel=1e-12)  # 3 thousandths of an inch
    assert any((tmp_path / "cache" / "pint").iterdir())
