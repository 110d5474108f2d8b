"""One self-contained HTML page of a run: for each step the scenes before and
after, the Gaussian sphere of its contacts, its transition on the procedure
tree, the contacts and mating pairs, the rotational relation, the chosen
models and the verdicts of the others, the clean-up with units, and the
program (text, with the JSON beside).

Images are embedded as SVG data; the page loads nothing from the network.
"""

from __future__ import annotations

import base64
import html
import io
import json

import numpy as np

from ..geometry.vectors import json_rounded
from ..robot.renderers import program_json, render_text
from ..world.contact_points import rotational_freedom
from .figures import scene_figure, scene_frame, sphere_figure, tree_figure

__all__ = ["report_html"]

_STYLE = """
body{font-family:system-ui,sans-serif;margin:2em;max-width:1200px;color:#222}
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
.figs{display:flex;flex-wrap:wrap;gap:1em}.figs figure{margin:0}.figs img{width:360px;border:1px solid #ddd}
figcaption{font-size:.85em;color:#555;text-align:center}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;font-size:.9em;text-align:left}
th{background:#f2f2f2}.ok{color:#2a7d2a}.no{color:#b22222}
pre{background:#f7f7f7;padding:.8em;overflow:auto;font-size:.8em;max-height:28em}
details{margin:.5em 0}
"""


def _img(fig, alt: str) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    data = base64.b64encode(buf.getvalue().encode("utf-8")).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/svg+xml;base64,{data}">'


def _figure(fig, caption: str) -> str:
    return f"<figure>{_img(fig, caption)}<figcaption>{html.escape(caption)}</figcaption></figure>"


def _fmt(v, unit="") -> str:
    a = json_rounded(v)
    text = ", ".join(f"{x:g}" for x in a) if isinstance(a, list) else f"{a:g}"
    return f"({text}) {unit}".strip() if isinstance(a, list) else f"{text} {unit}".strip()


