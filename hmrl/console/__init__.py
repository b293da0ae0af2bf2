"""The operator console: a live top-down view, teleoperation, LTP selection and recording."""

from hmrl.console.view import COLOURS, ConsoleView, FrameState, frame_state

__all__ = ["COLOURS", "ConsoleView", "FrameState", "frame_state"]
