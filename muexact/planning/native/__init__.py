"""muexact.planning.native: the compiled side: kernels, compiled loops, the checker's arrays for
them, and where their machine code comes from (JIT or ahead-of-time build).

Module map (from each module's docstring, by move_planning.sh):

- ``aot``: The ahead-of-time build of the planning kernels: every entry point compiled into one
  extension.
- ``compiled``: Where the planning kernels' machine code comes from: an ahead-of-time build, or
  numba's JIT.
- ``hit_rows``: Complete memo rows: every pool world a node's path collides in (for label-setting
  planners).
- ``hybrid_astar_loop``: Hybrid A*'s compiled parts: the cells of end poses, and the whole search
  loop on the checker's arrays (:func:`compiled_search`).
- ``jitcache``: Whether numba still has to compile the planning kernels, and one line on stderr
  saying so.
- ``kernel_arrays``: The compiled kernels' arguments as named groups of arrays (NamedTuples numba
  passes as they are).
- ``kernel_binding``: A checker's state as arrays for a compiled planner loop, and the way back to
  the checker.
- ``kernels``: The compiled layer (numba): every collision and chance-constraint kernel of the
  planners.
- ``rrt_loop``: The RRT's compiled parts: the nearest-node and primitive kernels, and its default
  loop (``expand="one"``, untried primitives first) compiled on the checker's arrays.
"""
