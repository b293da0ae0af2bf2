"""Real and recorded operators: gamepad, keyboard (pygame), replay, and session recording.

All of them answer for robot ``robot`` of the batch (a person steers one robot) and leave the
others to the machine. None of them blocks: each step they read what pygame has queued.
A device that disappears gives a warning and hands control back to the machine.
"""

from __future__ import annotations

import json
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import yaml

from hmrl.human.operators import OperatorCommand

__all__ = [
    "GamepadMapping",
    "GamepadOperator",
    "KeyboardOperator",
    "RecordingOperator",
    "ReplayOperator",
    "stick_to_command",
]


@dataclass(frozen=True)
class GamepadMapping:
    """Which axes steer, and how. pygame reports a stick pushed up as -1 on its vertical axis.

    ``v_axis`` (left stick, vertical) -> v_h: neutral 0, full up 1 m/s. ``w_axis`` (right
    stick, horizontal) -> omega_h in [-1, 1] rad/s. With ``w_left_positive`` (default) a push
    to the left turns left (omega > 0, the robot frame's convention); set it false for the
    paper's "full left push corresponds to -1". Deflections within ``dead_zone`` count as 0.
    """

    v_axis: int = 1
    w_axis: int = 3
    v_up_negative: bool = True
    w_left_positive: bool = True
    dead_zone: float = 0.1

    def __post_init__(self) -> None:
        if not 0 <= self.dead_zone < 1:
            raise ValueError(f"gamepad dead_zone must be in [0, 1), got {self.dead_zone}")
        if self.v_axis < 0 or self.w_axis < 0:
            raise ValueError("gamepad axes must be >= 0")

    @classmethod
    def from_file(cls, path: str | Path) -> GamepadMapping:
        """Load a mapping (YAML with the fields above) for a pad with another layout."""
        data = yaml.safe_load(Path(path).read_text()) or {}
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"{path}: unknown gamepad mapping keys {sorted(unknown)}")
        return cls(**data)


def stick_to_command(v_raw: float, w_raw: float, mapping: GamepadMapping
                     ) -> tuple[float, float, bool]:
    """Raw axis values in [-1, 1] -> (v_h m/s in [0, 1], omega_h rad/s in [-1, 1], active)."""
    def dead(x: float) -> float:
        return 0.0 if abs(x) <= mapping.dead_zone else x

    v = dead(-v_raw if mapping.v_up_negative else v_raw)
    w = dead(-w_raw if mapping.w_left_positive else w_raw)
    active = v > 0.0 or w != 0.0
    return float(np.clip(v, 0.0, 1.0)), float(np.clip(w, -1.0, 1.0)), active


class _OneRobotOperator:
    """Shared plumbing: answers for one robot of the batch, inactive for the rest."""

    def __init__(self, robot: int = 0) -> None:
        self.robot = robot
        self.num_robots = 1

    def bind(self, env) -> None:
        self.num_robots = env.num_robots
        if not 0 <= self.robot < self.num_robots:
            raise ValueError(f"operator robot {self.robot} not in a batch of {self.num_robots}")

    def reset(self, robots: np.ndarray) -> None:
        pass

    def _command(self, v: float, w: float, active: bool, choice: int = -1) -> OperatorCommand:
        n = self.num_robots
        action = torch.zeros(n, 2)
        flags = torch.zeros(n, dtype=torch.bool)
        choices = torch.full((n,), -1, dtype=torch.int64)
        action[self.robot] = torch.tensor([v, w])
        flags[self.robot] = active
        choices[self.robot] = choice
        return OperatorCommand(action, flags, choices)


def _init_pygame() -> None:
    """Only what a keyboard or a gamepad needs (display events, joysticks): not
    ``pygame.init()``, whose mixer prints ALSA errors on machines without sound."""
    import pygame

    if not pygame.display.get_init():
        pygame.display.init()
    if not pygame.joystick.get_init():
        pygame.joystick.init()
    if pygame.display.get_surface() is None:
        # events need a window; headless (SDL_VIDEODRIVER=dummy) works too
        os.environ.setdefault("SDL_VIDEO_ALLOW_SCREENSAVER", "1")
        pygame.display.set_mode((1, 1), flags=pygame.HIDDEN if hasattr(pygame, "HIDDEN") else 0)


class GamepadOperator(_OneRobotOperator):
    """A pygame joystick: left stick vertical -> v_h, right stick horizontal -> omega_h."""

    def __init__(self, index: int = 0, mapping: GamepadMapping | None = None, robot: int = 0,
                 joystick=None) -> None:
        super().__init__(robot)
        self.mapping = mapping or GamepadMapping()
        self.index = index
        self._joystick = joystick  # injectable (tests, custom drivers)
        self._lost = False

    def bind(self, env) -> None:
        """Also opens the gamepad: one that was asked for and is absent is an error now, not a
        run in which the machine silently drives alone under the H-MCDM name."""
        super().bind(env)
        self._device()

    def _device(self):
        if self._joystick is None:
            import pygame

            _init_pygame()
            pygame.joystick.init()
            if pygame.joystick.get_count() <= self.index:
                raise RuntimeError(f"no gamepad {self.index} connected "
                                   f"({pygame.joystick.get_count()} found)")
            self._joystick = pygame.joystick.Joystick(self.index)
        return self._joystick

    def command(self, tensordict, machine_action, w_m) -> OperatorCommand:
        if self._lost:
            return self._command(0.0, 0.0, False)
        try:
            joystick = self._device()
            _pump()
            v_raw = joystick.get_axis(self.mapping.v_axis)
            w_raw = joystick.get_axis(self.mapping.w_axis)
        except Exception as err:  # unplugged, driver error: the machine drives on
            warnings.warn(f"gamepad lost ({err}); control returns to the machine", stacklevel=2)
            self._lost = True
            return self._command(0.0, 0.0, False)
        return self._command(*stick_to_command(v_raw, w_raw, self.mapping))


