"""muexact.planning.planners: the built-in searches (written against the planner contract) and the
demo.

Module map (from each module's docstring, by move_planning.sh):

- ``demo``: The planning section of ``muexact demo``: one built-in problem planned, certified,
  drawn.
- ``examples_greedy``: A new planner written against the checker: greedy best-first search (the
  docs' example).
- ``hybrid_astar``: Hybrid A* over motion primitives, written against the chance-constraint checker
  only.
- ``hybrid_astar_labels``: Hybrid A* with risk labels (planner ``hybrid-astar-labels``): search
  states are (bin, hits).
- ``rrt``: RRT over motion primitives, written against the chance-constraint checker only.
"""
