"""A fixed camera's off-screen view of a scene: what never moves is rendered once, what moves every frame.

On a CPU (EGL on Mesa's llvmpipe) a frame's cost is filling the pixels: the textured floor covers
most of the view and multisampling doubles the work. The floor, the shelves' frame and boards and
an arm's rail never move, and neither do the camera and the lights, so they are rendered once,
multisampled, with their depth; each frame renders only the bodies that move, on an empty
background, and takes their pixel wherever it is nearer than the background's. Without shadows,
reflections or transparency, no pixel of a moving body depends on the static ones, so a frame is
the full render's, pixel for pixel, but for the multisampled edges of the static part (which stay
smooth) and those of the moving bodies (which are not multisampled). A scene where this does not
hold (a camera or light that moves, a see-through body) is rendered whole every frame.

A view rendered whole every frame (the hand camera's, which moves) draws an infinite plane as the
finite plane the renderer shows: MuJoCo draws an infinite plane as a fine grid out to the far clip,
which took half of the hand view's 320 x 240 frame on llvmpipe (6.7 ms a frame, 3.7 ms without); ten
quads a side draw the same pixels but along the horizon (a mean difference of 0.02 to 0.06 in 255
over instance 1's frames).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

CAMERA = "front_three_quarter"
"""The camera a run's video and the physics environment's frames show unless told otherwise."""

WIDTH, HEIGHT = 640, 480
"""Pixels of such a view, and of the symbolic drawing beside it."""

# The geom group that holds the static geoms in the view's own copy of the model; hidden by default.
STATIC_GROUP = 5

PIXEL = np.dtype("V3")
"""An RGB pixel as one element: a masked copy of whole pixels is several times cheaper than of their bytes."""

FLAT_STACKS = 2
"""Stacks along a cylinder's axis where nothing round is drawn: a cylinder's side is straight and lit alike
along it by directional lights, so two stacks draw what MuJoCo's sixteen do (the same pixels but for a
few in a hundred thousand, measured on instance 1's frames) in three quarters of the time of a Jaco frame."""

VISIBLE_GROUPS = mujoco.MjvOption().geomgroup.copy()
"""The geom groups a default view shows (0 to 2: Menagerie's visual geoms, not the collision class)."""


class SceneView:
    """Renders `camera` of `model` at width x height; `render(data)` is the image of one state, top row first."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, camera: str) -> None:
        # The view's own copy: regrouping geoms must not touch the model physics runs on.
        self.model = copy.deepcopy(model)
        if not _rounded(self.model):
            self.model.vis.quality.numstacks = FLAT_STACKS
        self.width, self.height = width, height
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if self.camera.fixedcamid < 0:
            raise ValueError(f"the scene has no camera named {camera!r}")
        self.viewport = mujoco.MjrRect(0, 0, width, height)
        self.layered = _layers_hold(self.model, self.camera.fixedcamid)
        static = _static_geoms(self.model)
        # Native group-5 geoms are hidden by default: keep them hidden in both passes.
        self.model.geom_group[self.model.geom_group == STATIC_GROUP] = STATIC_GROUP - 1
        if self.layered:
            self.model.geom_group[static] = STATIC_GROUP
        else:
            bound_planes(self.model)
        # The off-screen buffer the view's size: the model's (1280 x 960) would be cleared whole every frame.
        self.model.vis.global_.offwidth, self.model.vis.global_.offheight = width, height
        self.gl = mujoco.GLContext(width, height)
        self.gl.make_current()
        self.scene = mujoco.MjvScene(self.model, maxgeom=max(1000, 2 * self.model.ngeom))
        # Shadows and reflections cost most of a CPU frame and show nothing the mirror checks.
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.multisampled = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_150)
        self.context = self.multisampled
        if self.layered:
            samples = self.model.vis.quality.offsamples
            self.model.vis.quality.offsamples = 0
            self.context = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_150)
            self.model.vis.quality.offsamples = samples
        self.moving = mujoco.MjvOption()
        self.moving.geomgroup[STATIC_GROUP] = 0
        self.background: np.ndarray | None = None
        self.background_depth: np.ndarray | None = None
        self._rgb = np.empty((height, width, 3), dtype=np.uint8)
        self._depth = np.empty((height, width), dtype=np.float32)

    def render(self, data: mujoco.MjData, out: np.ndarray | None = None) -> np.ndarray:
        """The view of `data`'s state, top row first, written into `out` (height x width x 3) if given, else a new array."""
        self.draw(data)
        return self.read(out)

    def draw(self, data: mujoco.MjData) -> None:
        """Sends the view of `data`'s state to OpenGL; `read` waits for its pixels.

        Mesa's llvmpipe rasterizes a frame in its own threads once the frame's context is flushed, as
        making another context current does: a view drawn between another's `draw` and `read` is sent
        while that one is filled (two views of a Jaco frame: 5.8 ms instead of 8.0 to 8.9 in turn)."""
        self.gl.make_current()
        if not self.layered:
            self._submit(data, mujoco.MjvOption(), mujoco.mjtCatBit.mjCAT_ALL, self.multisampled, skybox=True)
            return
        if self.background is None:
            self._draw_background(data)
        self._submit(data, self.moving, mujoco.mjtCatBit.mjCAT_ALL, self.context, skybox=False)

    def read(self, out: np.ndarray | None = None) -> np.ndarray:
        """The view last drawn, top row first, written into `out` (height x width x 3) if given, else a new array."""
        self.gl.make_current()
        if out is None:
            out = np.empty((self.height, self.width, 3), dtype=np.uint8)
        # OpenGL's rows run bottom-up.
        if not self.layered:
            mujoco.mjr_readPixels(self._rgb, None, self.viewport, self.multisampled)
            out[...] = self._rgb[::-1]
            return out
        mujoco.mjr_readPixels(self._rgb, self._depth, self.viewport, self.context)
        out[...] = self.background[::-1]
        nearer = (self._depth < self.background_depth)[::-1]
        np.copyto(pixels(out), pixels(self._rgb[::-1]), where=nearer)
        return out

    def close(self) -> None:
        """Releases the OpenGL resources."""
        self.gl.make_current()
        for context in {id(self.multisampled): self.multisampled, id(self.context): self.context}.values():
            context.free()
        self.gl.free()

    def _draw_background(self, data: mujoco.MjData) -> None:
        option = mujoco.MjvOption()
        option.geomgroup[:] = 0
        option.geomgroup[STATIC_GROUP] = 1
        option.sitegroup[:] = 0
        option.tendongroup[:] = 0
        static = mujoco.mjtCatBit.mjCAT_STATIC | mujoco.mjtCatBit.mjCAT_DYNAMIC  # no decorations
        self._submit(data, option, static, self.multisampled, skybox=True)
        mujoco.mjr_readPixels(self._rgb, self._depth, self.viewport, self.multisampled)
        self.background, self.background_depth = self._rgb.copy(), self._depth.copy()

    def _submit(self, data: mujoco.MjData, option: mujoco.MjvOption, categories: int, context: mujoco.MjrContext, skybox: bool) -> None:
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = skybox
        mujoco.mjv_updateScene(self.model, data, option, None, self.camera, categories, self.scene)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, context)
        mujoco.mjr_render(self.viewport, self.scene, context)


