"""The operator console, headless (SDL_VIDEODRIVER=dummy)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

os.environ["SDL_VIDEODRIVER"] = "dummy"

from hmrl.console import COLOURS, ConsoleView, FrameState  # noqa: E402
from hmrl.geometry import beam_angles  # noqa: E402


def pixels(surface):
    import pygame

    return pygame.surfarray.array3d(surface).swapaxes(0, 1).astype(int)  # [row, col, rgb]


def near(img, centre, colour, radius=4, tol=10) -> int:
    c, r = centre
    patch = img[max(0, r - radius):r + radius + 1, max(0, c - radius):c + radius + 1]
    return int((np.abs(patch - np.array(colour)).sum(-1) <= tol).sum())


@pytest.fixture
def state():
    beams = beam_angles(180)
    ranges = np.full(180, 10.0)
    ranges[80:100] = 2.0  # a wall 2 m ahead
    return FrameState(pose=np.array([-2.0, -1.0, 0.0]), goal=np.array([3.0, 3.0]),
                      ranges=ranges, beam_angles=beams,
                      candidates=np.array([[0.0, 1.0], [-1.0, 2.0], [1.5, -2.5]]),
                      selected=np.array([0.0, 1.0]), w_m=0.5, human_active=True, alert=True)


def test_frame_shows_robot_goal_numbered_candidates_and_alert(state):
    view = ConsoleView((-5, -5, 5, 5))
    view.observe(state)
    img = pixels(view.draw(state))
    assert near(img, view.to_screen(state.pose[:2]), COLOURS["robot"]) > 20
    assert near(img, view.to_screen(state.goal), COLOURS["goal"]) > 20
    for xy in state.candidates:
        centre = view.to_screen(xy)
        # an orange disc with a dark digit drawn on it
        assert near(img, centre, COLOURS["candidate"], radius=9) > 60
        assert near(img, centre, COLOURS["text"], radius=6, tol=60) > 3
    # the selected LTP is ringed in green; the scan's wall 2 m ahead is revealed
    ring = view.to_screen(state.selected)
    assert near(img, (ring[0] + 13, ring[1]), COLOURS["selected"], radius=3) > 0
    assert near(img, view.to_screen((0.0, -1.0)), COLOURS["revealed"], radius=3) > 0
    # the alert banner fills the top rows in red; without the alert it is gone
    top = img[: view.banner_height // 3]
    assert (np.abs(top - np.array(COLOURS["banner"])).sum(-1) <= 10).mean() > 0.5
    state.alert = False
    quiet = pixels(view.draw(state))[: view.banner_height // 3]
    assert (np.abs(quiet - np.array(COLOURS["banner"])).sum(-1) <= 10).mean() == 0.0


def test_headless_session_writes_frames_and_a_replayable_recording(tmp_path):
    from hmrl.console.app import main
    from hmrl.demo import HMCDM
    from hmrl.human.devices import ReplayOperator

    record = tmp_path / "session.jsonl"
    main(["--mode", "hmdrl", "--checkpoint", str(HMCDM), "--headless", "--steps", "12",
          "--frames", str(tmp_path / "frames"), "--record", str(record), "human=ltp_guide",
          "human.simulated.ltp_decision_every=1"])
    frames = sorted((tmp_path / "frames").glob("frame_*.png"))
    assert len(frames) == 12
    lines = [json.loads(x) for x in record.read_text().splitlines()]
    steps = [x for x in lines if "human_action" in x]
    assert len(steps) == 12
    for key in ("time", "machine_action", "human_action", "executed_action", "ltp_choice",
                "alert", "ltp_human"):
        assert key in steps[0], key
    # the simulated person pressed LTP numbers, and the file replays
    assert any(c >= 0 for s in steps for c in s["ltp_choice"])
    replay = ReplayOperator(record)
    assert len(replay._steps) == 12
