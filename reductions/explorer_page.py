"""The teaching explorer page (``muexact explain``): one self-contained HTML file.

The page draws the reduced instance like the paper's Fig. 4 (inline SVG), lists the formula and
one toggle per variable, and for the current assignment shows its path, the clauses it satisfies,
the path's exact ``p_coll`` with the Eqs. (1)-(2) terms, the verdict against ``p_max`` and the
decode. Every number comes from :mod:`reductions.explorer` (or ``explorer_scene``) as embedded
JSON; the inline script (:mod:`reductions.explorer_assets`) only looks it up. The attributes the
tests read are the contract of ``docs/explorer.md``.
"""

from __future__ import annotations

import html
import json
import math
import os
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from reductions.dimacs import CNF
from reductions.explorer import Explorer, grid_explorer, literal_name
from reductions.explorer_assets import CSS, SCRIPT

#: One colour per variable (cycled), readable on a projector.
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b",
           "#e377c2", "#bcbd22", "#7f7f7f")


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def colour(var: int) -> str:
    """The colour of variable ``var`` (1-based)."""
    return PALETTE[(var - 1) % len(PALETTE)]


def _clause_text(clause: Sequence[int]) -> str:
    return " ∨ ".join(literal_name(lit) for lit in clause) or "empty"


def _data(ex: Explorer, cells: list[str] | None) -> str:
    """The embedded JSON; a state is [segments, p, prod, masks, safe, clauses, decoded, doors]."""
    terms = {f"{i}:{m}": [", ".join(f"{n} ({p})" for n, p in zip(t.hit, t.probabilities,
                                                                  strict=True)) or "none",
                          str(t.p_map), str(1 - t.p_map),
                          [j for j in range(8) if m >> j & 1]]
             for (i, m), t in ex.terms.items()}
    states = {s.key: [list(s.segments), None if s.p_coll is None else str(s.p_coll),
                      None if s.p_safe is None else str(s.p_safe), list(s.masks), s.safe,
                      "".join("1" if c else "0" for c in s.clauses), s.decoded, list(s.doors)]
              for s in ex.states}
    doc: dict[str, Any] = {"terms": terms, "states": states, "noPath": ex.no_path or ""}
    if cells is not None:
        doc["cells"] = cells
    # "</" never appears inside the script element (a name or reason could hold it)
    return json.dumps(doc, separators=(",", ":"), ensure_ascii=False).replace("</", "<\\/")


def _pattern(var: int) -> str:
    c = colour(var)
    return (f'<pattern id="neg{var}" width="0.25" height="0.25" patternUnits="userSpaceOnUse" '
            f'patternTransform="rotate(45)"><rect width="0.25" height="0.25" fill="#fff"/>'
            f'<rect width="0.11" height="0.25" fill="{c}" opacity="0.55"/></pattern>')


def _fill(lit: int) -> str:
    return colour(abs(lit)) if lit > 0 else f"url(#neg{abs(lit)})"


