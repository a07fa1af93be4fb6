import os
import shutil
import sys

import pytest
from background import BACKGROUND, LESSONS_SITE, ONE_THREAD, OWNS_RUNS, RUNS

os.environ.setdefault("MUJOCO_GL", "egl")
if "PYTEST_XDIST_WORKER" in os.environ:  # one of README's two workers: each keeps to one core's threads
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # (torch's and numpy's, here and in what a test starts)
    os.environ.setdefault("TOOLKIT_THREADS", "1")
os.environ.setdefault("TOOLKIT_QUICK", "1")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
IN_BACKGROUND = {"site"}  # the fixtures whose work runs in the background (background.py)


def _waits(item) -> bool:
    return bool(IN_BACKGROUND & set(getattr(item, "fixturenames", ())))


# on two workers, the files that take longest go first (the lessons' file waits for their run, which the
# other worker's tests share the cores with), so that both workers end together
LONG_FIRST = ("test_lessons", "test_classroom", "test_readme", "test_cluster", "test_eval", "test_cli")


def pytest_configure(config):
    if hasattr(config.option, "loadscopereorder"):  # xdist hands the files out in the order collected
        config.option.loadscopereorder = False


def _rank(item) -> int:
    name = item.path.stem
    return LONG_FIRST.index(name) if name in LONG_FIRST else len(LONG_FIRST)


def pytest_collection_modifyitems(session, config, items):
    """Alone, the tests that wait on a background run go last, so the others run while it works; on
    xdist's workers, the files of LONG_FIRST first."""
    items[:] = [i for i in items if not _waits(i)] + [i for i in items if _waits(i)]
    if "PYTEST_XDIST_WORKER" in os.environ:
        items.sort(key=_rank)


def pytest_collection_finish(session):
    """Start the background runs the collected tests need, unless another worker of the session has:
    every lesson (quick, headless, and each with its Try this) and the demo, through `python -m
    toolkit lessons`, one process at a time."""
    if any(_waits(i) for i in session.items):
        cmd = [sys.executable, "-m", "toolkit", "lessons", "--out", LESSONS_SITE, "--jobs", "1", "--try-this"]
        BACKGROUND.add("lessons", cmd, ONE_THREAD)
        BACKGROUND.start()


def pytest_sessionfinish(session, exitstatus):
    others = "PYTEST_XDIST_WORKER" in os.environ  # the other workers' tests may still need the runs
    BACKGROUND.stop(wait=others and exitstatus != pytest.ExitCode.INTERRUPTED)
    if OWNS_RUNS:
        shutil.rmtree(RUNS, ignore_errors=True)


@pytest.fixture(scope="module")
def browser():
    """The system Chromium, driven by Playwright (the pip package alone, no downloaded browser)."""
    if CHROMIUM is None:
        pytest.skip("chromium is not installed (.ci/run installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM, args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"]
        )
        yield b
        b.close()
