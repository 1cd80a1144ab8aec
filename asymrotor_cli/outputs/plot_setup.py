"""Where matplotlib keeps its configuration and font cache, decided before it is imported.

matplotlib uses ``MPLCONFIGDIR``, else the user's configuration folder; when
that cannot be written (HOME unset or unwritable, as for a service account)
it makes a temporary one itself and prints two lines about it on every run.
:func:`prepare` gives it a temporary folder first, silently, so that the
commands' stderr holds only their own lines.  Call it before matplotlib
is imported (it is idempotent).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["prepare"]


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def prepare() -> None:
    """Point ``MPLCONFIGDIR`` at a temporary folder when matplotlib's own cannot be written."""
    if os.environ.get("MPLCONFIGDIR"):
        return
    config = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    if not _writable(Path(config) / "matplotlib"):
        os.environ["MPLCONFIGDIR"] = tempfile.mkdtemp(prefix="asymrotor-matplotlib-")

