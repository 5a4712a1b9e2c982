"""One entry point to every sequential test: ``decision_table(test, p_max, **options)``.

It sits above the three tests' modules (``table`` for the SPRT and the z-test, ``designed``),
so that none of them imports another to dispatch.
"""

from __future__ import annotations

from typing import Any

from muexact.errors import ParameterError
from muexact.names import SEQUENTIAL_TESTS as TESTS
from muexact.names import SPRT_OPTIONS, ZTEST_OPTIONS
from muexact.sequential.config import sprt_config, ztest_config
from muexact.sequential.designed import design
from muexact.sequential.pool import design_for_pool
from muexact.sequential.table import DecisionTable, sprt_table, ztest_table


def decision_table(test: str, p_max: Any, *, pool: int | None = None,
                   **options: Any) -> DecisionTable:
    """Build the decision table of ``test`` ("sprt", "ztest" or "designed") for ``p_max``.

    Options default to the paper's settings for ``p_max`` (``muexact.sequential.defaults``):
    ``alpha, beta, half_width, max_samples, step`` and per test ``first_step``, ``conservative``
    (SPRT), ``initial_samples``, ``z`` (z-test), ``region``, ``power_fraction`` (designed).
    ``pool`` (designed only): design for a planner drawing from that many worlds, so that the
    *effective* type-I error on the pool is at most ``alpha`` (:mod:`muexact.sequential.pool`).

    >>> decision_table("ztest", 0.01).checkpoints
    (300,)
    """
    if pool is not None and test != "designed" and test in TESTS:
        raise ParameterError("pool", f"the {test} test has one table whatever the pool; only "
                                     "the designed test is designed for a pool")
    if test == "sprt":
        return sprt_table(sprt_config(p_max, **_only(options, _SPRT_KEYS, test)))
    if test == "ztest":
        return ztest_table(ztest_config(p_max, **_only(options, _ZTEST_KEYS, test)))
    if test == "designed":
        if pool is not None:
            return design_for_pool(p_max, pool, **options).test.table
        return design(p_max, **options).table

    raise ParameterError("test", f"unknown test {test!r}; choose one of {', '.join(TESTS)}")


_SPRT_KEYS = SPRT_OPTIONS
_ZTEST_KEYS = ZTEST_OPTIONS


def _only(options: dict[str, Any], keys: tuple[str, ...], test: str) -> dict[str, Any]:
    bad = sorted(set(options) - set(keys))
    if bad:
        raise ParameterError(bad[0], f"is not an option of the {test} test")
    return {k: v for k, v in options.items() if v is not None}
