"""The explorer page's style sheet and script (inlined into every page: nothing is fetched).

The script computes nothing: it reads the toggles, looks the state up in the embedded JSON and
shows what Python put there (``reductions.explorer``), setting the test contract's attributes
(``docs/explorer.md``).
"""

from __future__ import annotations

CSS = """
:root { --ink: #1b1f24; --muted: #5b6470; --paper: #fbfaf7; --line: #d5d0c4;
        --safe: #1a7f37; --unsafe: #c62828; --path: #0b3d91; }
* { box-sizing: border-box; }
body { margin: 0; padding: 1.2rem 2rem 2rem; background: var(--paper); color: var(--ink);
       font: 20px/1.45 system-ui, "DejaVu Sans", "Liberation Sans", Arial, sans-serif; }
h1 { font-size: 1.7rem; margin: 0 0 .2rem; }
h2 { font-size: 1.15rem; margin: 1.1rem 0 .4rem; color: var(--muted);
     text-transform: uppercase; letter-spacing: .05em; }
.sub { color: var(--muted); margin: 0 0 .6rem; }
.formula { display: flex; flex-wrap: wrap; gap: .4rem .6rem; align-items: center; }
.clause { border: 2px solid var(--line); border-radius: .5rem; padding: .1rem .55rem;
          font-family: "DejaVu Sans Mono", monospace; font-size: 1.05rem; background: #fff; }
.clause[data-satisfied="true"] { border-color: var(--safe); background: #e9f6ec; }
.clause[data-satisfied="false"] { border-color: var(--unsafe); background: #fdecea; }
.clause .mark { font-weight: 700; margin-left: .3rem; }
.and { color: var(--muted); font-size: 1.2rem; }
.toggles { display: flex; flex-wrap: wrap; gap: .5rem; }
.toggle { font: inherit; font-weight: 600; cursor: pointer; min-width: 7.5rem;
          padding: .35rem .8rem; border-radius: .6rem; border: 3px solid var(--c);
          background: #fff; color: var(--ink); }
.toggle[aria-pressed="true"] { background: var(--c); color: #fff; }
.toggle .val { font-family: "DejaVu Sans Mono", monospace; }
.figure { background: #fff; border: 1px solid var(--line); border-radius: .6rem;
          padding: .4rem; overflow-x: auto; }
.figure svg { display: block; width: 100%; height: auto; }
.caption { color: var(--ink); font-size: .95rem; max-width: 70rem; margin: .5rem 0 0; }
.panel { display: grid; grid-template-columns: minmax(18rem, 30rem) 1fr; gap: 1.5rem;
         align-items: start; }
.big { font-size: 1.5rem; margin: .2rem 0; }
.frac { font-family: "DejaVu Sans Mono", monospace; font-weight: 700; }
[data-role="verdict"] { font-weight: 800; padding: .05rem .55rem; border-radius: .4rem;
                        color: #fff; background: var(--muted); }
[data-role="verdict"].safe { background: var(--safe); }
[data-role="verdict"].unsafe { background: var(--unsafe); }
table.eq { border-collapse: collapse; font-size: .95rem; }
table.eq th, table.eq td { border-bottom: 1px solid var(--line); padding: .15rem .7rem;
                           text-align: left; }
table.eq td.num { font-family: "DejaVu Sans Mono", monospace; text-align: right; }
.eq1 { font-family: "DejaVu Sans Mono", monospace; font-size: 1rem; margin: .5rem 0;
       word-break: break-all; }
[data-role="decoded"] { font-family: "DejaVu Sans Mono", monospace; font-size: 1.3rem;
                        font-weight: 700; }
.note { color: var(--muted); font-size: .85rem; }
.warn { color: var(--unsafe); font-weight: 600; }
svg text { font-family: "DejaVu Sans", Arial, sans-serif; }
svg .seg { display: none; }
svg .seg.on { display: inline; }
svg .hit { stroke: #000; stroke-width: var(--hitw); }
"""

SCRIPT = """
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("explorer-data").textContent);
  var toggles = Array.prototype.slice.call(document.querySelectorAll("[data-var]"));
  var role = function (r) { return document.querySelector('[data-role="' + r + '"]'); };
  var shown = [];
  function key() {
    return toggles.map(function (t) {
      return t.getAttribute("aria-pressed") === "true" ? "1" : "0"; }).join("");
  }
  function show() {
    toggles.forEach(function (t) {
      var on = t.getAttribute("aria-pressed") === "true";
      t.querySelector(".val").textContent = on ? "1 (true)" : "0 (false)";
    });
    shown.forEach(function (e) { e.classList.remove("on"); });
    shown = [];
    document.querySelectorAll("svg .hit").forEach(function (e) { e.classList.remove("hit"); });
    var s = D.states[key()];
    var path = role("path");
    role("missing").hidden = !!s;
    if (!s) {
      role("p-coll").textContent = "not carried";
      role("verdict").textContent = "not carried";
      role("verdict").className = "";
      role("decoded").textContent = "not carried";
      role("eq1").textContent = "";
      path.setAttribute("data-cells", "");
      path.setAttribute("data-doors", "");
      document.querySelectorAll("[data-clause]").forEach(function (c) {
        c.setAttribute("data-satisfied", "unknown"); });
      return;
    }
    var segs = s[0], clauses = s[5];
    segs.forEach(function (id) {
      var g = document.getElementById("seg-" + id);
      g.classList.add("on"); shown.push(g);
    });
    path.setAttribute("data-cells", segs.map(function (id) {
      return D.cells ? D.cells[id] : ""; }).filter(Boolean).join(" "));
    path.setAttribute("data-doors", s[7].join(" "));
    document.querySelectorAll("[data-clause]").forEach(function (c) {
      var j = Number(c.getAttribute("data-clause")) - 1;
      var ok = clauses.charAt(j) === "1";
      c.setAttribute("data-satisfied", ok ? "true" : "false");
      var m = c.querySelector(".mark"); if (m) { m.textContent = ok ? "\\u2713" : "\\u2717"; }
    });
    var factors = [];
    s[3].forEach(function (mask, i) {
      var t = D.terms[i + ":" + mask];
      var row = document.querySelector('[data-map="' + i + '"]');
      row.querySelector(".hits").textContent = t[0];
      row.querySelector(".pmap").textContent = t[1];
      row.querySelector(".pone").textContent = t[2];
      factors.push(t[2]);
      t[3].forEach(function (j) {
        document.querySelectorAll('[data-scn="' + i + "-" + j + '"]').forEach(function (e) {
          e.classList.add("hit"); });
      });
    });
    role("p-coll").textContent = s[1] === null ? "none" : s[1];
    var v = role("verdict");
    v.textContent = s[4] ? "safe" : "unsafe";
    v.className = s[4] ? "safe" : "unsafe";
    role("eq1").textContent = s[1] === null ? D.noPath :
      "p_coll = 1 \\u2212 (" + (factors.join(" \\u00d7 ") || "empty product") + ") = 1 \\u2212 "
      + s[2] + " = " + s[1];
    role("decoded").textContent = s[6];
  }
  toggles.forEach(function (t) {
    t.addEventListener("click", function () {
      t.setAttribute("aria-pressed", t.getAttribute("aria-pressed") === "true" ? "false" : "true");
      show();
    });
  });
  show();
})();
"""
