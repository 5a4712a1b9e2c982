"""Motion primitives: the closed form against numerical integration, sweeps, arcs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from muexact.errors import InputError
from muexact.planning.scenes.geometry import Footprint
from muexact.planning.scenes.primitives import (
    SWEPT_RESOLUTION,
    apply_primitives,
    apply_primitives_many,
    arc_between,
    swept_poses,
    swept_poses_many,
    unicycle,
)
from muexact.planning.scenes.sceneio import builtin_scene

SCENE = builtin_scene("MG-SU")


def _integrate(pose: np.ndarray, v: float, omega: float, t: float) -> np.ndarray:
    def rhs(_t: float, s: np.ndarray) -> list[float]:
        return [v * math.cos(s[2]), v * math.sin(s[2]), omega]

    sol = solve_ivp(rhs, (0.0, t), pose, rtol=1e-11, atol=1e-12, method="DOP853")
    return sol.y[:, -1]


finite = st.floats(-20, 20, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(x=finite, y=finite, th=st.floats(-7, 7), v=st.floats(0.01, 3),
       omega=st.floats(-4, 4), t=st.floats(0.01, 2))
def test_closed_form_matches_numerical_integration(x, y, th, v, omega, t) -> None:
    got = unicycle(np.array([[x, y, th]]), v, omega, t)[0]
    want = _integrate(np.array([x, y, th]), v, omega, t)
    assert np.allclose(got, want, atol=1e-8, rtol=0)


def test_tiny_angular_speed_is_stable() -> None:
    straight = unicycle(np.array([[1.0, 2.0, 0.3]]), 0.8, 0.0, 0.6)[0]
    tiny = unicycle(np.array([[1.0, 2.0, 0.3]]), 0.8, 1e-13, 0.6)[0]
    assert np.allclose(straight, tiny, atol=1e-12)
    assert math.isclose(math.hypot(straight[0] - 1, straight[1] - 2), 0.48, abs_tol=1e-12)


def test_apply_primitives_order_and_shape() -> None:
    pose = np.array([2.0, 3.0, 0.7])
    ends = apply_primitives(pose, SCENE)
    assert ends.shape == (9, 3)
    for k, omega in enumerate(SCENE.angular_speeds):
        assert np.allclose(ends[k], _integrate(pose, 0.8, omega, 0.6), atol=1e-8)
        assert math.isclose(ends[k, 2] - pose[2], omega * 0.6, abs_tol=1e-12)
    many = apply_primitives_many(np.array([pose, pose + 1]), SCENE)
    assert many.shape == (2, 9, 3)
    assert np.allclose(many[0], ends) and np.allclose(many[1], apply_primitives(pose + 1, SCENE))


def test_paper_angular_speeds_are_the_settings() -> None:
    speeds = sorted(SCENE.angular_speeds)
    assert math.isclose(speeds[1], -3 * math.pi / 8) and math.isclose(speeds[-2], 3 * math.pi / 8)
    assert math.isclose(max(speeds), math.pi / 2)


@pytest.mark.parametrize("omega", [0.0, math.pi / 8, -math.pi / 2, 3 * math.pi / 8])
def test_sweep_ends_at_the_end_pose_and_respects_the_resolution(omega: float) -> None:
    pose = np.array([4.0, 4.0, -0.4])
    sweep = swept_poses(pose, omega, SCENE)
    end = unicycle(pose[None], 0.8, omega, 0.6)[0]
    assert np.allclose(sweep[-1], end, atol=1e-12)
    fp = Footprint(SCENE.footprint)
    pts = fp.place(np.vstack([pose, sweep]))[0]
    step = np.linalg.norm(np.diff(pts, axis=0), axis=-1).max()
    assert step <= SWEPT_RESOLUTION + 1e-12
    many = swept_poses_many(np.array([pose, pose]), omega, SCENE)
    assert np.allclose(many[1], sweep)


def test_arc_between_recovers_each_primitive() -> None:
    pose = np.array([1.0, 1.0, 2.0])
    for k, omega in enumerate(SCENE.angular_speeds):
        end = apply_primitives(pose, SCENE)[k]
        assert np.allclose(arc_between(pose, end, SCENE), swept_poses(pose, omega, SCENE),
                           atol=1e-9)
    wrapped = apply_primitives(pose, SCENE)[4].copy()
    wrapped[2] -= 2 * math.pi
    assert np.allclose(arc_between(pose, wrapped, SCENE)[:-1],
                       swept_poses(pose, SCENE.angular_speeds[4], SCENE)[:-1], atol=1e-9)


def test_arc_between_refuses_poses_no_arc_joins() -> None:
    with pytest.raises(InputError, match="not joined by a unicycle arc"):
        arc_between((0.0, 0.0, 0.0), (0.0, 0.5, 0.0), SCENE)


def test_a_sweep_beyond_the_pose_limit_is_refused_not_allocated() -> None:
    from muexact.errors import InputError
    from muexact.planning.scenes.primitives import MAX_SWEEP_POSES, arc_between, sweep_count

    s = dataclasses.replace(builtin_scene("BL"), duration=1e6, forward_speed=1e6)
    with pytest.raises(InputError, match="above the limit") as exc:
        sweep_count(0.0, s)
    assert exc.value.where == "robot/duration"
    base = builtin_scene("BL")
    assert sweep_count(0.0, base, resolution=base.duration * base.forward_speed
                       / MAX_SWEEP_POSES) == MAX_SWEEP_POSES  # at the limit: allowed
    with pytest.raises(InputError, match="endpoints mode"):
        arc_between((-9e5, 0, 0), (9e5, 0, 0), base)  # 1.8e6 m in one step
    with pytest.raises(InputError):
        sweep_count(0.0, base, resolution=1e-300)  # a count that is not even a finite float
