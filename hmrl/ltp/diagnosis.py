"""Why an LTP episode failed: a classification of failures from an episode's trace.

Pure numpy functions over one episode's trace (:data:`hmrl.evaluation.TRACE_KEYS`: poses,
the target in force, whether an LTP drove, the local-optimum flag; world frame, m) and the
true arena (:class:`~hmrl.envs.Arena`, for obstacle clearances). Used by
``scripts/diagnose_ltp.py`` on the failures that LTP-DRL has and the plain policy has not
(docs/ltp.md, "Why LTP-DRL fails").

Mechanisms (the first that applies, in this order):

collisions, looking at the last ``horizon`` steps before the contact:

- ``target_at_obstacle``: an LTP drove and the target in force lies within
  ``collision_distance + margin`` of an obstacle: the point itself cannot be reached safely;
- ``line_clips_obstacle``: an LTP drove, the target is clear, but the straight line from
  where the robot was when that target took over to the target passes within
  ``collision_distance`` of an obstacle: driving at it grazes an edge (a door jamb, the end of
  a U wall);
- ``ltp_other``: an LTP drove, target and line clear (the policy's own error on the way);
- ``goal_drove``: no LTP drove in those steps (the LTPs changed where the robot was, the goal
  then drove it into a wall);

timeouts:

- ``target_oscillation``: the target switched back to an earlier target at least
  ``oscillation_returns`` times (A -> B -> A ...);
- ``trapped``: the local-optimum flag fired (>= 50 steps with < 0.2 m displacement);
- ``too_slow``: none of these: still moving when time ran out (long detours).
"""

from __future__ import annotations

import numpy as np

__all__ = ["MECHANISMS", "TRAP_KINDS", "classify_failure", "ends_turning_in_place",
           "first_divergence", "segment_clearance", "target_returns", "trap_events"]

MECHANISMS = ("target_at_obstacle", "line_clips_obstacle", "ltp_other", "goal_drove",
              "target_oscillation", "trapped", "too_slow")


