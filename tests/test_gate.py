"""The certification gate: a Ctrl-C during a certification never admits, and its time is kept."""

from __future__ import annotations

import math
import time
from fractions import Fraction
from typing import Any

import numpy as np
import pytest

from muexact import interrupt
from muexact.planning.check import certify
from muexact.planning.check.gate import CertificationGate, try_confidence
from muexact.planning.planner_api import plan
from muexact.planning.scenes.sceneio import builtin_scene


@pytest.fixture(autouse=True)
def _no_request_left() -> Any:
    interrupt.clear()
    yield
    interrupt.clear()


def _gate(p_max: Fraction = Fraction(1, 2)) -> tuple[CertificationGate, list[Any]]:
    scene = builtin_scene("BL")
    path = [scene.start, (scene.start[0] + 4.0, scene.start[1], scene.start[2])]
    return CertificationGate(scene, p_max, Fraction(99, 100), np.random.SeedSequence(5),
                             mode="endpoints", mc_samples=500), path


def test_a_ctrl_c_during_certification_refuses() -> None:
    gate, path = _gate()
    with interrupt.deferred():
        interrupt.request()  # as SIGINT would: certify_path stops at its first obstacle
        assert gate(path) is False
    assert gate.admitted is None and gate.certifications == [] and gate.tries == 1
    assert gate.seconds > 0.0
    interrupt.clear()
    assert gate(path) is True and gate.admitted is gate.certifications[0]  # the same path passes


def test_a_keyboard_interrupt_without_a_request_propagates() -> None:
    gate, path = _gate()
    original = certify.certify_path

    def boom(*a: Any, **k: Any) -> Any:
        raise KeyboardInterrupt

    certify.certify_path = boom  # type: ignore[assignment]
    try:
        with pytest.raises(KeyboardInterrupt):
            gate(path)
    finally:
        certify.certify_path = original
    assert gate.admitted is None


def test_the_gates_seconds_are_its_own_time() -> None:
    gate, path = _gate()
    t0 = time.perf_counter()
    assert gate(path)
    first = gate.seconds
    assert gate(path)
    spent = time.perf_counter() - t0
    assert 0.0 < first < gate.seconds <= spent  # both tries counted, inside the wall time


@pytest.mark.parametrize("planner", ["rrt", "hybrid-astar"])
def test_a_ctrl_c_in_the_gate_never_admits_an_uncertified_goal(planner: str,
                                                                monkeypatch: Any) -> None:
    """The first certification is interrupted: plan must not come back solved without p_coll."""
    original = certify.certify_path

    def interrupted(*a: Any, **k: Any) -> Any:
        interrupt.request()
        return original(*a, **k)

    monkeypatch.setattr(certify, "certify_path", interrupted)
    with interrupt.deferred():
        r = plan("HG-HU", planner=planner, p_max="0.1", seed=0, mode="endpoints")
    assert r.interrupted and r.gate_tries == 1
    assert not r.solved and r.p_coll is None and not r.certified_safe
    assert r.gate_s > 0.0


def test_gate_s_is_the_gates_time_in_a_plan() -> None:
    r = plan("HG-HU", planner="rrt", p_max="0.1", seed=0, mode="endpoints")
    assert r.solved and r.gate_tries >= 1
    assert 0.0 < r.gate_s <= r.time_s


@pytest.mark.parametrize("c, t", [(Fraction(1, 2), 1), (Fraction(3, 4), 3), (Fraction(99, 100), 1),
                                  (Fraction(99, 100), 7), (Fraction(9, 10), 1000)])
def test_a_try_confidence_is_the_exact_one_rounded_up(c: Fraction, t: int) -> None:
    """The smallest float at or above ``1 - (1 - c) / (t (t + 1))``, computed here exactly."""
    exact = 1 - (1 - c) / (t * (t + 1))
    got = try_confidence(c, t)
    assert Fraction(got) >= exact and Fraction(math.nextafter(got, 0.0)) < exact
