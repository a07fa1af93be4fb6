"""A recording (recording.py) as one self-contained page: the 3D view, and beside it the text that teaches.

The text column holds the lesson's docstring, then each `# %%` cell of the lesson script (its
comment as prose, its code, and the steps it drew with their narration and pictures), then the
key figures.  Over the 3D view: the legend (names, colours, styles, colour bars) and the step
controls: Previous / Next (or the left and right arrow keys) jump the view to a step and frame it, Play runs the
timeline from there in simulated time at the chosen speed.  meshcat's own viewer script is
inlined, so the page opens from disk with no server.
"""

import html
import json
import os
import re

from .recording import FPS, OVERVIEW, Recording

STYLE = """
body{margin:0;font:15px/1.5 Georgia,serif;color:#222;display:flex;height:100vh;overflow:hidden}
#text{width:38%;min-width:320px;overflow:auto;padding:12px 22px;box-sizing:border-box;background:#fbfaf7}
#text h1{font-size:22px;margin:6px 0}
#text h2{font-size:17px;margin:22px 0 4px;border-top:1px solid #ddd;padding-top:10px}
#goal{font-style:italic;color:#444} pre{background:#f0eee8;padding:6px 8px;font:12px/1.35 monospace;overflow:auto}
.step{border-left:4px solid #ccc;padding:4px 10px;margin:8px 0;cursor:pointer;background:#fff}
.step.active{border-left-color:#d6336c;background:#fff0f5} .step b{font-family:sans-serif;font-size:13px}
.step p{margin:4px 0} .step img{max-width:100%;border:1px solid #ccc}
#view{flex:1;position:relative} #meshcat-pane{width:100%;height:100%}
#legend{position:absolute;top:8px;left:8px;background:rgba(255,255,255,.9);font:12px sans-serif;padding:6px 9px;
border-radius:4px;max-width:260px} .sw{display:inline-block;width:12px;height:12px;margin-right:6px;vertical-align:-2px}
.sw.points{border-radius:50%} .sw.wire{background:none!important;border:2px dashed} .bar{height:10px;width:150px;
display:inline-block;vertical-align:-1px;margin:0 4px}
#controls{position:absolute;left:0;right:0;bottom:0;background:rgba(30,30,30,.85);color:#fff;font:13px sans-serif;
padding:6px 10px;display:flex;gap:8px;align-items:center} #controls button{font-size:13px}
#label{flex:1;white-space:nowrap;overflow:hidden;text-overflow:ellipsis} table.figs td{padding:2px 8px}
"""

SCRIPT = """
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
function b64(s){var b=atob(s),a=new Uint8Array(b.length);for(var i=0;i<b.length;i++)a[i]=b.charCodeAt(i);return a;}
for (var i = 0; i < COMMANDS.length; i++) viewer.handle_command_bytearray(b64(COMMANDS[i]));
var anim = viewer.animator, current = -1;
if (anim.actions.length) { anim.play(); anim.pause(); }   // actions must have played once to be seekable
var IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
function camera(k){   // eye and target are world (z up); three.js's frame has y up: (x, y, z) -> (x, z, -y)
  var e = STEPS[k].camera[0], t = STEPS[k].camera[1];
  viewer.handle_command({type: "set_transform", path: "/Cameras/default", matrix: IDENTITY});
  viewer.camera.position.set(e[0], e[2], -e[1]);
  viewer.controls.target.set(t[0], t[2], -t[1]);
  viewer.controls.update();
}
function show(k, scroll){   // the page opens at its title: the first step is shown without scrolling to it
  current = k;
  document.querySelectorAll(".step").forEach(function(e){ e.classList.toggle("active", +e.dataset.k === k); });
  var el = document.getElementById("step" + k); if (el && scroll) el.scrollIntoView({block: "nearest"});
  document.getElementById("label").textContent = "step " + (k + 1) + " of " + STEPS.length + ": " + STEPS[k].title;
}
function go(k, quiet){
  k = Math.max(0, Math.min(STEPS.length - 1, k));
  anim.pause();
  if (anim.actions.length) anim.seek(STEPS[k].t + 0.5 / FPS);
  camera(k); show(k, !quiet); viewer.set_dirty();
}
function play(){ if (anim.actions.length) { anim.play(); } }
function pause(){ anim.pause(); }
function stepAt(t){ var k = 0; for (var i = 0; i < STEPS.length; i++) if (STEPS[i].t <= t + 1e-6) k = i; return k; }
function follow(){
  if (anim.playing && anim.actions.length) {   // Play frames each step it reaches as Next would
    var k = stepAt(anim.actions[0].time); if (k !== current) { camera(k); show(k, true); }
  }
  requestAnimationFrame(follow);
}
document.addEventListener("keydown", function(e){   // Up and Down stay the text's own scrolling
  if (/^(INPUT|SELECT|TEXTAREA)$/.test(e.target.tagName)) return;
  if (e.key === "ArrowRight") { go(current + 1); e.preventDefault(); }
  if (e.key === "ArrowLeft") { go(current - 1); e.preventDefault(); }
});
document.getElementById("speed").onchange = function(){ anim.mixer.timeScale = +this.value; };
function speed(x){ var s = document.getElementById("speed"); s.value = String(x); s.onchange(); }
window.toolkitPage = {go: go, play: play, pause: pause, speed: speed, steps: STEPS, viewer: viewer,
                      current: function(){ return current; }};
go(0, true); follow();
"""


