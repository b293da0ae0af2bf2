"""Headless top-down rendering (matplotlib, Agg): arena, obstacles, path, lidar rays, goal."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from hmrl.envs.scenarios import Arena  # noqa: E402

__all__ = ["draw_arena", "render_episode"]


def draw_arena(ax, arena: Arena, color: str = "0.25") -> None:
    """Draw the arena's boxes and cylinders on a matplotlib axis (world frame, metres)."""
    for cx, cy, hx, hy, yaw in arena.boxes:
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [(cx + c * x - s * y, cy + s * x + c * y)
                   for x, y in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]
        ax.add_patch(Polygon(corners, closed=True, color=color, lw=0))
    for cx, cy, r in arena.cylinders:
        ax.add_patch(Circle((cx, cy), r, color=color, lw=0))


def render_episode(
    path: str | Path,
    arena: Arena,
    poses: np.ndarray,
    goal: Sequence[float],
    ranges: np.ndarray | None = None,
    beam_angles: np.ndarray | None = None,
    robot_radius: float = 0.2,
    title: str | None = None,
    extra_points: np.ndarray | None = None,
    dpi: int = 120,
) -> Path:
    """Write a PNG of one episode.

    ``poses`` ``[T, 3]`` world-frame (x, y, yaw); ``goal`` (x, y); ``ranges`` ``[B]`` and
    ``beam_angles`` ``[B]`` (robot frame) draw the last scan from the last pose;
    ``extra_points`` ``[K, 2]`` (e.g. local target points) are drawn as small diamonds.
    """
    poses = np.asarray(poses, dtype=np.float64)
    fig, ax = plt.subplots(figsize=(6, 6))
    xmin, ymin, xmax, ymax = arena.bounds
    pad = 0.5
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    draw_arena(ax, arena)
    if ranges is not None and beam_angles is not None:
        x, y, yaw = poses[-1]
        ends = np.stack((x + ranges * np.cos(yaw + beam_angles),
                         y + ranges * np.sin(yaw + beam_angles)), axis=-1)
        for ex, ey in ends[:: max(1, len(ends) // 60)]:
            ax.plot([x, ex], [y, ey], color="tab:orange", lw=0.4, alpha=0.6)
    ax.plot(poses[:, 0], poses[:, 1], color="tab:blue", lw=1.5, label="path")
    ax.plot(*poses[0, :2], marker="o", color="tab:green", ms=8, ls="", label="start")
    ax.plot(*goal, marker="*", color="tab:red", ms=14, ls="", label="goal")
    x, y, yaw = poses[-1]
    ax.add_patch(Circle((x, y), robot_radius, fill=False, color="tab:blue", lw=1.5))
    ax.plot([x, x + 2 * robot_radius * math.cos(yaw)], [y, y + 2 * robot_radius * math.sin(yaw)],
            color="tab:blue", lw=1.5)
    if extra_points is not None and len(extra_points):
        pts = np.asarray(extra_points)
        ax.plot(pts[:, 0], pts[:, 1], marker="D", color="tab:purple", ms=4, ls="", label="LTP")
    ax.legend(loc="upper right", fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path
