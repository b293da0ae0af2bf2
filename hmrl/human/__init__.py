"""H-MCDM: human operators, the fusion transform and the stagnation alert."""

from hmrl.human.config import (
    FusionConfig,
    HumanConfig,
    make_operator,
    make_weight,
)
from hmrl.human.devices import (
    GamepadMapping,
    GamepadOperator,
    KeyboardOperator,
    RecordingOperator,
    ReplayOperator,
)
from hmrl.human.operators import (
    NullOperator,
    Operator,
    OperatorCommand,
    SimulatedOperator,
    SimulatedOperatorConfig,
    cost_to_go,
)
from hmrl.human.transforms import (
    HMCDM_KEYS,
    HMCDMFusion,
    HMCDMPolicy,
    HumanInput,
    MachineWeight,
    alert_detector,
    executed_action_postproc,
    store_executed_action,
)

__all__ = [
    "HMCDM_KEYS",
    "FusionConfig",
    "GamepadMapping",
    "GamepadOperator",
    "HMCDMFusion",
    "HMCDMPolicy",
    "HumanConfig",
    "HumanInput",
    "KeyboardOperator",
    "MachineWeight",
    "NullOperator",
    "Operator",
    "OperatorCommand",
    "RecordingOperator",
    "ReplayOperator",
    "SimulatedOperator",
    "SimulatedOperatorConfig",
    "alert_detector",
    "cost_to_go",
    "executed_action_postproc",
    "make_operator",
    "make_weight",
    "store_executed_action",
]
