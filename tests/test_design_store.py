"""The designed test kept on disk (muexact.sequential.store): a design read back equals a fresh
one field for field, a second process reads it instead of designing, and a damaged, stale or
foreign file, or a cache that cannot be written, only costs the recomputation."""

from __future__ import annotations

import dataclasses
import io
import json
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from muexact.sequential import cache, design, design_for_pool, store
from muexact.sequential.designed import design_uncached
from muexact.sequential.designio import decode_test, encode_test
from muexact.sequential.table import DecisionTable

#: quick designs (about 0.1 s each) with different shapes of settings
SETTINGS = [("0.1", {"max_samples": 100}),
            ("0.25", {"max_samples": 60, "step": 5, "region": "below"}),
            ("1/5", {"max_samples": 40, "alpha": "0.02", "power_fraction": "0.8"})]


def _same(a: Any, b: Any, where: str = "") -> None:
    """``a`` and ``b`` agree field for field, types included (a Fraction is not a float), and a
    decision table by its rows; an oracle that shares nothing with the store's codec."""
    assert type(a) is type(b), (where, type(a), type(b))
    if isinstance(a, DecisionTable):
        assert a.checkpoints == b.checkpoints and a.test == b.test, where
        assert [r.tolist() for r in a.verdict] == [r.tolist() for r in b.verdict], where
        assert all(not r.flags.writeable for r in b.verdict), where
        _same(a.config, b.config, where + ".config")
    elif dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            _same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert a.tolist() == b.tolist(), where
    else:
        assert a == b, (where, a, b)


