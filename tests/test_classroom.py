"""The classroom page in a real browser (Playwright with the system Chromium): it loads from the
printed token URL and draws, a typed command plans and shows its parse, a bad command shows its
message, Execute ends with the outcome; a second action while one runs is refused.  The server
answers only its own Host, Origin and token, reads only bounded JSON bodies field by field,
cancels, listens on 127.0.0.1 only and ends cleanly on SIGTERM, mid-plan included."""

import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import time
from urllib.parse import urlsplit

import pytest


def _listening(port, host="127.0.0.1"):
    with socket.socket() as s:
        s.settimeout(1)
        return s.connect_ex((host, port)) == 0


def _listen_addresses(port):
    """The local addresses of the LISTEN sockets on `port` (from /proc/net/tcp and tcp6)."""
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        for line in open(table).read().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.rsplit(":", 1)
            if state == "0A" and int(p, 16) == port:
                out.append(addr)
    return out


@pytest.fixture(scope="module")
def server():
    """(process, base URL, token, the URL it printed, the instructor's URL): one classroom for the module."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "toolkit", "classroom", "--port", "8470"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    printed, t0 = {}, time.time()
    while len(printed) < 2 and time.time() - t0 < 300:
        line = proc.stdout.readline()
        assert line or proc.poll() is None, proc.stderr.read()[-2000:]
        if line.startswith(("classroom: ", "instructor: ")):
            printed[line.split(":")[0]] = line.split()[1]
    parts = urlsplit(printed["classroom"])
    assert parts.netloc.startswith("127.0.0.1:") and parts.query.startswith("token=")
    base, token = f"http://{parts.netloc}/", parts.query.removeprefix("token=")
    yield proc, base, token, printed["classroom"], printed["instructor"]
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def _request(base, method, path, body=None, headers=None):
    """(status, reply as JSON or text): one request with exactly these headers (Host included)."""
    netloc = urlsplit(base).netloc
    conn = http.client.HTTPConnection(netloc, timeout=60)
    data = body if isinstance(body, bytes) or body is None else json.dumps(body).encode()
    conn.request(method, "/" + path, data, {"Host": netloc, **(headers or {})})
    r = conn.getresponse()
    text = r.read().decode()
    conn.close()
    is_json = r.getheader("Content-Type", "").startswith("application/json")
    return r.status, json.loads(text) if is_json else text


STUDENT = "student-of-the-tests"  # the session these tests drive through the API (a browser's is its cookie)


def _post(base, token, path, body, student=STUDENT):
    headers = {"X-Token": token, "X-Student": student, "Content-Type": "application/json"}
    return _request(base, "POST", path, body, headers)


def _status(base, token, student=STUDENT):
    return _request(base, "GET", "api/status", headers={"X-Token": token, "X-Student": student})[1]


def _wait_idle(base, token, timeout=300, student=STUDENT):
    t0 = time.time()
    while time.time() - t0 < timeout:
        s = _status(base, token, student)
        if not s["running"]:
            return s
        time.sleep(0.2)
    raise AssertionError("the classroom stayed busy")


def _frame_ready(page, min_page=1):
    page.wait_for_function(
        "(n) => { const f = document.getElementById('view'); const t = f.contentWindow && f.contentWindow.toolkitPage;"
        " return t && +new URL(f.src).pathname.split('/').pop() >= n; }",
        arg=min_page,
        timeout=120_000,
    )


def _idle(page, timeout=300_000):
    page.wait_for_function("() => document.getElementById('now').textContent === ''", timeout=timeout)


def _names(page):
    return page.locator("#objects li").all_inner_texts()


def _plan_and_execute(page, command):
    """Type, Plan and (where every step was found) Execute; returns whether it executed."""
    page.fill("#command", command)
    before = page.eval_on_selector("#view", "f => f.src")
    page.click("#plan")
    page.wait_for_function(
        "(b) => document.getElementById('now').textContent === '' && document.getElementById('view').src !== b"
        " && document.getElementById('message').textContent.startsWith('planned')",
        arg=before,
        timeout=120_000,
    )
    if page.is_disabled("#execute"):
        return False
    page.click("#execute")
    page.wait_for_function("() => document.getElementById('now').textContent.startsWith('executing')")
    _idle(page)
    return True


@pytest.fixture(scope="module")
def three_commands(server, browser):
    """One student, 1366 x 768: the checked example, then two commands of their own about the objects
    as the first listing named them, each planned and executed where a pose was found; after each
    Execute: the names, the view's step, the outcome's box, the arm's frames."""
    page = browser.new_page(viewport={"width": 1366, "height": 768})
    page.goto(server[3])
    page.wait_for_selector("#objects li", timeout=120_000)
    _frame_ready(page)
    seed = page.inner_text("#seedShown").split()[0]
    _checked_example(page)
    names = _names(page)
    example, why = page.inner_text("#example"), page.inner_text("#exampleWhy")
    commands = [example, f"put the {names[1]} near the {names[2]}", f"put the {names[0]} near the {names[2]}"]
    after = []
    for command in commands:
        page.fill("#command", command)
        page.wait_for_function("() => document.getElementById('understood').textContent.startsWith('move the ')")
        understood = page.inner_text("#understood")
        executed = _plan_and_execute(page, command)
        row = {"command": command, "understood": understood, "executed": executed, "names": _names(page)}
        if executed:
            page.wait_for_function(
                "() => { const t = document.getElementById('view').contentWindow.toolkitPage;"
                " return t && t.current() === t.steps.length - 1 && t.steps[t.current()].title.startsWith('where');"
                " }",
                timeout=60_000,
            )
            rect = "e => { const r = e.getBoundingClientRect(); return [r.top, r.bottom]; }"
            row.update(
                outcome=page.inner_text("#outcome"),
                box=page.eval_on_selector("#result", rect),
                label=page.frame_locator("#view").locator("#label").inner_text(),
                frames=page.evaluate("window.liveFrames"),
                phases=page.evaluate("window.livePhases"),
                legend=page.frame_locator("#view").locator("#legend").inner_text(),
            )
        after.append(row)
    yield {"seed": seed, "names": names, "example": example, "why": why, "after": after}
    page.close()


