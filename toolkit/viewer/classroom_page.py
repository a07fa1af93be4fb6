"""The classroom's page: the 3D view (a lesson-style page in a frame) and beside it the controls.

The frame shows the newest page the session made (scene, plan, execution; an execution opens at
its end state, its replay one click away).  The panel, top down: what runs now (the queue's place,
the arm's phase), the outcome in words, the checked example to try, the command box with its
parse as a sentence, the messages, the objects by the names the robot gave them (pointing at one
lights it up in the view), the scene's seed and setting.  The panel asks the server for its
status a few times a second; while Execute runs, the view is framed on the arm and what it moves
and follows it frame by frame (/api/live).
"""

import html

POLL_MS = 300  # our choice: how often the panel asks the server what changed
LIVE_MS = 40  # our choice: how often the view asks for the arm's newest frame while Execute runs (25 a second)

STYLE = """
body { margin: 0; display: flex; height: 100vh; font: 14px/1.35 system-ui, sans-serif; color: #222; }
#view { flex: 1; border: 0; height: 100vh; }
#panel { width: 380px; padding: 8px 12px; overflow-y: auto; background: #f7f5f0; border-left: 1px solid #ccc; }
h1 { font-size: 16px; margin: 2px 0 6px; } h2 { font-size: 13px; margin: 10px 0 3px; color: #555; }
input[type=text] { width: 100%; box-sizing: border-box; padding: 5px; font-size: 14px; }
button { margin: 3px 4px 3px 0; padding: 4px 10px; } select, input[type=number] { margin: 2px 0; }
#objects li { cursor: pointer; padding: 1px 4px; } #objects li:hover { background: #ffe97a; }
#objects { margin: 2px 0; padding-left: 20px; }
#message { white-space: pre-wrap; padding: 5px; background: #fff; border: 1px solid #ddd; min-height: 1.5em; }
#parse, #understood { white-space: pre-wrap; }
#now { min-height: 1.3em; font-weight: bold; color: #b45309; }
#result { display: none; padding: 6px 8px; background: #fff; border: 2px solid #888; border-radius: 4px; }
#result.good { border-color: #2f9e44; } #result.bad { border-color: #c92a2a; }
#outcome { white-space: pre-wrap; }
#notice { color: #b91c1c; white-space: pre-wrap; }
.hint { color: #666; font-size: 12px; }
"""