def _prose(text):
    """Plain text with blank-line paragraphs, indented blocks as code and `code` spans, as HTML."""
    out = []
    if not text.strip():
        return ""
    for para in re.split(r"\n\s*\n", text.strip("\n")):
        lines = para.split("\n")
        if all(line.startswith("    ") or not line.strip() for line in lines):
            out.append(f"<pre>{html.escape(chr(10).join(line[4:] for line in lines))}</pre>")
        else:
            block = html.escape(" ".join(line.strip() for line in lines))
            out.append("<p>" + re.sub(r"`([^`]+)`", r"<code>\1</code>", block) + "</p>")
    return "".join(out)


def cells(source):
    """The `# %%` cells of a lesson script: (title, prose, code, first line, last line), lines 1-based."""
    lines = source.split("\n")
    marks = [i for i, line in enumerate(lines) if re.match(r"\s*# %%", line)]
    out = []
    for n, i in enumerate(marks):
        end = marks[n + 1] if n + 1 < len(marks) else len(lines)
        title = lines[i].split("# %%", 1)[1].strip()
        j, prose = i + 1, []
        while j < end and re.match(r"\s*#", lines[j]):
            prose.append(re.sub(r"^\s*# ?", "", lines[j]))
            j += 1
        code = "\n".join(lines[j:end]).rstrip()
        indent = min((len(x) - len(x.lstrip()) for x in code.split("\n") if x.strip()), default=0)
        code = "\n".join(x[indent:] for x in code.split("\n"))
        out.append((title, "\n".join(prose), code, i + 1, end))
    return out


def _step_card(k, step):
    notes = []
    for note in step.notes:
        if note[0] == "text":
            notes.append(f"<p>{html.escape(note[1])}</p>")
        elif note[0] == "table":
            head = "".join(f"<th>{html.escape(str(h))}</th>" for h in note[2])
            body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(c))}</td>" for c in r) + "</tr>" for r in note[3])
            notes.append(f'<table class="figs"><caption>{html.escape(note[1])}</caption><tr>{head}</tr>{body}</table>')
        else:
            notes.append(
                f'<p><img alt="{html.escape(note[1])}" src="data:image/png;base64,{note[2]}"><br>'
                f"<small>{html.escape(note[1])}</small></p>"
            )
    return (
        f'<div class="step" id="step{k}" data-k="{k}" onclick="go({k})"><b>step {k + 1}: '
        f"{html.escape(step.title)}</b>{''.join(notes)}</div>"
    )


