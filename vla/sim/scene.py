"""The MuJoCo scene, built by editing the menagerie G1 ``MjSpec``: robot variant, table, objects,
cameras, lights, and the render-quality settings.

Geom groups (used for per-camera culling in fast mode):

- 0: world (floor, table, objects), seen by both cameras
- 1: the right forearm and hand (visual), seen by both cameras
- 2: the rest of the upper body (visual), seen by the head camera
- 3: collision geometry (never drawn)
- 4: pelvis and legs (visual), drawn only in ``full`` quality
- 5: sites (never drawn)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vla.sim import objects as obj
from vla.sim.assets import decimated_mesh, load_g1_spec, mesh_path
from vla.sim.config import RobotConfig, SimConfig, cache_dir
from vla.sim.robots import (
    FREE_JOINT,
    GRASP_SITE,
    GRASP_SITE_POS,
    HEAD_CAMERA,
    LEG_JOINTS,
    PELVIS_BODY,
    RIGHT_HAND_ROOT_BODY,
    TORSO_BODY,
    WRIST_CAMERA,
)

GROUP_WORLD, GROUP_RIGHT_ARM, GROUP_BODY, GROUP_COLLISION, GROUP_LEGS, GROUP_SITES = 0, 1, 2, 3, 4, 5

KEY_LIGHT = "key_light"

# Camera placements in their parent body's frame (m): position and a look-at point.
HEAD_CAMERA_BODY = TORSO_BODY
HEAD_CAMERA_POS = (0.06, 0.0, 0.43)
HEAD_CAMERA_TARGET = (0.45, -0.12, -0.09)  # the objects' area on the table, in the torso frame at rest
WRIST_CAMERA_BODY = RIGHT_HAND_ROOT_BODY
# behind the palm base on the index-finger side (+z, up when the fingers point forward), looking past the
# fingers at the grasp point (0.13, 0.045, 0)
WRIST_CAMERA_POS = (-0.03, 0.02, 0.07)
WRIST_CAMERA_TARGET = (0.15, 0.04, 0.0)
WRIST_CAMERA_UP = (0.0, 0.0, 1.0)

_LEG_BODIES_PREFIX = ("left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle")
_ARM_ROOTS = {"left": "left_shoulder_pitch_link", "right": "right_shoulder_pitch_link"}

# Contact bitmasks of ``robot.collisions=limbs``: two geoms touch when (contype1 & conaffinity2) or
# (contype2 & conaffinity1) is non-zero (MuJoCo's rule).
MASK_WORLD, MASK_BODY, MASK_LEGS, MASK_LEFT_ARM, MASK_RIGHT_ARM = 1, 2, 4, 8, 16
LIMB_MASKS: dict[str, tuple[int, int]] = {  # limb: (contype, conaffinity)
    "world": (MASK_WORLD, MASK_WORLD | MASK_BODY | MASK_LEGS | MASK_LEFT_ARM | MASK_RIGHT_ARM),
    "body": (MASK_BODY, MASK_WORLD | MASK_LEFT_ARM | MASK_RIGHT_ARM),
    "legs": (MASK_LEGS, MASK_WORLD | MASK_LEFT_ARM | MASK_RIGHT_ARM),
    "left_arm": (MASK_LEFT_ARM, MASK_WORLD | MASK_BODY | MASK_LEGS | MASK_RIGHT_ARM),
    "right_arm": (MASK_RIGHT_ARM, MASK_WORLD | MASK_BODY | MASK_LEGS | MASK_LEFT_ARM),
}
_RIGHT_ARM_BODIES_ROOT = "right_elbow_link"


def look_at_quat(pos, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Quaternion (w, x, y, z) of a MuJoCo camera at ``pos`` looking at ``target`` (camera -z forward,
    +y up), both in the parent frame."""
    import mujoco

    f = np.asarray(target, float) - np.asarray(pos, float)
    f /= np.linalg.norm(f)
    x = np.cross(f, np.asarray(up, float))
    x /= np.linalg.norm(x)
    z = -f
    y = np.cross(z, x)
    mat = np.stack([x, y, z], axis=1)  # columns: camera axes in the parent frame
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, mat.reshape(-1))
    return q


