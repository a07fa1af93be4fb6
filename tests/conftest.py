import os
import shutil

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("TOOLKIT_QUICK", "1")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def browser():
    """The system Chromium, driven by Playwright (the pip package alone, no downloaded browser)."""
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (.ci/run installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM,
                              args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"])  # fmt: skip
        yield b
        b.close()
