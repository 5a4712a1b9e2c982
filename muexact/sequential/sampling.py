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


def count_collisions(model: Model, k: int, rng: np.random.Generator) -> int:
    """Draw ``k`` samples from ``model`` and return how many collide."""
    if isinstance(model, BatchSampler):
        out = np.asarray(model.draw(k, rng))
        if out.shape != (k,):
            raise ParameterError("model", f"a batch of {k} samples has shape {out.shape}")
        return int(np.count_nonzero(out))
    if not callable(model):
        raise ParameterError("model", "must be a callable f(rng) or have draw(k, rng)")
    return sum(1 for _ in range(k) if model(rng))
