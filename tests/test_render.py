"""Offscreen rendering: the main job's files exist and show the robot."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np

from scheetah.render import RenderConfig, render


def test_render_writes_video_strip_and_still(tmp_path):
    cfg = RenderConfig(
        out=str(tmp_path),
        stand_seconds=0.5,
        drop_seconds=1.0,
        width=160,
        height=120,
        fps=10,
        strip_frames=3,
        drop_height=1.0,
    )
    paths = render(cfg)
    frames = iio.imread(paths["video"], plugin="FFMPEG", index=None)
    assert frames.shape[0] == 15 and frames.shape[1:3] == (120, 160)
    strip = iio.imread(paths["strip"])
    assert strip.shape[:2] == (120, 3 * 160)
    still = iio.imread(paths["still"])
    # the robot is in the picture: dark trunk pixels in the middle, not a blank sky-and-floor image
    centre = still[
        still.shape[0] // 3 : 2 * still.shape[0] // 3, still.shape[1] // 3 : 2 * still.shape[1] // 3
    ]
    assert (centre[..., :3].mean(-1) < 80).mean() > 0.05
    # the robot moves: the first and last frames of the drop differ
    assert np.abs(frames[5].astype(int) - frames[-1].astype(int)).mean() > 1.0
