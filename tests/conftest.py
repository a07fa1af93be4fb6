import os
import shutil

import background
import pytest
from background import BACKGROUND, ONE_THREAD

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("TOOLKIT_QUICK", "1")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
IN_BACKGROUND = {"site"}  # the fixtures whose work runs in the background (background.py)


def _waits(item) -> bool:
    return bool(IN_BACKGROUND & set(getattr(item, "fixturenames", ())))


def pytest_collection_modifyitems(session, config, items):
    """The tests that wait on a background run go last, so the others run while it works."""
    items[:] = [i for i in items if not _waits(i)] + [i for i in items if _waits(i)]


def _is_worker(config) -> bool:
    return hasattr(config, "workerinput")  # a pytest-xdist worker


def _is_controller(config) -> bool:
    return not _is_worker(config) and bool(getattr(config.option, "numprocesses", None))


def _lessons_wanted(config) -> bool:
    """Whether the session's arguments take in tests/test_lessons.py (the controller sees no items)."""
    here = os.path.dirname(os.path.abspath(__file__))
    for arg in config.args or [here]:
        path = os.path.abspath(arg.split("::")[0])
        if path in (here, os.path.dirname(here)) or os.path.basename(path) == "test_lessons.py":
            return not config.option.keyword and not config.option.markexpr
    return False


def pytest_configure(config):
    """With pytest-xdist (-n): the controller starts the lessons' run, which every worker reads from
    the controller's shared folder."""
    if _is_worker(config):
        shutil.rmtree(background.SHARED, ignore_errors=True)
        background.use_shared(config.workerinput["toolkit_shared"])
    elif _is_controller(config) and _lessons_wanted(config):
        BACKGROUND.add("lessons", background.LESSONS_RUN, ONE_THREAD)
        BACKGROUND.start()


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    """(pytest-xdist, in the controller) each worker gets the controller's shared folder."""
    node.workerinput["toolkit_shared"] = background.SHARED


def pytest_collection_finish(session):
    """Start the background runs the collected tests need: every lesson (quick, headless, and each
    with its Try this) and the demo, through `python -m toolkit lessons`, one process at a time
    (with -n, the controller has started it; a test that needs it and finds it not started runs it)."""
    if not _is_worker(session.config) and any(_waits(i) for i in session.items):
        BACKGROUND.add("lessons", background.LESSONS_RUN, ONE_THREAD)
        BACKGROUND.start()


def pytest_sessionfinish(session, exitstatus):
    if not _is_worker(session.config):
        BACKGROUND.stop()
        shutil.rmtree(background.SHARED, ignore_errors=True)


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
