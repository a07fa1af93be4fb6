"""The classroom page in a real browser (Playwright with the system Chromium): it loads and draws,
a typed command plans and shows its parse, a bad command shows its message, Execute ends with the
outcome; a second action while one runs is refused; the server listens on 127.0.0.1 only and
leaves no listener after SIGTERM."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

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
    proc = subprocess.Popen(
        [sys.executable, "-m", "toolkit", "classroom", "--port", "8470"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, TOOLKIT_QUICK="1"),
    )
    url, t0 = None, time.time()
    while url is None and time.time() - t0 < 300:
        line = proc.stdout.readline()
        assert line or proc.poll() is None, proc.stderr.read()[-2000:]
        if line.startswith("classroom: http://127.0.0.1:"):
            url = line.split()[1]
    yield proc, url
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def _post(url, body):
    req = urllib.request.Request(url, json.dumps(body).encode(), {"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def _wait_idle(url, timeout=300):
    t0 = time.time()
    while time.time() - t0 < timeout:
        with urllib.request.urlopen(url + "api/status") as r:
            s = json.loads(r.read())
        if not s["running"]:
            return s
        time.sleep(0.2)
    raise AssertionError("the classroom stayed busy")


def _frame_ready(page, min_page=1):
    page.wait_for_function(
        "(n) => { const f = document.getElementById('view'); const t = f.contentWindow && f.contentWindow.toolkitPage;"
        " return t && f.src.endsWith('/page/' + n) || (t && +f.src.split('/').pop() >= n); }",
        arg=min_page,
        timeout=120_000,
    )


def test_the_page_loads_draws_plans_and_executes(server, browser):
    _, url = server
    page = browser.new_page()
    page.goto(url)
    page.wait_for_selector("#objects li", timeout=60_000)
    _frame_ready(page)
    frame = page.frame_locator("#view")
    assert frame.locator("canvas").count() >= 1  # meshcat drew into its canvas
    names = page.locator("#objects li").all_inner_texts()
    assert len(names) >= 2
    page.locator("#objects li").first.hover()  # lights the object up: no error in the page
    found = False
    for where in ("left of", "right of", "in front of", "behind"):  # a direction with a pose, as a class would try
        before = page.eval_on_selector("#view", "f => f.src")
        page.fill("#command", f"put the {names[0]} {where} the {names[1]}")
        page.click("#plan")
        done = (
            "() => document.getElementById('busy').textContent === ''"
            " && document.getElementById('message').textContent.startsWith('planned')"
            f" && document.getElementById('view').src !== {json.dumps(before)}"
        )
        page.wait_for_function(done, timeout=120_000)  # a new page, and the planner idle again
        pred = {"left of": "left_of", "right of": "right_of", "in front of": "in_front_of", "behind": "behind"}[where]
        assert f"({pred}, {names[1]})" in page.inner_text("#parse")
        _frame_ready(page, 2)
        steps = page.evaluate("() => document.getElementById('view').contentWindow.toolkitPage.steps.length")
        assert steps >= 3  # the iterations and the final placement (or why none), to step through
        page.click("#next")
        if "every step found" in page.inner_text("#message"):
            found = True
            break
    assert found, page.inner_text("#message")
    page.click("#execute")
    page.wait_for_function(
        "() => document.getElementById('outcome').textContent.includes('every goal holds')", timeout=300_000
    )
    assert "goal holds after settling" in page.inner_text("#outcome")


def test_a_bad_command_shows_its_message_on_the_page(server, browser):
    _, url = server
    _wait_idle(url)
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
    _, url = server
    s = _wait_idle(url)
    names = [o["name"] for o in s["objects"]]
    code, first = _post(url + "api/plan", {"command": f"put the {names[0]} behind the {names[1]}"})
    code2, second = _post(url + "api/scene", {"seed": 1})
    assert code == 200 and first["running"] == "planning"
    assert code2 == 409 and second["error"].startswith("busy: planning is running")
    _wait_idle(url)
    code3, bad = _post(url + "api/scene", {"seed": 1, "setting": "attic"})
    assert code3 == 400 and "unknown kitchen setting" in bad["error"]


def test_listens_on_loopback_only_and_sigterm_leaves_no_listener(server):
    proc, url = server
    port = int(url.rsplit(":", 1)[1].strip("/"))
    addrs = _listen_addresses(port)
    assert addrs and all(a in ("0100007F", "00000000000000000000000001000000") for a in addrs), addrs
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(60) == 0
    time.sleep(0.3)
    assert not _listening(port)
