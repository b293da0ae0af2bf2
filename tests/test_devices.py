import os

import numpy as np
import pytest
import torch

from hmrl.human.devices import (
    GamepadMapping,
    GamepadOperator,
    KeyboardOperator,
    RecordingOperator,
    ReplayOperator,
    stick_to_command,
)
from hmrl.human.operators import SimulatedOperator, SimulatedOperatorConfig


class FakeEnv:
    num_robots = 3


class FakeJoystick:
    def __init__(self, axes):
        self.axes = axes
        self.unplugged = False

    def get_axis(self, i):
        if self.unplugged:
            raise OSError("device removed")
        return self.axes[i]


def test_stick_mapping_matches_the_paper_ranges():
    m = GamepadMapping(dead_zone=0.1)
    assert stick_to_command(0.0, 0.0, m) == (0.0, 0.0, False)
    assert stick_to_command(-1.0, 0.0, m) == (1.0, 0.0, True)  # full up -> v = 1
    assert stick_to_command(1.0, 0.0, m) == (0.0, 0.0, False)  # pulling back does not reverse
    assert stick_to_command(0.0, -1.0, m) == (0.0, 1.0, True)  # push left -> turn left
    assert stick_to_command(-0.05, 0.08, m) == (0.0, 0.0, False)  # inside the dead zone
    paper = GamepadMapping(w_left_positive=False)
    assert stick_to_command(0.0, -1.0, paper)[1] == -1.0  # the paper's sign


def test_gamepad_controls_one_robot_and_survives_unplugging():
    pad = FakeJoystick([0.0, -0.5, 0.0, 0.3])
    op = GamepadOperator(joystick=pad, robot=1)
    op.bind(FakeEnv())
    cmd = op.command(None, torch.zeros(3, 2), torch.full((3, 1), 0.5))
    assert cmd.active.tolist() == [False, True, False]
    torch.testing.assert_close(cmd.action[1], torch.tensor([0.5, -0.3]))
    pad.unplugged = True
    with pytest.warns(UserWarning, match="gamepad lost"):
        cmd = op.command(None, torch.zeros(3, 2), torch.full((3, 1), 0.5))
    assert not cmd.active.any()
    assert not op.command(None, torch.zeros(3, 2), torch.full((3, 1), 0.5)).active.any()


def test_mapping_file(tmp_path):
    path = tmp_path / "pad.yaml"
    path.write_text("v_axis: 2\nw_axis: 0\ndead_zone: 0.2\n")
    assert GamepadMapping.from_file(path) == GamepadMapping(v_axis=2, w_axis=0, dead_zone=0.2)
    path.write_text("v_axes: 2\n")
    with pytest.raises(ValueError, match="unknown"):
        GamepadMapping.from_file(path)


def test_opening_a_keyboard_leaves_the_sound_system_alone(monkeypatch):
    """pygame.init() would start the mixer, which prints ALSA errors without a sound card
    (here a dummy sound driver, which pygame.init() would open)."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    import pygame

    pygame.quit()
    op = KeyboardOperator(robot=0)
    op.bind(FakeEnv())
    op.command(None, torch.zeros(3, 2), torch.zeros(3, 1))  # opens pygame
    assert pygame.display.get_init() and pygame.joystick.get_init()
    assert pygame.mixer.get_init() is None
    pygame.quit()


def test_keyboard_arrows_and_digits():
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    import pygame

    op = KeyboardOperator(robot=0)
    op.bind(FakeEnv())
    op.command(None, torch.zeros(3, 2), torch.zeros(3, 1))  # opens pygame
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP))
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_LEFT))
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_7))
    cmd = op.command(None, torch.zeros(3, 2), torch.zeros(3, 1))
    torch.testing.assert_close(cmd.action[0], torch.tensor([1.0, 1.0]))
    assert cmd.active[0] and cmd.ltp_choice.tolist() == [7, -1, -1]
    pygame.event.post(pygame.event.Event(pygame.KEYUP, key=pygame.K_UP))
    pygame.event.post(pygame.event.Event(pygame.KEYUP, key=pygame.K_LEFT))
    cmd = op.command(None, torch.zeros(3, 2), torch.zeros(3, 1))
    assert not cmd.active.any() and cmd.ltp_choice[0] == -1  # a digit counts once


def test_record_then_replay_gives_the_same_commands(tmp_path):
    pads = [FakeJoystick([0.0, -x, 0.0, x / 2]) for x in (0.2, 0.6, 0.9)]
    rec = RecordingOperator(GamepadOperator(joystick=pads[0], robot=2), tmp_path / "s.jsonl")
    rec.bind(FakeEnv())
    rec.reset(np.arange(3))
    recorded = []
    for pad in pads:
        rec.inner._joystick = pad
        recorded.append(rec.command(None, torch.rand(3, 2), torch.full((3, 1), 0.5)))
    rec.close()
    replay = ReplayOperator(tmp_path / "s.jsonl")
    replay.bind(FakeEnv())
    for cmd in recorded:
        again = replay.command(None, torch.zeros(3, 2), torch.zeros(3, 1))
        torch.testing.assert_close(again.action, cmd.action)
        assert again.active.tolist() == cmd.active.tolist()
    with pytest.warns(UserWarning, match="ran out after 3 steps"):
        assert not replay.command(None, torch.zeros(3, 2), torch.zeros(3, 1)).active.any()
    # a recorder killed mid-write leaves a torn last line: dropped with a warning
    lines = (tmp_path / "s.jsonl").read_text().splitlines()
    torn = tmp_path / "torn.jsonl"
    torn.write_text("\n".join(lines) + "\n" + lines[-1][: len(lines[-1]) // 2])
    with pytest.warns(UserWarning, match="line 5 is cut short"):
        assert len(ReplayOperator(torn)._steps) == 3
    # a broken line elsewhere is an error naming the file and the line
    broken = tmp_path / "broken.jsonl"
    broken.write_text("\n".join([lines[0], "{oops", *lines[1:]]) + "\n")
    with pytest.raises(ValueError, match="broken.jsonl, line 2: not a JSON record"):
        ReplayOperator(broken)
    with pytest.raises(ValueError, match="replay file not found"):
        ReplayOperator(tmp_path / "none.jsonl")


def test_simulated_operator_config_rejects_bad_values():
    with pytest.raises(ValueError, match="compensation"):
        SimulatedOperatorConfig(compensation="half")
    with pytest.raises(ValueError, match="map"):
        SimulatedOperator(SimulatedOperatorConfig(map="lidar"))


def test_an_absent_gamepad_is_an_error_when_the_run_starts(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_JOYSTICK_DEVICE", "/nonexistent")
    op = GamepadOperator(index=7)  # no machine here has eight gamepads
    with pytest.raises(RuntimeError, match="no gamepad 7 connected"):
        op.bind(FakeEnv())
    present = GamepadOperator(joystick=FakeJoystick([0.0, 0.0, 0.0, 0.0]))
    present.bind(FakeEnv())  # an injected (or connected) device binds
