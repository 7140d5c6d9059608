"""H.264 MP4 files through imageio-ffmpeg's bundled ffmpeg (nothing else to install).

`Mp4Writer` pipes raw RGB frames to an ffmpeg process that encodes libx264, yuv420p (what
every browser plays), with the index at the front (`+faststart`: a browser starts playing
before the whole file loads) and no metadata but the muxer's own (no title: a video a
study participant sees names no method). ffmpeg writes the partial file
(`viz/publish.py`); `close()` renames it onto the final path. ffmpeg dies with the process
that started it (`PR_SET_PDEATHSIG`), so a trial child killed at its time limit leaves no
encoder behind and no file at the final path.
"""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import suppress
from fractions import Fraction
from pathlib import Path

import numpy as np

from impact.processes import die_with_parent
from impact.viz.publish import discard, partial_path, publish

CODEC, PIXEL_FORMAT = "libx264", "yuv420p"
CRF = 23  # x264's constant rate factor: its default quality
PRESET = "veryfast"  # ~2x faster than x264's default at 480x360, files ~10 % larger
CLOSE_TIMEOUT_S = 120.0


class VideoError(RuntimeError):
    """ffmpeg could not write a video (its own message, one line)."""


def ffmpeg_exe() -> str:
    """The ffmpeg binary imageio-ffmpeg ships (or IMAGEIO_FFMPEG_EXE's)."""
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def _encoder_child(parent: int):
    def setup() -> None:  # runs in the forked child before exec
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what Ctrl-C means
        die_with_parent(parent)

    return setup


class Mp4Writer:
    """Frames in, an H.264 MP4 at `path` out; use as a context manager (an exception inside
    discards the partial file) or call `close()` / `discard()`.

    size: (width, height) [px], both even (yuv420p halves the colour planes). fps: frames
    per second of the file's clock.
    """

    def __init__(self, path: Path, size: tuple[int, int], fps: int | Fraction):
        width, height = size
        if width % 2 or height % 2 or width < 2 or height < 2:
            raise ValueError(f"video size {width}x{height}: width and height must be even")
        self.path, self.size, self.frames = Path(path), (width, height), 0
        partial = partial_path(self.path)
        cmd = [
            ffmpeg_exe(),
            "-hide_banner",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            f"{width}x{height}",
            "-r",
            str(Fraction(fps)),
            "-i",
            "pipe:0",
            "-an",
            "-c:v",
            CODEC,
            "-preset",
            PRESET,
            "-crf",
            str(CRF),
            "-pix_fmt",
            PIXEL_FORMAT,
            "-map_metadata",
            "-1",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
            "-y",
            str(partial),
        ]
        self._log = tempfile.TemporaryFile()  # noqa: SIM115 - closed in _finish
        self._proc = subprocess.Popen(
            cmd,
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=self._log,
            preexec_fn=_encoder_child(os.getpid()),  # the trial child runs no threads
        )

    def write(self, rgb: np.ndarray) -> None:
        """Append one frame: (H, W, 3) uint8 at the writer's size."""
        height_width = (self.size[1], self.size[0], 3)
        if rgb.shape != height_width or rgb.dtype != np.uint8:
            raise ValueError(f"frame {rgb.shape} {rgb.dtype}: expected {height_width} uint8")
        try:
            self._proc.stdin.write(np.ascontiguousarray(rgb).tobytes())
        except OSError:  # BrokenPipeError: ffmpeg is gone
            self._proc.wait()
            why = self._message()
            self.discard()
            raise VideoError(f"{self.path}: ffmpeg stopped ({why})") from None
        self.frames += 1

    def close(self) -> Path:
        """Finish the file and move it to its final path; VideoError when ffmpeg failed."""
        try:
            self._proc.stdin.close()
            code = self._proc.wait(timeout=CLOSE_TIMEOUT_S)
        except (OSError, subprocess.TimeoutExpired):
            code = None
        if code != 0 or self.frames == 0:
            why = "no frames" if code == 0 else self._message()
            self.discard()
            raise VideoError(f"{self.path}: the video could not be written ({why})")
        self._log.close()
        return publish(self.path)

    def discard(self) -> None:
        """Stop ffmpeg and remove the partial file; the final path is left as it was."""
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        if self._proc.stdin and not self._proc.stdin.closed:
            with suppress(OSError):
                self._proc.stdin.close()
        discard(self.path)
        self._log.close()

    def _message(self) -> str:
        try:
            self._log.seek(0)
            text = self._log.read().decode(errors="replace")
        except (OSError, ValueError):
            text = ""
        lines = [line.strip() for line in text.splitlines() if line.strip()]
        return lines[-1] if lines else f"exit code {self._proc.returncode}"

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.discard()


def read_frames(path: Path) -> tuple[tuple[int, int], Iterator[np.ndarray]]:
    """((width, height), frames (H, W, 3) uint8) of a video, decoded by the same ffmpeg."""
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]

    def frames() -> Iterator[np.ndarray]:
        try:
            for data in reader:
                yield np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)
        finally:
            reader.close()

    return (width, height), frames()
