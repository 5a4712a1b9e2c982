"""muexact.planning.scenes: the scene model, its files, geometry, motion primitives and pictures.

Module map (from each module's docstring, by move_planning.sh):

- ``geometry``: Collision geometry for the hot path: convex separating-axis tests compiled with
  numba.
- ``motions``: Motions of any model: a pose, a motion between two poses, and a whole path, checked
  on the pool.
- ``plot_plan``: Pictures of a planning run (like the paper's Figs.
- ``polygons``: Polygon preparation for the kernels (off the hot path): cleaning, convex pieces,
  packing.
- ``posesio``: The ``muexact-poses/1`` format: a path, as ``muexact plan -o`` writes and
  ``certify`` reads it.
- ``primitives``: Differential-drive (unicycle) motion primitives in closed form, vectorised over
  poses.
- ``scene``: The continuous planning problem as one frozen, validated :class:`Scene`.
- ``scene_plot``: Pictures of a scene (matplotlib, like the paper's Figs.
- ``sceneio``: The ``muexact-scene/1`` JSON format and the paper's four problems by name.
"""
