"""A force strip along the bottom of rendered frames: contact force and FT reading against the reference.

A wiping video shows the arm moving but not whether it presses right; the strip makes that visible frame by
frame (lerobot-eval videos, ``render()``). Drawn with OpenCV on the rendered array: no plotting library per frame.
"""

from __future__ import annotations

import numpy as np

STRIP_FRACTION = 0.3  # share of the frame height the strip takes
FULL_SCALE = 2.0  # the strip's top is this many reference forces
# RGB colours (the frame is RGB, OpenCV does not care about channel order)
CONTACT_COLOUR = (255, 200, 40)  # true contact normal force, 100 Hz
SENSOR_COLOUR = (80, 200, 255)  # the FT reading the policy sees (pressing = -Fz, task frame), per control step
REFERENCE_COLOUR = (255, 255, 255)
BAND_COLOUR = (60, 140, 60)  # the +-band around the reference (the success band)


def force_row(force: np.ndarray | float, reference: float, top: int, height: int) -> np.ndarray:
    """Pixel row of a force inside the strip: the bottom row is 0 N, the top row FULL_SCALE x reference."""
    scale = FULL_SCALE * max(reference, 1e-6)
    level = np.clip(np.asarray(force, dtype=float) / scale, 0.0, 1.0)
    return np.rint(top + (1.0 - level) * (height - 1)).astype(int)


def draw_force_strip(
    frame: np.ndarray,
    *,
    contact_t: np.ndarray,
    contact_force: np.ndarray,
    sensor_t: np.ndarray,
    sensor_force: np.ndarray,
    reference: float,
    duration: float,
    band: float,
) -> np.ndarray:
    """Return a copy of ``frame`` (H, W, 3 uint8) with the force strip drawn over its bottom.

    Times are in seconds from the episode start and map to the strip's width over ``duration``; forces above
    the full scale are drawn at the top row.
    """
    import cv2  # opencv-python-headless ships with lerobot

    out = np.ascontiguousarray(frame.copy())
    h, w = out.shape[:2]
    sh = max(8, int(round(STRIP_FRACTION * h)))
    top = h - sh
    out[top:] = (0.35 * out[top:]).astype(np.uint8)  # darken: the traces stay readable over any scene

    lo, hi = force_row([(1 + band) * reference, (1 - band) * reference], reference, top, sh)
    cv2.rectangle(out, (0, int(lo)), (w - 1, int(hi)), BAND_COLOUR, thickness=-1)
    ref_row = int(force_row(reference, reference, top, sh))
    cv2.line(out, (0, ref_row), (w - 1, ref_row), REFERENCE_COLOUR, 1)

    def trace(t: np.ndarray, f: np.ndarray, colour: tuple[int, int, int]) -> None:
        if len(t) == 0:
            return
        x = np.rint(np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0) * (w - 1)).astype(np.int32)
        y = force_row(np.nan_to_num(f, nan=0.0), reference, top, sh).astype(np.int32)
        cv2.polylines(out, [np.stack([x, y], axis=1).reshape(-1, 1, 2)], False, colour, 1)

    trace(sensor_t, sensor_force, SENSOR_COLOUR)
    trace(contact_t, contact_force, CONTACT_COLOUR)  # on top: the force that matters
    font, scale = cv2.FONT_HERSHEY_SIMPLEX, max(0.3, h / 700)
    baseline = top + int(round(12 * scale / 0.35))
    x = 4
    for text, colour in (
        (f"contact {contact_force[-1] if len(contact_force) else 0.0:.1f} N", CONTACT_COLOUR),
        (f"FT {sensor_force[-1] if len(sensor_force) else 0.0:.1f} N", SENSOR_COLOUR),
        (f"ref {reference:.1f} N", REFERENCE_COLOUR),
    ):
        cv2.putText(out, text, (x, baseline), font, scale, colour, 1, cv2.LINE_AA)
        x += cv2.getTextSize(text, font, scale, 1)[0][0] + 10
    return out
