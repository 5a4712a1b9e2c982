"""Experiments run on top of the library: protocols that plan many times and tabulate the results.

Nothing in the library imports this package (``tests/test_layout.py``); the command line reaches
it through ``muexact bench`` (``commands/bench.py``), and benchmarks and tests use it directly.

- ``table1``: the paper's Table I protocol, a resumable sweep and its tables and picture.
"""
