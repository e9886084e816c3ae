"""Videos of runs: frames captioned with Pillow's ImageDraw, written as an animated GIF
(Pillow alone) or an MP4 (imageio with its ffmpeg plugin: the ``video`` extra), chosen by
the file's suffix. Frames are (height, width, 3) uint8 RGB arrays, each shown for its own
duration.

Pillow and imageio are imported only here, and only when a video is written: check with
``require_encoder`` before a run starts.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError

FORMATS = {".gif": "gif", ".mp4": "mp4"}
EXTRA = "pip install 'shycobra[video]'"
COLOURS = {  # caption text by outcome
    "ok": (110, 220, 110),
    "unexpected": (240, 200, 60),
    "error": (255, 80, 80),
    "": (235, 235, 235),
}
BAR = (20, 20, 24)  # the caption bar
PALETTE_SAMPLES = 24  # frames a GIF's one palette is computed from


@dataclass(frozen=True)
class Caption:
    """Two lines under a frame: ``title`` (and ``right``, flush right) in white, ``outcome``
    in the colour of ``kind`` (ok, unexpected, error, or '' for neutral)."""

    title: str
    outcome: str = ""
    kind: str = ""
    right: str = ""


def video_format(path: str | Path) -> str:
    """``gif`` or ``mp4`` by the file's suffix; anything else is an InputError."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"{path}: a video is a .gif or an .mp4 file, not '{suffix or 'none'}'")
    return FORMATS[suffix]


def require_encoder(path: str | Path) -> str:
    """Check, before anything runs, that ``path`` can be written: a known suffix, an existing
    directory, and the libraries its format needs (one-line InputError otherwise). Its
    format."""
    fmt = video_format(path)
    parent = Path(path).parent
    if not parent.is_dir():
        raise InputError(f"{path}: no directory {parent} to write the video in")
    try:
        import PIL.ImageDraw  # noqa: F401
    except ImportError as err:
        raise InputError(f"{path}: writing a video needs Pillow: pip install pillow") from err
    if fmt == "mp4":
        try:
            import imageio.v2  # noqa: F401
            import imageio_ffmpeg

            imageio_ffmpeg.get_ffmpeg_exe()
        except (ImportError, RuntimeError) as err:
            raise InputError(f"{path}: writing an .mp4 needs imageio-ffmpeg: {EXTRA}") from err
    return fmt


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)  # scalable (Pillow >= 10.1 with FreeType)
    except (TypeError, AttributeError, OSError):
        return ImageFont.load_default()


def _fit(draw, text: str, font, width: float) -> str:
    """``text``, cut with an ellipsis to fit ``width`` pixels."""
    if draw.textlength(text, font=font) <= width:
        return text
    while text and draw.textlength(text + "…", font=font) > width:
        text = text[:-1]
    return text + "…"


def captioned(frame: np.ndarray, caption: Caption) -> np.ndarray:
    """The frame with a caption bar drawn over its bottom: two lines of text."""
    from PIL import Image, ImageDraw

    height, width, _ = frame.shape
    size = max(9, height // 24)
    font = _font(size)
    pad = max(2, size // 3)
    bar = 2 * size + 3 * pad
    image = Image.fromarray(np.ascontiguousarray(frame[:, :, :3]))
    draw = ImageDraw.Draw(image)
    top = height - bar
    draw.rectangle([0, top, width, height], fill=BAR)
    right_w = draw.textlength(caption.right, font=font) if caption.right else 0.0
    if caption.right:
        draw.text((width - pad - right_w, top + pad), caption.right, font=font, fill=COLOURS[""])
    title = _fit(draw, caption.title, font, width - 3 * pad - right_w)
    draw.text((pad, top + pad), title, font=font, fill=COLOURS[""])
    outcome = _fit(draw, caption.outcome, font, width - 2 * pad)
    draw.text((pad, top + 2 * pad + size), outcome, font=font, fill=COLOURS[caption.kind])
    return np.asarray(image)


class VideoWriter:
    """Frames in, one file out at ``close()``: an MP4 streams its frames to ffmpeg (each
    repeated for its duration at ``fps``); a GIF keeps them (compressed) until the end, when
    one palette is computed from a sample of them — the same colour for the same pixel in every
    frame, so a frame stores only what changed — and each frame keeps its own duration."""

    def __init__(self, path: str | Path, fps: float) -> None:
        self.path, self.fps = Path(path), float(fps)
        self.format = require_encoder(self.path)
        self.frames = 0
        self._gif: list[tuple[bytes, tuple[int, ...], float]] = []
        self._mp4 = None
        self._carry = 0.0  # MP4: the part of a frame's duration not yet shown

    def add(self, frame: np.ndarray, seconds: float) -> None:
        frame = np.ascontiguousarray(frame[:, :, :3], dtype=np.uint8)
        self.frames += 1
        if self.format == "gif":
            self._gif.append((zlib.compress(frame.tobytes(), 1), frame.shape, seconds))
            return
        if self._mp4 is None:
            import imageio.v2 as imageio

            self._mp4 = imageio.get_writer(
                self.path,
                fps=self.fps,
                codec="libx264",
                quality=6,
                macro_block_size=2,
                pixelformat="yuv420p",
                ffmpeg_log_level="error",
            )
        self._carry += seconds * self.fps
        repeat = max(1, int(round(self._carry)))
        self._carry -= repeat
        for _ in range(repeat):
            self._mp4.append_data(frame)

    def close(self) -> None:
        if self.format == "mp4":
            if self._mp4 is not None:
                self._mp4.close()
            return
        self._write_gif()

    def _write_gif(self) -> None:
        from PIL import Image

        if not self._gif:
            return

        def image(k: int) -> Image.Image:
            data, shape, _ = self._gif[k]
            return Image.fromarray(np.frombuffer(zlib.decompress(data), np.uint8).reshape(shape))

        picks = np.unique(np.linspace(0, len(self._gif) - 1, PALETTE_SAMPLES).astype(int))
        sample = np.concatenate([np.asarray(image(int(k))) for k in picks], axis=0)
        colours = [BAR, *COLOURS.values()]  # the captions' colours, whatever the frames
        swatch = np.zeros((8, sample.shape[1], 3), np.uint8)
        for k, colour in enumerate(colours):
            swatch[:, k * sample.shape[1] // len(colours) :] = colour
        both = np.concatenate([sample, swatch], axis=0)
        palette = Image.fromarray(both).quantize(colors=256, method=Image.Quantize.MEDIANCUT)

        def frames():
            for k in range(1, len(self._gif)):
                yield image(k).quantize(palette=palette, dither=Image.Dither.NONE)

        first = image(0).quantize(palette=palette, dither=Image.Dither.NONE)
        first.save(
            self.path,
            save_all=True,
            append_images=frames(),
            duration=[max(20, int(round(1000 * s))) for _, _, s in self._gif],
            loop=0,
            optimize=True,  # each frame's palette cut to the colours it uses: half the size
        )
