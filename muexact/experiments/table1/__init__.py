"""The paper's Table I protocol (``muexact bench table1``, ``docs/table1.md``).

Module map:

- ``names``: the planners, tests, presets and executors a sweep accepts.
- ``sweep``: :class:`SweepSpec` (the cells and their seeded plans), one plan run, ``runs.csv``.
- ``sweep_exec``: :func:`run_sweep`, the plans run resumably in this process, on local
  processes or on Dask.
- ``tables``: ``runs.csv`` aggregated as the paper did, beside the paper's cells
  (``data/table1_paper.csv``).
- ``plots``: the picture of a sweep against the paper's cells.
"""
