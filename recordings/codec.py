"""Camera frame codecs: PNG (lossless, the default) and H.264 (visually lossless), one chunk at a time.

Each chunk of an episode is coded independently (one H.264 group of pictures per chunk, no B-frames, one
packet per frame), so a chunk file alone decodes, a crash loses only the chunk being written, and random
access to a frame decodes at most one chunk. Chosen by `playroom bench recordings` on the simulator's
renders: PNG about 0.75 KB per 96x72 frame losslessly, H.264 at CRF 10 in 4:4:4 about 0.5 KB; on the
procedural frames of `recordings.synthetic` PNG is ~11 KB and H.264 wins (docs/benchmarks.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

CODECS = ("h264", "png")


@dataclass(frozen=True)
class CodecConfig:
    """How camera frames are compressed."""

    name: str = "png"
    """"png" (OpenCV, lossless; ~1 KB per rendered 96x72 frame, the default chosen by `playroom bench
    recordings` on real renders) or "h264" (libx264 via PyAV, YUV 4:4:4, visually lossless, ~0.8 KB)."""
    crf: int = 10
    """H.264 constant rate factor: 0 is near-lossless, 10 keeps PSNR above 40 dB on room frames."""
    preset: str = "veryfast"
    """libx264 speed preset; slower presets shrink files a little at a large CPU cost."""
    png_level: int = 1
    """PNG zlib level 0-9; 1 is the fastest with nearly the smallest files on rendered frames."""

    def __post_init__(self) -> None:
        if self.name not in CODECS:
            raise ValueError(f"CodecConfig.name: expected one of {CODECS}, got {self.name!r}")
        if not 0 <= self.crf <= 51:
            raise ValueError(f"CodecConfig.crf: expected 0..51, got {self.crf}")
        if not 0 <= self.png_level <= 9:
            raise ValueError(f"CodecConfig.png_level: expected 0..9, got {self.png_level}")

    @property
    def lossless(self) -> bool:
        """Whether decoding returns the exact frames."""
        return self.name == "png"


class ChunkEncoder:
    """Encodes one camera's frames of one chunk, one packet per frame."""

    def __init__(self, config: CodecConfig, height: int, width: int) -> None:
        self._config = config
        self._shape = (height, width, 3)
        self._context = None
        if config.name == "h264":
            import av

            context = av.CodecContext.create("libx264", "w")
            context.width, context.height = width, height
            context.pix_fmt = "yuv444p"
            context.time_base = Fraction(1, 30)
            # zerolatency + no B-frames: each frame leaves the encoder as one packet, in display order.
            context.options = {
                "crf": str(config.crf),
                "preset": config.preset,
                "tune": "zerolatency",
                "bf": "0",
                "threads": "1",
            }
            self._context = context

    def encode(self, frame: np.ndarray) -> bytes:
        """Returns the packet for uint8 frame (H, W, 3) RGB."""
        if frame.shape != self._shape or frame.dtype != np.uint8:
            raise ValueError(f"frame: expected uint8 {self._shape}, got {frame.dtype} {frame.shape}")
        if self._context is None:
            import cv2

            ok, buf = cv2.imencode(
                ".png", frame[..., ::-1], [cv2.IMWRITE_PNG_COMPRESSION, self._config.png_level]
            )
            if not ok:
                raise RuntimeError("cv2.imencode failed to write a PNG")
            return buf.tobytes()
        import av

        packets = self._context.encode(av.VideoFrame.from_ndarray(frame, format="rgb24"))
        if len(packets) != 1:
            raise RuntimeError(f"libx264 returned {len(packets)} packets for one frame; expected exactly one")
        return bytes(packets[0])


def decode_chunk(
    codec: str, packets: list[bytes], height: int, width: int, count: int | None = None
) -> np.ndarray:
    """Returns the first `count` (default all) frames of a chunk as uint8 (count, H, W, 3)."""
    count = len(packets) if count is None else count
    out = np.empty((count, height, width, 3), np.uint8)  # (N, H, W, 3)
    if codec == "png":
        import cv2

        for i in range(count):
            image = cv2.imdecode(np.frombuffer(packets[i], np.uint8), cv2.IMREAD_COLOR)
            if image is None or image.shape != (height, width, 3):
                raise ValueError(f"frame {i}: not a {width}x{height} PNG")
            out[i] = image[..., ::-1]
        return out
    if codec != "h264":
        raise ValueError(f"codec: expected one of {CODECS}, got {codec!r}")
    import av

    context = av.CodecContext.create("h264", "r")
    context.thread_count = 1
    for i in range(count):
        try:
            frames = context.decode(av.Packet(packets[i]))
        except av.error.FFmpegError as exc:
            raise ValueError(f"frame {i}: H.264 packet does not decode ({exc})") from exc
        if len(frames) != 1 or frames[0].width != width or frames[0].height != height:
            raise ValueError(f"frame {i}: H.264 packet did not decode to one {width}x{height} frame")
        out[i] = frames[0].to_ndarray(format="rgb24")
    return out
