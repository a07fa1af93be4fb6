"""Every lesson runs in quick, headless mode and writes its page."""

import os
import pathlib
import subprocess
import sys

import pytest

LESSONS = sorted(p.name for p in (pathlib.Path(__file__).parent.parent / "lessons").glob("[0-9][0-9]_*.py"))


@pytest.mark.parametrize("lesson", LESSONS)
def test_lesson_runs_quick_and_writes_page(lesson, tmp_path):
    env = dict(os.environ, TOOLKIT_QUICK="1")
    path = pathlib.Path(__file__).parent.parent / "lessons" / lesson
    r = subprocess.run(
        [sys.executable, str(path), "--headless", "--out", str(tmp_path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    page = tmp_path / (lesson[:-3] + ".html")
    assert page.exists() and page.stat().st_size > 100_000
    assert "page:" in r.stdout
