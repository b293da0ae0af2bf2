"""The operator console, headless (SDL_VIDEODRIVER=dummy)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from tensordict import TensorDict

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
          "human.simulated.ltp_decision_every=1", "human.simulated.ltp_when=always",
          "human.simulated.ltp_margin=0"])  # looks every step, stalled or not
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


def test_headless_live_training_learns_in_the_background(tmp_path):
    import torch

    from hmrl.console.app import main
    from hmrl.training.policy import load_actor

    run_dir = tmp_path / "live"
    main(["--mode", "train", "--headless", "--steps", "150", "--run-dir", str(run_dir),
          "human=expert", "human.simulated.bout_probability=0.2", "algo.init_random_frames=40",
          "algo.batch_size=16", "algo.utd_ratio=1.0", "model.actor_widths=[32,32]",
          "model.critic_widths=[32,32]", "algo.buffer_size=1000", "train.torch_threads=1"])
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["frames"] == 150
    # the learner ran beside the control loop (it may lag a little behind the 111 owed: one
    # per frame from the 40th, which completes the warm-up, to the 150th)
    assert 20 <= summary["updates"] <= 111
    actor = load_actor(run_dir / "actor.pt")
    out = actor(TensorDict({"observation": torch.zeros(1, 24)}, [1]))
    assert out["action"].shape == (1, 2)


def test_background_learner_feeds_the_control_actor():
    import time

    import torch
    from torchrl.data import Bounded

    from hmrl.training import AlgoConfig
    from hmrl.training.interactive import BackgroundLearner
    from hmrl.training.learner import Learner

    from .test_training import compose_run

    cfg = compose_run("model.actor_widths=[16,16]", "model.critic_widths=[16,16]")
    algo = AlgoConfig(batch_size=8, buffer_size=100, init_random_frames=0, utd_ratio=1.0)
    trainer = Learner(Bounded(-1.0, 1.0, shape=(2,)), 24, cfg.model, algo)
    n = 20
    batch = TensorDict({
        "observation": torch.randn(n, 24), "action": torch.rand(n, 2) * 2 - 1,
        ("next", "observation"): torch.randn(n, 24), ("next", "reward"): torch.randn(n, 1),
        ("next", "done"): torch.zeros(n, 1, dtype=torch.bool),
        ("next", "terminated"): torch.zeros(n, 1, dtype=torch.bool),
        ("next", "truncated"): torch.zeros(n, 1, dtype=torch.bool)}, [n])
    learner = BackgroundLearner(trainer, publish_every=5)
    before = {k: v.clone() for k, v in learner.actor_state().items()}
    learner.start()
    learner.offer(batch)  # 20 frames at utd 1: 20 updates
    for _ in range(500):
        if learner.updates >= 20:
            break
        time.sleep(0.01)
    learner.stop()
    assert learner.updates == 20
    after = learner.actor_state()
    assert any(not torch.equal(before[k], after[k]) for k in before)


def test_headless_video(tmp_path):
    imageio = pytest.importorskip("imageio.v2", reason="MP4 needs the video extra")
    from hmrl.console.app import main

    video = tmp_path / "episode.mp4"
    main(["--mode", "drive", "--headless", "--steps", "15", "--video", str(video),
          "human=oracle"])
    reader = imageio.get_reader(video)
    frames = [f for f in reader]
    assert len(frames) == 15
    height, width, _ = frames[0].shape
    assert width % 16 == 0 and height % 16 == 0 and width > 300


def test_teleop_errors_are_one_line_and_a_window_needs_a_display(monkeypatch, capsys):
    from hmrl.console.app import main

    assert main(["--headless", "--steps", "1", "human.no_such_key=3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hmrl-teleop: invalid override")
    assert main(["--headless", "--mode", "watch", "--checkpoint", "missing/actor.pt",
                 "--steps", "1"]) == 2
    assert "no policy file at missing/actor.pt" in capsys.readouterr().err
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(SystemExit, match="no display"):
        main(["--steps", "1"])


def test_without_the_alert_the_banner_strip_holds_the_legend(state):
    view = ConsoleView((-5, -5, 5, 5))
    state.alert = False
    strip = pixels(view.draw(state))[: view.banner_height]
    for key in ("robot", "goal", "candidate", "selected", "human", "revealed", "trail"):
        assert (np.abs(strip - np.array(COLOURS[key])).sum(-1) <= 10).sum() > 10, key
    assert (np.abs(strip - np.array(COLOURS["text"])).sum(-1) <= 60).sum() > 100  # labels
    state.alert = True  # the alert replaces it
    alert = pixels(view.draw(state))[: view.banner_height]
    assert (np.abs(alert - np.array(COLOURS["candidate"])).sum(-1) <= 10).sum() == 0