def test_the_checked_example_executes_and_every_goal_holds(three_commands):
    first = three_commands["after"][0]
    assert three_commands["why"].startswith("checked") and three_commands["example"].startswith("put the ")
    assert first["executed"] and "the goal holds" in first["outcome"] and "Every goal holds." in first["outcome"]


def test_objects_keep_their_names_through_three_commands(three_commands):
    names, after = three_commands["names"], three_commands["after"]
    assert sum(r["executed"] for r in after) >= 2, after  # Executes between the first listing and the third
    for row in after:
        assert sorted(row["names"]) == sorted(names), (names, row["names"])
        assert row["understood"].startswith("move the "), row  # the first listing's names still name them
        if row["executed"]:
            assert all(n in row["legend"] for n in row["names"])  # the legend reads the same names


def test_after_execute_the_view_is_at_the_end_state_and_the_outcome_is_above_the_fold(three_commands):
    for row in [r for r in three_commands["after"] if r["executed"]]:
        assert "where it ended" in row["label"], row["label"]
        top, bottom = row["box"]
        assert 0 <= top < bottom <= 768, row["box"]  # seen at 1366 x 768 without scrolling
        assert " cm from its planned pose" in row["outcome"] or "was not moved" in row["outcome"]


def test_the_arm_is_followed_frame_by_frame_with_its_phases_named(three_commands):
    first = three_commands["after"][0]
    assert first["frames"] >= 10 and {"grasp", "lift", "carry", "place"} <= set(first["phases"]), first


def test_a_second_student_s_page_stays_as_it_was_and_a_refusal_stays_visible(server, browser):
    a, b = browser.new_context().new_page(), browser.new_context().new_page()
    for p in (a, b):
        p.goto(server[3])
        p.wait_for_selector("#objects li", timeout=120_000)
        _frame_ready(p)
    b_seed, b_src = b.inner_text("#seedShown"), b.eval_on_selector("#view", "f => f.src")
    a.fill("#seed", "7")
    a.click("#newScene")
    a.wait_for_function("() => document.getElementById('seedShown').textContent.startsWith('7 ')", timeout=120_000)
    b.evaluate("act('/api/execute', {})")  # b has planned nothing: refused
    b.wait_for_timeout(1000)  # polls later
    assert b.inner_text("#notice").startswith("plan a command first")
    assert (b.inner_text("#seedShown"), b.eval_on_selector("#view", "f => f.src")) == (b_seed, b_src)
    a.context.close(), b.context.close()


def test_the_parse_is_a_sentence_and_the_placeholder_names_objects_here(server, browser):
    page = browser.new_page()
    page.goto(server[3])
    page.wait_for_selector("#objects li", timeout=120_000)
    names = _names(page)
    assert page.get_attribute("#command", "placeholder") == f"e.g. put the {names[0]} left of the {names[1]}"
    page.fill("#command", f"can you stack the {names[0]} on the {names[1]} please")
    page.wait_for_function("() => document.getElementById('understood').textContent.startsWith('move')")
    assert page.inner_text("#understood") == f"move the {names[0]} on top of the {names[1]}"
    page.close()


