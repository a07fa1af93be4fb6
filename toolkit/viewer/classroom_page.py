"""The classroom's page: the 3D view (a lesson-style page in a frame) and beside it the controls.

The frame shows the newest page the session made (scene, plan, execution); the panel holds the
scene's seed and setting, the objects by the names the robot gave them (pointing at one lights
it up in the view), the parts to plan with, the command box, the parse, every message and the
outcome.  The panel asks the server for its status a few times a second; while Execute runs, the
view follows the arm frame by frame (/api/live) and a line says which part of the motion runs.
"""

import html
import json

POLL_MS = 300  # our choice: how often the panel asks the server what changed
LIVE_MS = 120  # our choice: how often the view asks for the arm's newest frame while Execute runs

STYLE = """
body { margin: 0; display: flex; height: 100vh; font: 14px/1.4 system-ui, sans-serif; color: #222; }
#view { flex: 1; border: 0; height: 100vh; }
#panel { width: 360px; padding: 10px 14px; overflow-y: auto; background: #f7f5f0; border-left: 1px solid #ccc; }
h1 { font-size: 17px; margin: 4px 0 8px; } h2 { font-size: 14px; margin: 14px 0 4px; }
input[type=text] { width: 100%; box-sizing: border-box; padding: 5px; font-size: 14px; }
button { margin: 3px 4px 3px 0; padding: 4px 10px; } select, input[type=number] { margin: 2px 0; }
#objects li { cursor: pointer; padding: 1px 4px; } #objects li:hover { background: #ffe97a; }
#message { white-space: pre-wrap; padding: 6px; background: #fff; border: 1px solid #ddd; min-height: 2em; }
#parse { white-space: pre-wrap; font-family: monospace; font-size: 12px; }
#understood { white-space: pre-wrap; }
#busy { color: #b45309; font-weight: bold; min-height: 1.2em; }
#notice { color: #b91c1c; white-space: pre-wrap; }
.hint { color: #666; font-size: 12px; }
"""

SCRIPT = """
const view = document.getElementById("view"), $ = (id) => document.getElementById(id);
const TOKEN = new URLSearchParams(location.search).get("token") || "";  // the server's, from its URL
let page = -1, highlighted = null;
function tp() { try { return view.contentWindow.toolkitPage; } catch (e) { return null; } }
function light(seg, on) {
  const t = tp(); if (!t) return;
  t.viewer.handle_command({type: "set_property", path: "/meshcat/highlight/" + seg, property: "visible", value: on});
  t.viewer.set_dirty(); highlighted = on ? seg : null;
}
view.addEventListener("load", () => {
  const t = tp(); if (!t) return;
  for (const o of window.lastObjects || []) light(o.segment, false);
  t.go(view.dataset.kind === "scene" ? 0 : t.steps.length - 1);  // a plan opens at its final placement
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
function show(s) {
  if (s.error) return;
  $("busy").textContent = !s.running ? "" : s.queue_place ? "waiting: place " + s.queue_place +
    " in the queue for " + s.running : s.running + " ...";
  view.dataset.kind = s.view;
  $("seed").value = $("seed").value || s.seed;
  $("seedShown").textContent = s.seed + " (" + s.setting + ", " + s.object_set + " objects)";
  $("message").textContent = s.message;
  $("parse").textContent = s.parse.map((p, i) => "step " + (i + 1) + ": " + p).join("\\n");
  const t = s.timing || {};
  $("timing").textContent = t.final_s ? "first iteration drawn after " + t.first_iteration_s +
    " s, final placement after " + t.final_s + " s" : "";
  if (JSON.stringify(s.objects) !== JSON.stringify(window.lastObjects)) {
    window.lastObjects = s.objects;
    $("objects").innerHTML = "";
    for (const o of s.objects) {
      const li = document.createElement("li"); li.textContent = o.name; li.dataset.segment = o.segment;
      li.onmouseenter = () => light(o.segment, true); li.onmouseleave = () => light(o.segment, false);
      li.onclick = () => {
        const c = $("command"); c.value = (c.value ? c.value + " " : "") + "the " + o.name; c.focus();
      };
      $("objects").appendChild(li);
    }
  }
  const ex = s.example || {};
  $("example").textContent = ex.checking ? "checking an example command on a copy of this scene ..." :
    ex.command ? ex.command : (ex.why || "");
  $("exampleWhy").textContent = ex.checking || !ex.command ? "" : ex.why;
  $("useExample").disabled = !ex.command;
  if (s.outcome) {
    $("outcome").textContent = s.outcome.steps.map((o, i) => "step " + (i + 1) + ": " +
      (o.placed ? "placed" : "not placed") + "; after settling: " + o.settled + " from the planned pose" +
      " (" + o.reason + ")").join("\\n") +
      "\\nevery goal holds at the end: " + s.outcome.every_goal_holds_at_end;
  } else $("outcome").textContent = "";
  if (s.page !== page) { page = s.page; view.src = "/page/" + page + "?token=" + encodeURIComponent(TOKEN); }
  $("plan").disabled = $("execute").disabled = $("newScene").disabled = !!s.running;
  $("cancel").disabled = !s.running || s.running === "making a scene";
  if (s.running === "executing" && !s.queue_place && !following) follow();
}
let following = false;  // the arm followed live while Execute runs (/api/live)
window.liveFrames = 0; window.livePhases = [];
async function follow() {
  following = true;
  while (true) {
    let r;
    try { r = await call("/api/live"); } catch (e) { break; }
    if (r.running !== "executing") break;
    const t = tp();
    if (t && r.pose && r.n !== window.lastLive) {
      window.lastLive = r.n; window.liveFrames += 1;
      if (!window.livePhases.includes(r.phase)) window.livePhases.push(r.phase);
      for (const [path, m] of Object.entries(r.pose))
        t.viewer.handle_command({type: "set_transform", path: path, matrix: new Float32Array(m)});
      t.viewer.set_dirty();
      $("progress").textContent = "step " + r.step + ": " + r.phase + " (frame " + r.n + " of the simulation)";
    }
    await new Promise((ok) => setTimeout(ok, LIVE_MS));
  }
  $("progress").textContent = ""; following = false;
}
async function poll() { try { show(await call("/api/status")); } catch (e) {} setTimeout(poll, POLL_MS); }
$("newScene").onclick = () => act("/api/scene", {seed: parseInt($("seed").value || "0"), setting: $("setting").value,
                                                  objects: $("objectSet").value});
$("nextSeed").onclick = () => { $("seed").value = parseInt($("seed").value || "0") + 1; $("newScene").click(); };
$("plan").onclick = () => act("/api/plan", {command: $("command").value, preset: $("preset").value,
                                           discriminator: $("discriminator").value});
$("command").addEventListener("keydown", (e) => { if (e.key === "Enter") $("plan").click(); });
let typing = null;  // the parse as it is understood, while the command is typed
$("command").addEventListener("input", () => {
  clearTimeout(typing);
  typing = setTimeout(async () => {
    const r = await call("/api/parse", {command: $("command").value});
    $("understood").textContent = r.problem || r.parse.map((p, i) => "step " + (i + 1) + ": " + p).join("\\n");
  }, 250);
});
$("useExample").onclick = () => { $("command").value = $("example").textContent; $("command").focus(); };
$("execute").onclick = () => act("/api/execute", {});
$("cancel").onclick = () => act("/api/cancel", {});
$("prev").onclick = () => { const t = tp(); if (t) t.go(Math.max(0, t.current() - 1)); };
$("next").onclick = () => { const t = tp(); if (t) t.go(Math.min(t.steps.length - 1, t.current() + 1)); };
poll();
"""


