"""Two trial videos in one file, in step (`impact render`): a debugging tool, so each half
is labelled with its method.

Both videos run on the same simulated clock (frame k of each shows simulated time k / fps),
so frame k of the result puts frame k of one beside frame k of the other; the shorter one
holds its last frame until the longer ends. The result is twice as wide, the same height.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
from PIL import Image

from impact.viz.mp4 import Mp4Writer, read_frames
from impact.viz.video import label_box

SEPARATOR_PX = 2


def _held(frames: Iterator[np.ndarray]) -> Iterator[np.ndarray | None]:
    """The frames, then None forever (the caller repeats the last)."""
    yield from frames
    while True:
        yield None


def side_by_side(left: Path, right: Path, labels: tuple[str, str], out: Path, fps: int) -> int:
    """Write `left` and `right` (MP4s of one size) side by side to `out`, each half labelled
    top right; returns the frame count (the longer video's)."""
    size_a, frames_a = read_frames(left)
    size_b, frames_b = read_frames(right)
    if size_a != size_b:
        raise ValueError(f"videos of different sizes: {size_a} and {size_b}")
    width, height = size_a
    streams = (_held(frames_a), _held(frames_b))
    last: list[np.ndarray | None] = [None, None]
    count = 0
    with Mp4Writer(out, (2 * width, height), fps) as writer:
        while True:
            got = [next(s) for s in streams]
            if got[0] is None and got[1] is None:
                break
            halves = []
            for i, frame in enumerate(got):
                if frame is not None:
                    last[i] = frame
                half = last[i] if last[i] is not None else np.zeros((height, width, 3), np.uint8)
                pil = Image.fromarray(half)
                label_box(pil, labels[i], corner="right")
                halves.append(np.asarray(pil))
            both = np.concatenate(halves, axis=1)
            both[:, width - SEPARATOR_PX // 2 : width + SEPARATOR_PX // 2] = 0
            writer.write(both)
            count += 1
    return count
