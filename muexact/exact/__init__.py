"""The exact side: grid problems and their files, Eqs. (1)-(2) on grids, the exact solvers,
solutions with certificates and the independent checker that verifies them, pictures.

Nothing here samples or imports the sampling side (``muexact.sequential``, ``muexact.planning``)
or ``reductions``; those build on this package. The public names are re-exported by ``muexact``.
"""