SCRIPT = """
const view = document.getElementById("view"), $ = (id) => document.getElementById(id);
const TOKEN = new URLSearchParams(location.search).get("token") || "";  // the server's, from its URL
let page = -1, typed = "", last = {};
function tp() { try { return view.contentWindow.toolkitPage; } catch (e) { return null; } }
function light(seg, on) {
  const t = tp(); if (!t) return;
  t.viewer.handle_command({type: "set_property", path: "/meshcat/highlight/" + seg, property: "visible", value: on});
  t.viewer.set_dirty();
}
view.addEventListener("load", () => {
  const t = tp(); if (!t) return;
  for (const o of last.objects || []) light(o.segment, false);
  t.go(view.dataset.kind === "scene" ? 0 : t.steps.length - 1);  // a plan at its placement, an execution at its end
});
async function call(url, body) {
  const post = body !== undefined;
  const r = await fetch(url, {method: post ? "POST" : "GET", body: post ? JSON.stringify(body) : undefined,
                              headers: {"Content-Type": "application/json", "X-Token": TOKEN}});
  const s = await r.json();
  if (s.error) $("notice").textContent = s.error;  // stays until this student's next action
  return s;
}
async function act(url, body) { $("notice").textContent = ""; show(await call(url, body)); }
function frameArm(camera) {  // the view on the arm and what it moves while Execute runs
  const t = tp(); if (!t || !camera) return;
  const [e, c] = camera;
  t.viewer.camera.position.set(e[0], e[2], -e[1]); t.viewer.controls.target.set(c[0], c[2], -c[1]);
  t.viewer.controls.update(); t.viewer.set_dirty();
}
function nowLine(s) {
  if (!s.running) return "";
  if (s.queue_place) return "waiting: place " + s.queue_place + " in line for " + s.running;
  return s.running === "executing" && s.progress ? "executing: " + s.progress : s.running + " ...";
}
function showExample(ex) {
  const checked = !!(ex.command && ex.checked);
  $("example").textContent = ex.checking ? "checking an example on a copy of this scene" +
    (ex.place ? " (place " + ex.place + " in line)" : "") + " ..." : checked ? ex.command : (ex.why || "");
  $("exampleWhy").textContent = checked ? ex.why : "";
  $("useExample").disabled = !checked;
  $("useExample").style.display = ex.checking || checked ? "" : "none";
  $("tryNew").style.display = !ex.checking && !checked ? "" : "none";
}
function showObjects(s) {
  if (JSON.stringify(s.objects) === JSON.stringify(last.objects)) return;
  $("objects").innerHTML = "";
  for (const o of s.objects) {
    const li = document.createElement("li"); li.textContent = o.name; li.dataset.segment = o.segment;
    li.onmouseenter = () => light(o.segment, true); li.onmouseleave = () => light(o.segment, false);
    li.onclick = () => {
      const c = $("command"); c.value = (c.value ? c.value + " " : "") + "the " + o.name; c.focus();
    };
    $("objects").appendChild(li);
  }
  const n = s.objects.map((o) => o.name);
  $("command").placeholder = n.length > 1 ? "e.g. put the " + n[0] + " left of the " + n[1] : "";
}
function show(s) {
  if (s.error) return;
  $("now").textContent = nowLine(s);
  view.dataset.kind = s.view;
  $("seed").value = $("seed").value || s.seed;
  $("seedShown").textContent = s.seed + " (" + s.setting + ", " + s.object_set + " objects)";
  $("message").textContent = s.message;
  $("parse").textContent = s.parse.map((p, i) => (s.parse.length > 1 ? "step " + (i + 1) + ": " : "") + p).join("\\n");
  const t = s.timing || {};
  $("timing").textContent = t.final_s ? "first iteration drawn after " + t.first_iteration_s +
    " s, final placement after " + t.final_s + " s" : "";
  showObjects(s);
  showExample(s.example || {});
  if (s.typed && s.typed !== typed) { typed = s.typed; $("command").value = s.typed; }
  $("result").style.display = s.outcome ? "block" : "none";
  if (s.outcome) {
    $("result").className = s.outcome.every_goal_holds_at_end ? "good" : "bad";
    $("outcome").textContent = s.outcome.words.join("\\n");
  }
  if (s.page !== page) { page = s.page; view.src = "/page/" + page + "?token=" + encodeURIComponent(TOKEN); }
  $("plan").disabled = $("newScene").disabled = $("nextSeed").disabled = !!s.running;
  $("execute").disabled = !!s.running || !s.planned;
  $("cancel").disabled = !s.running || s.running === "making a scene";
  if (s.running === "executing" && !s.queue_place && !following) follow(s.camera);
  last = s;
}
let following = false;  // the arm followed live while Execute runs (/api/live)
window.liveFrames = 0; window.livePhases = [];
async function follow(camera) {
  following = true; frameArm(camera);
  while (true) {
    let r;
    try { r = await call("/api/live"); } catch (e) { break; }
    if (r.running !== "executing") break;
    const t = tp();
    if (t && r.pose && r.n !== window.lastLive) {
      window.lastLive = r.n; window.liveFrames += 1;
      window.livePhases = r.phases || [r.phase];
      for (const [path, m] of Object.entries(r.pose))
        t.viewer.handle_command({type: "set_transform", path: path, matrix: new Float32Array(m)});
      t.viewer.set_dirty();
      $("now").textContent = "executing: step " + r.step + ": " + r.phase;
    }
    await new Promise((ok) => setTimeout(ok, LIVE_MS));
  }
  following = false;
}
async function poll() { try { show(await call("/api/status")); } catch (e) {} setTimeout(poll, POLL_MS); }
$("newScene").onclick = () => act("/api/scene", {seed: parseInt($("seed").value || "0"), setting: $("setting").value,
                                                  objects: $("objectSet").value});
$("nextSeed").onclick = () => { $("seed").value = parseInt($("seed").value || "0") + 1; $("newScene").click(); };
$("tryNew").onclick = () => $("nextSeed").click();
$("plan").onclick = () => act("/api/plan", {command: $("command").value, preset: $("preset").value,
                                           discriminator: $("discriminator").value});
$("command").addEventListener("keydown", (e) => { if (e.key === "Enter") $("plan").click(); });
let typing = null;  // the parse as it is understood, while the command is typed
$("command").addEventListener("input", () => {
  clearTimeout(typing);
  typing = setTimeout(async () => {
    const r = await call("/api/parse", {command: $("command").value});
    $("understood").textContent = r.problem || r.parse.join("\\n");
  }, 250);
});
$("useExample").onclick = () => { $("command").value = $("example").textContent; $("command").focus(); };
$("execute").onclick = () => act("/api/execute", {});
$("cancel").onclick = () => act("/api/cancel", {});
$("replay").onclick = () => { const t = tp(); if (t) { t.go(0); t.speed(4); t.play(); } };
$("prev").onclick = () => { const t = tp(); if (t) t.go(Math.max(0, t.current() - 1)); };
$("next").onclick = () => { const t = tp(); if (t) t.go(Math.min(t.steps.length - 1, t.current() + 1)); };
poll();
"""


