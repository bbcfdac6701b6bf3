"""Screenshots of viewer pages with headless Chromium (tests, docs), offline and sandboxed.

The flags keep Chromium off the network (no background requests, component updates, sync or
QUIC) and use a fresh profile per call; WebGL renders in software (SwiftShader).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from ega.errors import EgaError

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chrome")

FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--use-angle=swiftshader", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic",
         "--hide-scrollbars", "--mute-audio")


def find_chromium() -> str | None:
    """Path of a Chromium (or Chrome) executable, or None."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot(url_or_file: str | Path, out: str | Path, size: tuple[int, int] = (800, 600),
               budget_ms: int = 5000, timeout: float = 60.0,
               chromium: str | None = None, tries: int = 2) -> Path:
    """Render a page (a URL or an HTML file) and write a PNG of ``size`` (width, height) [px].

    ``budget_ms`` is Chromium's virtual time budget: how long the page may run scripts and
    fetch its (embedded) data before the picture is taken; a Chromium that has not finished
    after ``timeout`` [s] is killed and started again, ``tries`` times in all.
    """
    exe = chromium or find_chromium()
    if exe is None:
        raise EgaError("no Chromium found (apt-get install chromium): cannot take screenshots")
    target = str(url_or_file)
    if "://" not in target:
        target = Path(target).resolve().as_uri()
    out = Path(out).resolve()
    proc = None
    for _ in range(tries):  # headless Chromium now and then hangs under a virtual-time budget
        with tempfile.TemporaryDirectory(prefix="ega-chromium-") as profile:
            cmd = [exe, *FLAGS, f"--user-data-dir={profile}",
                   f"--window-size={size[0]},{size[1]}", f"--virtual-time-budget={budget_ms}",
                   f"--screenshot={out}", target]
            try:
                proc = subprocess.run(cmd, capture_output=True, timeout=timeout, check=False,
                                      stdin=subprocess.DEVNULL)
                break
            except subprocess.TimeoutExpired:
                continue
    if proc is None:
        raise EgaError(f"Chromium did not finish the screenshot within {timeout} s "
                       f"({tries} tries)")
    if proc.returncode != 0 or not out.is_file():
        tail = proc.stderr.decode("utf-8", "replace").strip().splitlines()[-1:] or [""]
        raise EgaError(f"Chromium failed (status {proc.returncode}): {tail[0]}")
    return out