# ---------------------------------------------------------------------------- grid drawing
def _grid_svg(ex: Explorer, problem: Any, info: Any) -> tuple[str, list[str]]:
    """The SVG of the reduced grid (rows drawn bottom to top) and each segment's cells."""
    w, h = problem.width, problem.height
    top, bottom, right = 0.9, 1.8, 1.0  # room for row names, gadget captions, the goal's G
    left = 3.4

    def y_of(row: float) -> float:
        return top + (h - 1 - row)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{-left} 0 {w + left + right} '
           f'{top + h + bottom}" role="img" aria-label="the reduced grid" '
           f'style="min-width:{min(28 * (w + 4), 60000)}px; --hitw: 0.09">']
    out.append("<defs>" + "".join(_pattern(v) for v in range(1, ex.cnf.num_vars + 1)) + "</defs>")
    out.append(f'<rect x="0" y="{top}" width="{w}" height="{h}" fill="#fff" stroke="#bbb" '
               f'stroke-width="0.04"/>')
    for x in range(w + 1):
        out.append(f'<line x1="{x}" y1="{top}" x2="{x}" y2="{top + h}" stroke="#e4e0d6" '
                   f'stroke-width="0.03"/>')
    for y in range(h + 1):
        out.append(f'<line x1="0" y1="{top + y}" x2="{w}" y2="{top + y}" stroke="#e4e0d6" '
                   f'stroke-width="0.03"/>')
    for x, y in sorted(problem.static):
        out.append(f'<rect x="{x}" y="{y_of(y)}" width="1" height="1" fill="#6b6f76"/>')
    labels = []  # drawn over the path
    for i, row in enumerate(info.scenario_literals):
        for j, lit in enumerate(row):
            for o in problem.maps[i].scenarios[j].obstacles:
                for x, y in sorted(o.cells):
                    out.append(f'<rect data-scn="{i}-{j}" x="{x + 0.04}" y="{y_of(y) + 0.04}" '
                               f'width="0.92" height="0.92" rx="0.12" fill="{_fill(lit)}" '
                               f'stroke="{colour(abs(lit))}" stroke-width="0.05"/>')
                    labels.append(f'<text x="{x + 0.5}" y="{y_of(y) + 0.62}" font-size="0.36" '
                               f'text-anchor="middle" font-weight="700" fill="#111" '
                               f'paint-order="stroke" stroke="#fff" stroke-width="0.08">'
                               f'{_e(literal_name(lit))}</text>')
    for y, name in ((2, "top corridor"), (1, "barrier"), (0, "bottom corridor")):
        out.append(f'<text x="-0.2" y="{y_of(y) + 0.62}" font-size="0.34" text-anchor="end" '
                   f'fill="#5b6470">{name}</text>')
    sx, sy = problem.start
    gx, gy = problem.goal[0]
    out.append(f'<text x="{sx + 0.5}" y="{y_of(sy) - 0.12}" font-size="0.4" '
               f'text-anchor="middle" font-weight="800" fill="#0b3d91">S</text>'
               f'<text x="{gx + 1.45}" y="{y_of(gy) + 0.64}" font-size="0.4" '
               f'text-anchor="middle" font-weight="800" fill="#0b3d91">G</text>')
    for g in info.layout.gadgets:
        x0, x1 = g.x0, g.x0 + g.width
        colour_ = colour(g.index) if g.kind == "variable" else "#444"
        label = (f"variable x{g.index}" if g.kind == "variable" else
                 f"c{g.index + 1}: {_clause_text([lit for _, lit in g.openings])}")
        if len(label) * 0.21 > g.width:
            label = f"x{g.index}" if g.kind == "variable" else f"c{g.index + 1}"
        yb = top + h + 0.25
        out.append(f'<path d="M{x0 + 0.1},{yb} v0.2 H{x1 - 0.1} v-0.2" fill="none" '
                   f'stroke="{colour_}" stroke-width="0.06"/>')
        attr = f' data-clause-label="{g.index + 1}"' if g.kind == "clause" else ""
        out.append(f'<text{attr} x="{(x0 + x1) / 2}" y="{yb + 0.75}" font-size="0.38" '
                   f'text-anchor="middle" fill="{colour_}" font-weight="600">{_e(label)}</text>')
        kind = "variable lane" if g.kind == "variable" else "clause wall"
        out.append(f'<text x="{(x0 + x1) / 2}" y="{yb + 1.25}" font-size="0.28" '
                   f'text-anchor="middle" fill="#5b6470">{kind}</text>')
    cells = []
    gadgets = info.layout.gadgets
    entry = [problem.start] + [(g.x0, 2) for g in gadgets[1:]]
    for k, seg in enumerate(ex.segments):
        seg_cells = [(int(x), int(y)) for x, y in seg]
        cells.append(" ".join(f"{x},{y}" for x, y in seg_cells))
        g = None
        if 0 < k < len(ex.segments) - 1:
            g = next(t for t, _ in enumerate(info.layout.gadgets)
                     if k - 1 < sum(len(q.openings) for q in info.layout.gadgets[:t + 1]))
        pre = [entry[g]] if g is not None else ([(w - 1, 2)] if k and seg_cells else [])
        pts = " ".join(f"{x + 0.5},{y_of(y) + 0.5}" for x, y in pre + seg_cells)
        ring = ""
        if g is not None:
            xo = next(c for c in seg_cells if c[1] == 1 and c[0] != info.layout.gadgets[g].x0)
            ring = (f'<circle cx="{xo[0] + 0.5}" cy="{y_of(1) + 0.5}" r="0.47" fill="none" '
                    f'stroke="#0b3d91" stroke-width="0.09"/>')
        dot = (f'<circle cx="{seg_cells[0][0] + 0.5}" cy="{y_of(seg_cells[0][1]) + 0.5}" '
               f'r="0.16" fill="#0b3d91"/>' if k == 0 else "")
        out.append(f'<g class="seg" id="seg-{k}"><polyline points="{pts}" fill="none" '
                   f'stroke="#0b3d91" stroke-width="0.15" stroke-linejoin="round" '
                   f'stroke-linecap="round" opacity="0.8"/>{ring}{dot}</g>')
    out += labels
    out.append('<g data-role="path"></g></svg>')
    return "".join(out), cells


