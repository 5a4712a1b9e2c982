"""Models the samplers accept: a one-sample callable ``f(rng) -> bool`` or a batch sampler.

A batch sampler has ``draw(k, rng)`` returning ``k`` samples (booleans or 0/1) at once; batches
matter for speed. A sample is 1 when the drawn world collides with the path.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from muexact.errors import ParameterError


@runtime_checkable
class BatchSampler(Protocol):
    """Draws ``k`` independent samples (1 = collision) with the given generator."""

    def draw(self, k: int, rng: np.random.Generator) -> Any:
        """Return ``k`` samples as a sequence of booleans or 0/1 values."""
        ...


Model = Callable[[np.random.Generator], Any] | BatchSampler


@dataclass(frozen=True)
class Bernoulli:
    """The model ``Z ~ Bernoulli(p)``: both a one-sample callable and a batch sampler.

    >>> m = Bernoulli(0.5); int(m.draw(4, np.random.default_rng(0)).sum()) in range(5)
    True
    """

    p: float

    def __post_init__(self) -> None:
        if not 0.0 <= float(self.p) <= 1.0:
            raise ParameterError("p", f"must lie in [0, 1], got {self.p!r}")

    def __call__(self, rng: np.random.Generator) -> bool:
        return bool(rng.random() < float(self.p))

    def draw(self, k: int, rng: np.random.Generator) -> np.ndarray:
        return rng.random(k) < float(self.p)


@dataclass(frozen=True)
class batch_model:  # noqa: N801 - used as a decorator
    """Mark ``fn(k, rng)`` as a batch sampler.

    >>> m = batch_model(lambda k, rng: rng.random(k) < 0.1)
    >>> len(m.draw(3, np.random.default_rng(1)))
    3
    """

    fn: Callable[[int, np.random.Generator], Any]

    def draw(self, k: int, rng: np.random.Generator) -> Any:
        return self.fn(k, rng)


def collision_counter(model: Model) -> Callable[[int, np.random.Generator], int]:
    """A function ``(k, rng) -> collisions among k new samples`` for ``model`` (checked once)."""
    draw = getattr(model, "draw", None)
    if callable(draw):
        def batch(k: int, rng: np.random.Generator) -> int:
            out = np.asarray(draw(k, rng))
            if out.shape != (k,):
                raise ParameterError("model", f"a batch of {k} samples has shape {out.shape}")
            return int(np.count_nonzero(out))
        return batch
    if not callable(model):
        raise ParameterError("model", "must be a callable f(rng) or have draw(k, rng)")

    def single(k: int, rng: np.random.Generator) -> int:
        return sum(1 for _ in range(k) if model(rng))
    return single


def count_collisions(model: Model, k: int, rng: np.random.Generator) -> int:
    """Draw ``k`` samples from ``model`` and return how many collide."""
    return collision_counter(model)(k, rng)


@dataclass(frozen=True)
class TableResult:
    """Outcome of running a decision table: ``reason`` is ``decided`` or ``budget`` (N_max)."""

    safe: bool
    samples: int
    collisions: int
    reason: str


def run_table(table: Any, model: Model, rng: np.random.Generator) -> TableResult:
    """Run any ``DecisionTable`` (e.g. the designed test) on ``model``, check point by check point.

    >>> from muexact.sequential import decision_table
    >>> r = run_table(decision_table("sprt", "0.1"), Bernoulli(1.0), np.random.default_rng(0))
    >>> r.safe, r.samples
    (False, 8)
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError("rng", "must be a numpy.random.Generator")
    count = collision_counter(model)
    n = k = 0
    last = len(table.checkpoints) - 1
    for i, c in enumerate(table.checkpoints):
        k += count(c - n, rng)
        n = c
        v = int(table.verdict[i][k])
        if v:
            return TableResult(v > 0, n, k, "budget" if i == last else "decided")
    raise AssertionError("the last row of a decision table decides every count")  # pragma: no cover
