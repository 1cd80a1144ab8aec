"""The HTML report (``asymrotor report``), read back and opened in a real headless browser.

Proved here:

* the page holds the analyses' numbers (verdict, unstable range, critical
  speeds) and nothing from outside (every figure a ``data:`` URL, no link
  to another host);
* Debian's Chromium, started headless on the file, loads it with no console
  error, renders every figure (the page's own count, ``data-figures``), and
  its screenshot shows the verdict banner in its colour: a control page with
  a script error and a broken image fails the same checks.

The browser tests need the ``chromium`` binary (Debian's package); they skip
without it, except where ``ASYMROTOR_REQUIRE_BROWSER=1`` (CI installs it and
sets that, so there they cannot be skipped).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from asymrotor_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
ROTOR = ROOT / "rotors" / "bones_hannam.yaml"
BROWSER_TIMEOUT_S = 120


def _browser() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("ASYMROTOR_REQUIRE_BROWSER") == "1":
            pytest.fail("ASYMROTOR_REQUIRE_BROWSER=1 but no chromium on PATH (apt-get install chromium)")
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium); CI installs it")
    return found


def _run_browser(page: Path, *arguments: str) -> subprocess.CompletedProcess:
    """Headless Chromium on a local file, bounded in time; its profile in a temporary folder."""
    profile = page.parent / "chromium-profile"
    command = [_browser(), "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
               f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", *arguments, page.as_uri()]
    return subprocess.run(command, capture_output=True, text=True, timeout=BROWSER_TIMEOUT_S)


def console_messages(stderr: str) -> list[str]:
    """Every console message of the page in Chromium's log (uncaught exceptions included).

    Chromium logs them all at one level (``INFO:CONSOLE``), errors and plain
    logs alike; the report writes none, so any message counts as a failure.
    """
    return [line for line in stderr.splitlines() if ":CONSOLE" in line]


def rendered_figures(dom: str) -> tuple[int, int]:
    """``(rendered, total)`` from the page's own count in ``<html data-figures="r/t">``."""
    match = re.search(r'data-figures="(\d+)/(\d+)"', dom)
    assert match, "the page's figure check did not run"
    return int(match[1]), int(match[2])


@pytest.fixture(scope="module")
def report_page(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report")
    done = CliRunner().invoke(app, ["report", str(ROTOR), "--out", str(out), "--count", "21",
                                    "--min-operating-rpm", "3000", "--max-operating-rpm", "6000"])
    assert done.exit_code == 0, done.stderr
    return out / "bones_hannam-report.html"


def test_the_report_holds_the_analyses_and_nothing_from_outside(report_page):
    """Bones and Hannam's rotor: stable with its dashpot (the file's reference), its two principal 1x critical
    speeds (8383 and 9589 rpm undamped, tests/test_critical_speeds.py) and their one damped peak are in the
    page; every image is embedded and no address points elsewhere."""
    from asymrotor_cli.analyses.critical_speeds import critical_speed_table
    from asymrotor_cli.rotorfile.loading import load_rotor

    text = report_page.read_text()
    assert '<p class="verdict stable">Stable from 7000 to 11000 rpm</p>' in text
    model = load_rotor(ROTOR)
    table = critical_speed_table(model, model.speed_range)
    for row in table.rows:
        assert f"{row.undamped.speed_rpm:.6g}" in text
    images = re.findall(r"<img src=\"([^\"]*)\"", text)
    assert len(images) >= 7 and all(src.startswith("data:image/png;base64,") for src in images)
    assert not re.search(r"(?:src|href)=\"(?!data:)", text)
    assert "http://" not in text and "https://" not in text
    assert "SHA-256" in text and "Certificates" in text


def test_the_report_renders_in_chromium_without_console_messages(report_page):
    """Every figure rendered (the page's own count after load), no console message at all."""
    done = _run_browser(report_page, "--virtual-time-budget=5000", "--dump-dom")
    assert done.returncode == 0, done.stderr[-2000:]
    rendered, total = rendered_figures(done.stdout)
    assert total >= 7 and rendered == total
    assert console_messages(done.stderr) == []


def test_a_broken_page_fails_the_same_checks(tmp_path):
    """Control: a page with a broken image, a script error and a console.error gives a lower count and both
    messages."""
    _browser()
    text = (ROOT / "asymrotor_cli" / "outputs" / "report_page.py").read_text()
    check = re.search(r'_FIGURE_CHECK = """(.*?)"""', text, re.S)[1]
    page = tmp_path / "broken.html"
    page.write_text('<!DOCTYPE html><html data-figures=""><body><img src="data:image/png;base64,AAAA">'
                    f"<script>{check}</script><script>undefinedFunction();</script>"
                    '<script>console.error("boom")</script></body></html>')
    done = _run_browser(page, "--virtual-time-budget=3000", "--dump-dom")
    rendered, total = rendered_figures(done.stdout)
    assert (rendered, total) == (0, 1)
    messages = console_messages(done.stderr)
    assert len(messages) == 2 and "Uncaught ReferenceError" in messages[0] and "boom" in messages[1], messages


def test_the_screenshot_shows_the_page(report_page, tmp_path):
    """A 1280 x 2000 screenshot: not blank, and the verdict banner's green (#dff3e4) fills a band near the top."""
    import matplotlib.image

    shot = tmp_path / "report.png"
    done = _run_browser(report_page, "--hide-scrollbars", "--window-size=1280,2000", f"--screenshot={shot}")
    assert done.returncode == 0 and shot.exists(), done.stderr[-2000:]
    pixels = matplotlib.image.imread(shot)[:, :, :3]
    assert pixels.shape[:2] == (2000, 1280)
    assert float(pixels.std()) > 0.05  # text, tables and figures, not an empty page
    banner = np.all(np.abs(pixels[:400] - np.array([0xDF, 0xF3, 0xE4]) / 255.0) < 0.02, axis=2)
    assert banner.sum() > 20_000, banner.sum()
