"""Debian's Chromium, headless, as the studio's browser tests and ``benchmarks/studio.py`` drive it (never a
downloaded browser)."""

from __future__ import annotations

from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
# No sandbox (tests run as root), software WebGL (no GPU), and none of Chromium's background traffic
# (the network is closed: its lookups would only fail and slow the start).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
