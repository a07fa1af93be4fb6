import base64
import http.client
import json
import os
import re
import shutil
import time
import urllib.request

import numpy as np
import pytest
import umsgpack

from toolkit import viewer
from toolkit.world import scene as W
from toolkit.world import sensing

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def page_commands(html):
    blobs = json.loads(re.search(r"var COMMANDS = (\[.*?\]);", html, re.S).group(1))
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def recorded_page(path, steps=3):
    w = W.random_world(2)
    with sensing.Sensor(w) as s:
        obs = s.observe()
    v = viewer.Viewer(title="test")
    v.look_at()
    v.world(w)
    keep = obs.points[:, 2] > -0.3
    for n in range(steps):
        v.step(f"step {n}")
        v.cloud(f"cloud/{n}", obs.points[keep], obs.labels[keep], size=0.012)
    viewer.save(v.recording(), str(path))
    return v, obs


def test_recorded_page_gives_each_step_its_stretch_of_the_timeline(tmp_path):
    v, _ = recorded_page(tmp_path / "p.html", steps=4)
    html = open(tmp_path / "p.html").read()
    assert "MeshCat.Viewer" in html and "<script src" not in html  # self-contained
    anim = [c for c in page_commands(html) if c["type"] == "set_animation"]
    assert len(anim) == 1
    per_step = int(viewer.meshcat_viewer.STEP_SECONDS * viewer.meshcat_viewer.FPS)
    times = {k["time"] for clip in anim[0]["animations"] for t in clip["clip"]["tracks"] for k in t["keys"]}
    assert max(times) + 1 == 4 * per_step == v.n_frames
    assert [s.first for s in v.steps] == [0, per_step, 2 * per_step, 3 * per_step]


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (.ci/run installs it)")
def test_browser_shows_the_scene(tmp_path):
    """The recorded page, opened from disk in Chromium, draws the scene, each object in its own colour."""
    import cv2
    from playwright.sync_api import sync_playwright

    _, obs = recorded_page(tmp_path / "p.html", steps=1)
    colours = (255 * np.array([o.rgba[:3] for o in W.random_world(2).spec.objects])).astype(int)
    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM, args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"]
        )
        page = b.new_page(viewport={"width": 1200, "height": 800})
        page.goto(f"file://{tmp_path / 'p.html'}")
        page.wait_for_function("window.toolkitPage !== undefined", timeout=60_000)
        page.wait_for_timeout(800)
        png = page.locator("#meshcat-pane").screenshot()
        b.close()
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)[..., ::-1].astype(int)
    assert img.std() > 10  # not blank
    found = sum((np.abs(img - rgb).max(-1) < 40).sum() > 20 for rgb in colours)  # objects in their mesh colours
    assert found >= 2, "the objects' colours are missing from the screenshot"


def _upgrade(port, host, origin, path="/"):
    """The status of a websocket handshake (or a GET of `path`) with this Host and Origin."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    headers = {"Host": host, "Connection": "Upgrade", "Upgrade": "websocket", "Sec-WebSocket-Version": "13"}
    headers["Sec-WebSocket-Key"] = base64.b64encode(os.urandom(16)).decode()
    if origin is not None:
        headers["Origin"] = origin
    conn.request("GET", path, headers=headers if path == "/" else {"Host": host})
    status = conn.getresponse().status
    conn.close()
    return status


def test_live_server_starts_on_loopback_and_stops(tmp_path):
    v = viewer.Viewer(live=True, port=7311)
    pid = v.proc.pid
    port = int(re.search(r":(\d+)/", v.url).group(1))
    assert v.url.startswith("http://127.0.0.1:")
    assert urllib.request.urlopen(v.url, timeout=10).status == 200
    listen = [l.split() for l in open("/proc/net/tcp").read().splitlines()[1:]]
    local = [l[1] for l in listen if l[3] == "0A" and int(l[1].split(":")[1], 16) == port]
    assert local and all(a.split(":")[0] == "0100007F" for a in local)  # 127.0.0.1 only
    v.points("p", np.zeros((3, 3)), np.ones((3, 3)))
    here = f"127.0.0.1:{port}"
    assert _upgrade(port, here, f"http://{here}") == 101  # the page's own websocket
    assert _upgrade(port, here, "http://evil.example") == 403  # another site's page
    assert _upgrade(port, f"evil.example:{port}", f"http://evil.example:{port}") == 403  # a rebinding page
    assert _upgrade(port, "evil.example", None, path="/static/") == 403
    v.close()
    time.sleep(0.2)
    assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"
    with pytest.raises(OSError):
        urllib.request.urlopen(v.url, timeout=2)
