"""Offscreen rendering and video writing (EGL; skipped if no GL context can be created)."""

import numpy as np
import pytest

from wbid.sim import MujocoSim
from wbid.sim.video import FrameRenderer, VideoRecorder, render_frames, write_video


@pytest.fixture(scope="module")
def sim():
    s = MujocoSim("hyq")
    try:
        FrameRenderer(s, 64, 48).close()
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"no offscreen GL context: {e}")
    return s


def test_sim_render_frames_shows_the_robot(sim):
    q0, _ = sim.state()
    q1 = q0.copy()
    q1[7:] += 0.3
    frames = render_frames(sim, [q0, q1], width=160, height=120)
    assert len(frames) == 2 and frames[0].shape == (120, 160, 3) and frames[0].dtype == np.uint8
    assert frames[0].std() > 5  # not a blank image
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).max() > 0  # posture changed


def test_sim_video_recorder_mp4_every_nth_step(sim, tmp_path):
    sim.reset(sim.state()[0])
    with VideoRecorder(sim, tmp_path / "stand.mp4", fps=50, width=160, height=120) as rec:
        assert rec.every == 20
        for _ in range(100):
            sim.step(np.zeros(12))
            rec.step()
    assert rec.frames_written == 5
    assert rec.path.exists() and rec.path.stat().st_size > 1000


def test_sim_gif_output(sim, tmp_path):
    frames = render_frames(sim, [sim.state()[0]] * 2, width=80, height=60)
    path = write_video(frames, tmp_path / "still.gif", fps=10)
    assert path.suffix == ".gif" and path.stat().st_size > 100
