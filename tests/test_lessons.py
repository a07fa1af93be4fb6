"""Every lesson runs (quick, headless) through `python -m toolkit lessons`, which writes their pages and the
start page; each lesson's "Try this" runs too; and the pages are driven in a real browser (Playwright
with the system Chromium): Next changes the picture before any Play, the text and the legend are in the
page, every link of the start page opens a page that draws, and the planner's step k shows iteration k."""

import json
import pathlib
import re
import shlex
import time

import numpy as np
import pytest
from background import BACKGROUND, LESSONS_SITE

from toolkit.exercises import CATALOGUE

ROOT = pathlib.Path(__file__).parent.parent
LESSONS = sorted(p.stem for p in (ROOT / "lessons").glob("[0-9][0-9]_*.py"))


@pytest.fixture(scope="module")
def site():
    """Every lesson's page and its Try this's, and the demo's: `python -m toolkit lessons --try-this`,
    run in the background from the session's start (conftest.py)."""
    rc, log = BACKGROUND.result("lessons")
    assert rc == 0, log[-3000:]
    return pathlib.Path(LESSONS_SITE)


@pytest.mark.parametrize("lesson", LESSONS)
def test_every_lesson_writes_its_page_its_figures_and_a_try_this(site, lesson):
    s = json.loads((site / lesson / "summary.json").read_text())
    page = site / lesson / s["page"]
    assert page.exists() and page.stat().st_size > 100_000
    assert s["title"].startswith("Lesson") and s["summary"] and s["figures"] and s["try_this"]
    text = page.read_text()
    assert "Try this" in text and shlex.split(s["try_this"])[0] in text
    for number, (_, _, of, _) in CATALOGUE.items():  # the lesson's exercises, linked by their commands
        assert (f"python -m toolkit exercise {number} --out my_work" in text) == (of == lesson)


def _words(step) -> str:
    return " ".join([step["title"], *step["notes"]])


@pytest.mark.parametrize("lesson", LESSONS)
def test_each_steps_words_are_about_what_it_draws(site, lesson):
    """A step that draws iteration k's layers says "iteration k"; narration that names iteration k
    sits under the step that draws it; a step that draws task t's scene names task t."""
    steps = json.loads((site / lesson / "steps.json").read_text())["steps"]
    for step in steps:
        drawn = {int(m.group(1)) for m in map(re.compile(r"(?:^|/)iter(\d+)(?:/|$)").search, step["layers"]) if m}
        for k in drawn:
            assert f"iteration {k}" in _words(step), (lesson, step["title"], k)
        for note in step["notes"]:
            named = {int(k) for k in re.findall(r"^iteration (\d+)", note)}
            assert named <= drawn or not any("iter" in layer for s in steps for layer in s["layers"]), (lesson, note)
        tasks = {int(m.group(1)) for m in map(re.compile(r"^task(\d+)/").search, step["layers"]) if m}
        assert all(f"task {t}" in step["title"] for t in tasks), (lesson, step["title"], tasks)


def test_lesson_09_plans_live_the_tasks_where_the_rows_part_and_they_are_the_recorded_rows(site):
    s = json.loads((site / "09_ablations" / "summary.json").read_text())
    matched, of = s["figures"]["live rows that match the record"].split(" of ")
    assert int(of) >= 5 and matched == of  # every live plan judged as the shipped run judged it
    steps = json.loads((site / "09_ablations" / "steps.json").read_text())["steps"]
    assert steps[0]["title"].startswith("Table 1 on 100 tasks (recorded in ")
    parted = [st for st in steps if "succeeds and stands," in st["title"] and "not:" in st["title"]]
    assert parted and all("put the " in st["title"] for st in parted)  # the task in words is the task shown


def test_the_start_page_lists_every_exercise(site):
    text = (site / "index.html").read_text()
    assert "<h2>Exercises</h2>" in text
    assert all(f"python -m toolkit check {n}</code>" in text for n in CATALOGUE)


def test_lesson_05_plots_touching_against_the_seen_gap(site):
    s = json.loads((site / "05_relation_predictor" / "summary.json").read_text())
    wrong, of = s["figures"]["touching: pairs p_rho gets wrong"].split(" of ")
    assert 0 <= int(wrong) <= int(of) and int(of) > 20  # the pairs of the quick mode's two scenes
    assert (site / "05_relation_predictor" / "touching.png").stat().st_size > 10_000


@pytest.mark.parametrize("lesson", LESSONS)
def test_each_try_this_runs(site, lesson):
    """The lesson's script with its "Try this" options, run as `python lessons/<lesson>.py <options>`,
    writes its page and its figures."""
    s = json.loads((site / lesson / "summary.json").read_text())
    tried = json.loads((site / lesson / "try_this" / "summary.json").read_text())
    assert (site / lesson / "try_this" / tried["page"]).stat().st_size > 100_000
    assert tried["name"] == s["name"] and tried["figures"]


def _load(browser, path):
    """A page opened on a lesson's file, and the list its script errors go into."""
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"file://{path}", wait_until="commit")
    return page, errors


def _ready(page, errors):
    """Wait until the page's script has set up the view and drawn it; no script error on the way."""
    page.wait_for_function("window.toolkitPage !== undefined", timeout=60_000)
    page.wait_for_timeout(800)
    assert not errors, errors


def _open(browser, path):
    page, errors = _load(browser, path)
    _ready(page, errors)
    return page


def _view(page):
    """The 3D view's pixels (H, W, 3)."""
    import cv2

    png = page.locator("#meshcat-pane").screenshot()
    return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR).astype(int)


def _draws(img):
    """A drawn scene, not the empty gradient: many distinct colours in the view (each channel in 32
    levels, the three packed in one number)."""
    q = img.reshape(-1, 3) // 8
    return len(np.unique((q[:, 0] << 10) | (q[:, 1] << 5) | q[:, 2])) > 200