@dataclass
class SceneInfo:
    """What the scene builder decided: names that the env looks up after compiling."""

    fixed_base: bool
    render_quality: str
    visual_faces: int


def _descendants(body) -> list:
    out = [body]
    for child in body.bodies:
        out.extend(_descendants(child))
    return out


def _edit_robot(spec, robot: RobotConfig) -> None:
    pelvis = spec.body(PELVIS_BODY)
    pelvis.pos = [0.0, 0.0, robot.pelvis_height]
    if robot.fixed_base:
        spec.delete(spec.joint(FREE_JOINT))
    for name in LEG_JOINTS:
        act = spec.actuator(name)
        act.gainprm[0] = robot.leg_kp
        act.biasprm[1] = -robot.leg_kp
    if not robot.hand_capsule_collision:
        for side in ("left", "right"):
            g = spec.geom(f"{side}_hand_collision")
            g.contype = 0
            g.conaffinity = 0
    if robot.exclude_elbow_wrist:
        for side in ("left", "right"):
            for link in ("wrist_roll", "wrist_pitch", "wrist_yaw"):
                spec.add_exclude(bodyname1=f"{side}_elbow_link", bodyname2=f"{side}_{link}_link")
    hand = spec.body(RIGHT_HAND_ROOT_BODY)
    site = hand.add_site()
    site.name = GRASP_SITE
    site.pos = list(GRASP_SITE_POS)
    site.size = [0.008, 0, 0]
    site.group = GROUP_SITES
    # the menagerie's own light is replaced by this scene's lights
    for light in list(spec.lights):
        spec.delete(light)


def _limb_of(spec) -> dict[str, str]:
    """Body name -> limb (``LIMB_MASKS`` key) for every body of the robot; the rest is ``world``."""
    limb = {b.name: "body" for b in _descendants(spec.body(PELVIS_BODY))}
    for name in limb:
        if name.startswith(_LEG_BODIES_PREFIX):
            limb[name] = "legs"
    for side, root in _ARM_ROOTS.items():
        for b in _descendants(spec.body(root)):
            limb[b.name] = f"{side}_arm"
    return limb


def collision_masks(spec, robot: RobotConfig) -> None:
    """Apply ``robot.collisions``: with ``limbs``, give every colliding geom its limb's bitmask
    (``LIMB_MASKS``); geoms that collide with nothing stay that way. ``model`` changes nothing."""
    if robot.collisions == "model":
        return
    limb = _limb_of(spec)
    for body in spec.bodies:
        for g in body.geoms:
            if g.contype == 0 and g.conaffinity == 0:
                continue
            g.contype, g.conaffinity = LIMB_MASKS[limb.get(body.name, "world")]


def _assign_visual_groups(spec) -> None:
    """Put each robot visual geom in the culling group of its body."""
    right_arm = {b.name for b in _descendants(spec.body(_RIGHT_ARM_BODIES_ROOT))}
    for body in spec.bodies:
        for g in body.geoms:
            if g.contype != 0 or g.conaffinity != 0 or g.group != 2:
                continue
            if body.name in right_arm:
                g.group = GROUP_RIGHT_ARM
            elif body.name == PELVIS_BODY or body.name.startswith(_LEG_BODIES_PREFIX):
                g.group = GROUP_LEGS
            else:
                g.group = GROUP_BODY


