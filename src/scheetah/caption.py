"""Text written onto rendered frames (videos and the render strip): Pillow, which matplotlib brings,
with matplotlib's own DejaVu Sans, so no system font is needed."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np


@lru_cache(maxsize=8)
def _font(size: int):
    import matplotlib
    from PIL import ImageFont

    return ImageFont.truetype(str(Path(matplotlib.get_data_path()) / "fonts/ttf/DejaVuSans.ttf"), size)


def write(
    frame: np.ndarray, lines: list[str], size: int | None = None, corner: str = "top-left"
) -> np.ndarray:
    """``frame`` (H, W, 3 uint8) with ``lines`` in white on a dark translucent box in ``corner``
    (top-left or top-right); ``size``: the font's height in pixels, 1/28 of the frame's by default."""
    lines = [line for line in lines if line]
    if not lines:
        return frame
    from PIL import Image, ImageDraw

    h, w = frame.shape[:2]
    size = size or max(8, round(h / 28))
    font = _font(size)
    pad, gap = max(2, size // 3), max(1, size // 4)
    widths = [font.getlength(line) for line in lines]
    box_w, box_h = round(max(widths)) + 2 * pad, len(lines) * size + (len(lines) - 1) * gap + 2 * pad
    x0 = pad if corner == "top-left" else w - box_w - pad
    image = Image.fromarray(np.ascontiguousarray(frame[..., :3]))
    shade = Image.new("RGBA", image.size, (0, 0, 0, 0))
    ImageDraw.Draw(shade).rectangle((x0, pad, x0 + box_w, pad + box_h), fill=(0, 0, 0, 140))
    image = Image.alpha_composite(image.convert("RGBA"), shade)
    draw = ImageDraw.Draw(image)
    for i, line in enumerate(lines):
        draw.text((x0 + pad, 2 * pad + i * (size + gap)), line, font=font, fill=(255, 255, 255, 255))
    return np.asarray(image.convert("RGB"))