# ---------------------------------------------------------------------------- scene drawing
def _scene_svg(ex: Explorer, reduced: Any, seg_poses: Sequence[np.ndarray]) -> str:
    from muexact.planning.scenes.polygons import Footprint
    from reductions.sat_to_scene import WALL

    scene = reduced.scene
    x0, y0, x1, y1 = scene.region
    hgt = y1 - y0
    bottom = 1.3

    def y_of(y: float) -> float:
        return round(y1 - y, 3)

    def pts(poly: Any) -> str:
        return " ".join(f"{round(float(x), 3)},{y_of(float(y))}" for x, y in poly)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{x0 - 0.2} -0.2 '
           f'{x1 - x0 + 0.4} {hgt + bottom + 0.2}" role="img" aria-label="the reduced scene" '
           f'style="min-width:{min(int(70 * (x1 - x0)), 60000)}px; --hitw: 0.05">']
    out.append("<defs>" + "".join(_pattern(v) for v in range(1, ex.cnf.num_vars + 1)) + "</defs>")
    out.append(f'<rect x="{x0}" y="0" width="{x1 - x0}" height="{hgt}" fill="#fff" '
               f'stroke="#bbb" stroke-width="0.02"/>')
    (gx0, gx1), (gy0, gy1) = scene.goal_box
    out.append(f'<rect x="{gx0}" y="{y_of(gy1)}" width="{gx1 - gx0}" height="{gy1 - gy0}" '
               f'fill="#e9f6ec" stroke="#1a7f37" stroke-width="0.03" stroke-dasharray="0.1"/>'
               f'<text x="{(gx0 + gx1) / 2}" y="{y_of(gy1) + 0.35}" font-size="0.3" '
               f'text-anchor="middle" fill="#1a7f37" font-weight="700">goal</text>')
    for t, lane in enumerate(reduced.lanes):
        yc = y_of(lane + 0.15)
        out.append(f'<line x1="{x0}" y1="{yc}" x2="{x1}" y2="{yc}" stroke="#c9c3b6" '
                   f'stroke-width="0.02" stroke-dasharray="0.12 0.1"/>'
                   f'<text x="{x0 + 0.05}" y="{yc - 0.06}" font-size="0.2" fill="#5b6470">'
                   f'lane {t}</text>')
    for poly in scene.static:
        out.append(f'<polygon points="{pts(poly)}" fill="#6b6f76"/>')
    for i, m in enumerate(scene.maps):
        for j, s in enumerate(m.scenarios):
            lit = (i + 1) if j == 0 else -(i + 1)
            for o in s.obstacles:
                out.append(f'<polygon data-scn="{i}-{j}" points="{pts(o.polygon)}" '
                           f'fill="{_fill(lit)}" stroke="{colour(i + 1)}" stroke-width="0.03"/>')
    for s in reduced.strips:
        for lane, lit in s.doors:
            yc = y_of(reduced.lanes[lane] + 0.15)
            out.append(f'<text x="{s.x0 + WALL / 2}" y="{yc}" font-size="0.22" '
                       f'text-anchor="middle" dominant-baseline="middle" font-weight="700" '
                       f'fill="#111" paint-order="stroke" stroke="#fff" stroke-width="0.05" '
                       f'transform="rotate(-90 {s.x0 + WALL / 2} {yc})">'
                       f'{_e(literal_name(lit))}</text>')
        if s.kind == "variable":
            label, sub, col = f"x{s.index}", "variable wall", colour(s.index)
        else:
            label, sub, col = f"c{s.index + 1}", "clause wall", "#444"
        out.append(f'<text x="{s.x0 + WALL / 2}" y="{hgt + 0.35}" font-size="0.3" '
                   f'text-anchor="middle" fill="{col}" font-weight="700">{label}</text>'
                   f'<text x="{s.x0 + WALL / 2}" y="{hgt + 0.65}" font-size="0.18" '
                   f'text-anchor="middle" fill="#5b6470">{sub}</text>')
    sx, sy, _ = scene.start
    out.append(f'<text x="{sx + 0.3}" y="{y_of(sy) + 0.45}" font-size="0.3" font-weight="800" '
               f'fill="#0b3d91">S</text>')
    # the footprint once, about its centroid (the pose turns it about that point), then placed
    # at the end of every primitive with <use>: SVG turns clockwise, y is drawn downwards
    foot = Footprint(scene.footprint)
    cx, cy = (float(v) for v in foot.centroid)
    local = " ".join(f"{round(float(x) - cx, 3)},{round(cy - float(y), 3)}"
                     for x, y in scene.footprint)
    out.append(f'<defs><polygon id="fp" points="{local}" fill="#0b3d91" fill-opacity="0.10" '
               f'stroke="#0b3d91" stroke-width="0.015"/></defs>')
    for k, poses in enumerate(seg_poses):
        shapes = "".join(f'<use href="#fp" transform="translate({round(float(x) + cx, 2)} '
                         f'{round(y1 - float(y) - cy, 2)}) rotate({round(-math.degrees(t), 1)})"/>'
                         for x, y, t in poses[1:])
        line = " ".join(f"{round(float(x) + cx, 2)},{round(y1 - float(y) - cy, 2)}"
                        for x, y, _ in poses)
        out.append(f'<g class="seg" id="seg-{k}">{shapes}<polyline points="{line}" fill="none" '
                   f'stroke="#0b3d91" stroke-width="0.06" stroke-linejoin="round"/></g>')
    out.append('<g data-role="path"></g></svg>')
    return "".join(out)


