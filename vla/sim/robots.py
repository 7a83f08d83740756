"""The G1's joint groups, body and site names, and the robot variants (``g1_fixed``; later ``g1_standing``).

The 31-D action/state order is the G1 model's actuators 12..42 in model order (``UPPER_BODY_JOINTS``).
Joint values are radians. Index arrays into ``qpos``/``qvel``/``ctrl`` depend on whether the pelvis free
joint exists (it shifts qpos by 7 and qvel by 6), so they are computed from the compiled model
(:func:`joint_index`) rather than hard-coded.

:class:`RobotRig` is the piece between a 31-D upper-body command and the 43 actuators: with
``balance: none`` the legs hold ``leg_posture`` and the upper body gets the command. A free-pelvis
balance layer (issue 8) plugs in here by overriding :meth:`RobotRig.command`; the environment does not
change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vla.errors import ConfigError
from vla.sim.config import RobotConfig, group_names, load_group

LEG_JOINTS: tuple[str, ...] = tuple(
    f"{side}_{j}_joint"
    for side in ("left", "right")
    for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
)
"""The 12 leg joints in model (actuator) order."""

WAIST_JOINTS: tuple[str, ...] = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
_ARM = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_roll", "wrist_pitch", "wrist_yaw")
LEFT_ARM_JOINTS: tuple[str, ...] = tuple(f"left_{j}_joint" for j in _ARM)
RIGHT_ARM_JOINTS: tuple[str, ...] = tuple(f"right_{j}_joint" for j in _ARM)
# The menagerie model orders the left hand's fingers middle-before-index and the right hand's
# index-before-middle; the action order follows the model.
LEFT_HAND_JOINTS: tuple[str, ...] = tuple(
    f"left_hand_{j}_joint"
    for j in ("thumb_0", "thumb_1", "thumb_2", "middle_0", "middle_1", "index_0", "index_1")
)
RIGHT_HAND_JOINTS: tuple[str, ...] = tuple(
    f"right_hand_{j}_joint"
    for j in ("thumb_0", "thumb_1", "thumb_2", "index_0", "index_1", "middle_0", "middle_1")
)

UPPER_BODY_JOINTS: tuple[str, ...] = (
    WAIST_JOINTS + LEFT_ARM_JOINTS + LEFT_HAND_JOINTS + RIGHT_ARM_JOINTS + RIGHT_HAND_JOINTS
)
"""The 31 action/state joints (waist 3, left arm 7, left hand 7, right arm 7, right hand 7)."""
assert len(UPPER_BODY_JOINTS) == 31

UPPER_BODY_ACTUATORS: np.ndarray = np.arange(12, 43)
"""Actuator indices of the 31 upper-body joints (the same with and without the free joint)."""
LEG_ACTUATORS: np.ndarray = np.arange(0, 12)

# Slices of the 31-D vector.
WAIST_SLICE = slice(0, 3)
LEFT_ARM_SLICE = slice(3, 10)
LEFT_HAND_SLICE = slice(10, 17)
RIGHT_ARM_SLICE = slice(17, 24)
RIGHT_HAND_SLICE = slice(24, 31)

RIGHT_HAND_ROOT_BODY = "right_wrist_yaw_link"
"""The right hand's root body (palm geometry lives on it); it and its descendants count as "the hand"."""
RIGHT_FOREARM_BODIES: tuple[str, ...] = (
    "right_elbow_link",
    "right_wrist_roll_link",
    "right_wrist_pitch_link",
)
RIGHT_PALM_SITE = "right_palm"
"""Menagerie site 0.1 m along the right hand's x axis (frame ``right_wrist_yaw_link``)."""
GRASP_SITE = "right_grasp"
"""Added site at (0.13, 0.045, 0) in ``right_wrist_yaw_link`` (FACTS: the grasp point between the fingers)."""
GRASP_SITE_POS = (0.13, 0.045, 0.0)
TORSO_BODY = "torso_link"
PELVIS_BODY = "pelvis"
FREE_JOINT = "floating_base_joint"
HEAD_CAMERA = "head"
WRIST_CAMERA = "wrist"

# A relaxed posture: arms down and slightly out (clear of the thighs), elbows bent, hands open. The
# right hand's grasp site is then at about (0.18, -0.26, 0.68): below the table top, behind its edge.
DEFAULT_HOME_POSTURE: tuple[float, ...] = (
    (0.0, 0.0, 0.0)
    + (0.2, 0.4, 0.0, 0.6, 0.0, 0.0, 0.0)  # left arm
    + (0.0,) * 7  # left hand
    + (0.2, -0.4, 0.0, 0.6, 0.0, 0.0, 0.0)  # right arm
    + (0.0,) * 7  # right hand
)


@dataclass(frozen=True)
class JointIndex:
    """Index arrays of a joint group in one compiled model: ``qpos``, ``dof`` (qvel) and ``actuator``
    (ctrl) indices, each in the group's order, plus joint ids and their [lo, hi] ranges (rad)."""

    names: tuple[str, ...]
    joint: np.ndarray
    qpos: np.ndarray
    dof: np.ndarray
    actuator: np.ndarray
    range: np.ndarray  # (n, 2)


def subtree_mask(model, roots) -> np.ndarray:
    """(nbody,) bool: True for the bodies named in ``roots`` and all their descendants."""
    ids = {model.body(n).id for n in roots}
    mask = np.zeros(model.nbody, dtype=bool)
    for b in range(model.nbody):
        p = b
        while p > 0 and p not in ids:
            p = int(model.body_parentid[p])
        mask[b] = p in ids
    return mask