def _decimate_visuals(spec, sim: SimConfig) -> None:
    """Give every visual mesh geom a decimated copy of its mesh; collision geoms keep the original."""
    import mujoco

    cache = cache_dir(sim.cache_dir)
    by_name = {m.name: m for m in spec.meshes}
    made: dict[str, str] = {}
    for body in spec.bodies:
        for g in body.geoms:
            if g.type != mujoco.mjtGeom.mjGEOM_MESH or g.contype != 0 or g.conaffinity != 0:
                continue
            src = by_name[g.meshname]
            if src.name not in made:
                verts, faces = decimated_mesh(
                    mesh_path(spec, src),
                    sim.decimate_ratio,
                    sim.decimate_min_faces,
                    sim.weld_tolerance,
                    cache,
                )
                lo = spec.add_mesh()
                lo.name = f"{src.name}_lo"
                lo.uservert = verts.reshape(-1).tolist()
                lo.userface = faces.reshape(-1).tolist()
                lo.scale = list(src.scale)
                lo.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
                made[src.name] = lo.name
            g.meshname = made[src.name]


def _add_world(spec, sim: SimConfig) -> None:
    import mujoco

    fast = sim.render_quality == "fast"
    wb = spec.worldbody
    # floor: finite in fast mode (an infinite plane is drawn as a large grid of quads)
    floor_mat = spec.add_material()
    floor_mat.name = "floor_mat"
    if fast:
        floor_mat.rgba = [0.35, 0.37, 0.40, 1.0]
    else:
        tex = spec.add_texture()
        tex.name = "floor_tex"
        tex.type = mujoco.mjtTexture.mjTEXTURE_2D
        tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_CHECKER
        tex.mark = mujoco.mjtMark.mjMARK_EDGE
        tex.rgb1 = [0.2, 0.3, 0.4]
        tex.rgb2 = [0.1, 0.2, 0.3]
        tex.markrgb = [0.8, 0.8, 0.8]
        tex.width = 300
        tex.height = 300
        floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor_tex"
        floor_mat.texuniform = True
        floor_mat.texrepeat = [5, 5]
        floor_mat.reflectance = 0.2
        sky = spec.add_texture()
        sky.name = "skybox"
        sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
        sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
        sky.rgb1 = [0.3, 0.5, 0.7]
        sky.rgb2 = [0.0, 0.0, 0.0]
        sky.width = 512
        sky.height = 3072
    floor = wb.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [3.0, 3.0, 1.0] if fast else [0.0, 0.0, 0.05]  # fast: finite, coarse render grid
    floor.material = "floor_mat"
    floor.group = GROUP_WORLD

    table = wb.add_body()
    table.name = obj.TABLE_BODY
    cx = obj.TABLE_FRONT_X + obj.TABLE_DEPTH / 2
    table.pos = [cx, obj.TABLE_CENTER_Y, obj.TABLE_TOP_Z - obj.TABLE_THICKNESS / 2]
    top = table.add_geom()
    top.name = obj.TABLE_GEOM
    top.type = mujoco.mjtGeom.mjGEOM_BOX
    top.size = [obj.TABLE_DEPTH / 2, obj.TABLE_WIDTH / 2, obj.TABLE_THICKNESS / 2]
    top.rgba = [0.55, 0.40, 0.26, 1.0]
    top.friction = list(obj.FRICTION)
    top.condim = obj.CONDIM
    top.group = GROUP_WORLD
    leg_h = obj.TABLE_TOP_Z - obj.TABLE_THICKNESS
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        leg = table.add_geom()
        leg.name = f"table_leg_{i}"
        leg.type = mujoco.mjtGeom.mjGEOM_BOX
        leg.size = [0.025, 0.025, leg_h / 2]
        leg.pos = [
            sx * (obj.TABLE_DEPTH / 2 - 0.04),
            sy * (obj.TABLE_WIDTH / 2 - 0.04),
            -obj.TABLE_THICKNESS / 2 - leg_h / 2,
        ]
        leg.rgba = [0.45, 0.32, 0.2, 1.0]
        leg.contype = 0
        leg.conaffinity = 0
        leg.group = GROUP_WORLD

    for spec_o in obj.OBJECTS:
        b = wb.add_body()
        b.name = spec_o.name
        b.pos = [spec_o.nominal_xy[0], spec_o.nominal_xy[1], spec_o.rest_z]
        j = b.add_freejoint()
        j.name = spec_o.joint_name
        g = b.add_geom()
        g.name = spec_o.geom_name
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER if spec_o.shape == "cylinder" else mujoco.mjtGeom.mjGEOM_BOX
        g.size = list(spec_o.size) + [0.0] * (3 - len(spec_o.size))
        g.mass = spec_o.mass
        g.friction = list(obj.FRICTION)
        g.condim = obj.CONDIM
        g.rgba = list(spec_o.rgb) + [1.0]
        g.group = GROUP_WORLD

    key = wb.add_light()
    key.name = KEY_LIGHT
    key.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    key.pos = [0.4, 0.0, 3.0]
    key.dir = [0.0, 0.0, -1.0]
    key.diffuse = [0.7, 0.7, 0.7]
    key.ambient = [0.0, 0.0, 0.0]
    key.specular = [0.2, 0.2, 0.2]
    key.castshadow = not fast