def test_cancel_during_execute_stops_the_arm_within_a_second(server, browser, three_commands):
    """On a fresh scene of three_commands' seed, whose example the board has checked already."""
    _, base, token, url, _ = server
    page = browser.new_page()
    page.goto(url)
    page.wait_for_selector("#objects li", timeout=120_000)
    _idle(page)
    seed = three_commands["seed"]
    page.fill("#seed", seed)
    page.click("#newScene")
    page.wait_for_function("(s) => document.getElementById('seedShown').textContent.startsWith(s + ' ')", arg=seed)
    _idle(page)
    _checked_example(page)
    page.click("#useExample")
    page.click("#plan")
    page.wait_for_function("() => !document.getElementById('execute').disabled", timeout=120_000)
    page.click("#execute")
    page.wait_for_function("() => ['lift', 'carry'].includes(window.livePhases.slice(-1)[0])", timeout=120_000)
    student = page.context.cookies()
    sid = next(c["value"] for c in student if c["name"] == "toolkit_student")
    page.click("#cancel")
    clicked, last, n = time.time(), time.time(), None
    while time.time() - clicked < 4:
        r = _request(base, "GET", "api/live", headers={"X-Token": token, "X-Student": sid})[1]
        if r.get("n") != n:
            n, last = r.get("n"), time.time()
        time.sleep(0.05)
    assert last - clicked <= 1.0, last - clicked  # no new frame of the arm a second after the click
    _idle(page)
    message = page.inner_text("#message")
    assert message.startswith("Execute cancelled: stopped at step 1, during "), message
    assert "the scene stays as the simulation left it" in message
    page.close()


def _checked_example(page):
    """Wait for Try this; where the scene has no working example, New scene (the next seed) until one does."""
    for _ in range(4):
        page.wait_for_function(
            "() => !document.getElementById('useExample').disabled"
            " || document.getElementById('tryNew').style.display === ''",
            timeout=300_000,
        )
        if not page.is_disabled("#useExample"):
            return
        assert page.inner_text("#example").startswith("no working example found")
        page.click("#tryNew")
        page.wait_for_function("() => document.getElementById('useExample').disabled", timeout=60_000)
    raise AssertionError("four scenes in a row had no working example")


def test_two_students_get_their_own_seeds_and_each_try_this_executes(server, browser, three_commands):
    """The first student is three_commands' (its first command the checked example, executed with
    every goal holding: test_the_checked_example_executes...); the second joins here."""
    first = three_commands["after"][0]
    assert first["command"] == three_commands["example"] and "Every goal holds." in first["outcome"]
    context = browser.new_context()  # a browser of its own: a student of its own
    page = context.new_page()
    page.goto(server[3])
    page.wait_for_selector("#objects li", timeout=120_000)
    seed = page.inner_text("#seedShown").split()[0]
    _checked_example(page)
    page.click("#useExample")
    assert _plan_and_execute(page, page.input_value("#command"))
    assert "Every goal holds." in page.inner_text("#outcome")
    context.close()
    assert seed != three_commands["seed"]


def test_the_instructors_page_lists_the_students_and_its_demo_reaches_every_one(server, browser):
    _, base, token, url, instructor = server
    probe, other = "student-probing-scene-3", "student-watching-the-demo"
    _wait_idle(base, token, student=probe)  # their first call made their session and its first scene
    assert _post(base, token, "api/scene", {"seed": 3}, probe)[0] == 200
    names = [o["name"] for o in _wait_idle(base, token, student=probe)["objects"]]
    _wait_idle(base, token, student=other)  # a second student, on a scene of their own
    page = browser.new_page()
    page.goto(instructor)
    page.wait_for_function("() => document.querySelectorAll('#rows tr').length >= 2", timeout=60_000)
    rows = page.locator("#rows tr").all_inner_texts()
    assert len({r.split()[1] for r in rows}) == len(rows) >= 2 and all(r.startswith("student ") for r in rows)
    page.fill("#seed", "3")
    command = f"put the {names[0]} left of the {names[1]}"
    page.fill("#command", command)
    page.click("#send")
    page.wait_for_function("() => document.getElementById('said').textContent.startsWith('sent to')")
    reached = int(page.inner_text("#said").split()[2])
    assert reached == len(rows)
    for student in (probe, other):
        t0 = time.time()
        while time.time() - t0 < 300 and (
            _status(base, token, student)["typed"] != command or _status(base, token, student)["running"]
        ):
            time.sleep(0.2)
    for student in (probe, other):
        s = _status(base, token, student)
        assert s["seed"] == 3 and s["typed"] == command and s["message"].startswith("planned"), s
    page.wait_for_function(
        "(c) => [...document.querySelectorAll('#rows tr')].every(r => r.textContent.includes(c))", arg=command
    )
    page.close()


