"""The operator's top-down view (the paper's RViz role), drawn with pygame.

:class:`ConsoleView` keeps what the lidar has revealed so far and the robot's trail, and draws
one frame from a :class:`FrameState`: revealed obstacles, robot pose and heading, global goal,
trail, the numbered top-10 LTP candidates (0-9) with the selected one highlighted, w_m, who is
in control, and the stagnation alert as a banner. Works headless (``SDL_VIDEODRIVER=dummy``):
:meth:`ConsoleView.draw` returns a ``pygame.Surface`` and :meth:`save_png` writes it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["COLOURS", "ConsoleView", "FrameState", "frame_state"]

COLOURS = {
    "background": (250, 250, 250),
    "revealed": (60, 60, 60),
    "robot": (31, 119, 180),
    "heading": (10, 40, 90),
    "trail": (150, 190, 230),
    "goal": (214, 39, 40),
    "candidate": (255, 127, 14),
    "selected": (44, 160, 44),
    "banner": (200, 0, 0),
    "text": (20, 20, 20),
    "human": (148, 103, 189),
}


@dataclass
class FrameState:
    """What one frame shows (world frame, metres / radians)."""

    pose: np.ndarray  # (x, y, yaw)
    goal: np.ndarray  # (x, y)
    ranges: np.ndarray  # [B] m
    beam_angles: np.ndarray  # [B] rad, robot frame
    max_range: float = 10.0
    candidates: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # shown, best first
    selected: np.ndarray | None = None  # (x, y) driven to, when an LTP drives
    w_m: float = 1.0
    human_active: bool = False
    human_ltp: bool = False
    alert: bool = False
    step: int = 0
    status: str = ""


class ConsoleView:
    """Draws frames of one robot's world ``bounds`` = (xmin, ymin, xmax, ymax) in metres."""

    def __init__(self, bounds, pixels_per_metre: float = 60.0, margin: int = 10,
                 banner_height: int = 34, status_height: int = 26) -> None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        pygame.font.init()
        self.pygame = pygame
        self.bounds = tuple(float(b) for b in bounds)
        self.scale = pixels_per_metre
        self.margin, self.banner_height, self.status_height = margin, banner_height, status_height
        xmin, ymin, xmax, ymax = self.bounds
        width = int((xmax - xmin) * self.scale) + 2 * margin
        height = int((ymax - ymin) * self.scale) + 2 * margin + banner_height + status_height
        # multiples of 16: video codecs want whole macro-blocks
        self.size = (-(-width // 16) * 16, -(-height // 16) * 16)
        self.font = pygame.font.Font(None, 24)
        self.big_font = pygame.font.Font(None, 30)
        self.layer = pygame.Surface(self.size)  # the revealed map, drawn once per return
        self.layer.fill(COLOURS["background"])
        self.trail: list[tuple[float, float]] = []

    # ------------------------------------------------------------------ geometry
    def to_screen(self, xy) -> tuple[int, int]:
        """World (x, y) m -> pixel (column, row); y grows upwards on screen."""
        xmin, _, _, ymax = self.bounds
        return (int(round(self.margin + (xy[0] - xmin) * self.scale)),
                int(round(self.banner_height + self.margin + (ymax - xy[1]) * self.scale)))

    def reset(self) -> None:
        """A new episode: forget the revealed map and the trail."""
        self.layer.fill(COLOURS["background"])
        self.trail.clear()

    def observe(self, state: FrameState) -> None:
        """Add this scan's returns to the revealed map and the pose to the trail."""
        hit = state.ranges < state.max_range - 1e-3
        angles = state.pose[2] + state.beam_angles[hit]
        pts = np.stack((state.pose[0] + state.ranges[hit] * np.cos(angles),
                        state.pose[1] + state.ranges[hit] * np.sin(angles)), -1)
        for xy in pts:
            c, r = self.to_screen(xy)
            self.pygame.draw.rect(self.layer, COLOURS["revealed"], (c - 1, r - 1, 3, 3))
        self.trail.append((float(state.pose[0]), float(state.pose[1])))

    # ------------------------------------------------------------------ drawing
    def draw(self, state: FrameState, surface=None):
        pg = self.pygame
        surface = surface or pg.Surface(self.size)
        surface.blit(self.layer, (0, 0))
        if len(self.trail) > 1:
            pg.draw.lines(surface, COLOURS["trail"], False,
                          [self.to_screen(p) for p in self.trail], 2)
        # goal: a red disc with a ring
        gc = self.to_screen(state.goal)
        pg.draw.circle(surface, COLOURS["goal"], gc, 9)
        pg.draw.circle(surface, COLOURS["goal"], gc, 14, 2)
        # LTP candidates 0..9, the selected one ringed
        for k, xy in enumerate(state.candidates[:10]):
            centre = self.to_screen(xy)
            pg.draw.circle(surface, COLOURS["candidate"], centre, 10)
            label = self.font.render(str(k), True, COLOURS["text"])
            surface.blit(label, label.get_rect(center=centre))
        if state.selected is not None:
            ring = COLOURS["human"] if state.human_ltp else COLOURS["selected"]
            pg.draw.circle(surface, ring, self.to_screen(state.selected), 15, 4)
        # robot: disc (0.2 m radius) and heading
        rc = self.to_screen(state.pose[:2])
        radius = max(4, int(0.2 * self.scale))
        pg.draw.circle(surface, COLOURS["robot"], rc, radius)
        tip = self.to_screen((state.pose[0] + 0.4 * math.cos(state.pose[2]),
                              state.pose[1] + 0.4 * math.sin(state.pose[2])))
        pg.draw.line(surface, COLOURS["heading"], rc, tip, 3)
        # banner: the stagnation alert, else the legend
        if not state.alert:
            self._legend(surface)
        else:
            pg.draw.rect(surface, COLOURS["banner"], (0, 0, self.size[0], self.banner_height))
            text = self.big_font.render("ALERT: the robot is stuck - take over", True,
                                        (255, 255, 255))
            surface.blit(text, text.get_rect(center=(self.size[0] // 2,
                                                     self.banner_height // 2)))
        # status line: w_m and who is in control
        who = "HUMAN" if state.human_active else "MACHINE"
        if state.human_ltp:
            who += " (LTP chosen by human)"
        line = f"step {state.step}   w_m {state.w_m:.2f}   control: {who}   {state.status}"
        text = self.font.render(line, True, COLOURS["text"])
        surface.blit(text, (self.margin, self.size[1] - self.status_height + 4))
        return surface

    #: the legend in the banner strip: (colour key, marker, label)
    LEGEND = (("robot", "disc", "robot"), ("goal", "disc", "goal"),
              ("candidate", "disc", "LTPs 0-9"), ("selected", "ring", "target"),
              ("human", "ring", "human's pick"), ("revealed", "square", "walls seen"),
              ("trail", "line", "path"))

    def _legend(self, surface) -> None:
        pg = self.pygame
        x, y = self.margin, self.banner_height // 2
        for colour, marker, label in self.LEGEND:
            text = self.font.render(label, True, COLOURS["text"])
            if x + 18 + text.get_width() > self.size[0] - self.margin:
                break  # a narrow map: the items that fit, none cut off
            c = COLOURS[colour]
            if marker == "disc":
                pg.draw.circle(surface, c, (x + 7, y), 7)
            elif marker == "ring":
                pg.draw.circle(surface, c, (x + 7, y), 8, 3)
            elif marker == "square":
                pg.draw.rect(surface, c, (x + 3, y - 4, 8, 8))
            else:
                pg.draw.line(surface, c, (x, y), (x + 14, y), 3)
            surface.blit(text, (x + 18, y - text.get_height() // 2))
            x += 18 + text.get_width() + 10

    def save_png(self, surface, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.pygame.image.save(surface, str(path))
        return path


def frame_state(td, beam_angles, max_range: float, step: int, robot: int = 0) -> FrameState:
    """A :class:`FrameState` of robot ``robot`` from an env output TensorDict (the keys of
    :class:`~hmrl.envs.LidarNavEnv`, and of the H-MCDM / LTP transforms when present)."""
    def get(key, default=None):
        value = td.get(key, None)
        return default if value is None else value[robot]

    candidates, selected, human_ltp = np.zeros((0, 2)), None, False
    if get(("ltp", "candidates")) is not None:
        shown = get(("ltp", "shown")).numpy()
        candidates = get(("ltp", "candidates")).numpy()[shown]
        if bool(get(("ltp", "engaged"))):
            selected = get(("ltp", "selected")).numpy()
        human_ltp = bool(get(("ltp", "human")))
    w_m = get(("hmcdm", "w_m"))
    active = get(("hmcdm", "human_active"))
    alert = get(("human", "alert"))
    return FrameState(
        pose=get("pose").double().numpy(), goal=get("goal_xy").double().numpy(),
        ranges=get(("lidar", "ranges")).double().numpy(), beam_angles=np.asarray(beam_angles),
        max_range=max_range, candidates=candidates, selected=selected,
        w_m=1.0 if w_m is None else float(w_m), human_active=bool(active) if active is not None
        else False, human_ltp=human_ltp, alert=bool(alert) if alert is not None else False,
        step=step)
