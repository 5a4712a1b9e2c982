"""muexact.planning.check: the chance constraint: world pools, the checker and its memo, the gate,
certified collision probabilities, the baselines' scenes.

Module map (from each module's docstring, by move_planning.sh):

- ``baselines``: Baselines a user would compare against: planners that resolve the scenario layer
  naively.
- ``certify``: The certified collision probability of a path (Eqs.
- ``checker``: The chance-constraint checker: a state-validity checker for paths under mixed
  uncertainty.
- ``checker_arrays``: The checker's compiled face: its arrays and counters for a compiled planner
  loop, and the way back (the optional contract
  :class:`~muexact.planning.contract.CompiledChecker`).
- ``gate``: The certification gate: a goal candidate ends the search only if fresh samples certify
  it.
- ``memo``: The checker's memo: one object holding every node array, and the plain-Python test
  engine.
- ``worlds``: The world-sample pool: pre-drawn worlds and the planners' collision hot path.
"""
