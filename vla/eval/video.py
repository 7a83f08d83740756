"""Episode videos: the head and wrist camera frames side by side, the instruction and outcome on a banner.

Encoded with PyAV (the FFmpeg bindings lerobot already depends on) as H.264 (``libx264``) in an mp4
container, falling back to MPEG-4 Part 2 where libx264 is missing. Frames are upscaled by an integer
factor (nearest neighbour, so pixels stay sharp) until each camera is at least ``min_height`` pixels tall;
the banner above them holds the instruction, the outcome (``success`` or ``fail: <mode>``) and the time.
Written atomically (temporary name, then rename).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vla.data.atomic import atomic_file
from vla.errors import DataError

CODECS = ("libx264", "mpeg4")
GREEN = (40, 200, 60)
RED = (230, 60, 50)
WHITE = (235, 235, 235)


def _upscale(frames: np.ndarray, factor: int) -> np.ndarray:
    if factor == 1:
        return frames
    return frames.repeat(factor, axis=-3).repeat(factor, axis=-2)


def _fit_text(text: str, width: int, scale: float, thickness: int) -> str:
    import cv2

    if cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, thickness)[0][0] <= width:
        return text
    while (
        len(text) > 4
        and cv2.getTextSize(text + "...", cv2.FONT_HERSHEY_SIMPLEX, scale, thickness)[0][0] > width
    ):
        text = text[:-1]
    return text + "..."


def compose_frames(
    head: np.ndarray,
    wrist: np.ndarray | None,
    instruction: str,
    outcome: str,
    success: bool,
    fps: float = 30.0,
    min_height: int = 192,
) -> np.ndarray:
    """(T, H, W, 3) uint8 head (+ wrist) frames -> (T, banner + s*H, s*W or 2*s*W, 3) uint8 video frames.

    ``s`` is the smallest integer with ``s * H >= min_height``. The banner shows ``instruction`` (line 1)
    and ``outcome`` in green (success) or red (failure) with the elapsed time ``t / fps`` s (line 2).
    Width and height are rounded up to even numbers (H.264 with 4:2:0 chroma needs them even).
    """
    import cv2

    head = np.asarray(head)
    if head.ndim != 4 or head.shape[-1] != 3 or head.dtype != np.uint8:
        raise DataError(f"video frames must be uint8 (T, H, W, 3), got {head.dtype} {head.shape}")
    if wrist is not None:
        wrist = np.asarray(wrist)
        if wrist.shape != head.shape or wrist.dtype != np.uint8:
            raise DataError(f"wrist frames {wrist.dtype} {wrist.shape} do not match head frames {head.shape}")
    t, h, w, _ = head.shape
    s = max(1, -(-int(min_height) // h))
    tiles = [_upscale(head, s)] + ([_upscale(wrist, s)] if wrist is not None else [])
    body = np.concatenate(tiles, axis=2)
    bw = body.shape[2]
    scale = max(0.35, min(0.6, bw / 900))
    line = int(round(26 * scale / 0.5))
    banner_h = 2 * line + 8
    out_h = banner_h + body.shape[1]
    out_h += out_h % 2
    out_w = bw + bw % 2
    frames = np.zeros((t, out_h, out_w, 3), dtype=np.uint8)
    frames[:, banner_h : banner_h + body.shape[1], :bw] = body
    text1 = _fit_text(instruction, out_w - 12, scale, 1)
    banner = np.zeros((banner_h, out_w, 3), dtype=np.uint8)
    cv2.putText(banner, text1, (6, line), cv2.FONT_HERSHEY_SIMPLEX, scale, WHITE, 1, cv2.LINE_AA)
    color = GREEN if success else RED
    for i in range(t):
        b = banner.copy()
        text2 = _fit_text(f"{outcome}   t={i / fps:5.2f}s", out_w - 12, scale, 1)
        cv2.putText(b, text2, (6, 2 * line + 2), cv2.FONT_HERSHEY_SIMPLEX, scale, color, 1, cv2.LINE_AA)
        frames[i, :banner_h] = b
    return frames


def encode_mp4(
    path: Path | str, frames: np.ndarray, fps: float = 30.0, codecs: Sequence[str] = CODECS
) -> Path:
    """Write (T, H, W, 3) uint8 RGB frames (H and W even) to an mp4 at ``path``, atomically.

    Uses the first of ``codecs`` this FFmpeg build has. Returns ``path``.
    """
    from fractions import Fraction

    import av

    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[0] == 0 or frames.dtype != np.uint8:
        raise DataError(
            f"encode_mp4 needs non-empty uint8 (T, H, W, 3) frames, got {frames.dtype} {frames.shape}"
        )
    _, h, w, _ = frames.shape
    codec = None
    for name in codecs:
        try:
            av.codec.Codec(name, "w")
            codec = name
            break
        except Exception:  # noqa: BLE001 - an encoder missing from this FFmpeg build
            continue
    if codec is None:
        raise DataError(f"none of the video encoders {list(codecs)} is available in this FFmpeg build (PyAV)")
    path = Path(path)
    with atomic_file(path) as tmp:
        with av.open(str(tmp), mode="w", format="mp4") as container:
            stream = container.add_stream(codec, rate=Fraction(fps).limit_denominator(1001))
            stream.width, stream.height, stream.pix_fmt = w, h, "yuv420p"
            if codec == "libx264":
                stream.options = {"crf": "23", "preset": "veryfast"}
            for f in frames:
                for packet in stream.encode(
                    av.VideoFrame.from_ndarray(np.ascontiguousarray(f), format="rgb24")
                ):
                    container.mux(packet)
            for packet in stream.encode():
                container.mux(packet)
    return path


def write_episode_video(
    path: Path | str,
    head: np.ndarray,
    wrist: np.ndarray | None,
    instruction: str,
    success: bool,
    failure_mode: str | None,
    fps: float = 30.0,
    min_height: int = 192,
) -> Path:
    """Compose and encode one episode's video (see :func:`compose_frames`); returns ``path``."""
    outcome = "success" if success else f"fail: {failure_mode or 'unknown'}"
    frames = compose_frames(head, wrist, instruction, outcome, success, fps=fps, min_height=min_height)
    return encode_mp4(path, frames, fps=fps)


def read_video(path: Path | str) -> np.ndarray:
    """Decode every frame of a video file to (T, H, W, 3) uint8 RGB."""
    import av

    with av.open(str(path)) as container:
        return np.stack([f.to_ndarray(format="rgb24") for f in container.decode(video=0)])
