"""Sequential tests for chance constraints: SPRT, z-test, a designed test, their exact OC."""

from __future__ import annotations

from muexact.sequential.config import (
    PaperSettings,
    SPRTConfig,
    ZTestConfig,
    defaults,
    sprt_config,
    ztest_config,
)
from muexact.sequential.oc import (
    OperatingCharacteristic,
    oc_curve,
    operating_characteristic,
    p_safe,
)
from muexact.sequential.table import DecisionTable, decision_table

__all__ = [
    "DecisionTable",
    "OperatingCharacteristic",
    "PaperSettings",
    "SPRTConfig",
    "ZTestConfig",
    "decision_table",
    "defaults",
    "oc_curve",
    "operating_characteristic",
    "p_safe",
    "sprt_config",
    "ztest_config",
]