@pytest.fixture
def fresh_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty cache folder, the in-process memo forgotten and the counter reset."""
    monkeypatch.setenv("MUEXACT_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv(store.ENV, raising=False)
    cache.clear()
    store.computed.clear()
    yield tmp_path
    cache.clear()


def _files(folder: Path) -> list[Path]:
    return sorted((folder / "designs").glob("*.json"))


@pytest.mark.parametrize("p_max,options", SETTINGS)
def test_a_design_read_back_is_the_fresh_design(fresh_cache: Path, p_max: str,
                                                 options: dict) -> None:
    first = design(p_max, **options)  # designed and written
    assert store.computed == {"designed": 1} and len(_files(fresh_cache)) == 1
    cache.clear()
    again = design(p_max, **options)  # read from the disk
    assert store.computed == {"designed": 1}
    _same(design_uncached(p_max, **options), again)
    _same(first, again)


def test_a_pool_design_read_back_is_the_fresh_one(fresh_cache: Path) -> None:
    made = design_for_pool("0.25", 200, max_samples=60, step=5)
    cache.clear()
    before = dict(store.computed)
    again = design_for_pool("0.25", 200, max_samples=60, step=5)
    assert store.computed == before
    _same(made, again)
    store.computed.clear()
    cache.clear()
    # the same settings spelled otherwise share the file: the key is the validated settings
    _same(made, design_for_pool(Fraction(1, 4), 200, max_samples=60, step=5, first_step=5))
    assert store.computed == {}


def test_a_test_without_multipliers_round_trips(fresh_cache: Path) -> None:
    # the fallbacks (curtailed or all-clean fixed-sample tests) carry no multipliers
    t = dataclasses.replace(design(*SETTINGS[2][:1], **SETTINGS[2][1]), multipliers=None,
                            method="curtailed fixed-sample")
    back = decode_test(json.loads(json.dumps(encode_test(t))))
    _same(t, back)


def _child(code: str, cache_dir: Path) -> dict:
    env = {**os.environ, "MUEXACT_CACHE_DIR": str(cache_dir)}
    env.pop(store.ENV, None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=120, check=True)
    return json.loads(out.stdout)


CHILD = """
import json
from muexact.sequential import design, store
from muexact.sequential.designio import encode_test
t = design("0.1", max_samples=100)
print(json.dumps({"computed": store.computed, "test": encode_test(t)}))
"""


def test_a_second_process_reads_the_design_instead_of_designing(tmp_path: Path) -> None:
    first = _child(CHILD, tmp_path)
    second = _child(CHILD, tmp_path)
    assert first["computed"] == {"designed": 1}
    assert second["computed"] == {}  # the designer never ran in the second process
    assert second["test"] == first["test"]


def test_two_processes_at_once_design_once(tmp_path: Path) -> None:
    env = {**os.environ, "MUEXACT_CACHE_DIR": str(tmp_path)}
    env.pop(store.ENV, None)
    code = CHILD.replace('"0.1", max_samples=100', '"0.2", max_samples=160')
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                              env=env) for _ in range(2)]
    outs = [json.loads(p.communicate(timeout=120)[0]) for p in procs]
    assert sum(o["computed"].get("designed", 0) for o in outs) == 1
    assert outs[0]["test"] == outs[1]["test"]


@pytest.mark.parametrize("damage", ["truncated", "not json", "payload edited", "other code",
                                    "other key", "empty"])
def test_a_damaged_or_stale_file_is_recomputed_silently(fresh_cache: Path, damage: str) -> None:
    p_max, options = SETTINGS[0]
    good = design(p_max, **options)
    (path,) = _files(fresh_cache)
    text = path.read_text()
    doc = json.loads(text)
    if damage == "truncated":
        path.write_text(text[: len(text) // 2])
    elif damage == "not json":
        path.write_bytes(b"\xff\x00 garbage")
    elif damage == "empty":
        path.write_text("")
    else:
        if damage == "payload edited":  # a guarantee changed, the checksum left as it was
            doc["payload"]["type_one"] = "1/1000000"
        elif damage == "other code":
            doc["code"] = "0" * 24
        else:
            doc["key"]["alpha"] = "1/3"
        path.write_text(json.dumps(doc))
    cache.clear()
    again = design(p_max, **options)
    assert store.computed == {"designed": 2}  # recomputed ...
    _same(good, again)
    cache.clear()
    design(p_max, **options)  # ... and written whole again
    assert store.computed == {"designed": 2}


def test_an_unwritable_cache_still_designs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("MUEXACT_CACHE_DIR", str(blocker / "cache"))
    cache.clear()
    store.computed.clear()
    p_max, options = SETTINGS[2]
    _same(design_uncached(p_max, **options), design(p_max, **options))
    assert store.computed == {"designed": 1}
    assert blocker.read_text() == "not a folder"
    cache.clear()


def test_the_disk_can_be_turned_off(fresh_cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(store.ENV, "0")
    p_max, options = SETTINGS[2]
    design(p_max, **options)
    cache.clear()
    design(p_max, **options)
    assert store.computed == {"designed": 2} and not _files(fresh_cache)


def test_a_computed_design_says_so_once_and_a_read_one_not(fresh_cache: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    p_max, options = SETTINGS[2]
    design(p_max, **options)
    assert err.getvalue() == ""  # the library is quiet
    store.enable()
    try:
        cache.clear()
        design(p_max, **options)  # read back: nothing to say
        assert err.getvalue() == ""
        design(*SETTINGS[0][:1], **SETTINGS[0][1])  # designed now: one line
        design(*SETTINGS[1][:1], **SETTINGS[1][1])  # and no second one in this process
    finally:
        store.enable(False)
    assert err.getvalue() == store.MESSAGE and err.getvalue().count("\n") == 1


@pytest.mark.slow
def test_plan_says_once_that_it_designs_then_reads_the_design(tmp_path: Path) -> None:
    # the command line's wiring: the first plan designs (one line on stderr), the second reads
    # the design and plans the same path
    env = {**os.environ, "MUEXACT_CACHE_DIR": str(tmp_path)}
    env.pop(store.ENV, None)
    cmd = [sys.executable, "-m", "muexact", "plan", "MG-SU", "--planner", "rrt", "--p-max",
           "0.1", "--test", "designed", "--max-samples", "100", "--guarantee", "none", "--json"]
    first, second = (subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
                     for _ in range(2))
    assert first.returncode == second.returncode == 0, first.stderr
    assert first.stderr.count(store.MESSAGE.strip()) == 1
    assert store.MESSAGE.strip() not in second.stderr
    a, b = json.loads(first.stdout), json.loads(second.stdout)
    assert a["poses"] == b["poses"] and a["checks"] == b["checks"]
