"""Test configuration: a derandomised hypothesis profile under CI, so CI never fails by chance;
tests marked ``slow`` (long property, fuzz, calibration, subprocess-signal and docs runs) left out
of the default run, which stays under a minute.

``python -m pytest`` runs the quick tests (the slow ones, and the ``browser`` ones that need
chromium, are *deselected*, not skipped; ``-m browser`` runs those);
``python -m pytest --run-slow`` runs every test (what ``.ci/run`` does); ``-m slow`` runs only the
slow ones; naming test files or node ids (``tests/test_fuzz.py``, ``file.py::test``) runs what
is named, whatever its marks.
"""

from __future__ import annotations

import os

# The kernels come from numba's JIT in every test (and every subprocess a test starts), whatever
# build a user's cache holds; tests/test_aot.py compares the ahead-of-time build with it.
os.environ["MUEXACT_AOT"] = "0"
# Every test (and every subprocess it starts) keeps designs and builds in one temporary cache
# folder of this run, never in the user's: made by the first process (pytest-xdist's workers
# inherit it) and removed by it at exit.
if "MUEXACT_TEST_CACHE_DIR" not in os.environ:
    import atexit
    import shutil
    import tempfile

    _cache = tempfile.mkdtemp(prefix="muexact-test-cache-")
    atexit.register(shutil.rmtree, _cache, True)
    os.environ["MUEXACT_TEST_CACHE_DIR"] = _cache
os.environ["MUEXACT_CACHE_DIR"] = os.environ["MUEXACT_TEST_CACHE_DIR"]

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "ci", derandomize=True, deadline=None, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--run-slow", action="store_true", default=False,
                     help="also run the tests marked slow (CI runs every test)")


def _slow_wanted(config: pytest.Config) -> bool:
    """Whether this run asked for the slow tests: --run-slow, a -m naming them, or files named."""
    if config.getoption("--run-slow"):
        return True
    if "slow" in (config.getoption("markexpr") or ""):
        return True
    return any("::" in str(arg) or str(arg).endswith(".py") for arg in config.args)


def _browser_wanted(config: pytest.Config) -> bool:
    """Whether this run asked for the browser tests (``-m browser``, --run-slow, files named);
    the README's quick command runs without chromium, so it leaves them out."""
    return "browser" in (config.getoption("markexpr") or "") or _slow_wanted(config)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    left_out = set()
    if not _slow_wanted(config):
        left_out.add("slow")
    if not _browser_wanted(config):
        left_out.add("browser")
    out = [item for item in items if any(item.get_closest_marker(m) for m in left_out)]
    if out:
        config.hook.pytest_deselected(items=out)
        items[:] = [item for item in items if not any(item.get_closest_marker(m)
                                                       for m in left_out)]
