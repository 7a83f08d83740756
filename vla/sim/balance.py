"""The whole-body balance layer for the free pelvis (``robot.balance: wholebody``).

:class:`WholeBodyBalance` is a :class:`vla.sim.robots.RobotRig` whose :meth:`~WholeBodyBalance.command`
turns the 31 commanded upper-body targets into targets for all 43 actuators by solving a mink
differential-IK QP (:class:`vla.expert.ik.DifferentialIK`) once per control step on the simulator's own
model, with the pelvis free joint, the 12 leg joints and the 3 waist joints active:

- both feet (``left_foot`` / ``right_foot`` sites) held at their pose at the episode's reset
  (FrameTasks, cost ``FOOT_COST`` for position and orientation);
- the centre of mass over the support polygon (ComTask, cost ``[10, 10, 0]``: x and y only); the
  polygon is the bounding box of the feet's contact spheres at the start. In x (fore-aft, where the
  feet give little room) the CoM is held at the polygon's centre, reached by a linear ramp over
  ``SHIFT_SECONDS`` from the measured start CoM (the standing G1's CoM starts ~3 cm behind it). In y
  (between the feet) it may stay where the commanded upper body puts it within ``COM_Y_BAND`` of the
  centre line: pinning it to the centre made the layer shift the pelvis left as the torso leaned right,
  and the hand then fell 1-2 cm short of a box in the far-right corner;
- the pelvis orientation held at its start orientation (FrameTask, orientation only);
- the waist tracking its commanded yaw/roll/pitch (PostureTask) with roll and pitch bounded to
  ``+-WAIST_ROLL_BOUND`` / ``+-WAIST_PITCH_BOUND`` rad (ConfigurationLimit; the expert plans within the
  same bounds, :attr:`WholeBodyBalance.joint_bounds`); the waist moved no faster than
  ``robot.waist_max_velocity`` (VelocityLimit; the expert plans within the same speeds,
  :attr:`WholeBodyBalance.velocity_bounds`, so a policy that commands a faster swing is slowed here);
  the legs regularized toward ``robot.leg_posture``.

The two arms and hands are not corrected: their commanded targets go to the actuators as they are, and
are written into the IK state before each solve so that the CoM the QP balances is the one of the
commanded arm posture. The IK state is a kinematic reference: it starts from the reset ``qpos`` of each
episode and then integrates its own solution (the leg targets that keep the
reference CoM centred, as in the FACTS "Standing" recipe, where re-seeding the base pose from the
measurement made no difference; a target re-seeded from the measured legs would only ask for a small
correction of their sag each tick, which the position actuators cannot hold against gravity).
The measured state of everything the QP does not move (the objects' free joints) is copied in each tick.

The measured state enters through an ankle strategy (``robot.ankle_feedback: [kp, kd]``, off at
``[0, 0]``): the pelvis's measured pitch relative to its reset orientation (rad) and its body-frame rate
(rad/s) add ``kp * pitch + kd * rate``, clipped to ``+-ANKLE_FEEDBACK_LIMIT``, to both ankle pitch
targets, so that a robot tipping fore or aft about its ankles (the legs are stiff position servos and the
reference does not see the tip) is turned back over its feet. Roll is left alone: with the feet apart a
sideways tip lifts one foot's edge, which rolling both ankles does not undo (measured: the same feedback
on roll made the robot fall from a sideways push of 80 N for 0.3 s that it stands through without it).
It is off by default: it lowers the expert's falls under action noise, but a held sideways lean that
tips the robot backward falls sooner with it (``configs/robot/g1_standing.yaml`` has the measurements).

The arm yield (``robot.arm_yield_margin``, m; off at 0) keeps the hands from pushing the robot over. The
reference cannot see a hand pressing on an object or the table: the legs hold their pose and the whole
robot tips about its heels once the push's moment exceeds its weight's (a policy's wrist pressing 40-50 N
on a knocked-over bottle for a second did that). Each tick the layer measures the centre of pressure of
the feet (:meth:`WholeBodyBalance.contacts`). While it lies within the margin of the support
polygon's edge, each arm (its 7 joints and its hand's 7) that touches anything but the robot loses its
share of the command: its targets become the measured joints plus the gravity hold (``qfrc_bias / kp``)
plus ``share * (commanded - that)``, where ``share`` falls from 1 to 0 over ``YIELD_SECONDS`` and rises
back over ``RECOVER_SECONDS`` once the centre of pressure is more than ``1.5 * margin`` inside or the arm
touches nothing. A yielded arm presses with its damping only (the fingers too: a thumb pressing a fallen
bottle pushed 40 N), and an arm that touches nothing tracks its command as before. Shifting the CoM
target against the measured contact moment instead was tried and made things worse: a hand resting on
the table pressed harder as the robot leaned forward to balance it, and the robot fell onto the table
within 3 s (the policy's seeds 100002 and 100007).

Units: metres, radians, seconds; targets in the world frame.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from vla.errors import ConfigError
from vla.sim.config import RobotConfig
from vla.sim.robots import (
    FREE_JOINT,
    LEFT_ARM_SLICE,
    LEFT_HAND_SLICE,
    LEG_JOINTS,
    PELVIS_BODY,
    RIGHT_ARM_SLICE,
    RIGHT_HAND_SLICE,
    WAIST_JOINTS,
    WAIST_SLICE,
    RobotRig,
    joint_index,
    subtree_mask,
)

FOOT_SITES = ("left_foot", "right_foot")
FOOT_BODIES = ("left_ankle_roll_link", "right_ankle_roll_link")
FOOT_COST = 100.0
"""FrameTask cost of each foot (position per metre and orientation per radian)."""
COM_COST = (10.0, 10.0, 0.0)
"""ComTask cost per world axis (z free: the feet and pelvis tasks fix the height)."""
PELVIS_ORIENTATION_COST = 5.0
LEG_POSTURE_COST = 1e-2
WAIST_POSTURE_COST = 1.0
"""Waist tracking weight (per radian): the commanded waist is followed unless balance needs it."""
WAIST_ROLL_BOUND = 0.3
"""|waist roll| <= this (rad) in the balance QP. Wider than FACTS' 0.1 (with 0.1 the expert's box grasps
missed by 6 cm: at the fixed pelvis it rolls the waist 0.46 rad); the ComTask shifts the pelvis to keep
the lean balanced (10 episodes/task: 43/50 at 0.3, 42/50 at 0.2, 0 falls either way). FACTS: a waist
free to +-0.52 leaned the torso 28-31 deg."""
WAIST_PITCH_BOUND = 0.3
"""|waist pitch| <= this (rad), wider than FACTS' 0.1 for the same reason."""
COM_Y_BAND = 0.03
"""How far (m) the CoM may move sideways (world y) off the support polygon's centre line with the
commanded upper body (:meth:`WholeBodyBalance.com_lean`) before the layer shifts the pelvis against it;
0 pins the CoM to the centre in y as well."""
SHIFT_SECONDS = 1.0
"""Seconds over which the CoM target ramps from the start CoM to the support-polygon centre."""
ITERATIONS = 1
"""QP solves per control step."""
ANKLE_PITCH = [LEG_JOINTS.index("left_ankle_pitch_joint"), LEG_JOINTS.index("right_ankle_pitch_joint")]
"""Positions of the ankle pitch joints in ``LEG_JOINTS`` (the leg actuators' order)."""
ANKLE_FEEDBACK_LIMIT = 0.1
"""|ankle pitch offset| (rad) the ankle strategy may add to the reference."""
YIELD_SECONDS = 0.1
"""Seconds over which an arm's share of the command falls from 1 to 0 while the centre of pressure is
within ``robot.arm_yield_margin`` of the support polygon's edge."""
RECOVER_SECONDS = 0.5
"""Seconds over which it rises back from 0 to 1 once the centre of pressure is well inside again."""
ARM_ROOTS = ("left_shoulder_pitch_link", "right_shoulder_pitch_link")
"""The first body of each arm: an arm's contacts are those of the bodies below it (hand included)."""


