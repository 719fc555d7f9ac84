"""Offscreen rendering of a MujocoSim: frames and MP4/GIF videos.

The GL backend must be chosen before ``mujoco`` is imported; importing ``wbid.sim`` sets
``MUJOCO_GL=egl`` unless already set (``osmesa`` also works once libosmesa6 is installed).
Shadows and reflections are off (≈ 25–85 ms per frame instead of 180–650 ms on llvmpipe).

Usage::

    with VideoRecorder(sim, "walk.mp4", fps=30) as rec:
        for _ in range(n):
            sim.step(tau)
            rec.step()          # renders every N-th physics step (N = 1 / (fps * dt))
    print(rec.path)             # .mp4, or .gif if imageio-ffmpeg is unavailable
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pathlib  # noqa: E402
from typing import Iterable  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from .spec import GROUP_COLLISION  # noqa: E402

__all__ = ["FrameRenderer", "VideoRecorder", "render_frames", "write_video"]


class FrameRenderer:
    """Renders RGB frames of ``sim`` with a camera tracking the base body.

    Geom groups shown: ground, URDF visuals, foot spheres (collision geoms hidden).
    """

    def __init__(self, sim, width: int = 640, height: int = 480, distance: float | None = None,
                 azimuth: float = 135.0, elevation: float = -20.0):
        self.sim = sim
        vis = sim.model.vis.global_
        vis.offwidth, vis.offheight = max(vis.offwidth, width), max(vis.offheight, height)
        self.renderer = mujoco.Renderer(sim.model, height=height, width=width)
        flags = self.renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = sim.base_body
        if distance is None:  # scale with the robot (not model.stat.extent: ground boxes are huge)
            feet = np.array(list(sim.foot_positions().values()))
            span = max(np.linalg.norm(a - b) for a in feet for b in feet)
            distance = max(0.5, 2.5 * span, 2.5 * sim.base_height())  # a biped: its height
        self.camera.distance = distance
        self.camera.azimuth = azimuth
        self.camera.elevation = elevation
        self.option = mujoco.MjvOption()
        self.option.geomgroup[GROUP_COLLISION] = 0

    def render(self) -> np.ndarray:
        """(height, width, 3) uint8 image of the current sim state."""
        self.renderer.update_scene(self.sim.data, camera=self.camera, scene_option=self.option)
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()


def render_frames(sim, states: Iterable[np.ndarray], **kwargs) -> list[np.ndarray]:
    """Render one frame per Pinocchio configuration q in ``states`` (sim state is changed).
    kwargs go to :class:`FrameRenderer`."""
    fr = FrameRenderer(sim, **kwargs)
    frames = []
    try:
        for q in states:
            sim.reset(q)
            frames.append(fr.render())
    finally:
        fr.close()
    return frames


def _write_gif(frames: list[np.ndarray], path: pathlib.Path, fps: float) -> pathlib.Path:
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=max(1, round(1000.0 / fps)), loop=0)
    return path


def write_video(frames: list[np.ndarray], path: str | pathlib.Path, fps: float = 30.0) -> pathlib.Path:
    """Write frames to MP4 (imageio + imageio-ffmpeg) or, failing that / for a .gif path, GIF.
    Returns the path written."""
    path = pathlib.Path(path)
    if not frames:
        raise ValueError("no frames to write")
    if path.suffix.lower() != ".gif":
        try:
            import imageio.v2 as imageio

            with imageio.get_writer(path, fps=fps, codec="libx264", macro_block_size=8) as w:
                for f in frames:
                    w.append_data(f)
            return path
        except Exception:  # noqa: BLE001 - no ffmpeg: fall back to GIF
            path = path.with_suffix(".gif")
    return _write_gif(frames, path, fps)


class VideoRecorder:
    """Records ``sim`` while it runs: call :meth:`step` after every physics step.

    MP4 frames are streamed to ffmpeg; if imageio-ffmpeg is unavailable (or ``path`` ends in
    .gif) frames are kept in memory and written as a GIF by Pillow on :meth:`close`.
    ``path`` is updated to the file actually written.
    """

    def __init__(self, sim, path: str | pathlib.Path, fps: float = 30.0, width: int = 640,
                 height: int = 480, every: int | None = None, **camera):
        self.sim = sim
        self.path = pathlib.Path(path)
        self.fps = float(fps)
        self.every = every or max(1, round(1.0 / (self.fps * sim.timestep)))
        self.frames_written = 0
        self._count = 0
        self._renderer = FrameRenderer(sim, width, height, **camera)
        self._gif_frames: list[np.ndarray] | None = None
        self._writer = None
        if self.path.suffix.lower() == ".gif":
            self._gif_frames = []
        else:
            try:
                import imageio.v2 as imageio

                self._writer = imageio.get_writer(self.path, fps=self.fps, codec="libx264",
                                                  macro_block_size=8)
            except Exception:  # noqa: BLE001
                self.path = self.path.with_suffix(".gif")
                self._gif_frames = []

    def capture(self) -> np.ndarray:
        """Render and store one frame now."""
        frame = self._renderer.render()
        if self._writer is not None:
            self._writer.append_data(frame)
        else:
            self._gif_frames.append(frame)
        self.frames_written += 1
        return frame

    def step(self) -> None:
        """Count a physics step; render on the first and every ``every``-th one."""
        if self._count % self.every == 0:
            self.capture()
        self._count += 1

    def close(self) -> pathlib.Path:
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        elif self._gif_frames is not None and self._gif_frames:
            _write_gif(self._gif_frames, self.path, self.fps)
            self._gif_frames = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        return self.path

    def __enter__(self) -> "VideoRecorder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