def segment_clearance(arena, a, b, spacing: float = 0.02) -> float:
    """Smallest obstacle clearance (m) of points every ``spacing`` m on the segment a-b."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    count = max(2, int(np.ceil(np.linalg.norm(b - a) / spacing)) + 1)
    t = np.linspace(0.0, 1.0, count)[:, None]
    return float(np.min(arena.clearance(a + t * (b - a))))


def _switch_steps(target: np.ndarray, tol: float = 1e-3) -> np.ndarray:
    """Steps t >= 1 at which the target in force differs from step t - 1."""
    if len(target) < 2:
        return np.zeros(0, dtype=np.int64)
    moved = np.linalg.norm(np.diff(target, axis=0), axis=-1) > tol
    return np.flatnonzero(moved) + 1


def target_returns(target: np.ndarray, radius: float = 0.5) -> int:
    """How often the target switched to a point within ``radius`` (m) of a target used
    before (other than the one it switched from): A -> B -> A counts once."""
    steps = _switch_steps(target)
    history = [target[0]]
    returns = 0
    for t in steps:
        new = target[t]
        earlier = np.asarray(history[:-1])
        if len(earlier) and np.min(np.linalg.norm(earlier - new, axis=-1)) < radius:
            returns += 1
        history.append(new)
    return returns


def classify_failure(arena, trace: dict, outcome: str, collision_distance: float = 0.35,
                     horizon: int = 10, margin: float = 0.15,
                     oscillation_returns: int = 3) -> str:
    """The mechanism (one of :data:`MECHANISMS`) of a failed episode's ``trace`` (``pose``
    [T+1, 3], ``target`` [T+1, 2], ``engaged`` [T+1], ``stuck`` [T+1]); ``outcome`` is
    ``collision`` or ``timeout``. ``horizon`` in steps, distances in m."""
    pose, target = np.asarray(trace["pose"]), np.asarray(trace["target"])
    engaged, stuck = np.asarray(trace["engaged"], bool), np.asarray(trace["stuck"], bool)
    if outcome == "collision":
        last = len(pose) - 1
        window = np.arange(max(0, last - horizon), last + 1)
        driving = window[engaged[window]]
        if not len(driving):
            return "goal_drove"
        t = driving[-1]
        goal_point = target[t]
        if arena.clearance(goal_point[None])[0] < collision_distance + margin:
            return "target_at_obstacle"
        since = t  # where the robot was when this target took over
        while since > 0 and engaged[since - 1] and np.linalg.norm(
                target[since - 1] - goal_point) <= 1e-3:
            since -= 1
        if segment_clearance(arena, pose[since, :2], goal_point) < collision_distance:
            return "line_clips_obstacle"
        return "ltp_other"
    if outcome == "timeout":
        if target_returns(target[engaged] if engaged.any() else target[:0]) \
                >= oscillation_returns:
            return "target_oscillation"
        if stuck.any():
            return "trapped"
        return "too_slow"
    raise ValueError(f"classify_failure needs a collision or timeout outcome, got {outcome!r}")


#: What the robot did in the ``window`` steps before each time it was flagged trapped
TRAP_KINDS = ("frozen", "turning", "back_and_forth")


def trap_events(trace: dict, window: int = 50, min_displacement: float = 0.2,
                turn: float = 1.0, escape: float = 1.0, still_step: float = 0.01,
                turn_round: float = 2.5) -> list[dict]:
    """Each time an episode got trapped (a run of the local-optimum flag, recomputed from the
    poses with :func:`hmrl.metrics.stuck_flags`), what happened in the ``window`` steps
    before it was first flagged: ``kind`` is ``frozen`` (the robot stayed within
    ``min_displacement`` m of where the window began and its heading within a range of
    ``turn`` rad), ``turning`` (stayed within that distance, turned more) or
    ``back_and_forth`` (went further and came back); ``ltp_share``: the share of the window
    in which an LTP drove; ``bearing``: the mean |bearing| (rad, robot frame) of the target in
    force over the window; ``escaped``: the robot got ``escape`` m away from where it was
    flagged within the next ``window`` steps (it turned round and left, rather than staying
    held or creeping just past the threshold and being flagged again); ``excursion``: the
    farthest (m) the robot got from where the window began; ``still``: the share of the
    window's steps in which it moved less than ``still_step`` m (0.01 m a step of 0.1 s:
    under 0.1 m/s, standing or turning in place); ``turned_round``: the heading swept more than
    ``turn_round`` rad (a reversal) over the window and the ``window`` steps after it.
    Driving into a dead end, turning round in place and driving out along the same line is
    flagged by the rule however fast the turn: by continuity some 50-step window begins on
    the way in and ends on the way out at the same distance from the turning point (unless
    the two lines lie more than ``min_displacement`` apart)."""
    from hmrl.geometry import goal_polar
    from hmrl.metrics import stuck_flags

    pose = np.asarray(trace["pose"], float)
    target, engaged = np.asarray(trace["target"], float), np.asarray(trace["engaged"], bool)
    flags = stuck_flags(pose[:, :2], window, min_displacement)
    starts = np.flatnonzero(flags & ~np.r_[False, flags[:-1]])
    events = []
    for t in starts:  # flag index t is step t + 1: the window is poses t + 1 - window .. t + 1
        seg = slice(t + 1 - window, t + 2)
        p, g = pose[seg], target[seg]
        inside = np.linalg.norm(p[:, :2] - p[0, :2], axis=-1).max() < min_displacement
        heading = np.unwrap(p[:, 2])
        kind = ("back_and_forth" if not inside
                else "frozen" if heading.max() - heading.min() < turn else "turning")
        bearing = np.abs(goal_polar(p, g)[:, 1])
        after = pose[t + 1:t + 2 + window, :2]
        steps = np.linalg.norm(np.diff(p[:, :2], axis=0), axis=-1)
        events.append({"step": int(t + 1), "kind": kind,
                       "ltp_share": float(engaged[seg].mean()),
                       "bearing": float(bearing.mean()),
                       "escaped": bool(np.linalg.norm(after - after[0], axis=-1).max()
                                       >= escape),
                       "excursion": float(np.linalg.norm(p[:, :2] - p[0, :2], axis=-1).max()),
                       "still": float((steps < still_step).mean()),
                       "turned_round": bool(np.ptp(np.unwrap(
                           pose[t + 1 - window:t + 2 + window, 2])) > turn_round)})
    return events


def ends_turning_in_place(trace: dict, steps: int = 5, moved: float = 0.1,
                          turned: float = 0.3) -> bool:
    """Whether an episode's last ``steps`` steps were a turn in place: the robot moved less
    than ``moved`` m and turned more than ``turned`` rad (wrapped) between the pose
    ``steps`` steps before the end and the last one. On a collision this tells the paper's
    sensor rule (a wall nearer than 0.35 m coming into the 180-degree view) from driving
    into something."""
    from hmrl.geometry import wrap_angle

    pose = np.asarray(trace["pose"], float)
    if len(pose) <= steps:
        return False
    first, last = pose[-1 - steps], pose[-1]
    return bool(np.linalg.norm(last[:2] - first[:2]) < moved
                and abs(wrap_angle(last[2] - first[2])) > turned)


def first_engagement(trace: dict, start_radius: float = 0.3) -> tuple[int | None, bool]:
    """The first step of an episode at which an LTP drove (None: never) and whether it came
    before the robot had got ``start_radius`` m from its start position (an LTP taking over
    while the robot turns round at the start, not where it is held later)."""
    engaged = np.asarray(trace["engaged"], bool)
    if not engaged.any():
        return None, False
    step = int(np.argmax(engaged))
    pose = np.asarray(trace["pose"], float)
    moved = np.linalg.norm(pose[:step + 1, :2] - pose[0, :2], axis=-1).max()
    return step, bool(moved < start_radius)


def first_divergence(trace: dict, other: dict, tol: float = 1e-6) -> dict | None:
    """Where two traces of the same episode (same scenario and noise, e.g. HM-DRL and
    LTP-DRL with ``env.noise.stream=episode``) first drive to different targets: ``step``
    (the first step whose targets in force differ by more than ``tol`` m), ``pose`` (the
    robot's world-frame x, y there, m, in ``trace``), ``target`` / ``other_target`` (world
    xy, m) and ``hold`` (steps ``trace`` kept its target from then on). None where the
    targets agree over the steps both traces have."""
    a, b = np.asarray(trace["target"], float), np.asarray(other["target"], float)
    n = min(len(a), len(b))
    differs = np.linalg.norm(a[:n] - b[:n], axis=-1) > tol
    if not differs.any():
        return None
    step = int(np.argmax(differs))
    same = np.linalg.norm(a[step:] - a[step], axis=-1) <= tol
    hold = int(np.argmin(same)) if not same.all() else len(same)
    return {"step": step, "pose": np.asarray(trace["pose"], float)[step, :2],
            "target": a[step], "other_target": b[step], "hold": hold}
