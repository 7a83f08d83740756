"""Offscreen rendering of the scene's fixed cameras: one GL context, one ``MjvScene`` per camera, raw
``mjv_updateScene`` + ``mjr_render`` + ``mjr_readPixels`` into preallocated buffers.

In ``fast`` quality each camera draws only its geom groups (see :mod:`vla.sim.scene`): the head camera
skips the legs, the wrist camera sees only the world (table, objects) and the right forearm and hand;
shadows, reflections, skybox and haze are off. ``full`` draws every visual group with all effects.

Parallel workers must be started with ``spawn`` (or ``forkserver``): a forked child of a process that
holds a GL context can hang in llvmpipe.
"""

from __future__ import annotations

import os
import time

import numpy as np

from vla.sim.scene import GROUP_BODY, GROUP_LEGS, GROUP_RIGHT_ARM, GROUP_WORLD

CAMERA_GROUPS_FAST = {
    "head": (GROUP_WORLD, GROUP_RIGHT_ARM, GROUP_BODY),
    "wrist": (GROUP_WORLD, GROUP_RIGHT_ARM),
}
CAMERA_GROUPS_FULL = (GROUP_WORLD, GROUP_RIGHT_ARM, GROUP_BODY, GROUP_LEGS)

_current_context = [None]  # the GLContext made current last in this process


def _gl_context_class():
    """The GL context class for ``MUJOCO_GL`` (egl when unset, even if mujoco was imported before the
    default was set)."""
    backend = os.environ.get("MUJOCO_GL", "egl").lower()
    if backend in ("", "egl"):
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    else:
        from mujoco import GLContext
    return GLContext


class Renderer:
    """Renders named fixed cameras of one model into uint8 (H, W, 3) RGB arrays.

    ``timings`` accumulates seconds spent per camera in scene update + draw (``<cam>``) and in pixel
    readback (``readback``), with ``frames`` counting rendered images; :meth:`reset_timings` clears them.
    """

    def __init__(self, model, size: int, cameras: list[str], quality: str = "fast") -> None:
        import mujoco

        self.model = model
        self.size = int(size)
        self.cameras = list(cameras)
        self.quality = quality
        self._ctx = _gl_context_class()(self.size, self.size)
        self._make_current()
        self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._viewport = mujoco.MjrRect(0, 0, self.size, self.size)
        self._buf = np.empty((self.size, self.size, 3), dtype=np.uint8)
        self._scenes: dict[str, tuple] = {}
        fast = quality == "fast"
        for name in self.cameras:
            cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
            if cam_id < 0:
                raise ValueError(f"model has no camera {name!r}")
            scn = mujoco.MjvScene(model, maxgeom=max(200, 2 * model.ngeom))
            for flag in (
                mujoco.mjtRndFlag.mjRND_SHADOW,
                mujoco.mjtRndFlag.mjRND_REFLECTION,
                mujoco.mjtRndFlag.mjRND_SKYBOX,
                mujoco.mjtRndFlag.mjRND_HAZE,
            ):
                scn.flags[flag] = 0 if fast else 1
            cam = mujoco.MjvCamera()
            cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            cam.fixedcamid = cam_id
            opt = mujoco.MjvOption()
            groups = CAMERA_GROUPS_FAST[name] if fast else CAMERA_GROUPS_FULL
            opt.geomgroup[:] = [1 if g in groups else 0 for g in range(len(opt.geomgroup))]
            self._scenes[name] = (scn, cam, opt)
        self.timings: dict[str, float] = {}
        self.reset_timings()

    def reset_timings(self) -> None:
        self.timings = {name: 0.0 for name in self.cameras}
        self.timings["readback"] = 0.0
        self.timings["frames"] = 0

    def _make_current(self) -> None:
        if _current_context[0] is not self._ctx:
            self._ctx.make_current()
            _current_context[0] = self._ctx

    def render(self, data, camera: str) -> np.ndarray:
        """A new uint8 (size, size, 3) RGB image of ``camera`` for the current ``data``."""
        import mujoco

        if self._con is None:
            raise RuntimeError("renderer is closed")
        self._make_current()
        scn, cam, opt = self._scenes[camera]
        t0 = time.perf_counter()
        mujoco.mjv_updateScene(self.model, data, opt, None, cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        mujoco.mjr_render(self._viewport, scn, self._con)
        t1 = time.perf_counter()
        mujoco.mjr_readPixels(self._buf, None, self._viewport, self._con)
        img = self._buf[::-1].copy()
        t2 = time.perf_counter()
        self.timings[camera] += t1 - t0
        self.timings["readback"] += t2 - t1
        self.timings["frames"] += 1
        return img

    def render_all(self, data) -> dict[str, np.ndarray]:
        """Images of every configured camera, by camera name."""
        return {name: self.render(data, name) for name in self.cameras}

    def close(self) -> None:
        """Free the GL resources (idempotent)."""
        if self._con is not None:
            self._make_current()
            self._con.free()
            self._con = None
            self._scenes.clear()
        if self._ctx is not None:
            if _current_context[0] is self._ctx:
                _current_context[0] = None
            self._ctx.free()
            self._ctx = None

    def __del__(self) -> None:  # best effort; close() is the supported way
        try:
            self.close()
        except Exception:  # noqa: BLE001
            pass
