"""The lessons' start page: a card for each lesson (its title, summary, key figure and thumbnail,
linking to its page), the demo's, and the exercises, each with the commands that write and grade it.

    html = start_page([(name, summary), ...], demo=True)   # summary: a lesson's summary.json
"""

import html


def start_page(cards, demo=True) -> str:
    """The start page: each lesson's title, one-line summary, key figure and thumbnail, linking to its page."""
    items = []
    for name, s in cards:
        figures = list(s["figures"].items())
        key = f"{html.escape(figures[0][0])}: <b>{html.escape(_fmt(figures[0][1]))}</b>" if figures else ""
        thumb = f'<img src="{name}/thumbnail.png" alt="">' if s.get("thumbnail") else ""
        items.append(
            f'<a class="card" href="{name}/{s["page"]}">{thumb}<h2>{html.escape(s["title"])}</h2>'
            f'<p>{html.escape(s["summary"])}</p><p class="fig">{key}</p>'
            f'<p class="t">{s["seconds"]:.0f} s to run</p></a>'
        )
    if demo:
        items.append(
            '<a class="card" href="demo/demo.html"><img src="demo/thumbnail.png" alt="">'
            "<h2>The demo: the whole job</h2><p>A kitchen task "
            "sensed, planned, picked and placed by the Panda, and measured by physics.</p></a>"
        )
    return f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>Semantic placement: the lessons</title>
<style>body{{font:15px/1.45 Georgia,serif;margin:24px;background:#fbfaf7;color:#222}}
.grid{{display:grid;grid-template-columns:repeat(auto-fill,minmax(300px,1fr));gap:16px}}
.card{{display:block;background:#fff;border:1px solid #ddd;border-radius:6px;padding:10px 14px;color:inherit;
text-decoration:none}} .card:hover{{border-color:#d6336c}} .card img{{width:100%;border-radius:4px}}
.card h2{{font-size:17px;margin:8px 0 4px}} .fig{{font-family:sans-serif;font-size:13px}}
.t{{color:#777;font-size:12px}}
</style></head><body><h1>Predicting stable configurations for semantic placement: the lessons</h1>
<p>Paxton et al., CoRL 2021, in MuJoCo. Each lesson is a plain script (<code>lessons/</code>); its page shows
its text, its code cell by cell and every step in 3D. Use Previous / Next or the arrow keys.</p>
<div class="grid">{"".join(items)}</div>{_exercises()}</body></html>"""


def _exercises() -> str:
    """The start page's list of exercises, each with the command that writes its starter."""
    from ..exercises import CATALOGUE

    rows = "".join(
        f"<li><b>{n}</b> (lesson {html.escape(lesson)}): {html.escape(task)}; you write <code>{name}</code>."
        f" <code>python -m toolkit exercise {n} --out my_work</code>, then <code>python -m toolkit check {n}</code>"
        "</li>"
        for n, (_, name, lesson, task) in CATALOGUE.items()
    )
    return (
        "<h2>Exercises</h2><p>Each writes one piece of the method; <code>check</code> grades it against the toolkit's"
        " own and runs it in the pipeline beside it (<code>check --all my_work</code>: every exercise, one table).</p>"
        f"<ul>{rows}</ul>"
    )


def _fmt(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)