# ---------------------------------------------------------------------------- the page
GRID_CAPTION = (
    "How the reduction works (the paper's Appendix, Fig. 4). The strip is three cells high. "
    "Each <b>variable lane</b> x<i>v</i> and each <b>clause wall</b> is a barrier on the middle "
    "row: grey cells are static, and every coloured opening is an obstacle that exists only in "
    "the scenario of the literal written in it (solid: x<i>v</i>, hatched: ¬x<i>v</i>). Map "
    "x<i>v</i> has two scenarios of probability 1/2, so a path that hits both x<i>v</i> and "
    "¬x<i>v</i> collides for sure. The robot runs along the bottom corridor, must pass one "
    "opening of every barrier, and goes on along the top: it crosses obstacles <i>on "
    "purpose</i>, choosing one literal per variable and a true literal in every clause. With "
    "p_max = 1 − (1/2)<sup>n</sup> a path is safe exactly when it never hits both sides of a "
    "variable, so a safe path exists iff the formula is satisfiable.")
SCENE_CAPTION = (
    "How the continuous reduction works. The paper's robot (0.628 × 0.30 m, nine motion "
    "primitives) drives east through walls: one <b>variable wall</b> per variable, then one "
    "<b>clause wall</b> per clause. Grey is static; each coloured door is a fixed obstacle of the "
    "scenario of its literal (solid: x<i>v</i>, hatched: ¬x<i>v</i>), on a lane one lane-change "
    "manoeuvre apart. Map x<i>v</i> has scenarios x<i>v</i> and ¬x<i>v</i> of probability q and "
    "an empty one. Every path must drive through a door of every wall; p_max lies between the "
    "risk of hitting one literal per variable and that of hitting both sides of one, so a path "
    "within p_max (swept footprint) exists iff the formula is satisfiable.")