def render(
    presets: tuple, discriminators: tuple, settings: tuple, example: str, max_chars: int, object_sets: tuple = ()
) -> str:
    def options(items):
        return "".join(f'<option value="{html.escape(i)}">{html.escape(i)}</option>' for i in items)

    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Semantic placement: classroom</title><style>{STYLE}</style></head>
<body>
<iframe id="view" title="the 3D view"></iframe>
<div id="panel">
<h1>Semantic placement: classroom</h1>
<h2>Scene</h2>
<div>seed <input id="seed" type="number" style="width:6em">
setting <select id="setting">{options(settings)}</select>
objects <select id="objectSet">{options(object_sets)}</select></div>
<button id="newScene">New scene</button><button id="nextSeed">Next seed</button>
<div class="hint">shown: scene <span id="seedShown"></span></div>
<h2>What the robot sees</h2>
<div class="hint">point at a name to light the object up; click to add it to the command</div>
<ul id="objects"></ul>
<h2>Try this</h2>
<div><span id="example"></span> <button id="useExample" disabled>Use it</button></div>
<div class="hint" id="exampleWhy"></div>
<h2>Command</h2>
<input id="command" type="text" maxlength="{max_chars}" placeholder={json.dumps(example)}>
<div>planner <select id="preset">{options(presets)}</select>
f <select id="discriminator">{options(discriminators)}</select></div>
<div class="hint" id="understood"></div>
<button id="plan">Plan</button><button id="execute">Execute</button><button id="cancel" disabled>Cancel</button>
<span id="busy"></span>
<div id="notice" role="alert"></div>
<div class="hint" id="progress"></div>
<h2>Parse</h2><div id="parse"></div>
<h2>Messages</h2><div id="message"></div>
<div class="hint" id="timing"></div>
<h2>Steps</h2><button id="prev">Previous</button><button id="next">Next</button>
<span class="hint">(or the page's own controls, and Play for the arm)</span>
<h2>Outcome</h2><div id="outcome" style="white-space: pre-wrap"></div>
</div>
<script>{SCRIPT.replace("POLL_MS", str(POLL_MS)).replace("LIVE_MS", str(LIVE_MS))}</script>
</body></html>"""
