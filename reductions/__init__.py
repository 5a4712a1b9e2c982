"""Formal reductions with witness maps both ways (the 3-SAT to MUFPP-S reduction of the Appendix).

``reductions.sat_to_grid`` (exported here) builds the grid instance; ``reductions.sat_to_scene``
the continuous scene for the paper's robot (imported on its own: it loads the planning model).

>>> from reductions import parse_dimacs, reduce_cnf, assignment_to_path, path_to_assignment
>>> cnf = parse_dimacs("p cnf 3 2\\n1 -2 -3 0\\n-1 -2 3 0\\n")
>>> prob = reduce_cnf(cnf)
>>> path_to_assignment(prob, assignment_to_path(prob, [1, -2, 3])).dimacs()
'v 1 -2 3 0'
"""

from reductions.dimacs import CNF, load_dimacs, parse_dimacs
from reductions.sat_to_grid import (
    KIND,
    Assignment,
    Decoding,
    Gadget,
    Layout,
    ReductionInfo,
    as_assignment,
    assignment_to_path,
    decode_path,
    distinct_literals,
    layout,
    path_to_assignment,
    predicted_size,
    reduce_cnf,
    reduction_info,
    scenario_labels,
    witness_solution,
)

__all__ = [
    "KIND",
    "CNF",
    "Assignment",
    "Decoding",
    "Gadget",
    "Layout",
    "ReductionInfo",
    "as_assignment",
    "assignment_to_path",
    "decode_path",
    "distinct_literals",
    "layout",
    "load_dimacs",
    "parse_dimacs",
    "path_to_assignment",
    "predicted_size",
    "reduce_cnf",
    "reduction_info",
    "scenario_labels",
    "witness_solution",
]
