"""Configuration of the H-MCDM fusion and of the human operator."""

from __future__ import annotations

from dataclasses import dataclass, field

from hmrl.human.operators import NullOperator, SimulatedOperator, SimulatedOperatorConfig

__all__ = ["FusionConfig", "HumanConfig", "make_operator", "make_weight"]


@dataclass(frozen=True)
class FusionConfig:
    """``mode``: ``none`` (Basic-DRL), ``fuse`` (H-MCDM, a = w_m a_m + (1 - w_m) a_h while the
    human is active) or ``human_only`` (a = a_h). ``schedule`` of w_m: ``constant`` (``w_m``),
    ``linear`` (``w_m`` -> ``w_end`` over ``decay_frames``) or ``adaptive`` (``w_m`` within
    ``near`` m of an obstacle, ``w_end`` beyond ``far`` m). ``alert_window`` steps under 0.2 m
    raise the stagnation alert."""

    mode: str = "none"
    schedule: str = "constant"
    w_m: float = 0.5
    w_end: float = 0.9
    decay_frames: int = 200_000
    near: float = 0.5
    far: float = 2.0
    alert_window: int = 30

    def __post_init__(self) -> None:
        if self.mode not in ("none", "fuse", "human_only"):
            raise ValueError(f"fusion.mode must be none, fuse or human_only, got {self.mode!r}")
        make_weight(self)  # validates the schedule
        if self.alert_window < 1:
            raise ValueError("fusion.alert_window must be >= 1")


@dataclass(frozen=True)
class HumanConfig:
    """``operator``: ``none`` or ``simulated`` (with its ``simulated`` settings)."""

    operator: str = "none"
    simulated: SimulatedOperatorConfig = field(default_factory=SimulatedOperatorConfig)

    def __post_init__(self) -> None:
        if self.operator not in ("none", "simulated"):
            raise ValueError(f"human.operator must be none or simulated, got {self.operator!r}")


def make_weight(fusion: FusionConfig):
    from hmrl.human.transforms import MachineWeight

    return MachineWeight(fusion.schedule, fusion.w_m, fusion.w_end, fusion.decay_frames,
                         fusion.near, fusion.far)


def make_operator(human: HumanConfig, seed: int):
    if human.operator == "simulated":
        return SimulatedOperator(human.simulated, seed=seed)
    return NullOperator()
