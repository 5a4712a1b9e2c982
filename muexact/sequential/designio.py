"""The designed test's data (its settings, the test and its guarantees) and their JSON form.

The designed test's search lives in :mod:`muexact.sequential.designed`; what it produces is
here, with :func:`encode_test` / :func:`decode_test`, the exact round trip through JSON that
keeps a design on disk (:mod:`muexact.sequential.store`): Fractions as text, floats by ``repr``,
and the decision table rebuilt from its boundaries, so a design read back equals a fresh one
field for field.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from muexact.errors import ParameterError
from muexact.sequential.config import checkpoints_from
from muexact.sequential.table import SAFE, UNSAFE, DecisionTable

__all__ = ["DesignConfig", "FixedSampleTest", "DesignedTest", "table_from_boundaries",
           "encode_config", "decode_config", "encode_test", "decode_test"]


@dataclass(frozen=True)
class DesignConfig:
    """Settings of the designed test.

    ``region`` is ``"around"`` (``p0, p1 = p_max +- d``, as the paper) or ``"below"``
    (``p0 = p_max``, ``p1 = p_max - 2d``: the type-I guarantee then holds at ``p_max`` itself).
    """

    p_max: Fraction
    half_width: Fraction
    alpha: Fraction
    max_samples: int
    step: int
    first_step: int
    region: str
    power_fraction: Fraction

    @property
    def p0(self) -> Fraction:
        """The unsafe hypothesis: the type-I error is bounded for every ``p >= p0``."""
        return self.p_max + self.half_width if self.region == "around" else self.p_max

    @property
    def p1(self) -> Fraction:
        """The safe hypothesis at which the power is required."""
        if self.region == "around":
            return self.p_max - self.half_width
        return self.p_max - 2 * self.half_width

    @property
    def checkpoints(self) -> tuple[int, ...]:
        """Cumulative sample counts after which the test checks."""
        return checkpoints_from(self.first_step, self.step, self.max_samples)

    @property
    def objective_points(self) -> tuple[Fraction, ...]:
        """The true ``p`` whose expected sample counts are averaged: ``0, p_max/2, p1``."""
        return (Fraction(0), self.p_max / 2, self.p1)



@dataclass(frozen=True)
class FixedSampleTest:
    """The most powerful non-randomised fixed-sample test at ``N``: safe iff collisions <= c."""

    samples: int
    critical: int
    type_one: Fraction
    power: Fraction



@dataclass(frozen=True)
class DesignedTest:
    """The designed test and its exact guarantees.

    ``accept[i]``/``reject[i]`` are the boundaries ``s_i``/``u_i`` at ``checkpoints[i]`` (-1: no
    acceptance there, ``n + 1``: no rejection); ``type_one`` and ``power`` are exact, at ``p0``
    and ``p1``; ``expected_samples`` is the averaged objective (float), and ``method`` says
    which search produced the boundaries.
    """

    config: DesignConfig
    table: DecisionTable
    checkpoints: tuple[int, ...]
    accept: tuple[int, ...]
    reject: tuple[int, ...]
    type_one: Fraction
    power: Fraction
    ceiling: FixedSampleTest
    expected_samples: float
    multipliers: tuple[float, float] | None
    method: str


def table_from_boundaries(
    checkpoints: tuple[int, ...], accept: tuple[int, ...], reject: tuple[int, ...],
    config: Any = None,
) -> DecisionTable:
    """A threshold-shaped table: safe for ``k <= accept[i]``, unsafe for ``k >= reject[i]``.

    >>> table_from_boundaries((5, 10), (-1, 1), (3, 2)).verdict[0].tolist()
    [0, 0, 0, -1, -1, -1]
    """
    rows = []
    for n, s, u in zip(checkpoints, accept, reject, strict=True):
        if not -1 <= s < u <= n + 1:
            raise ParameterError("boundaries", f"need -1 <= s < u <= n + 1, got {s}, {u} at {n}")
        k = np.arange(n + 1)
        row = np.zeros(n + 1, dtype=np.int8)
        row[k <= s] = SAFE
        row[k >= u] = UNSAFE
        rows.append(row)
    return DecisionTable(checkpoints, tuple(rows), "designed", config)


def encode_config(cfg: DesignConfig) -> dict[str, Any]:
    """The settings as JSON (Fractions as text): also the disk cache's key of a design.

    >>> from muexact.sequential import design_config
    >>> encode_config(design_config("0.1"))["half_width"]
    '1/100'
    """
    return {"p_max": str(cfg.p_max), "half_width": str(cfg.half_width), "alpha": str(cfg.alpha),
            "max_samples": cfg.max_samples, "step": cfg.step, "first_step": cfg.first_step,
            "region": cfg.region, "power_fraction": str(cfg.power_fraction)}


def decode_config(doc: dict[str, Any]) -> DesignConfig:
    """The inverse of :func:`encode_config`."""
    return DesignConfig(Fraction(doc["p_max"]), Fraction(doc["half_width"]),
                        Fraction(doc["alpha"]), int(doc["max_samples"]), int(doc["step"]),
                        int(doc["first_step"]), str(doc["region"]),
                        Fraction(doc["power_fraction"]))


def encode_test(t: DesignedTest) -> dict[str, Any]:
    """A designed test as JSON; its table is implied by the boundaries."""
    c = t.ceiling
    return {"config": encode_config(t.config), "checkpoints": list(t.checkpoints),
            "accept": list(t.accept), "reject": list(t.reject), "type_one": str(t.type_one),
            "power": str(t.power),
            "ceiling": {"samples": c.samples, "critical": c.critical,
                        "type_one": str(c.type_one), "power": str(c.power)},
            "expected_samples": t.expected_samples,
            "multipliers": None if t.multipliers is None else list(t.multipliers),
            "method": t.method}


def decode_test(doc: dict[str, Any]) -> DesignedTest:
    """The inverse of :func:`encode_test` (the table rebuilt as the design builds it)."""
    cfg = decode_config(doc["config"])
    cps = tuple(int(n) for n in doc["checkpoints"])
    if cps != cfg.checkpoints:
        raise ParameterError("checkpoints", "do not match the settings")
    accept = tuple(int(s) for s in doc["accept"])
    reject = tuple(int(u) for u in doc["reject"])
    c = doc["ceiling"]
    ceiling = FixedSampleTest(int(c["samples"]), int(c["critical"]), Fraction(c["type_one"]),
                              Fraction(c["power"]))
    lams = doc["multipliers"]
    return DesignedTest(cfg, table_from_boundaries(cps, accept, reject, cfg), cps, accept,
                        reject, Fraction(doc["type_one"]), Fraction(doc["power"]), ceiling,
                        float(doc["expected_samples"]),
                        None if lams is None else (float(lams[0]), float(lams[1])),
                        str(doc["method"]))
