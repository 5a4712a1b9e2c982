"""The compiled layer's names: every kernel named anywhere exists, no private reach-ins."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

from muexact.planning.native import jitcache, kernels

PLANNING = Path(kernels.__file__).resolve().parent.parent  # muexact/planning


def _named_kernels() -> list[str]:
    specs = set(jitcache.SEARCH_KERNELS + jitcache.CERTIFY_KERNELS)
    for ks in jitcache.PLANNER_KERNELS.values():
        specs.update(ks)
    return sorted(specs)


@pytest.mark.parametrize("spec", _named_kernels())
def test_every_kernel_the_cold_cache_notice_names_exists(spec: str) -> None:
    modname, _, name = spec.partition(":")
    dispatcher = getattr(importlib.import_module(modname), name)
    assert hasattr(dispatcher, "signatures") and hasattr(dispatcher, "_cache"), spec


def test_the_kernels_docstring_lists_real_kernels() -> None:
    listed = re.findall(r"^- ``(\w+)\(", kernels.__doc__ or "", flags=re.M)
    assert len(listed) >= 10
    for name in listed:
        assert hasattr(getattr(kernels, name), "py_func"), name


def test_search_kernels_cover_each_builtin_planner() -> None:
    from muexact.planning.registry import PLANNERS

    for p in PLANNERS:
        assert set(jitcache.SEARCH_KERNELS) <= set(jitcache.search_kernels(p))


def _private_imports(path: Path) -> list[str]:
    bad = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("muexact"):
            bad += [f"{path.name}: from {node.module} import {a.name}" for a in node.names
                    if a.name.startswith("_") and a.name != "__future__"]
    return bad


def test_no_private_names_imported_across_planning_modules() -> None:
    files = [*PLANNING.rglob("*.py"), PLANNING.parents[0] / "commands" / "plan.py",
             PLANNING.parents[0] / "commands" / "certify.py"]
    assert len(files) > 15
    assert [b for f in files for b in _private_imports(f)] == []


@pytest.mark.parametrize("mode", ["endpoints", "swept"])
def test_a_checker_s_arrays_have_the_declared_types(mode: str) -> None:
    """What a real checker hands the kernels is of the types its groups declare (so the
    warm-up's placeholders compile the signature a search uses)."""
    import numba
    import numpy as np

    from muexact.planning.check.checker import ChanceConstraintChecker
    from muexact.planning.check.worlds import WorldPool
    from muexact.planning.native.kernel_arrays import LoopArrays, leaves, placeholder
    from muexact.planning.native.kernel_binding import binding_for
    from muexact.planning.scenes.sceneio import builtin_scene
    from muexact.sequential import decision_table

    rng = np.random.default_rng(0)
    scene = builtin_scene("MG-SU")
    c = ChanceConstraintChecker(scene, WorldPool(scene, 50, rng), decision_table("sprt", 0.1),
                                rng=rng, mode=mode)
    binding = binding_for(c)
    assert binding is not None
    real, declared = binding.arrays(), placeholder(LoopArrays)
    assert numba.typeof(real) == numba.typeof(declared)
    assert len(leaves(real)) == len(leaves(declared)) > 30