class WholeBodyBalance(RobotRig):
    """Balance layer for a free-pelvis G1 (see the module docstring).

    ``control_dt`` (s): the control step the QP integrates over. Counters: :attr:`solve_seconds`
    (wall time in the QP since construction), :attr:`ticks` (control steps solved), :attr:`infeasible`
    (QP solves without a solution: the reference held still). Set at each reset: :attr:`support_box`
    (world x min, x max, y min, y max of the feet's contact spheres, m), :attr:`support_centre` and
    :attr:`com_start` (world, m); the arm yield's :attr:`arm_share` (left, right: the share of each
    arm's command it passes, 1 = all) and :attr:`yield_ticks` (control steps with an arm yielding).
    """

    def __init__(self, cfg: RobotConfig, model, control_dt: float) -> None:
        super().__init__(cfg, model)
        if cfg.fixed_base:
            raise ConfigError(f"robot {cfg.name}: balance wholebody needs fixed_base: false")
        self.control_dt = float(control_dt)
        self.waist = joint_index(model, WAIST_JOINTS)
        self.feet = [
            mink.FrameTask(s, "site", position_cost=FOOT_COST, orientation_cost=FOOT_COST) for s in FOOT_SITES
        ]
        self.pelvis_task = mink.FrameTask(
            PELVIS_BODY, "body", position_cost=0.0, orientation_cost=PELVIS_ORIENTATION_COST
        )
        self.com_task = mink.ComTask(cost=np.asarray(COM_COST))
        posture_cost = np.zeros(model.nv)
        posture_cost[self.legs.dof] = LEG_POSTURE_COST
        posture_cost[self.waist.dof] = WAIST_POSTURE_COST
        self.posture_task = mink.PostureTask(model, cost=posture_cost)
        self.limit = mink.ConfigurationLimit(model, gain=0.95)
        for name, (lo, hi) in self.joint_bounds.items():
            a = int(model.jnt_qposadr[model.joint(name).id])
            self.limit.lower[a] = max(self.limit.lower[a], lo)
            self.limit.upper[a] = min(self.limit.upper[a], hi)
        limits: list[mink.Limit] = [self.limit]
        if self.velocity_bounds:
            limits.append(mink.VelocityLimit(model, self.velocity_bounds))
        from vla.expert.ik import DifferentialIK  # lazy: vla.expert imports vla.sim

        self.ik = DifferentialIK(
            model,
            (FREE_JOINT, *LEG_JOINTS, *WAIST_JOINTS),
            tasks=[*self.feet, self.pelvis_task, self.com_task, self.posture_task],
            limits=limits,
            iterations=ITERATIONS,
        )
        robot_dofs = np.concatenate(
            [np.arange(self.free_qpos, self.free_qpos + 7), self.legs.qpos, self.upper.qpos]
        )
        self._robot_qpos = np.sort(robot_dofs)
        self._other_qpos = np.setdiff1d(np.arange(model.nq), self._robot_qpos)
        self.foot_geoms = [
            g
            for g in range(model.ngeom)
            if model.body(int(model.geom_bodyid[g])).name in FOOT_BODIES
            and (model.geom_contype[g] or model.geom_conaffinity[g])
        ]
        self._q: np.ndarray | None = None
        self._rest = np.zeros(model.nq)
        self._t = 0.0
        self.com_start = np.zeros(3)
        self.support_centre = np.zeros(3)
        self.support_box = np.zeros(4)
        self._pelvis_quat0 = np.array([1.0, 0.0, 0.0, 0.0])
        self.ankle_kp, self.ankle_kd = cfg.ankle_feedback
        self.yield_margin = cfg.arm_yield_margin
        self._setup_contacts(model)
        self.arm_share = np.ones(2)
        self.yield_ticks = 0

    @property
    def joint_bounds(self) -> dict[str, tuple[float, float]]:
        """Joint bounds (rad) the layer imposes on the commanded upper body; the expert plans within them."""
        return {
            "waist_roll_joint": (-WAIST_ROLL_BOUND, WAIST_ROLL_BOUND),
            "waist_pitch_joint": (-WAIST_PITCH_BOUND, WAIST_PITCH_BOUND),
        }

    @property
    def velocity_bounds(self) -> dict[str, float]:
        """Joint speed bounds (rad/s, ``robot.waist_max_velocity``) on the waist: the layer's QP holds them
        and the expert plans within them."""
        return dict(zip(WAIST_JOINTS, self.cfg.waist_max_velocity, strict=False))

    @property
    def solve_seconds(self) -> float:
        return self.ik.solve_seconds

    @property
    def ticks(self) -> int:
        return self.ik.solve_count

    @property
    def infeasible(self) -> int:
        return self.ik.infeasible_count

    def reset(self, data) -> None:
        """The base reset, then the feet, pelvis and CoM targets and the support polygon from the reset
        joint state (kinematics of the IK's own data: the robot's pose depends on its ``qpos`` only)."""
        super().reset(data)
        self._t = 0.0
        cfg = self.ik.configuration
        q = data.qpos.copy()
        cfg.update(q=q)
        for task in (*self.feet, self.pelvis_task):
            task.set_target_from_configuration(cfg)
        self.com_start = cfg.data.subtree_com[self.pelvis_body].copy()
        pts = cfg.data.geom_xpos[self.foot_geoms, :2]
        self.support_box = np.array([pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max()])
        lo_x, hi_x, lo_y, hi_y = self.support_box
        self.support_centre = np.array([0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y), self.com_start[2]])
        self.com_task.set_target(self.com_start)
        self._rest = q.copy()
        self._pelvis_quat0 = q[self.free_qpos + 3 : self.free_qpos + 7].copy()
        self.arm_share = np.ones(2)
        self.yield_ticks = 0
        posture = q.copy()
        posture[self.legs.qpos] = self.leg_posture
        self.posture_task.set_target(posture)
        self._q = q

    def com_target(self, t: float) -> np.ndarray:
        """The CoM target (world, m) at episode time ``t`` (s): the ramp from the start CoM to the centre."""
        s = min(max(t / SHIFT_SECONDS, 0.0), 1.0) if SHIFT_SECONDS > 0 else 1.0
        return (1.0 - s) * self.com_start + s * self.support_centre

    def com_lean(self, upper_target: np.ndarray) -> np.ndarray:
        """How far (world, m) the CoM target sits off the centre for the commanded upper body: the
        sideways (y) shift of the CoM that the 31 commanded targets (rad) would cause with the pelvis and
        legs at their reset pose, clipped to +-``COM_Y_BAND``; x and z 0."""
        out = np.zeros(3)
        if COM_Y_BAND <= 0:
            return out
        lean = self._rest.copy()
        lean[self.upper.qpos] = upper_target
        cfg = self.ik.configuration  # its state is re-seeded by the next solve
        cfg.update(q=lean)
        shift = float(cfg.data.subtree_com[self.pelvis_body][1] - self.com_start[1])
        out[1] = np.clip(shift, -COM_Y_BAND, COM_Y_BAND)
        return out

    def command(self, data, upper_target: np.ndarray) -> None:
        """Solve one balance QP for the commanded 31 upper-body targets (rad, clipped) and write all 43
        actuator targets: legs and waist from the QP, arms and hands as commanded."""
        if self._q is None:
            raise RuntimeError("WholeBodyBalance.reset(data) must run before command()")
        q = self._q
        q[self._other_qpos] = data.qpos[self._other_qpos]
        upper = np.asarray(upper_target, dtype=np.float64)
        waist_q = self.waist.qpos
        arms = self.upper.qpos[WAIST_SLICE.stop :]
        q[arms] = upper[WAIST_SLICE.stop :]
        posture = self.posture_task.target_q
        posture[waist_q] = upper[WAIST_SLICE]
        posture[arms] = upper[WAIST_SLICE.stop :]
        self.posture_task.set_target(posture)
        self._t += self.control_dt
        self.com_task.set_target(self.com_target(self._t) + self.com_lean(upper))
        self._q = q = self.ik.solve(q, self.control_dt)
        out = upper.copy()
        out[WAIST_SLICE] = q[waist_q]
        if self.yield_margin > 0:
            self._yield_arms(data, out)
        data.ctrl[self.upper.actuator] = np.clip(out, self.ctrl_low, self.ctrl_high)
        legs = q[self.legs.qpos]
        if self.ankle_kp or self.ankle_kd:
            tilt, rate = self.pelvis_tilt(data)
            legs = legs.copy()
            offset = self.ankle_kp * tilt[1] + self.ankle_kd * rate[1]
            legs[ANKLE_PITCH] += np.clip(offset, -ANKLE_FEEDBACK_LIMIT, ANKLE_FEEDBACK_LIMIT)
        data.ctrl[self.legs.actuator] = legs

    def episode_stats(self) -> dict:
        """With the arm yield on: ``arm_yield_steps``, the control steps since reset in which an arm
        yielded (its share of the command below 1)."""
        return {"arm_yield_steps": int(self.yield_ticks)} if self.yield_margin > 0 else {}

    def _setup_contacts(self, model) -> None:
        """Body masks for the contact checks: the robot's bodies, the feet, and each arm's."""
        self._robot_body = subtree_mask(model, [PELVIS_BODY])
        self._arm_of_body = np.full(model.nbody, -1)
        for arm, root in enumerate(ARM_ROOTS):
            self._arm_of_body[subtree_mask(model, [root])] = arm
        self._foot_body = np.zeros(model.nbody, dtype=bool)
        self._foot_body[[model.body(n).id for n in FOOT_BODIES]] = True
        self._arm_slots = [
            np.arange(LEFT_ARM_SLICE.start, LEFT_HAND_SLICE.stop),
            np.arange(RIGHT_ARM_SLICE.start, RIGHT_HAND_SLICE.stop),
        ]
        self._arm_kp = [model.actuator_gainprm[self.upper.actuator[s], 0].copy() for s in self._arm_slots]

    def contacts(self, data) -> tuple[np.ndarray, np.ndarray]:
        """The measured centre of pressure of the feet on the floor (world x, y, m; the support centre
        when they carry no load) and, per arm (left, right), whether it touches anything outside the
        robot (table, objects)."""
        model = self.model
        f6 = np.empty(6)
        fz, moment = 0.0, np.zeros(2)
        touching = np.zeros(2, dtype=bool)
        for i in range(data.ncon):
            c = data.contact[i]
            b1, b2 = int(model.geom_bodyid[c.geom1]), int(model.geom_bodyid[c.geom2])
            r1, r2 = self._robot_body[b1], self._robot_body[b2]
            if r1 == r2:
                continue  # inside the robot, or between two other bodies
            b = b1 if r1 else b2
            if self._foot_body[b]:
                mujoco.mj_contactForce(model, data, i, f6)
                z = abs(float(f6[0] * c.frame[2]))  # world z of the normal force
                fz += z
                moment += z * c.pos[:2]
            elif self._arm_of_body[b] >= 0:
                touching[self._arm_of_body[b]] = True
        cop = moment / fz if fz > 1e-6 else self.support_centre[:2].copy()
        return cop, touching

    def edge_distance(self, cop: np.ndarray) -> float:
        """How far (m) a point (world x, y) lies inside the support polygon (negative: outside)."""
        lo_x, hi_x, lo_y, hi_y = self.support_box
        return float(min(cop[0] - lo_x, hi_x - cop[0], cop[1] - lo_y, hi_y - cop[1]))

    def _yield_arms(self, data, out: np.ndarray) -> None:
        """The arm yield (module docstring): update each arm's share of its command from the measured
        centre of pressure and blend the targets in ``out`` (31, rad) toward the held measured arm."""
        cop, touching = self.contacts(data)
        inside = self.edge_distance(cop)
        dt = self.control_dt
        for arm in range(2):
            if inside < self.yield_margin and touching[arm]:
                self.arm_share[arm] = max(0.0, self.arm_share[arm] - dt / YIELD_SECONDS)
            elif inside > 1.5 * self.yield_margin or not touching[arm]:
                self.arm_share[arm] = min(1.0, self.arm_share[arm] + dt / RECOVER_SECONDS)
            share = self.arm_share[arm]
            if share >= 1.0:
                continue
            slots = self._arm_slots[arm]
            held = (
                data.qpos[self.upper.qpos[slots]] + data.qfrc_bias[self.upper.dof[slots]] / self._arm_kp[arm]
            )
            out[slots] = held + share * (out[slots] - held)
        if (self.arm_share < 1.0).any():
            self.yield_ticks += 1

    def pelvis_tilt(self, data) -> tuple[np.ndarray, np.ndarray]:
        """The measured pelvis rotation since reset as a rotation vector (rad; x roll, y pitch, z yaw, in
        the reset pelvis frame) and the pelvis angular velocity (rad/s, body frame, the free joint's)."""
        a = self.free_qpos + 3
        neg, rel, vec = np.empty(4), np.empty(4), np.empty(3)
        mujoco.mju_negQuat(neg, self._pelvis_quat0)
        mujoco.mju_mulQuat(rel, neg, data.qpos[a : a + 4])
        mujoco.mju_quat2Vel(vec, rel, 1.0)
        d = self.free_dof + 3
        return vec, data.qvel[d : d + 3].copy()

    def reference_com(self) -> np.ndarray:
        """The balance reference's CoM (world, m) after the last solve."""
        return self.ik.configuration.data.subtree_com[self.pelvis_body].copy()


def make_rig(cfg: RobotConfig, model, control_dt: float) -> RobotRig:
    """The rig for ``cfg.balance``: ``none`` -> :class:`RobotRig`, ``wholebody`` ->
    :class:`WholeBodyBalance` (``control_dt``: seconds per control step)."""
    if cfg.balance == "none":
        return RobotRig(cfg, model)
    if cfg.balance == "wholebody":
        return WholeBodyBalance(cfg, model, control_dt)
    raise ConfigError(f"robot.balance {cfg.balance!r} has no implementation")