def joint_index(model, names: tuple[str, ...] = UPPER_BODY_JOINTS) -> JointIndex:
    """Index arrays for ``names`` (1-DOF joints, each with a position actuator of the same name)."""
    import mujoco

    jids, qpos, dofs, acts = [], [], [], []
    for n in names:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)
        a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
        if j < 0 or a < 0:
            raise ValueError(f"model has no joint/actuator named {n!r}")
        jids.append(j)
        qpos.append(model.jnt_qposadr[j])
        dofs.append(model.jnt_dofadr[j])
        acts.append(a)
    jids = np.asarray(jids)
    return JointIndex(
        names=tuple(names),
        joint=jids,
        qpos=np.asarray(qpos),
        dof=np.asarray(dofs),
        actuator=np.asarray(acts),
        range=model.jnt_range[jids].copy(),
    )


def robot_names() -> list[str]:
    """Robot variants available as ``configs/robot/<name>.yaml``."""
    return group_names("robot")


def load_robot(name: str) -> RobotConfig:
    """``configs/robot/<name>.yaml`` as a RobotConfig (unknown name: ConfigError listing the valid ones)."""
    return load_group("robot", name, RobotConfig)


def home_posture(cfg: RobotConfig) -> np.ndarray:
    """The 31 upper-body joint positions at reset (rad)."""
    return np.asarray(cfg.home_posture or DEFAULT_HOME_POSTURE, dtype=np.float64)


class RobotRig:
    """Turns a 31-D upper-body joint target into all actuator targets, resets the robot's joints and
    tells whether it fell.

    ``balance: none``: legs hold ``cfg.leg_posture``; the upper body gets the (clipped) command. The
    expert and the policies only ever send 31-D upper-body targets, so a balance layer for the free
    pelvis replaces :meth:`command` (and may use :meth:`reset` to capture foot poses) without any
    change elsewhere.
    """

    def __init__(self, cfg: RobotConfig, model) -> None:
        import mujoco

        self.cfg = cfg
        self.model = model
        self.upper = joint_index(model, UPPER_BODY_JOINTS)
        self.legs = joint_index(model, LEG_JOINTS)
        self.ctrl_low = model.actuator_ctrlrange[self.upper.actuator, 0].copy()
        self.ctrl_high = model.actuator_ctrlrange[self.upper.actuator, 1].copy()
        self.home = np.clip(home_posture(cfg), self.upper.range[:, 0], self.upper.range[:, 1])
        self.leg_posture = np.clip(np.asarray(cfg.leg_posture), self.legs.range[:, 0], self.legs.range[:, 1])
        self.free_qpos = -1
        self.pelvis_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, PELVIS_BODY)
        if not cfg.fixed_base:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, FREE_JOINT)
            if j < 0:
                raise ConfigError(f"robot {cfg.name}: fixed_base false needs the free joint {FREE_JOINT!r}")
            self.free_qpos = int(model.jnt_qposadr[j])
            self.free_dof = int(model.jnt_dofadr[j])

    @property
    def joint_bounds(self) -> dict[str, tuple[float, float]]:
        """Joint bounds (rad) the rig imposes on the commanded upper body beyond the model's ranges
        (none here; the standing G1's balance layer bounds the waist). The expert plans within them."""
        return {}

    @property
    def velocity_bounds(self) -> dict[str, float]:
        """Joint speed bounds (rad/s) the expert plans within (none here; see the balance layer)."""
        return {}

    def clip(self, action: np.ndarray) -> np.ndarray:
        """The 31-D target clipped to the actuators' control ranges (= joint limits, rad)."""
        return np.clip(action, self.ctrl_low, self.ctrl_high)

    def reset(self, data) -> None:
        """Put the robot's joints at the home posture, at rest, with matching actuator targets."""
        data.qpos[self.upper.qpos] = self.home
        data.qpos[self.legs.qpos] = self.leg_posture
        if self.free_qpos >= 0:
            data.qpos[self.free_qpos : self.free_qpos + 7] = (0.0, 0.0, self.cfg.pelvis_height, 1, 0, 0, 0)
            data.qvel[self.free_dof : self.free_dof + 6] = 0.0
        data.qvel[self.upper.dof] = 0.0
        data.qvel[self.legs.dof] = 0.0
        data.ctrl[self.upper.actuator] = self.home
        data.ctrl[self.legs.actuator] = self.leg_posture

    def command(self, data, upper_target: np.ndarray) -> None:
        """Write actuator targets for one control step: ``upper_target`` (31, rad, already clipped)."""
        data.ctrl[self.upper.actuator] = upper_target
        data.ctrl[self.legs.actuator] = self.leg_posture

    def episode_stats(self) -> dict:
        """What the rig adds to the env's episode statistics since the last reset (none here)."""
        return {}

    def fallen(self, data) -> bool:
        """A free pelvis below ``fall_height`` or tilted more than ``fall_tilt_deg`` (always False when
        fixed)."""
        if self.free_qpos < 0:
            return False
        z = data.xpos[self.pelvis_body, 2]
        up_z = data.xmat[self.pelvis_body, 8]  # world z of the pelvis z axis
        return bool(z < self.cfg.fall_height or up_z < np.cos(np.deg2rad(self.cfg.fall_tilt_deg)))