def pixels(image: np.ndarray) -> np.ndarray:
    """An RGB image (rows of contiguous pixels) as a height x width array of PIXEL, sharing its memory."""
    return image.view(PIXEL)[..., 0]


def _static_geoms(model: mujoco.MjModel) -> np.ndarray:
    """Which geoms a default view shows and that never move: those of bodies welded to the world."""
    return (model.body_weldid[model.geom_bodyid] == 0) & VISIBLE_GROUPS[model.geom_group].astype(bool)


def bound_planes(model: mujoco.MjModel) -> None:
    """Each infinite plane as the finite one the renderer shows (out to the far clip), in ten quads a side.

    An infinite plane's texture repeats per metre, as a finite plane's does with a uniform texture, and
    with an odd number of repeats from its centre to each edge the checkers fall where the infinite
    plane has them (measured: a mean difference of 0.003 in 255 over the overview, 0.4 with an even
    number). A plane whose material other geoms share stays infinite (their textures would change)."""
    far = model.vis.map.zfar * model.stat.extent
    plane = model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
    for geom in np.flatnonzero(plane & ((model.geom_size[:, 0] <= 0) | (model.geom_size[:, 1] <= 0))):
        material = model.geom_matid[geom]
        if material >= 0 and np.count_nonzero(model.geom_matid == material) > 1:
            continue
        repeats = model.mat_texrepeat[material] if material >= 0 else np.zeros(2)
        half = [(2 * np.ceil(0.5 * (far * r - 1)) + 1) / r if r > 0 else far for r in repeats]
        model.geom_size[geom] = [*half, 0.2 * max(half)]
        if material >= 0:
            model.mat_texuniform[material] = 1


def _rounded(model: mujoco.MjModel) -> bool:
    """Whether a default view draws something whose outline its stacks shape (a sphere, capsule or
    ellipsoid geom, a site, by default a sphere, or a tendon), or has a light that is not directional
    (a spotlight lights a cylinder unevenly along its axis)."""
    round_types = [mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_ELLIPSOID]
    visible = VISIBLE_GROUPS[model.geom_group].astype(bool)
    sites = VISIBLE_GROUPS[model.site_group].astype(bool) if model.nsite else np.zeros(0, bool)
    directional = bool(np.all(model.light_type == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)) if model.nlight else True
    return bool(np.any(np.isin(model.geom_type[visible], round_types)) or np.any(sites) or model.ntendon or not directional)


def _layers_hold(model: mujoco.MjModel, camera: int) -> bool:
    """Whether a frame is its static part plus its moving part: a still camera and lights, and nothing see-through."""
    still = lambda body: model.body_weldid[body] == 0  # noqa: E731
    fixed = int(mujoco.mjtCamLight.mjCAMLIGHT_FIXED)
    if not (still(model.cam_bodyid[camera]) and model.cam_mode[camera] == fixed):
        return False
    if any(not still(model.light_bodyid[i]) or model.light_mode[i] != fixed for i in range(model.nlight)):
        return False
    materials = model.geom_matid[model.geom_matid >= 0]
    return bool(np.all(model.geom_rgba[:, 3] >= 1.0) and np.all(model.mat_rgba[materials, 3] >= 1.0))
