"""Pictures of reduced instances: the exact side's ``render_grid`` with the reduction's literal
labels and gadget captions (drawn here, above both, so the exact side never imports a reduction).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from muexact.errors import InputError
from muexact.exact.grid import GridProblem
from muexact.exact.render import Annotation, Caption, render_grid
from reductions.sat_to_grid import reduction_info, scenario_labels


def _literal(lit: int) -> str:
    return f"x{lit}" if lit > 0 else f"¬x{-lit}"


def annotation(problem: GridProblem) -> Annotation | None:
    """The labels and gadget captions of a reduced instance; None for any other instance (or a
    reduction record that does not describe this grid)."""
    if "reduction" not in problem.extra:
        return None
    try:
        gadgets = reduction_info(problem).layout.gadgets
    except InputError:
        return None
    captions = []
    for g in gadgets:
        if g.kind == "variable":
            short, long = f"x{g.index}", f"variable x{g.index}"
        else:
            short = f"c{g.index + 1}"
            body = " ∨ ".join(_literal(lit) for _, lit in g.openings) or "empty"
            long = f"clause {short}: {body}"
        captions.append(Caption(g.x0, g.width, short, long))
    return Annotation(scenario_labels(problem), tuple(captions))


def render(problem: GridProblem, out: str | os.PathLike[str],
           path: Sequence[Sequence[int]] | None = None, **options: Any) -> None:
    """Draw any grid instance; a reduced one gets its literals and gadgets named.

    >>> from reductions import CNF, reduce_cnf
    >>> render(reduce_cnf(CNF(1, ((1,),))), "/tmp/unit.svg")  # doctest: +SKIP
    """
    render_grid(problem, out, path=path, annotation=annotation(problem), **options)
