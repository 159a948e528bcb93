"""The frame's 2D drawing (Pillow): the legend strip with its colour bar, axes in metres,
level lines, panel labels, and how panels are laid out and composed into one frame."""
import math

import numpy as np

BACKGROUND = (255, 255, 255)


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: fixed-size bitmap font
        return ImageFont.load_default()


def legend(width: int, height: int, lut: np.ndarray, speed_max: float, text: str) -> np.ndarray:
    """The strip under the panels: `text` on the left, the colour bar with its m/s scale on
    the right.  Returns (height, width, 3) uint8."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", (width, height), BACKGROUND)
    draw = ImageDraw.Draw(img)
    font = _font(max(height // 3, 10))
    pad = max(height // 6, 2)
    draw.text((pad, height // 2), text, fill=(0, 0, 0), font=font, anchor="lm")
    bar_w, bar_h = max(width // 4, 64), max(height // 4, 4)
    bar_x, bar_y = width - bar_w - 3 * pad - font.getlength("m/s"), pad
    ramp = lut[np.linspace(0, 255, bar_w).round().astype(int)]
    img.paste(Image.fromarray(np.repeat(ramp[None], bar_h, axis=0)), (int(bar_x), bar_y))
    for frac in (0.0, 0.5, 1.0):
        x = bar_x + frac * (bar_w - 1)
        draw.line([(x, bar_y + bar_h), (x, bar_y + bar_h + pad)], fill=(0, 0, 0))
        draw.text((x, bar_y + bar_h + pad), f"{frac * speed_max:.3g}", fill=(0, 0, 0), font=font, anchor="ma")
    draw.text((bar_x + bar_w + pad, bar_y + bar_h // 2), "m/s", fill=(0, 0, 0), font=font, anchor="lm")
    return np.asarray(img)


def round_step(span: float, ticks: int = 6) -> float:
    """A round tick spacing (1, 2 or 5 x 10^k) giving about `ticks` ticks over `span`."""
    power = 10.0 ** math.floor(math.log10(max(span / ticks, 1e-12)))
    return next(m * power for m in (1, 2, 5, 10) if span / (m * power) <= ticks)


AXIS_INK = (0, 0, 0)
STILL_BLUE = (40, 90, 200)  # the still water level
RUNUP_RED = (210, 40, 40)   # the highest run-up so far


def axes(panel: np.ndarray, view, px_per_m: float) -> np.ndarray:
    """Ticks every round number of metres along the panel's bottom and left edges, each
    labelled (x along the bottom, y up the left), drawn inside the panel: its axes in metres."""
    from PIL import Image, ImageDraw

    h, w = panel.shape[:2]
    x0, y0, x1, y1 = view
    img = Image.fromarray(panel)
    draw = ImageDraw.Draw(img)
    font = _font(int(np.clip(h // 14, 9, 16)))
    tick = max(h // 60, 4)
    digits = lambda step: max(0, -math.floor(math.log10(step)))  # noqa: E731 - decimals a tick needs
    step = round_step(x1 - x0)
    for k in range(math.ceil(x0 / step), math.floor(x1 / step) + 1):
        c = (k * step - x0) * px_per_m
        draw.line([(c, h - 1), (c, h - 1 - tick)], fill=AXIS_INK)
        if 3 * font.size < c < w - 6 * font.size:  # clear of the y labels and the axis name
            draw.text((c, h - 2 - tick), f"{k * step:.{digits(step)}f}", fill=AXIS_INK, font=font, anchor="mb")
    step = round_step(y1 - y0, ticks=max(min(6, int(h / (3 * font.size))), 1))
    for k in range(math.ceil(y0 / step), math.floor(y1 / step) + 1):
        r = (y1 - k * step) * px_per_m
        draw.line([(0, r), (tick, r)], fill=AXIS_INK)
        if font.size < r < h - 2 * font.size:  # clear of the panel's label and the x labels
            draw.text((tick + 2, r), f"{k * step:.{digits(step)}f}", fill=AXIS_INK, font=font, anchor="lm")
    draw.text((w - 4, h - 2 - tick), "x, y [m]", fill=AXIS_INK, font=font, anchor="rb")
    return np.asarray(img)


def levels(panel: np.ndarray, view, px_per_m: float, marks: list[tuple[float, tuple, str]]) -> np.ndarray:
    """Horizontal lines across the panel at elevations y [m], each in its colour and labelled
    at the right end ((y, colour, text) each; those outside the view are left out)."""
    if not marks:
        return panel
    from PIL import Image, ImageDraw

    h, w = panel.shape[:2]
    img = Image.fromarray(panel)
    draw = ImageDraw.Draw(img)
    size = int(np.clip(h // 14, 9, 16))
    font, taken = _font(size), []  # the label rows already written (top, bottom), so none covers another
    for y, colour, text in marks:
        r = (view[3] - y) * px_per_m
        if math.isfinite(r) and 0 <= r < h:
            for c in range(0, w, 12):  # dashed: the water stays visible through it
                draw.line([(c, r), (min(c + 7, w - 1), r)], fill=colour)
            above, below = (r - 3 - size, r - 2), (r + 2, r + 3 + size)  # over its line, else under it
            free = [box for box in (above, below) if all(box[1] <= t or box[0] >= b for t, b in taken)]
            top, bottom = free[0] if free else (min(t for t, _ in taken) - size - 2, min(t for t, _ in taken) - 1)
            taken.append((top, bottom))
            draw.text((w - 4, bottom), text, fill=colour, font=font, anchor="rb")
    return np.asarray(img)


def label(panel: np.ndarray, text: str) -> np.ndarray:
    """`text` written in the panel's top-left corner."""
    if not text:
        return panel
    from PIL import Image, ImageDraw

    img = Image.fromarray(panel)
    size = int(np.clip(min(panel.shape[0] // 5, panel.shape[1] // (0.6 * max(len(text), 1))), 9, 20))
    ImageDraw.Draw(img).text((4, 3), text, fill=(0, 0, 0), font=_font(size))
    return np.asarray(img)


def _hstack(panels: list[np.ndarray]) -> np.ndarray:
    height = max(p.shape[0] for p in panels)
    parts = []
    for k, p in enumerate(panels):
        if k:
            parts.append(np.full((height, 2, 3), 200, np.uint8))
        parts.append(np.pad(p, ((0, height - p.shape[0]), (0, 0), (0, 0)), constant_values=255))
    return np.concatenate(parts, axis=1)


def compose(grid: list[list[np.ndarray]], strip: np.ndarray) -> np.ndarray:
    """Rows of panels (side by side within a row, rows centred one under another, thin grey
    separators), the legend strip under them, padded to multiples of 16 pixels (what H.264 /
    yuv420p encoders want)."""
    rows = [_hstack(r) for r in grid]
    width = max([r.shape[1] for r in rows] + [strip.shape[1]])
    parts = []
    for k, r in enumerate(rows):
        if k:
            parts.append(np.full((2, width, 3), 200, np.uint8))
        left = (width - r.shape[1]) // 2
        parts.append(np.pad(r, ((0, 0), (left, width - r.shape[1] - left), (0, 0)), constant_values=255))
    strip = np.pad(strip, ((0, 0), (0, width - strip.shape[1]), (0, 0)), constant_values=255)
    frame = np.concatenate(parts + [strip], axis=0)
    h, w = frame.shape[:2]
    H, W = -(-h // 16) * 16, -(-w // 16) * 16
    if (H, W) != (h, w):
        frame = np.pad(frame, ((0, H - h), (0, W - w), (0, 0)), constant_values=255)
    return frame


def layout(views: list, n_sources: int, width: int, height: int) -> tuple[list[float], bool]:
    """(pixels per metre of each view, side_by_side) for every source in every view within
    width x height.  Each view fills the panel width (a zoomed window is magnified), all
    shrunk together if the panels would be too tall.  Either all panels are stacked, or the
    sources sit side by side in one row per view - whichever draws the scene larger (wide
    flumes stack, tall tanks sit side by side)."""
    best = None
    for side in ((False, True) if n_sources > 1 else (False,)):
        columns, rows = (n_sources, 1) if side else (1, n_sources)
        panel_w = (width - 2 * (columns - 1)) / columns
        scales = [panel_w / (v[2] - v[0]) for v in views]
        tall = rows * sum((v[3] - v[1]) * k for v, k in zip(views, scales))
        room = height - 2 * (rows * len(views) - 1)
        if tall > room:
            scales = [k * room / tall for k in scales]
        if best is None or scales[0] > best[0][0]:
            best = (scales, side)
    return best
