"""Adapter: a Pyro program that returns a boolean becomes a model for the sequential tests.

Needs the ``pyro`` extra (``pip install '.[pyro]'``); torch and pyro are imported only here, so
the rest of muexact never needs them. Runs are reproducible: each draw takes one 63-bit seed from
the caller's ``numpy.random.Generator`` and samples inside ``torch.random.fork_rng`` seeded with
it, so torch's global random state is left as it was.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from muexact.errors import ParameterError


def _torch() -> Any:
    try:
        import pyro  # noqa: F401
        import torch
    except ImportError as exc:  # pragma: no cover - the extra is installed where this is used
        raise ParameterError(
            "model", "the Pyro adapter needs the pyro extra: pip install '.[pyro]'"
        ) from exc
    return torch


def _as_bits(value: Any, k: int | None) -> np.ndarray:
    """A program's return value as 0/1 integers (shape ``(k,)``, or a scalar when k is None)."""
    torch = _torch()
    if isinstance(value, torch.Tensor):
        arr = value.detach().cpu().numpy()
    else:
        arr = np.asarray(value)
    if arr.dtype == bool:
        arr = arr.astype(np.int8)
    if not np.isin(arr, (0, 1)).all():
        raise ParameterError("model", f"a Pyro program must return a boolean or 0/1, got {value!r}")
    want = () if k is None else (k,)
    if arr.shape != want:
        raise ParameterError("model", f"expected a result of shape {want}, got {arr.shape}")
    return arr.astype(np.int8)


@dataclass(frozen=True)
class PyroModel:
    """A Pyro program ``program(*args, **kwargs) -> bool`` as a one-sample and a batch model.

    With ``vectorized=True`` a batch of ``k`` runs the program once inside
    ``pyro.plate("muexact_worlds", k, dim=-1)`` and expects a result of shape ``(k,)``;
    otherwise the program runs ``k`` times.

    >>> import pyro, pyro.distributions as dist
    >>> def hit():
    ...     return pyro.sample("x", dist.Normal(0.0, 1.0)) > 1.0
    >>> m = PyroModel(hit)
    >>> int(m.draw(5, np.random.default_rng(0)).sum()) in range(6)
    True
    """

    program: Callable[..., Any]
    args: tuple[Any, ...] = ()
    kwargs: dict[str, Any] = field(default_factory=dict)
    vectorized: bool = False

    def __post_init__(self) -> None:
        if not callable(self.program):
            raise ParameterError("program", "must be a callable Pyro program")

    def _seeded(self, rng: np.random.Generator) -> Any:
        if not isinstance(rng, np.random.Generator):
            raise ParameterError("rng", "must be a numpy.random.Generator")
        torch = _torch()
        seed = int(rng.integers(0, 2**63 - 1))
        ctx = torch.random.fork_rng(devices=[])
        return ctx, seed, torch

    def __call__(self, rng: np.random.Generator) -> bool:
        """One sample: True when the program's world collides."""
        ctx, seed, torch = self._seeded(rng)
        with ctx:
            torch.manual_seed(seed)
            return bool(_as_bits(self.program(*self.args, **self.kwargs), None))

    def draw(self, k: int, rng: np.random.Generator) -> np.ndarray:
        """``k`` samples (0/1) from one seed drawn from ``rng``."""
        import pyro

        if k < 0:
            raise ParameterError("k", f"must be non-negative, got {k}")
        ctx, seed, torch = self._seeded(rng)
        with ctx:
            torch.manual_seed(seed)
            if k == 0:
                return np.zeros(0, dtype=np.int8)
            if self.vectorized:
                with pyro.plate("muexact_worlds", k, dim=-1):
                    return _as_bits(self.program(*self.args, **self.kwargs), k)
            return np.array(
                [_as_bits(self.program(*self.args, **self.kwargs), None) for _ in range(k)],
                dtype=np.int8,
            )


def pyro_model(program: Callable[..., Any], *args: Any, vectorized: bool = False,
               **kwargs: Any) -> PyroModel:
    """Wrap ``program`` (called with ``args``/``kwargs``) as a model for ``sprt``/``ztest``.

    >>> import pyro, pyro.distributions as dist
    >>> from muexact.sequential import sprt
    >>> m = pyro_model(lambda: pyro.sample("c", dist.Bernoulli(0.0)).bool())
    >>> sprt(m, np.random.default_rng(1), "0.1").safe
    True
    """
    return PyroModel(program, tuple(args), dict(kwargs), vectorized)
