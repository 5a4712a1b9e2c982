"""The Pyro adapter: a Pyro program returning a boolean as the samplers' model."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.stats import beta as beta_dist

from muexact.errors import ParameterError

pytestmark = [pytest.mark.pyro, pytest.mark.slow]


def _modules() -> tuple:
    pyro = pytest.importorskip("pyro")
    dist = pytest.importorskip("pyro.distributions")
    torch = pytest.importorskip("torch")
    from muexact.pyro_model import PyroModel, pyro_model

    return pyro, dist, torch, PyroModel, pyro_model


def test_reproducible_from_the_numpy_generator() -> None:
    pyro, dist, torch, _, pyro_model = _modules()

    def hit(threshold: float) -> object:
        return pyro.sample("x", dist.Normal(0.0, 1.0)) > threshold

    m = pyro_model(hit, 1.0)
    a = m.draw(50, np.random.default_rng(11))
    b = m.draw(50, np.random.default_rng(11))
    c = m.draw(50, np.random.default_rng(12))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert set(np.unique(a)) <= {0, 1}
    # torch's global random state is left alone
    torch.manual_seed(5)
    before = torch.rand(1)
    torch.manual_seed(5)
    m(np.random.default_rng(0))
    assert torch.equal(torch.rand(1), before)


def test_frequency_matches_the_program_probability() -> None:
    pyro, dist, _, _, pyro_model = _modules()
    m = pyro_model(lambda: pyro.sample("c", dist.Bernoulli(0.3)).bool(), vectorized=True)
    runs = 4000
    k = int(m.draw(runs, np.random.default_rng(3)).sum())
    level = 1e-4
    lo = beta_dist.ppf(level / 2, k, runs - k + 1)
    hi = beta_dist.ppf(1 - level / 2, k + 1, runs - k)
    assert lo <= 0.3 <= hi


def test_samplers_accept_the_adapter_and_agree_with_the_dp() -> None:
    pyro, dist, _, _, pyro_model = _modules()
    from muexact.sequential import decision_table, operating_characteristic, sprt, ztest

    m = pyro_model(lambda: pyro.sample("c", dist.Bernoulli(0.05)).bool(), vectorized=True)
    runs = 150
    rng = np.random.default_rng(4)
    n_safe = sum(sprt(m, rng, "0.1").safe for _ in range(runs))
    p = operating_characteristic(decision_table("sprt", "0.1"), 0.05).p_safe
    lo = beta_dist.ppf(5e-5, n_safe, runs - n_safe + 1)
    hi = beta_dist.ppf(1 - 5e-5, n_safe + 1, runs - n_safe)
    assert lo <= p <= hi
    single = pyro_model(lambda: pyro.sample("c", dist.Bernoulli(0.0)).bool())
    r = ztest(single, np.random.default_rng(0), "0.25")
    assert (r.safe, r.samples) == (True, 110)


def test_bad_programs_are_rejected() -> None:
    pyro, dist, torch, PyroModel, pyro_model = _modules()
    with pytest.raises(ParameterError):
        pyro_model(lambda: pyro.sample("x", dist.Normal(0.0, 1.0)))(np.random.default_rng(0))
    with pytest.raises(ParameterError):
        pyro_model(lambda: torch.tensor([1, 0]), vectorized=True).draw(3,
                                                                       np.random.default_rng(0))
    with pytest.raises(ParameterError):
        PyroModel(42)  # type: ignore[arg-type]
    with pytest.raises(ParameterError):
        pyro_model(lambda: True)(7)  # type: ignore[arg-type]


def test_the_core_does_not_import_torch() -> None:
    code = ("import sys, muexact.sequential, muexact.cli; "
            "muexact.sequential.decision_table('sprt', '0.1'); "
            "sys.exit(1 if 'torch' in sys.modules or 'pyro' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
