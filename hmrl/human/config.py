"""Configuration of the H-MCDM fusion and of the human operator."""

from __future__ import annotations

from dataclasses import dataclass, field

from hmrl.human.operators import NullOperator, SimulatedOperator, SimulatedOperatorConfig

__all__ = [
    "FusionConfig",
    "HumanConfig",
    "make_operator",
    "make_weight",
]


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


OPERATORS = ("none", "simulated", "gamepad", "keyboard", "replay")


@dataclass(frozen=True)
class HumanConfig:
    """``operator``: ``none``, ``simulated`` (with its ``simulated`` settings), ``gamepad``
    (pygame joystick ``gamepad_index``, optional ``gamepad_mapping`` YAML), ``keyboard`` or
    ``replay`` (``replay_file``). ``record_file``: write every step of the session there.
    ``robot``: which robot of the batch a real or replayed person steers."""

    operator: str = "none"
    simulated: SimulatedOperatorConfig = field(default_factory=SimulatedOperatorConfig)
    gamepad_index: int = 0
    gamepad_mapping: str | None = None
    replay_file: str | None = None
    record_file: str | None = None
    robot: int = 0

    def __post_init__(self) -> None:
        if self.operator not in OPERATORS:
            raise ValueError(f"human.operator must be one of {OPERATORS}, got {self.operator!r}")
        if self.operator == "replay" and not self.replay_file:
            raise ValueError("human.operator=replay needs human.replay_file")


def make_weight(fusion: FusionConfig):
    from hmrl.human.transforms import MachineWeight

    return MachineWeight(fusion.schedule, fusion.w_m, fusion.w_end, fusion.decay_frames,
                         fusion.near, fusion.far)


def make_operator(human: HumanConfig, seed: int, full_time: bool = False):
    """The configured operator; ``full_time``: a simulated one drives every step (Human
    strategy) instead of in voluntary bouts."""
    from hmrl.human import devices

    if human.operator == "simulated":
        operator = SimulatedOperator(human.simulated, seed=seed, full_time=full_time)
    elif human.operator == "gamepad":
        mapping = (devices.GamepadMapping.from_file(human.gamepad_mapping)
                   if human.gamepad_mapping else None)
        operator = devices.GamepadOperator(human.gamepad_index, mapping, robot=human.robot)
    elif human.operator == "keyboard":
        operator = devices.KeyboardOperator(robot=human.robot)
    elif human.operator == "replay":
        operator = devices.ReplayOperator(human.replay_file)
    else:
        operator = NullOperator()
    if human.record_file:
        operator = devices.RecordingOperator(operator, human.record_file)
    return operator
