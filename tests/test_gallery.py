"""docs/gallery.md: every figure the tool draws, made by scripts/gallery.py.

The page is what the script writes (nothing edited by hand), every image it
shows is in docs/gallery/ and every file there is shown; the long check runs
the script's commands and finds each figure the page names.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def gallery_script():
    spec = importlib.util.spec_from_file_location("gallery", ROOT / "scripts" / "gallery.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["gallery"] = module
    spec.loader.exec_module(module)
    return module


def test_the_page_is_the_scripts_and_shows_every_figure_file():
    script = gallery_script()
    page = (ROOT / "docs" / "gallery.md").read_text(encoding="utf-8")
    assert page == script.page_text(), "docs/gallery.md is out of date: run python scripts/gallery.py"
    shown = re.findall(r"!\[[^\]]*\]\(gallery/([^)]+)\)", page)
    files = sorted(p.name for p in (ROOT / "docs" / "gallery").iterdir())
    assert sorted(shown) == files
    assert all((ROOT / "docs" / "gallery" / name).read_bytes().startswith(b"\x89PNG") for name in files)
    commands = {arguments[0] for _, arguments, _ in script.FIGURES}
    assert {"sweep", "modes", "critical", "map", "threshold", "diameter-scan", "response"} <= commands


@pytest.mark.long
def test_the_script_makes_every_figure_it_names(tmp_path):
    script = gallery_script()
    names = script.make_figures(tmp_path)
    assert sorted(names) == sorted(p.name for p in tmp_path.iterdir())
    assert sorted(names) == sorted(p.name for p in (ROOT / "docs" / "gallery").iterdir())