def test_next_changes_the_picture_before_any_play(site, browser):
    page = _open(browser, site / "08_planner" / "08_planner.html")
    first = _view(page)
    page.click("text=Next")  # no Play pressed: seeking works at once
    page.wait_for_timeout(800)
    second = _view(page)
    assert page.evaluate("toolkitPage.current()") == 1
    assert (np.abs(first - second).max(-1) > 30).mean() > 0.004  # another iteration's samples: thousands of pixels
    page.keyboard.press("ArrowLeft")
    page.wait_for_timeout(500)
    assert page.evaluate("toolkitPage.current()") == 0
    assert "active" in page.get_attribute("#step0", "class")


def test_the_text_the_narration_and_the_legend_are_in_the_page(site, browser):
    s = json.loads((site / "08_planner" / "summary.json").read_text())
    page = _open(browser, site / "08_planner" / s["page"])
    text = page.inner_text("#text")
    assert s["title"] in text and "Eq. 1" in text and "iteration 0:" in text and "result:" in text
    legend = page.inner_text("#legend")
    assert "(query)" in legend and "(anchor)" in legend and "elite" in legend and "final placement" in legend
    assert "The task: put the" in text


def test_every_link_of_the_start_page_opens_a_page_that_draws(site, browser):
    index = _open_plain(browser, site / "index.html")
    links = index.eval_on_selector_all("a.card", "els => els.map(e => e.getAttribute('href'))")
    assert len(links) == len(LESSONS) + 1 and "demo/demo.html" in links
    thumbs = index.eval_on_selector_all("a.card img", "els => els.map(e => e.getAttribute('src'))")
    assert len(thumbs) == len(links)  # every card has its picture, and each its own
    assert len({(site / t).read_bytes() for t in thumbs}) == len(thumbs)
    summaries = index.eval_on_selector_all("a.card p:first-of-type", "els => els.map(e => e.textContent)")
    assert all(s and not s.lstrip().startswith("python ") for s in summaries), summaries
    pages = [(href, _load(browser, site / href)) for href in links]  # all loading at once
    for href, (page, errors) in pages:
        page.wait_for_function("window.toolkitPage !== undefined", timeout=60_000)
        t0 = time.time()  # drawn once its view has many colours (within 10 s; it has been loading all along)
        while not (drawn := _draws(_view(page))) and time.time() - t0 < 10:
            page.wait_for_timeout(100)
        assert drawn and not errors, (href, errors)
        top, title_at = page.evaluate(
            "() => { const t = document.getElementById('text'); return [t.scrollTop,"
            " t.querySelector('h1').getBoundingClientRect().top]; }"
        )
        assert top == 0 and 0 <= title_at < 80, (href, top, title_at)  # the page opens at its title
        page.close()


def _open_plain(browser, path):
    page = browser.new_page()
    page.goto(f"file://{path}")
    return page


def test_the_planners_step_k_shows_iteration_k(site, browser):
    page = _open(browser, site / "08_planner" / "08_planner.html")
    steps = page.evaluate("toolkitPage.steps.map(s => s.title)")
    iters = [k for k, t in enumerate(steps) if t.startswith("iteration")]
    assert len(iters) >= 2
    for n, k in enumerate(iters):
        page.evaluate(f"toolkitPage.go({k})")
        page.wait_for_timeout(300)
        shown = page.evaluate(f"""[...Array({len(iters)}).keys()].map(j => {{
            var node = toolkitPage.viewer.scene_tree.find(["meshcat", "plan", "iter" + j, "samples"]);
            return node.object.visible; }})""")
        assert shown == [j == n for j in range(len(iters))], (k, shown)


def _cards(site, lesson):
    """[(title, narration)] of a lesson page's step cards, in order."""
    import html
    import re

    s = json.loads((site / lesson / "summary.json").read_text())
    text = (site / lesson / s["page"]).read_text()
    found = re.findall(r'<div class="step" id="step\d+"[^>]*><b>step \d+: (.*?)</b>(.*?)</div>', text, re.S)
    return [(html.unescape(t), html.unescape(re.sub(r"<[^>]+>", " ", n))) for t, n in found]


def _card(cards, starts):
    return next(n for t, n in cards if t.startswith(starts))


def test_each_narration_sits_with_the_step_it_describes(site):
    c01 = _cards(site, "01_kitchen_world")
    assert "objects:" in _card(c01, "objects at their drop poses") and "settled after" not in c01[0][1]
    assert "settled after" in _card(c01, "after settling")
    assert "largest drift" in _card(c01, "500 steps later")
    c03 = _cards(site, "03_predicates")
    assert "->" in _card(c03, "the whole cloud")
    pairs = [(t, n) for t, n in c03 if ": truth" in t]
    assert pairs
    for title, notes in pairs:  # "left_of(2,3): truth True, ..." narrated as "disagree on left_of(2, 3): ..."
        name, ij = title.split(":")[0].rstrip(")").split("(")
        assert f"disagree on {name}({ij.replace(',', ', ')})" in notes, (title, notes)
        assert notes.count("disagree on") == 1
    c10 = _cards(site, "10_pick_and_place")
    assert "placement:" in _card(c10, "support check") and "motion:" not in _card(c10, "support check")
    assert "motion:" in _card(c10, "pick and place") and "waypoint" in _card(c10, "pick and place")


def test_numbers_in_the_narration_have_two_or_three_significant_digits(site):
    import re

    for lesson in LESSONS:
        for title, notes in _cards(site, lesson):
            numbers = re.findall(r"\d+\.\d+", title + notes)
            long = [x for x in numbers if len(x.replace(".", "").lstrip("0")) > 3]
            assert not long, (lesson, title, long)