def explorer_html(ex: Explorer, svg: str, cells: list[str] | None, title: str) -> str:
    """The whole page for the explorer data ``ex`` and its drawing ``svg``."""
    from muexact import __version__

    n = ex.cnf.num_vars
    toggles = "".join(
        f'<button type="button" class="toggle" data-var="{v}" aria-pressed="false" '
        f'style="--c:{colour(v)}">x{v} = <span class="val">0 (false)</span></button>'
        for v in range(1, n + 1)) or '<span class="note">the formula has no variables</span>'
    clauses = '<span class="and">∧</span>'.join(
        f'<span class="clause" data-clause="{j + 1}" data-satisfied="false">c{j + 1} = '
        f'({_e(_clause_text(c))})<span class="mark"></span></span>'
        for j, c in enumerate(ex.cnf.clauses)) or '<span class="note">no clauses</span>'
    rows = "".join(
        f'<tr data-map="{i}"><td>{_e(name)}</td><td>{_e(", ".join(f"{s} ({p})" for s, p in zip(ex.scenario_names[i], ex.scenario_probs[i], strict=True)))}'  # noqa: E501
        f'</td><td class="hits"></td><td class="num pmap"></td><td class="num pone"></td></tr>'
        for i, name in enumerate(ex.map_names))
    kind = "grid (MUFPP-S)" if ex.kind == "grid" else "continuous scene"
    caption = GRID_CAPTION if ex.kind == "grid" else SCENE_CAPTION
    carried = ("" if ex.complete else
               f'<p class="warn">This page carries {_e(ex.carried)}; other assignments show '
               f'"not carried".</p>')
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{_e(title)}</title><style>{CSS}</style></head>
<body>
<h1>{_e(title)}</h1>
<p class="sub">3-SAT reduced to a {kind}: flip the variables and watch the path, its exact
collision probability and the clauses respond. p_max = <span class="frac"
data-role="p-max">{ex.p_max}</span>.</p>
{carried}
<h2>Formula</h2><div class="formula">{clauses}</div>
<h2>Assignment (click to flip)</h2><div class="toggles">{toggles}</div>
<p class="warn" data-role="missing" hidden>This assignment is not carried by the page
({_e(ex.carried)}).</p>
<h2>The reduced instance and the path of this assignment</h2>
<div class="figure">{svg}</div>
<p class="caption">{caption}</p>
<div class="panel">
<div><h2>Collision probability</h2>
<p class="big">p_coll = <span class="frac" data-role="p-coll"></span></p>
<p class="big">p_max = <span class="frac">{ex.p_max}</span> &rarr;
<span data-role="verdict"></span></p>
<h2>Decoded from the path</h2>
<p><span data-role="decoded"></span></p>
<p class="note">The assignment read back off the scenarios the drawn path hits (muexact's
decoder); "none" when the path is not within p_max.</p></div>
<div><h2>Eqs. (1)-(2): which scenarios the path hits</h2>
<table class="eq"><thead><tr><th>map</th><th>scenarios (p)</th><th>hit by the path</th>
<th>p<sub>coll,i</sub> (Eq. 2)</th><th>1 − p<sub>coll,i</sub></th></tr></thead>
<tbody>{rows}</tbody></table>
<p class="eq1" data-role="eq1"></p>
<p class="note">Eq. (2): a map collides with the probability mass of the scenarios whose
obstacles the path touches (each obstacle is certain, p<sup>k</sup> = 1). Eq. (1): the maps are
independent, so p_coll = 1 − ∏<sub>i</sub>(1 − p<sub>coll,i</sub>). Every number on this page was
computed exactly (fractions) by muexact {_e(__version__)} and embedded; the page's script only
looks them up.</p></div>
</div>
<p class="note">Carried: {_e(ex.carried)}.</p>
<script type="application/json" id="explorer-data">{_data(ex, cells)}</script>
<script>{SCRIPT}</script>
</body></html>
"""


def explain_page(cnf: CNF, scene: bool = False, title: str | None = None) -> str:
    """The explorer page of ``cnf`` (its grid reduction, or with ``scene`` its scene)."""
    if scene:
        from reductions.explorer_scene import scene_explorer

        ex, reduced, seg_poses = scene_explorer(cnf)
        svg, cells = _scene_svg(ex, reduced, seg_poses), None
    else:
        from reductions.sat_to_grid import reduce_cnf, reduction_info

        ex = grid_explorer(cnf)
        problem = reduce_cnf(cnf)
        svg, cells = _grid_svg(ex, problem, reduction_info(problem))
    return explorer_html(ex, svg, cells, title or "3-SAT explorer")


def write_explain_page(cnf: CNF, out: str | os.PathLike[str], scene: bool = False,
                       title: str | None = None, protect: Sequence[str] = ()) -> None:
    """Write :func:`explain_page` to ``out`` (atomically; never over a ``protect`` file)."""
    from muexact import jsonio

    jsonio.write_text(out, explain_page(cnf, scene=scene, title=title), protect=list(protect))


def demo_section(out: str | os.PathLike[str], write: Callable[[str], None]) -> int:
    """``muexact demo``'s explorer: the paper's example as ``explorer.html`` in ``out``; 0 when
    the page carries all 8 assignments and names the witness of ``v 1 -2 3 0``."""
    from pathlib import Path

    from muexact import jsonio

    cnf = CNF(3, ((1, -2, -3), (-1, -2, 3)))
    page = Path(out) / "explorer.html"
    text = explain_page(cnf, title="the paper's example (Fig. 4), explained")
    jsonio.write_text(page, text)
    write(f"== teaching explorer: wrote {page} (open it in a browser and flip x1, x2, x3: the "
          f"path, its exact p_coll and the clauses follow)\n")
    return 0 if '"101":' in text and "v 1 -2 3 0" in text else 1
