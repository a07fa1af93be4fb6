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
    """(process, base URL, token, the URL it printed): one classroom for the module's tests."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "toolkit", "classroom", "--port", "8470"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    printed, t0 = None, time.time()
    while printed is None and time.time() - t0 < 300:
        line = proc.stdout.readline()
        assert line or proc.poll() is None, proc.stderr.read()[-2000:]
        printed = line.split()[1] if line.startswith("classroom: ") else None
    parts = urlsplit(printed)
    assert parts.netloc.startswith("127.0.0.1:") and parts.query.startswith("token=")
    yield proc, f"http://{parts.netloc}/", parts.query.removeprefix("token="), printed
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


def test_the_page_loads_draws_and_its_checked_example_plans_and_executes(server, browser):
    """The page proposes a command it has carried out on a copy of the scene; typed in, it plans, its
    parse is shown; while Execute runs the view's arm moves and a line names the part of the motion,
    and it ends with every goal holding."""
    url = server[3]
    page = browser.new_page()
    page.goto(url)
    page.wait_for_selector("#objects li", timeout=60_000)
    _frame_ready(page)
    frame = page.frame_locator("#view")
    assert frame.locator("canvas").count() >= 1  # meshcat drew into its canvas
    assert len(page.locator("#objects li").all_inner_texts()) >= 2
    page.locator("#objects li").first.hover()  # lights the object up: no error in the page
    page.wait_for_function("() => !document.getElementById('useExample').disabled", timeout=300_000)
    assert page.inner_text("#exampleWhy").startswith("checked"), page.inner_text("#exampleWhy")
    page.click("#useExample")
    example = page.input_value("#command")
    assert example.startswith("put the ")
    before = page.eval_on_selector("#view", "f => f.src")
    page.click("#plan")
    page.wait_for_function(
        "(before) => document.getElementById('busy').textContent === ''"
        " && document.getElementById('message').textContent.startsWith('planned')"
        " && document.getElementById('view').src !== before",
        arg=before,
        timeout=120_000,
    )
    assert "every step found" in page.inner_text("#message")
    assert page.inner_text("#parse").startswith("step 1: (")
    _frame_ready(page, 2)
    robot = (
        "() => { const n = document.getElementById('view').contentWindow.toolkitPage.viewer.scene_tree"
        ".find(['meshcat', 'world', 'robot']); return Object.keys(n.children).map(k =>"
        " n.children[k].object.position.toArray().concat(n.children[k].object.quaternion.toArray())); }"
    )
    still = page.evaluate(robot)
    page.click("#execute")
    page.wait_for_function("() => window.liveFrames >= 5", timeout=120_000)  # the arm followed as it runs
    assert page.inner_text("#progress").startswith("step 1: ")
    moving = page.evaluate(robot)
    assert len(moving) == len(still) and moving != still  # the drawn links moved, no new nodes appeared
    page.wait_for_function(
        "() => document.getElementById('outcome').textContent.includes('every goal holds')", timeout=300_000
    )
    outcome = page.inner_text("#outcome")
    assert "after settling: goal holds" in outcome and "every goal holds at the end: true" in outcome, outcome
    assert {"grasp", "carry"} <= set(page.evaluate("window.livePhases"))


def test_two_students_keep_their_own_scene_and_plan_and_a_refusal_stays_visible(server, browser):
    """Two browsers, two sessions: one makes a scene and plans, the other's page does not change; the
    other's refused Execute keeps its message on the page; a plan opens at its final placement."""
    url = server[3]
    a, b = browser.new_page(), browser.new_page()
    for p in (a, b):
        p.goto(url)
        p.wait_for_selector("#objects li", timeout=120_000)
        _frame_ready(p)
    b_seed, b_src = b.inner_text("#seedShown"), b.eval_on_selector("#view", "f => f.src")
    a.fill("#seed", "7")
    a.click("#newScene")
    a.wait_for_function("() => document.getElementById('seedShown').textContent.startsWith('7 ')", timeout=120_000)
    a.wait_for_function("() => document.getElementById('busy').textContent === ''", timeout=120_000)
    names = a.locator("#objects li").all_inner_texts()
    a.fill("#command", f"put the {names[0]} behind the {names[1]}")
    a.click("#plan")
    b.click("#execute")  # b has planned nothing: refused
    a.wait_for_function(
        "() => document.getElementById('busy').textContent === ''"
        " && document.getElementById('message').textContent.startsWith('planned')",
        timeout=120_000,
    )
    a.wait_for_function(
        "() => { const t = document.getElementById('view').contentWindow.toolkitPage;"
        " return t && t.steps.length > 2 && t.current() === t.steps.length - 1; }",
        timeout=60_000,
    )
    shown = a.frame_locator("#view").locator("#narration, .step.current, body").first.inner_text()
    assert "final" in shown.lower() or "no pose" in shown.lower() or "placement" in shown.lower(), shown[:300]
    assert b.inner_text("#notice").startswith("plan a command first")  # still there, many polls later
    assert (b.inner_text("#seedShown"), b.eval_on_selector("#view", "f => f.src")) == (b_seed, b_src)
    assert not b.inner_text("#parse")


def test_a_bad_command_shows_its_message_on_the_page(server, browser):
    _, base, token, url = server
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
    _, base, token, _ = server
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
    _, base, token, url = server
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
    _, base, token, _ = server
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
    _, base, token, _ = server
    before = _wait_idle(base, token)
    sent = {"X-Token": token, "X-Student": STUDENT, "Content-Type": "application/json", **headers}
    got, reply = _request(base, "POST", "api/scene", body, sent)
    assert got == code and message in reply["error"], reply
    after = _status(base, token)
    assert (after["seed"], after["setting"], after["page"]) == (before["seed"], before["setting"], before["page"])


def test_a_student_can_ask_for_a_kitchen_of_ycb_scans(server):
    _, base, token, _ = server
    student = "student-of-the-ycb-scene"
    _wait_idle(base, token, student=student)
    code, _ = _post(base, token, "api/scene", {"seed": 2, "objects": "ycb"}, student)
    s = _wait_idle(base, token, student=student)
    assert code == 200 and (s["seed"], s["object_set"]) == (2, "ycb") and len(s["objects"]) >= 2
    assert s["message"].startswith("scene 2 (counter): the robot sees")


def test_commands_are_bounded_in_length_and_steps(server):
    _, base, token, _ = server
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
    _, base, token, _ = server
    names = [o["name"] for o in _wait_idle(base, token)["objects"]]
    where = ("left of", "behind", "right of", "in front of", "left of")
    five = " then ".join(f"put the {names[0]} {w} the {names[1]}" for w in where)
    assert _post(base, token, "api/plan", {"command": five})[1]["running"] == "planning"
    code, reply = _post(base, token, "api/cancel", {})
    assert code == 200 and reply["message"].startswith("cancelling")
    assert _wait_idle(base, token, timeout=30)["message"] == "planning cancelled"
    code, reply = _post(base, token, "api/cancel", {})
    assert code == 400 and "nothing to cancel" in reply["error"]


def test_listens_on_loopback_only_and_sigterm_mid_plan_ends_it_cleanly(server):
    proc, base, token, _ = server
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