def test_a_students_token_does_not_open_the_instructors_page(server):
    _, base, token, url, instructor = server
    mine = urlsplit(instructor).query.removeprefix("token=")
    assert mine != token
    assert mine not in _request(base, "GET", "?token=" + token)[1]  # the students' page does not carry it
    for path in ("instructor?token=" + token, "api/instructor/status"):
        code, reply = _request(base, "GET", path, headers={"X-Token": token, "Cookie": "toolkit_token=" + token})
        assert code == 403 and "token" in reply["error"], (path, reply)
    code, _ = _request(base, "POST", "api/instructor/demo", {"seed": 1, "command": "x"}, {"X-Token": token})
    assert code == 403
    assert _request(base, "GET", "api/status", headers={"X-Token": mine, "X-Student": STUDENT})[0] == 403
    assert _request(base, "GET", "api/instructor/status", headers={"X-Token": mine})[0] == 200


def test_a_bad_command_shows_its_message_on_the_page(server, browser):
    _, base, token, url, _ = server
    _wait_idle(base, token)
    page = browser.new_page()
    page.goto(url)
    page.wait_for_selector("#objects li", timeout=60_000)
    page.fill("#command", "put the cookie box near the mug")
    page.wait_for_function("() => document.getElementById('understood').textContent.includes('cookie')")  # as typed
    page.click("#plan")
    page.wait_for_function("() => document.getElementById('message').textContent.includes('cookie')")
    text = page.inner_text("#message")
    assert "I do not know the word 'cookie'" in text and "The objects here are:" in text


def test_a_second_action_while_one_runs_is_refused(server):
    _, base, token, *_ = server
    s = _wait_idle(base, token)
    names = [o["name"] for o in s["objects"]]
    code, first = _post(base, token, "api/plan", {"command": f"put the {names[0]} behind the {names[1]}"})
    code2, second = _post(base, token, "api/scene", {"seed": 1})
    assert code == 200 and first["running"] == "planning"
    assert code2 == 409 and second["error"].startswith("busy: planning is running")
    _wait_idle(base, token)
    code3, bad = _post(base, token, "api/scene", {"seed": 1, "setting": "attic"})
    assert code3 == 400 and "unknown setting" in bad["error"]


def test_the_printed_url_answers_the_page_and_nothing_answers_without_its_token(server):
    _, base, token, url, _ = server
    code, text = _request(base, "GET", "?token=" + token)
    assert code == 200 and "<title>Semantic placement: classroom</title>" in text  # the page itself, no redirect
    for path, headers in (("", {}), ("api/status", {}), ("api/status", {"X-Token": token[:-1] + "x"})):
        code, reply = _request(base, "GET", path, headers=headers)
        assert code == 403 and "token" in reply["error"], (path, reply)
    assert _request(base, "GET", "api/status", headers={"X-Token": token, "X-Student": STUDENT})[0] == 200
    code, reply = _request(base, "GET", "api/status", headers={"X-Token": token})
    assert code == 400 and "open the classroom's page first" in reply["error"]
    code, _ = _request(base, "GET", "page/1", headers={"Cookie": "toolkit_token=" + token})
    assert code in (200, 404)  # the page's frames carry the cookie the page was given


@pytest.mark.parametrize("host", ["evil.example", "evil.example:{port}", "127.0.0.2:{port}", "localhost:1"])
def test_a_foreign_or_rebinding_host_is_refused(server, host):
    _, base, token, *_ = server
    port = urlsplit(base).port
    code, reply = _request(base, "GET", "api/status", headers={"Host": host.format(port=port), "X-Token": token})
    assert code == 403 and "answers only at" in reply["error"]
    local = {"Host": f"localhost:{port}", "X-Token": token, "X-Student": STUDENT}
    assert _request(base, "GET", "api/status", headers=local)[0] == 200