def _text(rec: Recording, doc, source, figures, try_this=None, exercises=()):
    title, _, rest = (doc or rec.title).strip().partition("\n")
    parts = [f"<h1>{html.escape(title)}</h1>"]
    if rec.goal:
        parts.append(f'<p id="goal">The task: {html.escape(rec.goal)}.</p>')
    parts.append(_prose(rest))
    parts += [f"<p>{html.escape(n[1])}</p>" for n in rec.intro if n[0] == "text"]
    placed = set()
    for name, prose, code, first, last in cells(source) if source else []:
        mine = [k for k, s in enumerate(rec.steps) if s.origin is not None and first <= s.origin < last]
        parts.append(f"<h2>{html.escape(name)}</h2>{_prose(prose)}<pre>{html.escape(code)}</pre>")
        parts += [_step_card(k, rec.steps[k]) for k in mine]
        placed |= set(mine)
    rest_steps = [k for k in range(len(rec.steps)) if k not in placed]
    if rest_steps:
        parts.append("<h2>Steps</h2>" if source else "")
        parts += [_step_card(k, rec.steps[k]) for k in rest_steps]
    if figures:
        rows = "".join(
            f"<tr><td>{html.escape(k)}</td><td><b>{html.escape(_fmt(v))}</b></td></tr>" for k, v in figures.items()
        )
        parts.append(f'<h2>Key figures</h2><table class="figs">{rows}</table>')
    if try_this:
        command, look_for = try_this
        parts.append(f"<h2>Try this</h2><pre>{html.escape(command)}</pre>{_prose(look_for)}")
    for command, task in exercises:
        number = command.split()[4]
        parts.append(
            f'<h2 class="exercise">Exercise {html.escape(number)}: {html.escape(task)}</h2>'
            f"<p>Write it yourself; the toolkit grades it, then runs it in the pipeline beside its own:</p>"
            f"<pre>{html.escape(command)}\npython -m toolkit check {html.escape(number)}</pre>"
        )
    return "".join(parts)


def _fmt(v):
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def _legend(rec: Recording):
    rows = []
    for label, (colour, style) in rec.legend.items():
        if style == "bar":
            lo, hi, words = colour.split("|")
            rows.append(
                f'<div>{html.escape(label)}: {html.escape(words.split(",")[0])}<span class="bar" '
                f'style="background:linear-gradient(90deg,{lo},#f0e000,{hi})"></span>'
                f"{html.escape(words.split(',')[1])}</div>"
            )
        else:
            border = f"border-color:{colour}" if style == "wire" else f"background:{colour}"
            rows.append(f'<div><span class="sw {style}" style="{border}"></span>{html.escape(label)}</div>')
    return f'<div id="legend"><b>Legend</b>{"".join(rows)}</div>' if rows else ""


def _steps_js(rec: Recording):
    """Each step's title, start time (s) and camera (eye, target): its own, or the last one framed before it."""
    camera, out = OVERVIEW, []
    for s in rec.steps:
        camera = s.camera or camera
        out.append(
            {
                "title": s.title,
                "t": s.first / FPS,
                "camera": [[float(x) for x in camera[0]], [float(x) for x in camera[1]]],
            }
        )
    return out or [{"title": rec.title, "t": 0.0, "camera": [list(OVERVIEW[0]), list(OVERVIEW[1])]}]


def render(rec: Recording, doc="", source=None, figures=None, try_this=None, exercises=()) -> str:
    """The page for a recording: the 3D view, and beside it the text (doc, the lesson's cells from
    `source`, each step's narration), the figures, a "try this" (command, what to look for), the
    lesson's exercises ((command, task) each) and the legend (see the module's docstring)."""
    from meshcat.servers.zmqserver import VIEWER_ROOT

    commands = rec.commands
    steps = _steps_js(rec)
    with open(os.path.join(VIEWER_ROOT, "main.min.js")) as fh:
        js = fh.read()
    controls = (
        '<div id="controls"><button onclick="go(current-1)">&#9664; Previous</button>'
        '<button onclick="go(current+1)">Next &#9654;</button><span id="label"></span>'
        '<button onclick="play()">Play</button><button onclick="pause()">Pause</button>'
        'speed <select id="speed"><option value="0.25">0.25x</option><option value="0.5">0.5x</option>'
        '<option value="1" selected>1x</option><option value="2">2x</option><option value="4">4x</option>'
        '<option value="8">8x</option></select></div>'
    )
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(rec.title)}</title><style>{STYLE}</style></head>
<body><div id="text">{_text(rec, doc, source, figures or {}, try_this, exercises)}</div>
<div id="view"><div id="meshcat-pane"></div>{_legend(rec)}{controls}</div>
<script>{js}</script>
<script>var FPS = {FPS}; var COMMANDS = {json.dumps(commands)}; var STEPS = {json.dumps(steps)};
{SCRIPT}</script></body></html>"""


def save(rec: Recording, path: str, **kw) -> str:
    """Write the page for a recording to `path` (its folder made if missing); kw: render's. Returns the path."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    text = render(rec, **kw)
    with open(path, "w") as f:
        f.write(text)
    return path
