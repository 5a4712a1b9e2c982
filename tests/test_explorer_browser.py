"""The explorer page in a real browser: Debian's chromium, headless and offline, driven by
playwright (the ``browser`` extra; no browser download). For every assignment of a few small
formulas the test clicks the toggles (``data-var``) and reads the documented contract (docs/
explorer.md) back from the page: the risk, the verdict, every clause's ``data-satisfied`` and the
decode, against answers computed here (clause truth from the formula; ``muexact.p_coll`` of the
drawn grid path and a brute-force enumeration of worlds; on the scene, the risk counted from the
doors taken and ``certify_path`` of the witness). A screenshot must not be blank.

Marked ``browser``: deselected by the README's quick command, run by ``.ci/run``
(``pytest -m browser``) after it installs chromium.
"""

from __future__ import annotations

import itertools
import os
import shutil
from collections.abc import Iterator
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import muexact
from reductions import CNF, assignment_to_path, decode_path, reduce_cnf
from reductions.explorer_page import write_explain_page

pytestmark = pytest.mark.browser

CHROMIUM = os.environ.get("MUEXACT_CHROMIUM", "/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]

GRID_FORMULAS = {
    "paper": CNF(3, ((1, -2, -3), (-1, -2, 3))),  # SAT, 6 of 8 assignments are models
    "unsat": CNF(2, ((1, 2), (1, -2), (-1, 2), (-1, -2))),  # UNSAT, 4 clauses
    "units": CNF(3, ((2,), (-1, -1, 3), (1, -3, 2))),  # a unit clause, a repeated literal
}
SCENE_FORMULAS = {
    "paper": CNF(3, ((1, -2, -3), (-1, -2, 3))),
    "unsat": CNF(2, ((1,), (-1, 2), (-2,))),
}


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Chromium through playwright (which gives every launch a fresh temporary profile)."""
    from playwright.sync_api import sync_playwright

    assert shutil.which(CHROMIUM), (
        f"{CHROMIUM} not found: install Debian's chromium (apt-get install chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)
        yield b
        b.close()


def open_page(browser: Any, path: Path) -> tuple[Any, list[str]]:
    """The page, offline: any request other than the file itself is recorded and refused."""
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    problems: list[str] = []
    page.on("pageerror", lambda e: problems.append(f"error: {e}"))
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning") else None)

    def route(r: Any) -> None:
        if r.request.url == path.as_uri():
            r.continue_()
        else:
            problems.append(f"fetched {r.request.url}")
            r.abort()

    page.route("**/*", route)
    page.goto(path.as_uri())
    return page, problems


def text(page: Any, role: str) -> str:
    return page.text_content(f'[data-role="{role}"]').strip()


def set_assignment(page: Any, values: tuple[bool, ...], current: list[bool]) -> None:
    for v, (want, have) in enumerate(zip(values, current, strict=True), start=1):
        if want != have:
            page.click(f'[data-var="{v}"]')
            current[v - 1] = want
    for v, want in enumerate(values, start=1):  # the toggle shows what was clicked
        assert page.get_attribute(f'[data-var="{v}"]', "aria-pressed") == str(want).lower()


def clause_truth(cnf: CNF, values: tuple[bool, ...]) -> list[bool]:
    return [any(values[abs(lit) - 1] == (lit > 0) for lit in c) for c in cnf.clauses]


def world_risk(problem: Any, cells: list[tuple[int, int]]) -> Fraction:
    """p_coll by enumerating worlds (one scenario per map), from the definition."""
    visited = set(cells)
    total = Fraction(0)
    for world in itertools.product(*(range(len(m.scenarios)) for m in problem.maps)):
        ss = [m.scenarios[j] for m, j in zip(problem.maps, world, strict=True)]
        weight = Fraction(1)
        for s in ss:
            weight *= s.p
        if any(c in visited for s in ss for o in s.obstacles for c in o.cells):
            total += weight
    return total


def dimacs(values: tuple[bool, ...]) -> str:
    return " ".join(["v", *(str(v if b else -v) for v, b in enumerate(values, 1)), "0"])


def assert_not_blank(page: Any, out: Path) -> None:
    import matplotlib.image as mpimg

    page.screenshot(path=str(out), full_page=True)
    img = mpimg.imread(str(out))[..., :3]
    assert img.shape[0] > 300 and img.shape[1] > 300
    assert float(np.var(img)) > 0.01, "the screenshot is blank"
    # the figure holds many colours (the gadgets' literals), not one flat tone
    assert len(np.unique((img * 15).round().reshape(-1, 3), axis=0)) >= 8


@pytest.mark.parametrize("name", sorted(GRID_FORMULAS))
def test_grid_page_in_chromium(browser: Any, tmp_path: Path, name: str) -> None:
    cnf = GRID_FORMULAS[name]
    problem = reduce_cnf(cnf)
    html = tmp_path / f"{name}.html"
    write_explain_page(cnf, html, title=name)
    page, problems = open_page(browser, html)
    n = cnf.num_vars
    current = [False] * n
    assert text(page, "decoded") != "" and text(page, "p-coll") != ""  # all false at load
    for values in itertools.product((False, True), repeat=n):
        set_assignment(page, values, current)
        truth = clause_truth(cnf, values)
        for j, ok in enumerate(truth, start=1):
            assert page.get_attribute(f'[data-clause="{j}"]', "data-satisfied") == \
                str(ok).lower(), (values, j)
        cells_attr = page.get_attribute('[data-role="path"]', "data-cells")
        cells = [tuple(int(t) for t in c.split(",")) for c in cells_attr.split()]
        risk = muexact.p_coll(problem, cells)  # the drawn path, re-evaluated
        assert risk == world_risk(problem, cells)
        assert text(page, "p-coll") == str(risk), values
        assert text(page, "verdict") == ("safe" if risk <= problem.p_max else "unsafe")
        if all(truth):
            assert cells == list(assignment_to_path(problem, values))
            assert text(page, "verdict") == "safe"
            assert text(page, "decoded") == dimacs(values)
        else:
            assert text(page, "verdict") == "unsafe"
            d = decode_path(problem, cells)
            assert not d.ok and text(page, "decoded") == f"none: {d.reason}"
    assert_not_blank(page, tmp_path / f"{name}.png")
    assert problems == []
    page.close()


@pytest.mark.parametrize("name", sorted(SCENE_FORMULAS))
def test_scene_page_in_chromium(browser: Any, tmp_path: Path, name: str) -> None:
    from muexact.planning.check.certify import certify_path
    from reductions.sat_to_scene import reduce_cnf_to_scene, scene_witness

    cnf = SCENE_FORMULAS[name]
    reduced = reduce_cnf_to_scene(cnf)
    q, p_max = reduced.probabilities.q, reduced.scene.p_max
    html = tmp_path / f"{name}.html"
    write_explain_page(cnf, html, scene=True, title=name)
    page, problems = open_page(browser, html)
    n = cnf.num_vars
    current = [False] * n
    for values in itertools.product((False, True), repeat=n):
        set_assignment(page, values, current)
        truth = clause_truth(cnf, values)
        for j, ok in enumerate(truth, start=1):
            assert page.get_attribute(f'[data-clause="{j}"]', "data-satisfied") == \
                str(ok).lower()
        doors = [int(t) for t in page.get_attribute('[data-role="path"]', "data-doors").split()]
        assert len(doors) == n + len(cnf.clauses)
        assert all(values[abs(lit) - 1] == (lit > 0) for lit in doors[:n])  # variable walls
        hit = set(doors)
        risk = 1 - np.prod([1 - q * sum(1 for lit in hit if abs(lit) == v)
                            for v in range(1, n + 1)], dtype=object)
        assert text(page, "p-coll") == str(risk), values
        assert text(page, "verdict") == ("safe" if risk <= p_max else "unsafe")
        if all(truth):
            r = certify_path(reduced.scene, scene_witness(reduced, values), mc_samples=10)
            assert text(page, "p-coll") == str(r.exact_upper)
            assert text(page, "verdict") == "safe" and text(page, "decoded") == dimacs(values)
        else:
            assert text(page, "verdict") == "unsafe"
            assert text(page, "decoded").startswith("none: ")
    assert_not_blank(page, tmp_path / f"{name}.png")
    assert problems == []
    page.close()


@pytest.mark.parametrize("scene", [False, True], ids=["grid", "scene"])
def test_corner_cases_in_chromium(browser: Any, tmp_path: Path, scene: bool) -> None:
    """An empty clause (no path under any assignment) and a formula without variables."""
    html = tmp_path / "empty.html"
    write_explain_page(CNF(2, ((1, 2), ())), html, scene=scene)
    page, problems = open_page(browser, html)
    current = [False, False]
    for values in itertools.product((False, True), repeat=2):
        set_assignment(page, values, current)
        assert text(page, "p-coll") == "none" and text(page, "verdict") == "unsafe"
        assert text(page, "decoded").startswith("none: ")
        assert page.get_attribute('[data-clause="1"]', "data-satisfied") == \
            str(any(values)).lower()
        assert page.get_attribute('[data-clause="2"]', "data-satisfied") == "false"
    page.close()
    html = tmp_path / "zero.html"
    write_explain_page(CNF(0, ()), html, scene=scene)
    page, more = open_page(browser, html)
    assert text(page, "p-coll") == "0" and text(page, "verdict") == "safe"  # p_max = 0
    assert text(page, "decoded") == "v 0"
    page.close()
    assert problems == [] and more == []