def _pump() -> None:
    import pygame

    if pygame.get_init():
        pygame.event.pump()


class KeyboardOperator(_OneRobotOperator):
    """Arrow keys drive (up: v = 1 m/s, left/right: omega = +-1 rad/s) while held; the digit
    keys 0-9 choose a local target point, effective at the next decision step."""

    def __init__(self, robot: int = 0) -> None:
        super().__init__(robot)
        self._held: set[int] = set()

    def command(self, tensordict, machine_action, w_m) -> OperatorCommand:
        import pygame

        _init_pygame()
        choice = -1
        for event in pygame.event.get((pygame.KEYDOWN, pygame.KEYUP)):
            if event.type == pygame.KEYDOWN:
                self._held.add(event.key)
                if pygame.K_0 <= event.key <= pygame.K_9:
                    choice = event.key - pygame.K_0
            else:
                self._held.discard(event.key)
        v = 1.0 if pygame.K_UP in self._held else 0.0
        w = (1.0 if pygame.K_LEFT in self._held else 0.0) - \
            (1.0 if pygame.K_RIGHT in self._held else 0.0)
        active = v > 0 or w != 0
        return self._command(v, w, active, choice)


class RecordingOperator:
    """Wraps any operator and writes one JSON line per step: wall time, step, a_m (actor
    space), w_m, a_h (physical), active, LTP choice — the file :class:`ReplayOperator` plays.

    :meth:`annotate` adds fields known only after the step (the executed action, flags, the
    LTP in force) to the same line; a line is written when the next step starts or on
    :meth:`close`.
    """

    def __init__(self, inner, path: str | Path) -> None:
        self.inner = inner
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w")
        self._step = 0
        self._pending: dict | None = None

    def _flush(self) -> None:
        if self._pending is not None:
            self._file.write(json.dumps(self._pending) + "\n")
            self._file.flush()
            self._pending = None

    def bind(self, env) -> None:
        self.inner.bind(env)

    def reset(self, robots: np.ndarray) -> None:
        self.inner.reset(robots)
        self._flush()
        self._file.write(json.dumps({"reset": [int(r) for r in robots],
                                     "step": self._step}) + "\n")

    def command(self, tensordict, machine_action, w_m) -> OperatorCommand:
        cmd = self.inner.command(tensordict, machine_action, w_m)
        self._flush()
        self._pending = {
            "time": time.time(), "step": self._step,
            "machine_action": machine_action.tolist(), "w_m": w_m.reshape(-1).tolist(),
            "human_action": cmd.action.tolist(), "active": cmd.active.tolist(),
            "ltp_choice": cmd.ltp_choice.tolist(),
        }
        self._step += 1
        return cmd

    def annotate(self, fields: dict) -> None:
        """Add ``fields`` (JSON-serialisable) to the current step's line."""
        if self._pending is not None:
            self._pending.update(fields)

    def close(self) -> None:
        self._flush()
        self._file.close()


class ReplayOperator:
    """Plays back a :class:`RecordingOperator` file step by step; inactive once it runs out
    (with a warning). A torn last line (a recorder killed mid-write) is dropped with a
    warning; a broken line elsewhere is an error naming the file and the line."""

    def __init__(self, path: str | Path) -> None:
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"replay file not found: {path}")
        raw = path.read_text().splitlines()
        last = max((i for i, x in enumerate(raw) if x.strip()), default=-1)
        lines = []
        for i, text in enumerate(raw):
            if not text.strip():
                continue
            try:
                lines.append(json.loads(text))
            except json.JSONDecodeError as err:
                if i == last:
                    warnings.warn(f"{path}: line {i + 1} is cut short (the recording was "
                                  "interrupted); replaying the steps before it", stacklevel=2)
                    continue
                raise ValueError(f"{path}, line {i + 1}: not a JSON record ({err.msg})") from None
        self._steps = [x for x in lines if isinstance(x, dict) and "human_action" in x]
        if not self._steps:
            raise ValueError(f"{path}: no recorded steps")
        self._path = path
        self._next = 0

    def bind(self, env) -> None:
        self.num_robots = env.num_robots
        if len(self._steps[0]["active"]) != self.num_robots:
            raise ValueError(f"the recording is for {len(self._steps[0]['active'])} robots, "
                             f"the env has {self.num_robots}")

    def reset(self, robots: np.ndarray) -> None:
        pass

    def command(self, tensordict, machine_action, w_m) -> OperatorCommand:
        n = self.num_robots
        if self._next >= len(self._steps):
            if self._next == len(self._steps):
                warnings.warn(f"{self._path}: the recording ran out after {self._next} steps; "
                              "the operator is inactive from here", stacklevel=2)
                self._next += 1
            return OperatorCommand(torch.zeros(n, 2), torch.zeros(n, dtype=torch.bool),
                                   torch.full((n,), -1, dtype=torch.int64))
        step = self._steps[self._next]
        self._next += 1
        return OperatorCommand(torch.tensor(step["human_action"], dtype=torch.float32),
                               torch.tensor(step["active"], dtype=torch.bool),
                               torch.tensor(step["ltp_choice"], dtype=torch.int64))
