"""Sequential tests for chance constraints: SPRT, z-test, a designed test, their exact OC."""

from __future__ import annotations

from muexact.sequential.build import decision_table
from muexact.sequential.config import (
    PaperSettings,
    SPRTConfig,
    ZTestConfig,
    defaults,
    sprt_config,
    ztest_config,
)
from muexact.sequential.designed import (
    DesignConfig,
    DesignedTest,
    design,
    design_config,
    most_powerful_fixed,
    table_from_boundaries,
)
from muexact.sequential.oc import (
    OperatingCharacteristic,
    oc_curve,
    operating_characteristic,
    p_safe,
)
from muexact.sequential.pool import PoolDesign, PoolOC, design_for_pool, pool_oc, smallest_pool
from muexact.sequential.sampling import (
    BatchSampler,
    Bernoulli,
    TableResult,
    batch_model,
    run_table,
)
from muexact.sequential.sprt import SPRTResult, sprt
from muexact.sequential.table import DecisionTable
from muexact.sequential.ztest import ZTestResult, ztest

__all__ = [
    "BatchSampler",
    "Bernoulli",
    "DecisionTable",
    "DesignConfig",
    "DesignedTest",
    "SPRTResult",
    "TableResult",
    "ZTestResult",
    "batch_model",
    "design",
    "design_config",
    "most_powerful_fixed",
    "run_table",
    "sprt",
    "table_from_boundaries",
    "ztest",
    "OperatingCharacteristic",
    "PaperSettings",
    "SPRTConfig",
    "ZTestConfig",
    "decision_table",
    "defaults",
    "oc_curve",
    "operating_characteristic",
    "p_safe",
    "PoolDesign",
    "PoolOC",
    "design_for_pool",
    "pool_oc",
    "smallest_pool",
    "sprt_config",
    "ztest_config",
]
