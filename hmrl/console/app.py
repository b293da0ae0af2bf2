"""``hmrl-teleop``: the operator console (live pygame window, or headless frames and video).

Modes (each is a set of Hydra overrides; more overrides after them win):

* ``drive`` — the person drives alone (``experiment=human_only human=keyboard``; arrows, or
  ``human=gamepad``);
* ``hmdrl`` — the HM-DRL decision phase: a trained policy drives to local target points and
  the person picks LTPs with the keys 0-9 (``experiment=hmdrl human=keyboard``; needs
  ``--checkpoint``); arrows steer too (fused with w_m);
* ``watch`` — a trained policy alone (``--checkpoint``; add ``ltp=paper`` for LTP-DRL);
* ``train`` — H-MCDM training with the person in the loop (``experiment=hmcdm_1h
  human=gamepad train.num_robots=1``): one robot steps in real time while the TD3 updates run
  in a background thread (:class:`~hmrl.training.interactive.LiveTrainer`), so the window and
  the control loop never wait for the learner; on quit the policy goes to ``--run-dir``.

Window keys: space pauses, ``+``/``-`` double/halve the speed (real time = the env's dt per
step), Esc or closing the window quits; the digit and arrow keys go to the operator.
``--headless`` renders the same view off-screen: ``--frames DIR`` writes PNG frames and
``--video FILE.mp4`` an MP4 (needs ``imageio[ffmpeg]``). ``--record FILE`` writes the session
(per step: time, a_m, a_h, executed action, flags, LTP choice) for ``human=replay``.

Examples::

    hmrl-teleop --mode drive
    hmrl-teleop --mode hmdrl --checkpoint docs/results/hmcdm_300k_seed0/actor.pt
    hmrl-teleop --mode hmdrl --checkpoint ... --headless --frames out/ --steps 200 human=ltp_guide
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

MODES = {
    "drive": ["experiment=human_only", "human=keyboard"],
    "hmdrl": ["experiment=hmdrl", "human=keyboard"],
    "watch": [],
    "train": ["experiment=hmcdm_1h", "human=gamepad", "train.num_robots=1"],
}


def build(mode: str, overrides: list[str], checkpoint: str | None, seed: int,
          record: str | None = None, run_dir: str | None = None):
    """For a console mode: ``(stack, reset, step, finish, cfg)`` — ``step(td)`` returns
    ``(out, next_td)`` like ``env.step_and_maybe_reset``; ``finish()`` returns a summary."""
    from hmrl.experiment import compose, load_policy, make_stack

    if mode not in MODES:
        raise SystemExit(f"hmrl-teleop: unknown mode {mode!r}; choose from {sorted(MODES)}")
    extra = [f"seed={seed}"] + ([f"++human.record_file={record}"] if record else [])
    if checkpoint:
        extra.append(f"eval.checkpoint='{checkpoint}'")
    cfg = compose([*MODES[mode], *overrides, *extra])
    if mode == "train":
        from hmrl.training.interactive import LiveTrainer

        trainer = LiveTrainer(cfg, run_dir or f"outputs/{cfg.name}_live/seed{seed}")
        return trainer.stack, trainer.reset, trainer.step, trainer.close, cfg
    stack = make_stack(cfg, "console")
    if cfg.fusion.mode != "human_only" and not checkpoint:
        raise SystemExit(f"hmrl-teleop: mode {mode} needs --checkpoint (an actor.pt)")
    policy = stack.policy(load_policy(cfg))
    env = stack.env

    def step(td):
        return env.step_and_maybe_reset(policy(td))

    def finish():
        stack.close()
        return {}

    return stack, env.reset, step, finish, cfg


def run(args) -> dict:
    """The console loop; returns a summary (steps, episodes, outcomes, frames written)."""
    if args.headless:
        os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame
    import torch
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from hmrl.console.view import ConsoleView, frame_state
    from hmrl.human.devices import RecordingOperator

    stack, reset, step, finish, cfg = build(args.mode, args.overrides, args.checkpoint,
                                            args.seed, args.record, args.run_dir)
    base = stack.base
    pygame.display.init()
    td = reset()
    view = ConsoleView(base.scenarios[0].arena.bounds)
    screen = None if args.headless else pygame.display.set_mode(view.size)
    if screen is not None:
        pygame.display.set_caption(f"hmrl console: {args.mode}")
    writer = None
    if args.video:
        try:
            import imageio.v2 as imageio
        except ImportError:
            raise SystemExit("hmrl-teleop: --video needs imageio[ffmpeg] "
                             "(pip install 'imageio[ffmpeg]')") from None
        writer = imageio.get_writer(args.video, fps=round(1 / cfg.env.robot.dt))
    operator = stack.operator
    recorder = operator if isinstance(operator, RecordingOperator) else None
    speed, paused, running = args.speed, False, True
    summary = {"steps": 0, "episodes": 0, "outcomes": [], "frames": 0}
    view.observe(frame_state(td, base.beam_angles, cfg.env.lidar.max_range, 0))
    step_in_episode = 0
    exploration = ExplorationType.RANDOM if args.mode == "train" else \
        ExplorationType.DETERMINISTIC
    with set_exploration_type(exploration):
        while running:
            tick = time.perf_counter()
            if pygame.event.get(pygame.QUIT):
                running = False
            for event in pygame.event.get(pygame.KEYDOWN):
                if event.key == pygame.K_ESCAPE:
                    running = False
                elif event.key == pygame.K_SPACE:
                    paused = not paused
                elif event.key in (pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS):
                    speed *= 2.0
                elif event.key in (pygame.K_MINUS, pygame.K_KP_MINUS):
                    speed /= 2.0
                else:
                    pygame.event.post(event)  # digits and arrows: the operator's
            if paused:
                time.sleep(0.05)
                continue
            with torch.no_grad():
                out, td = step(td)
            nxt = out["next"]
            step_in_episode += 1
            summary["steps"] += 1
            state = frame_state(nxt, base.beam_angles, cfg.env.lidar.max_range,
                                step_in_episode)
            state.status = f"speed x{speed:g}"
            view.observe(state)
            if recorder is not None:
                fields = {"alert": state.alert, "ltp_human": state.human_ltp}
                if ("human", "active") in out.keys(True):
                    fields.update(executed_action=out["action"].tolist(),
                                  human_active=out["human", "active"].reshape(-1).tolist())
                if state.selected is not None:
                    fields["ltp_selected"] = state.selected.tolist()
                recorder.annotate(fields)
            surface = view.draw(state, screen)
            if screen is not None:
                pygame.display.flip()
            if args.frames:
                view.save_png(surface, Path(args.frames) / f"frame_{summary['frames']:05d}.png")
            if writer is not None:
                writer.append_data(pygame.surfarray.array3d(surface).swapaxes(0, 1))
            if args.frames or writer is not None:
                summary["frames"] += 1
            if bool(nxt["done"][0]):
                outcome = next(k for k in ("success", "collision", "timeout")
                               if bool(nxt["info", k][0]))
                summary["episodes"] += 1
                summary["outcomes"].append(outcome)
                step_in_episode = 0
                view.reset()
                view.observe(frame_state(td, base.beam_angles, cfg.env.lidar.max_range, 0))
                if args.episodes and summary["episodes"] >= args.episodes:
                    running = False
            if args.steps and summary["steps"] >= args.steps:
                running = False
            if screen is not None:  # real-time pacing at the env's dt / speed
                time.sleep(max(0.0, cfg.env.robot.dt / speed - (time.perf_counter() - tick)))
    if writer is not None:
        writer.close()
    if recorder is not None:
        recorder.close()
    summary.update(finish())
    pygame.display.quit()
    return summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", default="drive", choices=sorted(MODES))
    parser.add_argument("--checkpoint", default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--speed", type=float, default=1.0)
    parser.add_argument("--steps", type=int, default=0, help="stop after this many (0: never)")
    parser.add_argument("--episodes", type=int, default=0, help="stop after this many")
    parser.add_argument("--headless", action="store_true")
    parser.add_argument("--frames", default=None, help="write PNG frames into this folder")
    parser.add_argument("--video", default=None, help="write an MP4 (imageio[ffmpeg])")
    parser.add_argument("--record", default=None, help="record the session (JSONL)")
    parser.add_argument("--run-dir", default=None, help="train mode: where the policy goes")
    parser.add_argument("--debug", action="store_true", help="tracebacks for every error")
    args, overrides = parser.parse_known_args(argv)
    args.overrides = overrides
    if not args.headless and sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise SystemExit("hmrl-teleop: no display (DISPLAY / WAYLAND_DISPLAY unset): a window "
                         "would run invisibly; use --headless with --frames DIR or --video "
                         "FILE.mp4")
    try:
        print(run(args))
    except Exception as err:  # a user's mistake: one line, exit 2 (--debug: the traceback)
        message = _user_error_message(err)
        if message is None or args.debug or os.environ.get("HYDRA_FULL_ERROR") == "1":
            raise
        print(f"hmrl-teleop: {message} (--debug shows the traceback)", file=sys.stderr)
        return 2
    return 0


def _user_error_message(err: Exception) -> str | None:
    """A Hydra override error, or what :func:`hmrl.cli.user_error_message` counts as the
    user's mistake; None for a bug."""
    from hydra.errors import HydraException

    from hmrl.cli import user_error_message

    if isinstance(err, HydraException):
        return f"invalid override: {str(err).splitlines()[0]}"
    return user_error_message(err)


if __name__ == "__main__":
    sys.exit(main())