@pytest.mark.parametrize(
    "headers, body, code, message",
    [
        ({"Origin": "http://evil.example"}, {"seed": 2}, 403, "another web page"),
        ({"Origin": "http://127.0.0.1:1"}, {"seed": 2}, 403, "another web page"),
        ({"Content-Type": "text/plain"}, b'{"seed": 2}', 415, "application/json"),
        ({"Content-Type": "application/x-www-form-urlencoded"}, b"seed=2", 415, "application/json"),
        ({}, b'{"seed": 2, "pad": "' + b"x" * 70_000 + b'"}', 413, "at most 65536"),
        ({}, b"not json", 400, "not JSON"),
        ({}, b"[1, 2]", 400, "a JSON object"),
        ({}, b'"seed"', 400, "a JSON object"),
        ({}, {"seed": 1.7}, 400, "whole number from 0 to 2147483647"),
        ({}, {"seed": True}, 400, "whole number"),
        ({}, {"seed": -1}, 400, "whole number"),
        ({}, {"seed": 2**31}, 400, "whole number"),
        ({}, {"seed": 1e30}, 400, "whole number"),
        ({}, {"seed": None}, 400, "whole number"),
        ({}, {"seed": [1]}, 400, "whole number"),
        ({}, {"seed": 2, "setting": ["drawer"]}, 400, "unknown setting"),
        ({}, {"seed": 2, "colour": "red"}, 400, "unknown field 'colour'"),
        ({}, {"seed": 2, "objects": "lego"}, 400, "unknown objects"),
    ],
)
def test_a_refused_scene_request_says_why_and_leaves_the_session_as_it_was(server, headers, body, code, message):
    _, base, token, *_ = server
    before = _wait_idle(base, token)
    sent = {"X-Token": token, "X-Student": STUDENT, "Content-Type": "application/json", **headers}
    got, reply = _request(base, "POST", "api/scene", body, sent)
    assert got == code and message in reply["error"], reply
    after = _status(base, token)
    assert (after["seed"], after["setting"], after["page"]) == (before["seed"], before["setting"], before["page"])


def test_a_student_can_ask_for_a_kitchen_of_ycb_scans(server):
    _, base, token, *_ = server
    student = "student-of-the-ycb-scene"
    _wait_idle(base, token, student=student)
    code, _ = _post(base, token, "api/scene", {"seed": 2, "objects": "ycb"}, student)
    s = _wait_idle(base, token, student=student)
    assert code == 200 and (s["seed"], s["object_set"]) == (2, "ycb") and len(s["objects"]) >= 2
    assert s["message"].startswith("scene 2 (counter, ycb objects): the robot sees")


def test_commands_are_bounded_in_length_and_steps(server):
    _, base, token, *_ = server
    _wait_idle(base, token)
    code, reply = _post(base, token, "api/plan", {"command": "put the mug left of the box " * 20})
    assert code == 400 and "at most 500" in reply["error"]
    for text, why in (("then", "has no step"), ("; ; ;", "has no step"), ("then then then", "has no step")):
        assert why in _post(base, token, "api/parse", {"command": text})[1]["problem"]
    names = [o["name"] for o in _status(base, token)["objects"]]
    six = " then ".join(f"put the {names[0]} left of the {names[1]}" for _ in range(6))
    assert "at most 5 steps" in _post(base, token, "api/parse", {"command": six})[1]["problem"]
    code, reply = _post(base, token, "api/plan", {"command": six})
    assert code == 200 and reply["running"] is None and "at most 5 steps" in reply["message"]


def test_cancel_stops_a_running_plan(server):
    _, base, token, *_ = server
    names = [o["name"] for o in _wait_idle(base, token)["objects"]]
    where = ("left of", "behind", "right of", "in front of", "left of")
    five = " then ".join(f"put the {names[0]} {w} the {names[1]}" for w in where)
    assert _post(base, token, "api/plan", {"command": five})[1]["running"] == "planning"
    code, reply = _post(base, token, "api/cancel", {})
    assert code == 200 and reply["message"].startswith("cancelling")
    assert _wait_idle(base, token, timeout=30)["message"] == "planning cancelled: stopped while planning step 1"
    code, reply = _post(base, token, "api/cancel", {})
    assert code == 400 and "nothing to cancel" in reply["error"]


def test_listens_on_loopback_only_and_sigterm_mid_plan_ends_it_cleanly(server):
    proc, base, token, *_ = server
    port = urlsplit(base).port
    addrs = _listen_addresses(port)
    assert addrs and all(a in ("0100007F", "00000000000000000000000001000000") for a in addrs), addrs
    names = [o["name"] for o in _wait_idle(base, token)["objects"]]
    _post(base, token, "api/plan", {"command": f"put the {names[0]} behind the {names[1]}"})
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(60) == 130
    assert "terminate called" not in proc.stderr.read()
    time.sleep(0.3)
    assert not _listening(port)