def _add_cameras(spec, sim: SimConfig) -> None:
    head = spec.body(HEAD_CAMERA_BODY).add_camera()
    head.name = HEAD_CAMERA
    head.pos = list(HEAD_CAMERA_POS)
    head.quat = look_at_quat(HEAD_CAMERA_POS, HEAD_CAMERA_TARGET).tolist()
    head.fovy = sim.head_fovy
    wrist = spec.body(WRIST_CAMERA_BODY).add_camera()
    wrist.name = WRIST_CAMERA
    wrist.pos = list(WRIST_CAMERA_POS)
    wrist.quat = look_at_quat(WRIST_CAMERA_POS, WRIST_CAMERA_TARGET, WRIST_CAMERA_UP).tolist()
    wrist.fovy = sim.wrist_fovy


def _visual_settings(spec, sim: SimConfig) -> None:
    fast = sim.render_quality == "fast"
    vis = spec.visual
    vis.global_.offwidth = max(int(sim.image_size), 64)
    vis.global_.offheight = max(int(sim.image_size), 64)
    # the headlight (at the rendering camera) is the fill light; the key light is randomized per episode
    vis.headlight.ambient = [0.1, 0.1, 0.1]
    vis.headlight.diffuse = [0.35, 0.35, 0.35]
    vis.headlight.specular = [0.0, 0.0, 0.0]
    if fast:
        vis.quality.shadowsize = 0
        vis.quality.offsamples = 0
        vis.rgba.haze = [0.0, 0.0, 0.0, 1.0]
    else:
        vis.quality.shadowsize = 4096
        vis.quality.offsamples = 4
        vis.rgba.haze = [0.15, 0.25, 0.35, 1.0]


def build_spec(sim: SimConfig, robot: RobotConfig):
    """The full scene as an ``MjSpec`` (not compiled)."""
    spec = load_g1_spec()
    spec.modelname = f"g1_table_{robot.name}_{sim.render_quality}"
    spec.option.timestep = sim.timestep
    _edit_robot(spec, robot)
    _assign_visual_groups(spec)
    if sim.render_quality == "fast" and sim.decimate_ratio < 1.0:
        _decimate_visuals(spec, sim)
    _add_world(spec, sim)
    collision_masks(spec, robot)
    _add_cameras(spec, sim)
    _visual_settings(spec, sim)
    return spec


def visual_face_count(model) -> int:
    """Faces drawn for the robot's visual meshes (groups 1, 2, 4)."""
    n = 0
    for g in range(model.ngeom):
        if model.geom_dataid[g] >= 0 and model.geom_type[g] == 7 and model.geom_group[g] in (1, 2, 4):
            n += int(model.mesh_facenum[model.geom_dataid[g]])
    return n


def build_model(sim: SimConfig, robot: RobotConfig):
    """Compile the scene: returns (``mujoco.MjModel``, :class:`SceneInfo`)."""
    spec = build_spec(sim, robot)
    model = spec.compile()
    info = SceneInfo(
        fixed_base=robot.fixed_base, render_quality=sim.render_quality, visual_faces=visual_face_count(model)
    )
    return model, info