def _step_section(k, step, program_text, program_json, kb) -> str:
    e = html.escape
    end, start = step.end, step.start
    came = ", ".join(sorted({c.environment for c in start.contacts})) or "nowhere"
    went = ", ".join(sorted({c.environment for c in end.contacts})) or "nothing"
    out = [f"<h2>Step {k}: {e(step.manipulated)} from {e(came)} ({start.relation.name}) "
           f"to {e(went)} ({end.relation.name})</h2>"]
    if step.after.description:
        out.append(f"<p>{e(step.after.description)}</p>")
    normals = np.vstack([c.normals for c in end.contacts]) if end.contacts else np.zeros((0, 3))
    # one frame for both: the change is what differs between the two pictures
    frame = scene_frame([step.before, step.after], step.manipulated)
    box = step.before.objects[step.manipulated].aabb
    away = (box[0] > frame[1]).any() or (box[1] < frame[0]).any()
    before = (f"before step {k}: where {step.manipulated} goes; it waits on {came}, outside this view"
              if away else f"before step {k}: {step.manipulated} on {came} ({start.relation.name})")
    after = f"after step {k}: {step.manipulated} on {went} ({end.relation.name}), contact surfaces orange"
    figs = [_figure(scene_figure(step.before, step.manipulated, start, title="", frame=frame), before),
            _figure(scene_figure(step.after, step.manipulated, end, title="", frame=frame), after),
            _figure(sphere_figure(end.relation, normals), f"the contacts after the step: {end.relation.name}"),
            _figure(tree_figure(kb.tree, highlight=tuple(step.models), start="3d-s", goal=end.relation.name),
                    "the step's path on the procedure tree")]
    out.append('<div class="figs">' + "".join(figs) + "</div>")
    rows = "".join(f"<tr><td>{e(c.environment)}</td><td>{c.kind}</td><td>{c.pair}</td>"
                   f"<td>{e(c.mating.get('contact', '-'))}</td>"
                   f"<td>{e('; '.join(f'{m.mate}: ' + ('mates' if m.holds else 'fails, ' + m.why) for m in c.mates) or '-')}</td></tr>"
                   for c in end.contacts)
    out.append("<h3>Contacts after the step</h3><table><tr><th>with</th><th>kind</th><th>mating pair</th>"
               f"<th>mating table</th><th>mechanical mates</th></tr>{rows}</table>")
    freedom, rotational = rotational_freedom(end, kb)
    name = f"<b>{e(rotational.id)}</b> ({e(rotational.description)})" if rotational else "<b>unnamed</b>"
    out.append(f"<p class=\"rotational\">Rotational relation: {name}: {e(freedom.summary(step.after.unit))}.</p>")
    verdicts = "".join(f"<tr><td>{e(v.model)}</td><td>{e(v.condition or '-')}</td>"
                       f"<td class=\"{'ok' if v.holds else 'no'}\">{'holds' if v.holds else 'fails'}</td>"
                       f"<td>{e(v.why)}</td></tr>" for v in step.verdicts)
    out.append(f"<h3>Task models</h3><p>Chosen: <b>{e(' -> '.join(step.models))}</b> "
               f"({e(step.decision.rule)}).</p>")
    if verdicts:
        out.append("<table><tr><th>candidate</th><th>condition</th><th>verdict</th><th>why</th></tr>"
                   f"{verdicts}</table>")
    out.append("<details><summary>The chain of decisions</summary><ul>"
               + "".join(f"<li>{e(line)}</li>" for line in step.explain()) + "</ul></details>")
    unit = step.after.unit
    items = "".join(f"<tr><td>{i.contact}</td><td>{e(i.kind)}</td><td>{_fmt(i.offset, unit)}</td>"
                    f"<td>{'-' if i.axis_angle_deg is None else _fmt(i.axis_angle_deg, 'deg')}</td></tr>"
                    for i in step.cleanup.items)
    out.append(f"<h3>Clean-up</h3><p>The observed pose turned by {_fmt(step.cleanup.angle_deg, 'deg')} "
               f"(its contacts' faces and axes made parallel), then moved by {_fmt(step.cleanup.translation, unit)}, "
               f"{_fmt(step.cleanup.size, unit)} in all; left as observed, free by its contacts: "
               f"{e(step.cleanup.left_free)}.</p>")
    if items:
        out.append("<table><tr><th>contact</th><th>kind</th><th>off by</th><th>axes apart</th></tr>"
                   f"{items}</table>")
    out.append("<h3>Program</h3><div class=\"figs\">"
               f"<pre>{e(program_text)}</pre>"
               f"<details><summary>JSON</summary><pre>{e(json.dumps(program_json, indent=1))}</pre></details></div>")
    return "\n".join(out)


def report_html(steps, programs, kb, title: str, observed=None, numbers=None, failed=()) -> str:
    """The page of a recognised demonstration (steps and their programs);
    ``observed`` {step number: text}: what the observer found, for a step whose
    states were observed from a recording; ``numbers`` the steps' numbers in
    their demonstration (default 1, 2, ...) and ``failed`` the (number,
    object, reason) of each step left without a program (``run --keep-going``)."""

    numbers = list(numbers) if numbers is not None else list(range(1, len(steps) + 1))
    doc = program_json(steps, programs, kb.gripper(), steps[0].after.unit if steps else "mm", numbers)
    body = [f"<h1>{html.escape(title)}</h1>",
            f"<p>{len(steps)} step(s); task models: "
            + html.escape("; ".join(f"{s.manipulated}: {' -> '.join(s.models)}" for s in steps)) + "</p>"]
    sections = []
    for k, s, p, j in zip(numbers, steps, programs, doc["steps"]):
        section = _step_section(k, s, render_text(p, kb), j, kb)
        if observed and k in observed:
            head, _, rest = section.partition("\n")
            section = f"{head}\n<p class=\"observed\">Observed: {html.escape(observed[k])}.</p>\n{rest}"
        sections.append((k, section))
    sections += [(k, f"<div class=\"step\"><h2>Step {k}: {html.escape(mid)}</h2>\n"
                     f"<p class=\"failed\">No program: {html.escape(why)}</p></div>") for k, mid, why in failed]
    body += [section for _, section in sorted(sections, key=lambda x: x[0])]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")
