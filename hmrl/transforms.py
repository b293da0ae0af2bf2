"""hmrl's TorchRL transforms in one place (public API).

Each takes its key names as arguments and works on any TorchRL env that provides those keys:

- :class:`HumanInput` asks an :class:`~hmrl.human.Operator` for a_h every step;
- :class:`HMCDMFusion` executes ``a = w_m a_m + (1 - w_m) a_h`` where the human is active, with
  w_m from a :class:`MachineWeight` schedule;
- :class:`HMCDMPolicy` puts both in the behaviour policy (the default: a collector then stores
  the fused action as it is); on an env's inverse path instead, the collector needs
  ``postproc=`` :data:`store_executed_action` (:func:`executed_action_postproc`);
- :class:`LTPGoal` substitutes the goal with local target points;
- :class:`LocalOptimumDetector` (and :func:`alert_detector`) flag stagnation;
- :func:`nav_observation` concatenates the paper's 24-dim state.
"""

from hmrl.envs.transforms import LocalOptimumDetector, nav_observation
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
from hmrl.ltp.transform import LTPGoal, add_ltp

__all__ = [
    "HMCDM_KEYS",
    "HMCDMFusion",
    "HMCDMPolicy",
    "HumanInput",
    "LTPGoal",
    "LocalOptimumDetector",
    "MachineWeight",
    "add_ltp",
    "alert_detector",
    "executed_action_postproc",
    "nav_observation",
    "store_executed_action",
]