def _options(items) -> str:
    return "".join(f'<option value="{html.escape(i)}">{html.escape(i)}</option>' for i in items)


def render(presets: tuple, discriminators: tuple, settings: tuple, max_chars: int, object_sets: tuple = ()) -> str:
    script = SCRIPT.replace("POLL_MS", str(POLL_MS)).replace("LIVE_MS", str(LIVE_MS))
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Semantic placement: classroom</title><style>{STYLE}</style></head>
<body>
<iframe id="view" title="the 3D view"></iframe>
<div id="panel">
<h1>Semantic placement: classroom</h1>
<div id="now" role="status"></div>
<div id="result"><div id="outcome"></div>
<button id="replay">Replay the motion</button><span class="hint">(the view shows where it ended)</span></div>
<h2>Try this</h2>
<div><span id="example"></span> <button id="useExample" disabled>Use it</button>
<button id="tryNew" style="display:none">New scene</button></div>
<div class="hint" id="exampleWhy"></div>
<h2>Command</h2>
<input id="command" type="text" maxlength="{max_chars}">
<div class="hint" id="understood"></div>
<button id="plan">Plan</button><button id="execute" disabled>Execute</button>
<button id="cancel" disabled>Cancel</button>
<div>planner <select id="preset">{_options(presets)}</select>
f <select id="discriminator">{_options(discriminators)}</select></div>
<div id="notice" role="alert"></div>
<h2>Understood as</h2><div id="parse"></div>
<h2>Messages</h2><div id="message"></div>
<div class="hint" id="timing"></div>
<h2>What the robot sees</h2>
<div class="hint">point at a name to light the object up; click to add it to the command</div>
<ul id="objects"></ul>
<h2>Scene</h2>
<div>seed <input id="seed" type="number" style="width:6em">
setting <select id="setting">{_options(settings)}</select>
objects <select id="objectSet">{_options(object_sets)}</select></div>
<button id="newScene">New scene</button><button id="nextSeed">Next seed</button>
<div class="hint">shown: scene <span id="seedShown"></span></div>
<h2>Steps</h2><button id="prev">Previous</button><button id="next">Next</button>
<span class="hint">(or the view's own controls, and Play for the arm)</span>
</div>
<script>{script}</script>
</body></html>"""
