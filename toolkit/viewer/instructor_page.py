"""The instructor's page: a table with a row per student, updated live, and the demo moment.

Each row: the student, their scene, their last command, whether its plan found every step, their
last Execute's outcome, how long they waited for their last action and for its first iteration,
and what runs for them now.  The demo form sends every student one scene and one command, typed
into their box and planned.
"""

import html

POLL_MS = 1000  # our choice: how often the instructor's table is asked for again

COLUMNS = (
    ("student", "student"),
    ("scene", "scene"),
    ("last_command", "last command"),
    ("plan", "plan"),
    ("executed", "Execute's outcome"),
    ("waited_s", "waited (s)"),
    ("first_iteration_s", "first iteration (s)"),
    ("running", "now"),
)

STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 14px 20px; color: #222; }
table { border-collapse: collapse; width: 100%; } th, td { border: 1px solid #ccc; padding: 3px 6px; text-align: left; }
th { background: #eee; } form { margin: 10px 0; padding: 8px; background: #f7f5f0; border: 1px solid #ddd; }
input[type=text] { width: 40em; } #said { color: #555; }
"""

SCRIPT = """
const $ = (id) => document.getElementById(id);
const TOKEN = new URLSearchParams(location.search).get("token") || "";
const COLUMNS = COLUMNS_JSON;
async function call(url, body) {
  const post = body !== undefined;
  const r = await fetch(url, {method: post ? "POST" : "GET", body: post ? JSON.stringify(body) : undefined,
                              headers: {"Content-Type": "application/json", "X-Token": TOKEN}});
  return r.json();
}
function cell(v) {
  const td = document.createElement("td"); td.textContent = v === null || v === undefined ? "" : v; return td;
}
async function poll() {
  try {
    const r = await call("/api/instructor/status");
    const body = $("rows"); body.innerHTML = "";
    for (const row of r.students || []) {
      const tr = document.createElement("tr");
      for (const [key] of COLUMNS) tr.appendChild(cell(key === "running" && row.queue_place ?
        "waiting (place " + row.queue_place + ")" : row[key]));
      body.appendChild(tr);
    }
    $("count").textContent = (r.students || []).length + " students";
  } catch (e) {}
  setTimeout(poll, POLL_MS);
}
$("demo").onsubmit = async (e) => {
  e.preventDefault();
  const r = await call("/api/instructor/demo", {seed: parseInt($("seed").value || "0"), setting: $("setting").value,
                                                 objects: $("objects").value, command: $("command").value});
  $("said").textContent = r.error || "sent to " + r.students + " students";
};
poll();
"""


def render(settings: tuple, object_sets: tuple, max_chars: int) -> str:
    import json

    opts = lambda items: "".join(f"<option>{html.escape(i)}</option>" for i in items)  # noqa: E731
    head = "".join(f"<th>{html.escape(title)}</th>" for _, title in COLUMNS)
    script = SCRIPT.replace("COLUMNS_JSON", json.dumps(COLUMNS)).replace("POLL_MS", str(POLL_MS))
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Semantic placement: the instructor's view</title><style>{STYLE}</style></head>
<body><h1>The classroom: the instructor's view</h1>
<form id="demo"><b>A demo moment</b>: every student gets this scene and this command, typed and planned.<br>
seed <input id="seed" type="number" value="0" style="width:6em"> setting <select id="setting">{opts(settings)}</select>
objects <select id="objects">{opts(object_sets)}</select><br>
command <input id="command" type="text" maxlength="{max_chars}" placeholder="put the ... left of the ...">
<button id="send" type="submit">Send to every student</button> <span id="said"></span></form>
<div id="count"></div>
<table><thead><tr>{head}</tr></thead><tbody id="rows"></tbody></table>
<script>{script}</script></body></html>"""
