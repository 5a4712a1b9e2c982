"""The start-up work of issue 15: the scipy-free Clopper-Pearson bound, ``muexact warmup``."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import beta

from muexact.planning.check.certify import clopper_pearson


def _scipy_bounds(hits: int, n: int, alpha: float) -> tuple[float, float]:
    """The textbook form: the beta quantiles (the oracle, computed by scipy)."""
    lo = 0.0 if hits == 0 else float(beta.ppf(alpha / 2, hits, n - hits + 1))
    hi = 1.0 if hits == n else float(beta.ppf(1 - alpha / 2, hits + 1, n - hits))
    return lo, hi


@settings(max_examples=60, deadline=None)
@given(n=st.sampled_from([1, 2, 7, 50, 1000, 20000]), frac=st.floats(0, 1),
       alpha=st.sampled_from([0.05, 0.01, 0.0025, 1e-6]))
def test_clopper_pearson_matches_the_beta_quantiles(n: int, frac: float, alpha: float) -> None:
    hits = round(frac * n)
    ours, ref = clopper_pearson(hits, n, alpha), _scipy_bounds(hits, n, alpha)
    for x, y in zip(ours, ref, strict=True):
        assert math.isclose(x, y, rel_tol=1e-10, abs_tol=0.0) or x == y


@pytest.mark.parametrize("hits,n", [(0, 20000), (1, 20000), (300, 20000), (19999, 20000)])
def test_clopper_pearson_large_n(hits: int, n: int) -> None:
    ours, ref = clopper_pearson(hits, n, 0.0025), _scipy_bounds(hits, n, 0.0025)
    assert all(math.isclose(x, y, rel_tol=1e-10) or x == y for x, y in zip(ours, ref, strict=True))
    assert ours[0] <= hits / n <= ours[1]


def test_warmup_loads_every_kernel_and_says_so_on_stderr_when_cold(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from muexact import cli
    from muexact.planning.native import jitcache

    monkeypatch.setattr(jitcache, "is_cold", lambda spec: True)
    assert cli.main(["warmup"]) == 0
    cap = capsys.readouterr()
    assert cap.err == jitcache.MESSAGE  # the one line, on stderr only
    assert cap.out.startswith(f"muexact warmup: {len(jitcache.ALL_KERNELS)} kernels ready")
    assert all(jitcache.loaded(k) for k in jitcache.ALL_KERNELS)
    assert cli.main(["warmup", "--quiet"]) == 0
    assert capsys.readouterr().out == ""


def test_warmup_names_only_real_kernels() -> None:
    import importlib

    from muexact.planning.native import jitcache

    for spec in jitcache.ALL_KERNELS:
        modname, _, name = spec.partition(":")
        assert hasattr(getattr(importlib.import_module(modname), name), "py_func"), spec


def test_plan_and_certify_do_not_import_scipy_stats(tmp_path: object) -> None:
    # scipy.stats was half a second of every ``muexact plan``; only numba's scipy.linalg is left
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    code = ("import sys; from muexact import cli; "
            "rc = cli.main(['plan', 'MG-SU', '--p-max', '0.1', '--mode', 'endpoints']); "
            "print(rc, 'scipy.stats' in sys.modules, 'scipy.special' in sys.modules)")
    env = {**os.environ, "PYTHONPATH": str(root)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=root, env=env)
    lines = out.stdout.strip().splitlines()
    assert "solved" in lines[0] and "certified [" in out.stdout  # the gate certified it
    assert lines[-1] == "0 False False"


def test_the_fast_exit_loses_no_output(tmp_path: object) -> None:
    # plan ends its process with os._exit after flushing: stdout and -o must be complete
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    out_file = Path(str(tmp_path)) / "poses.json"
    env = {**os.environ, "PYTHONPATH": str(root)}
    run = subprocess.run([sys.executable, "-m", "muexact", "plan", "MG-SU", "--p-max", "0.1",
                          "--mode", "endpoints", "--json", "-o", str(out_file)],
                         capture_output=True, text=True, cwd=root, env=env, check=False)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["solved"] is True
    assert json.loads(out_file.read_text())["poses"]
    bad = subprocess.run([sys.executable, "-m", "muexact", "certify", "MG-SU", str(out_file),
                          "--samples", "0"], capture_output=True, text=True, cwd=root, env=env,
                         check=False)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--samples" in bad.stderr


def test_kernels_load_without_scipy_linalg_and_scipy_linalg_still_works() -> None:
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    code = ("import sys\n"
            "import numpy as np\n"
            "from muexact.planning.native import kernels\n"
            "print(kernels.union_box(np.ones((1, 1, 4))).tolist(), 'scipy.linalg' in sys.modules)\n"
            "import numba\n"
            "f = numba.njit(lambda a, b: np.dot(a, b))\n"  # numba's BLAS path still there
            "print(f(np.arange(3.0), np.arange(3.0)))\n"
            "import scipy.linalg\n"
            "print(scipy.linalg.eigh(np.diag([2.0, 1.0]))[0].tolist(),\n"
            "      scipy.linalg.cython_blas.__name__)\n")
    env = {**os.environ, "PYTHONPATH": str(root)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=root, env=env)
    assert out.stdout.split("\n")[:3] == ["[1.0, 1.0, 1.0, 1.0] False", "5.0",
                                          "[1.0, 2.0] scipy.linalg.cython_blas"]
