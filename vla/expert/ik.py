"""Whole-body differential inverse kinematics: a mink QP solved on the simulator's own MuJoCo model.

:class:`DifferentialIK` is the generic piece: a :class:`mink.Configuration` built from the very
``MjModel`` the simulator steps (its own ``MjData``, a copy of the state, re-seeded from the measured
``qpos`` every control tick), a list of mink tasks, a list of mink limits and a set of *active* joints.
Every other degree of freedom (legs, hands, objects' free joints) is frozen by solving the QP in the
active subspace only: the task Hessian, gradient and limit rows that mink assembles over all ``nv``
DOFs are restricted to the active columns (exact, since frozen DOFs move by zero) and rows that no
longer touch an active DOF are dropped. Tasks and limits are plain mink objects, so a balance layer
for the free pelvis (issue 8) composes feet, centre-of-mass and pelvis tasks with the same solver by
passing the free joint and the legs as active.

:class:`HandIK` is the expert's instance: a frame task on the right-hand grasp site, a posture
regularizer, joint position limits, joint velocity limits and collision avoidance between the table
and the right hand/forearm. Units: metres, radians, seconds; targets are in the world frame.
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Sequence
from dataclasses import dataclass

import daqp
import mink
import mujoco
import numpy as np
import qpsolvers

from vla.errors import ConfigError
from vla.sim.objects import OBJECTS, TABLE_GEOM
from vla.sim.robots import (
    GRASP_SITE,
    PELVIS_BODY,
    RIGHT_ARM_JOINTS,
    RIGHT_FOREARM_BODIES,
    RIGHT_HAND_ROOT_BODY,
    TORSO_BODY,
    UPPER_BODY_JOINTS,
    WAIST_JOINTS,
    joint_index,
    subtree_mask,
)

RIGHT_UPPER_ARM_BODY = "right_shoulder_yaw_link"
"""The right upper arm (shoulder-yaw link): its geom reaches from the shoulder to the elbow."""


def _check(cond: bool, msg: str) -> None:
    if not cond:
        raise ConfigError(msg)


@dataclass
class IKConfig:
    """Knobs of the expert's IK QP.

    position_cost / orientation_cost: weights of the grasp-site frame task (per metre / per radian);
    lm_damping: its Levenberg-Marquardt damping. posture_arm_cost / posture_waist_cost: posture
    regularizer weights (per radian) pulling the right arm and the waist toward the home posture (a
    stiff waist costs reach: FACTS saw 36-86 mm errors). damping: global QP damping. solver: a qpsolvers
    backend. iterations: QP solves per control tick (each integrates ``control_dt / iterations``).
    arm_max_velocity / waist_max_velocity: joint velocity limits (rad/s; mink VelocityLimit).
    limit_gain: ConfigurationLimit gain in (0, 1]. collision: enable table-vs-hand/forearm avoidance;
    collision_min_distance (m): distance kept between the table top and the forearm and wrist geoms
    (elbow, wrist roll and pitch links); palm_min_distance (m): the same for the palm geoms (the right
    wrist-yaw link; at the box's grasp height its lower edge is 3.5 mm above the table, so a centimetre
    margin would lift the grasp off the box). Finger geoms are excluded so they can close on an object
    resting on the table. collision_detection_distance (m):
    pairs closer than this are constrained; collision_gain: fraction of the remaining gap that may close
    per tick, in (0, 1]. obstacles: also keep the right hand (fingers included), wrist and forearm
    ``obstacle_min_distance`` (m) away from the objects that are not being grasped (set per episode
    with :meth:`HandIK.set_obstacles`). self_collision: keep the right upper arm, forearm and hand
    ``self_min_distance`` (m) away from the torso and pelvis (reaching left across the body pressed
    the elbow into the torso).
    """

    position_cost: float = 1.0
    orientation_cost: float = 0.5
    lm_damping: float = 1e-3
    posture_arm_cost: float = 1e-2
    posture_waist_cost: float = 0.02
    damping: float = 1e-12
    solver: str = "daqp"
    iterations: int = 2
    arm_max_velocity: float = 4.0
    waist_max_velocity: float = 2.0
    limit_gain: float = 0.95
    collision: bool = True
    collision_min_distance: float = 0.015
    palm_min_distance: float = 0.002
    collision_detection_distance: float = 0.05
    collision_gain: float = 0.5
    obstacles: bool = True
    obstacle_min_distance: float = 0.01
    self_collision: bool = True
    self_min_distance: float = 0.01

    def __post_init__(self) -> None:
        for name in ("position_cost", "orientation_cost", "posture_arm_cost", "posture_waist_cost"):
            _check(getattr(self, name) >= 0, f"expert.ik.{name} must be >= 0, got {getattr(self, name)}")
        _check(self.position_cost > 0, "expert.ik.position_cost must be > 0")
        _check(self.lm_damping >= 0 and self.damping >= 0, "expert.ik damping terms must be >= 0")
        _check(
            self.solver in qpsolvers.available_solvers,
            f"expert.ik.solver {self.solver!r} is not installed; available: {qpsolvers.available_solvers}",
        )
        _check(
            1 <= int(self.iterations) <= 20, f"expert.ik.iterations must be in 1..20, got {self.iterations}"
        )
        _check(
            self.arm_max_velocity > 0,
            f"expert.ik.arm_max_velocity must be > 0 rad/s, got {self.arm_max_velocity}",
        )
        _check(self.waist_max_velocity > 0, "expert.ik.waist_max_velocity must be > 0 rad/s")
        _check(0 < self.limit_gain <= 1, f"expert.ik.limit_gain must be in (0, 1], got {self.limit_gain}")
        _check(
            0 <= self.collision_min_distance < self.collision_detection_distance <= 0.3
            and 0 <= self.palm_min_distance < self.collision_detection_distance,
            "expert.ik: need 0 <= collision_min_distance, palm_min_distance < collision_detection_distance"
            " <= 0.3 m",
        )
        _check(
            0 <= self.self_min_distance < self.collision_detection_distance,
            "expert.ik.self_min_distance must be in [0, collision_detection_distance) m",
        )
        _check(
            0 <= self.obstacle_min_distance < self.collision_detection_distance,
            "expert.ik.obstacle_min_distance must be in [0, collision_detection_distance) m",
        )
        _check(
            0 < self.collision_gain <= 1,
            f"expert.ik.collision_gain must be in (0, 1], got {self.collision_gain}",
        )


class TableCollisionLimit(mink.CollisionAvoidanceLimit):
    """mink's collision avoidance with its bound in displacement units.

    mink writes the bound as ``gain * (d - d_min) / dt`` and applies it to the displacement ``dq``
    (``G dq <= h``), which lets a pair close far more than the gap within one step when ``dt`` < 1 s.
    Evaluating it at ``dt = 1`` gives ``normal . (J2 - J1) dq >= -gain * (d - d_min)``: each step may
    close at most ``gain`` of the gap beyond ``d_min`` (m), whatever the control rate.
    """

    def compute_qp_inequalities(self, configuration: mink.Configuration, dt: float) -> mink.Constraint:
        del dt
        return super().compute_qp_inequalities(configuration, 1.0)


class DifferentialIK:
    """A mink differential-IK QP over a subset of the model's DOFs.

    ``model``: the simulator's MjModel (not a copy of its description). ``active_joints``: names of the
    joints the QP may move (hinge, slide, ball or free). ``tasks`` / ``limits``: mink objects, evaluated
    on the full model and restricted to the active DOFs. The IK state lives in
    ``self.configuration.data`` (its own MjData): :meth:`solve` seeds it from a measured ``qpos`` each
    call, so it never drifts from the simulated robot.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        active_joints: Sequence[str],
        tasks: Sequence[mink.tasks.task.BaseTask] = (),
        limits: Sequence[mink.Limit] = (),
        *,
        solver: str = "daqp",
        damping: float = 1e-12,
        iterations: int = 2,
    ) -> None:
        self.model = model
        self.configuration = mink.Configuration(model)
        self.tasks: list = list(tasks)
        self.limits: list = list(limits)
        self.solver = solver
        self.damping = float(damping)
        self.iterations = int(iterations)
        dofs: list[int] = []
        for name in active_joints:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise ConfigError(f"IK: the model has no joint named {name!r}")
            width = {0: 6, 1: 3, 2: 1, 3: 1}[int(model.jnt_type[j])]
            start = int(model.jnt_dofadr[j])
            dofs.extend(range(start, start + width))
        self.active = np.asarray(sorted(set(dofs)), dtype=np.int64)
        self._velocity = np.zeros(model.nv)
        self._layouts: dict[int, tuple | None] = {}  # by id(limit)
        self.solve_seconds = 0.0
        self.solve_count = 0
        self.infeasible_count = 0

    def add_task(self, task) -> None:
        self.tasks.append(task)

    def add_limit(self, limit: mink.Limit) -> None:
        self.limits.append(limit)

    _CONSTANT_ROW_LIMITS = (mink.ConfigurationLimit, mink.VelocityLimit)

    def _row_layout(self, limit: mink.Limit, G_full: np.ndarray) -> tuple | None:
        """For limits whose rows are fixed single-DOF selections (joint position and velocity limits
        without ball joints), the (rows, active columns, coefficients) of their upper and lower bound
        rows, cached; None for limits with configuration-dependent rows (collision avoidance)."""
        layout = None
        ball = len(getattr(limit, "_ball_qposadr", ()))
        if isinstance(limit, self._CONSTANT_ROW_LIMITS) and not ball:
            G = G_full[:, self.active]
            nz = G != 0.0
            single = nz.sum(axis=1) == 1
            rows = np.nonzero(single)[0]
            cols = np.argmax(nz[rows], axis=1)
            g = G[rows, cols]
            up = g > 0
            layout = (rows[up], cols[up], g[up], rows[~up], cols[~up], g[~up])
        self._layouts[id(limit)] = layout
        return layout

    def _solve_qp(self, H, c, G, h, lb, ub) -> np.ndarray | None:
        """min 1/2 x'Hx + c'x s.t. Gx <= h, lb <= x <= ub; None when the solver finds no solution."""
        if self.solver != "daqp":
            return qpsolvers.solve_qp(H, c, G, h, lb=lb, ub=ub, solver=self.solver)
        n = len(c)
        m = 0 if G is None else len(h)
        bupper = np.empty(n + m)
        blower = np.full(n + m, -1e30)
        bupper[:n] = np.minimum(ub, 1e30)
        blower[:n] = np.maximum(lb, -1e30)
        if m:
            bupper[n:] = h
        A = G if m else np.zeros((0, n))
        x, _, exitflag, _ = daqp.solve(H, c, A, bupper, blower, np.zeros(n + m, dtype=ctypes.c_int))
        return x if exitflag > 0 else None

    def _step(self, dt: float, tick_rows: dict, moved: np.ndarray | None) -> np.ndarray:
        """One QP in the active subspace; returns the full-``nv`` velocity (rad/s, m/s; frozen DOFs 0).

        The objective is mink's (``sum_i |W_i dq - e_i|^2`` plus LM terms on the diagonal) with each
        task's weighted Jacobian restricted to the active columns before the product. Limit rows that
        touch a single active DOF (joint position and velocity limits) become simple bounds, evaluated
        every sub-step (cheaper for active-set solvers such as daqp). The other rows (collision
        avoidance) are linearized once per control tick, at the measured state, and kept in
        ``tick_rows``; later sub-steps enforce them on the whole tick's displacement,
        ``G (moved + dq) <= h``, where ``moved`` is the active displacement already taken this tick."""
        cfg = self.configuration
        a = self.active
        n = len(a)
        Ws, es = [], []
        mu = self.damping
        H_dense = None
        c = np.zeros(n)
        for task in self.tasks:
            r = task.compute_qp_residual(cfg)
            if r is None:
                Ht, ct = task.compute_qp_objective(cfg)
                Ht = Ht[np.ix_(a, a)]
                H_dense = Ht if H_dense is None else H_dense + Ht
                c += ct[a]
            else:
                W, e, m = r
                Ws.append(W[:, a])
                es.append(e)
                mu += m
        if Ws:
            W = np.vstack(Ws)
            H = W.T @ W
            c -= np.concatenate(es) @ W
        else:
            H = np.zeros((n, n))
        H.flat[:: n + 1] += mu
        if H_dense is not None:
            H += H_dense
        lb = np.full(n, -np.inf)
        ub = np.full(n, np.inf)
        G_rows, h_rows = [], []
        for limit in self.limits:
            key = id(limit)
            if moved is not None and key in tick_rows:  # linearized at the start of this tick
                G, h = tick_rows[key]
                if G is not None:
                    G_rows.append(G)
                    h_rows.append(h - G @ moved)
                continue
            con = limit.compute_qp_inequalities(cfg, dt)
            if con.inactive:
                tick_rows[key] = (None, None)
                continue
            h = con.h
            layout = self._layouts[key] if key in self._layouts else self._row_layout(limit, con.G)
            if layout is not None:  # constant single-DOF rows: bounds without touching G
                up_rows, up_cols, up_g, lo_rows, lo_cols, lo_g = layout
                ub[up_cols] = np.minimum(ub[up_cols], h[up_rows] / up_g)
                lb[lo_cols] = np.maximum(lb[lo_cols], h[lo_rows] / lo_g)
                continue
            G = con.G[:, a]
            keep = np.isfinite(h) & np.any(G != 0.0, axis=1)
            if keep.any():
                G, h = G[keep], h[keep]
                G_rows.append(G)
                h_rows.append(h)
                tick_rows[key] = (G, h)
            else:
                tick_rows[key] = (None, None)
        G = np.vstack(G_rows) if G_rows else None
        h = np.concatenate(h_rows) if h_rows else None
        lb = np.minimum(lb, ub)  # conflicting bounds (e.g. a joint pushed past its limit): stop there
        sol = self._solve_qp(H, c, G, h, lb, ub)
        v = self._velocity
        v[:] = 0.0
        if sol is not None:
            v[a] = sol / dt
        else:  # infeasible (e.g. a joint pushed past its range): hold still this step
            self.infeasible_count += 1
        return v

    def solve(self, qpos: np.ndarray, dt: float, count: bool = True) -> np.ndarray:
        """Seed the IK state from ``qpos`` (measured, full model vector), run ``iterations`` QP solves
        of ``dt / iterations`` seconds each, and return the resulting full ``qpos`` (a copy). The wall
        time always adds to ``solve_seconds``; ``count`` adds one to ``solve_count`` (control ticks)."""
        t0 = time.perf_counter()
        cfg = self.configuration
        cfg.update(q=qpos)
        sub_dt = dt / self.iterations
        tick_rows: dict = {}
        moved = np.zeros(len(self.active))
        for k in range(self.iterations):
            v = self._step(sub_dt, tick_rows, moved if k else None)
            moved += v[self.active] * sub_dt
            cfg.integrate_inplace(v, sub_dt)
        self.solve_seconds += time.perf_counter() - t0
        self.solve_count += int(count)
        return cfg.data.qpos.copy()


def subtree_collision_geoms(model: mujoco.MjModel, body_names: Sequence[str], subtree: bool) -> list[int]:
    """Ids of the colliding geoms (contype or conaffinity set) on ``body_names`` (and their
    descendants when ``subtree``)."""
    if subtree:
        bodies = set(np.flatnonzero(subtree_mask(model, body_names)).tolist())
    else:
        bodies = {model.body(n).id for n in body_names}
    return [
        g
        for g in range(model.ngeom)
        if int(model.geom_bodyid[g]) in bodies and (model.geom_contype[g] or model.geom_conaffinity[g])
    ]


class HandIK:
    """The expert's IK: the right-hand grasp site to a world pose, waist and right arm active.

    Tasks: a FrameTask on ``GRASP_SITE`` and a PostureTask toward the home posture. Limits: joint
    ranges (ConfigurationLimit), joint velocities (VelocityLimit on the active joints) and, when
    enabled, :class:`TableCollisionLimit` between the table top and the right palm, wrist and forearm
    geoms (fingers excluded), between the whole right hand and forearm and the objects that are not
    being grasped (:meth:`set_obstacles`), and between the right arm and the torso and pelvis.
    :meth:`solve` returns the 31 upper-body joint positions (rad, order ``UPPER_BODY_JOINTS``) of the
    IK solution.
    """

    ACTIVE_JOINTS: tuple[str, ...] = WAIST_JOINTS + RIGHT_ARM_JOINTS

    def __init__(
        self,
        model: mujoco.MjModel,
        cfg: IKConfig | None = None,
        frame: str = GRASP_SITE,
        max_velocities: dict[str, float] | None = None,
    ) -> None:
        """``max_velocities``: joint name -> speed bound (rad/s) that narrows the configured ones (the
        standing G1's balance layer slows the waist:
        :attr:`vla.sim.balance.WholeBodyBalance.velocity_bounds`)."""
        self.cfg = cfg = cfg or IKConfig()
        self.model = model
        self.upper = joint_index(model, UPPER_BODY_JOINTS)
        self.frame_task = mink.FrameTask(
            frame_name=frame,
            frame_type="site",
            position_cost=cfg.position_cost,
            orientation_cost=cfg.orientation_cost,
            lm_damping=cfg.lm_damping,
        )
        posture_cost = np.zeros(model.nv)
        posture_cost[joint_index(model, RIGHT_ARM_JOINTS).dof] = cfg.posture_arm_cost
        posture_cost[joint_index(model, WAIST_JOINTS).dof] = cfg.posture_waist_cost
        self.posture_task = mink.PostureTask(model, cost=posture_cost)
        velocities = {n: cfg.arm_max_velocity for n in RIGHT_ARM_JOINTS}
        velocities.update({n: cfg.waist_max_velocity for n in WAIST_JOINTS})
        for name, v in (max_velocities or {}).items():
            if name not in velocities:
                raise ConfigError(f"IK: {name!r} is not an active joint ({', '.join(velocities)})")
            if not v > 0:
                raise ConfigError(f"IK: the speed bound of {name} must be > 0 rad/s, got {v}")
            velocities[name] = min(velocities[name], float(v))
        self.max_velocities = dict(velocities)
        limits: list[mink.Limit] = [
            mink.ConfigurationLimit(model, gain=cfg.limit_gain),
            mink.VelocityLimit(model, velocities),
        ]
        self.collision_limits: list[TableCollisionLimit] = []
        if cfg.collision:
            table = [model.geom(TABLE_GEOM).id]
            palm = subtree_collision_geoms(model, [RIGHT_HAND_ROOT_BODY], subtree=False)
            forearm = subtree_collision_geoms(model, list(RIGHT_FOREARM_BODIES), subtree=False)
            for geoms, margin in ((forearm, cfg.collision_min_distance), (palm, cfg.palm_min_distance)):
                self.collision_limits.append(
                    TableCollisionLimit(
                        model,
                        geom_pairs=[(geoms, table)],
                        gain=cfg.collision_gain,
                        minimum_distance_from_collisions=margin,
                        collision_detection_distance=cfg.collision_detection_distance,
                    )
                )
                self.collision_limits[-1].broadphase_min_pairs = 0  # cull far pairs before GJK
            limits.extend(self.collision_limits)
        # Self-collision (upper arm, forearm and palm vs torso and pelvis) and obstacles (the whole hand,
        # fingers included, and the forearm vs the objects not being grasped). At run time both live in
        # one limit per obstacle set (fewer limit evaluations per solve); the planning checks
        # (:meth:`residual`) use the self-collision part alone.
        self._self_pairs: list = []
        if cfg.self_collision:
            arm = subtree_collision_geoms(
                model, [RIGHT_UPPER_ARM_BODY, *RIGHT_FOREARM_BODIES, RIGHT_HAND_ROOT_BODY], subtree=False
            )
            body = subtree_collision_geoms(model, [TORSO_BODY, PELVIS_BODY], subtree=False)
            self._self_pairs = [(arm, body)]
            limits.append(self._contact_limit(self._self_pairs, cfg.self_min_distance))
        self._base_limits = list(limits)
        self._fromto = np.zeros(6)
        self._obstacles: list[str] = []
        self._object_geoms: dict[str, int] = {}
        self._obstacle_arm: list[int] = []
        self._runtime_limits: dict[tuple[str, ...], list[mink.Limit]] = {}
        if cfg.obstacles:
            self._obstacle_arm = subtree_collision_geoms(model, [RIGHT_HAND_ROOT_BODY], subtree=True)
            self._obstacle_arm += subtree_collision_geoms(model, list(RIGHT_FOREARM_BODIES), subtree=False)
            for spec in OBJECTS:
                g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, spec.geom_name)
                if g >= 0:
                    self._object_geoms[spec.name] = g
        self.solver = DifferentialIK(
            model,
            self.ACTIVE_JOINTS,
            tasks=[self.frame_task, self.posture_task],
            limits=limits,
            solver=cfg.solver,
            damping=cfg.damping,
            iterations=cfg.iterations,
        )

    def bound_joints(self, bounds: dict[str, tuple[float, float]]) -> None:
        """Narrow the joint-position limits of the named joints to ``[lo, hi]`` (rad, intersected with the
        model's range), e.g. the waist pitch/roll bounds of the standing G1's balance layer."""
        limit = self._base_limits[0]
        for name, (lo, hi) in bounds.items():
            j = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise ConfigError(f"IK: the model has no joint named {name!r}")
            a = int(self.model.jnt_qposadr[j])
            limit.lower[a] = max(float(self.model.jnt_range[j, 0]), float(lo))
            limit.upper[a] = min(float(self.model.jnt_range[j, 1]), float(hi))

    def _contact_limit(self, pairs: list, margin: float) -> TableCollisionLimit:
        cfg = self.cfg
        lim = TableCollisionLimit(
            self.model,
            geom_pairs=pairs,
            gain=cfg.collision_gain,
            minimum_distance_from_collisions=margin,
            collision_detection_distance=cfg.collision_detection_distance,
        )
        lim.broadphase_min_pairs = 0  # cull far pairs (bounding spheres) before the GJK distance
        return lim

    def set_obstacles(self, names: Sequence[str]) -> None:
        """Avoid the objects ``names`` (any of ``cup``, ``box``, ``bottle``; the grasped one is left out)
        from now on; a no-op when ``obstacles`` is off."""
        key = tuple(sorted(n for n in set(names) if n in self._object_geoms))
        self._obstacles = list(key)
        if key not in self._runtime_limits:
            cfg = self.cfg
            pairs = [(self._obstacle_arm, [self._object_geoms[n]]) for n in key]
            limits = [lim for lim in self._base_limits if not isinstance(lim, TableCollisionLimit)]
            limits += self.collision_limits
            if pairs and self._self_pairs and cfg.self_min_distance == cfg.obstacle_min_distance:
                limits.append(self._contact_limit(self._self_pairs + pairs, cfg.obstacle_min_distance))
            else:
                if self._self_pairs:
                    limits.append(self._base_limits[-1])
                if pairs:
                    limits.append(self._contact_limit(pairs, cfg.obstacle_min_distance))
            self._runtime_limits[key] = limits
        self.solver.limits = self._runtime_limits[key]

    def residual(self, qpos: np.ndarray, position: np.ndarray, wxyz: np.ndarray, steps: int = 12) -> float:
        """How far (m) the grasp site stays from ``position`` when the IK converges kinematically from
        ``qpos`` with the hand at orientation ``wxyz`` (``steps`` solves of 0.2 s each, no physics, the
        obstacle limits off: a local method would only get stuck on them): a reachability check for
        planning. The IK state keeps the converged configuration (see :meth:`obstacle_clearance`);
        the current target is restored afterwards."""
        saved = self.frame_task.transform_target_to_world
        limits = self.solver.limits
        self.solver.limits = self._base_limits
        self.set_target(position, wxyz)
        q = np.asarray(qpos, dtype=np.float64).copy()
        try:
            for _ in range(int(steps)):
                q = self.solver.solve(q, 0.2, count=False)
        finally:
            self.solver.limits = limits
            if saved is not None:
                self.frame_task.set_target(saved)
        pos, _ = self.frame_pose()
        return float(np.linalg.norm(pos - np.asarray(position)))

    def obstacle_clearance(self, horizon: float = 0.1) -> float:
        """Smallest distance (m) between the right hand/forearm and the current obstacles in the IK
        state (after the last solve); ``horizon`` when nothing is closer than that."""
        cfg = self.solver.configuration
        best = horizon
        for name in self._obstacles:
            g2 = self._object_geoms[name]
            for g1 in self._obstacle_arm:
                d = mujoco.mj_geomDistance(self.model, cfg.data, g1, g2, horizon, self._fromto)
                best = min(best, d)
        return float(best)

    def set_posture(self, qpos: np.ndarray) -> None:
        """The posture regularizer's target (full model ``qpos``; only waist and right arm are weighted)."""
        self.posture_task.set_target(np.asarray(qpos, dtype=np.float64).copy())

    def set_target(self, position: np.ndarray, wxyz: np.ndarray) -> None:
        """The grasp-site target: ``position`` (3,) world frame (m), orientation ``wxyz`` quaternion."""
        pose = mink.SE3.from_rotation_and_translation(
            mink.SO3(np.asarray(wxyz, dtype=np.float64)), np.asarray(position, dtype=np.float64)
        )
        self.frame_task.set_target(pose)

    def solve(self, qpos: np.ndarray, dt: float) -> np.ndarray:
        """The 31 upper-body joint positions (rad) after one control tick of ``dt`` seconds from ``qpos``."""
        q = self.solver.solve(qpos, dt)
        return q[self.upper.qpos]

    def frame_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The IK state's grasp-site (position (m), wxyz) in the world frame after the last solve."""
        T = self.solver.configuration.get_transform_frame_to_world(self.frame_task.frame_name, "site")
        return T.translation().copy(), T.rotation().wxyz.copy()

    @property
    def seconds(self) -> float:
        """Total wall time spent in QP solves (s): control ticks and :meth:`residual` checks."""
        return self.solver.solve_seconds

    @property
    def calls(self) -> int:
        return self.solver.solve_count

    @property
    def infeasible(self) -> int:
        """QP solves that found no solution (the IK held still for that sub-step)."""
        return self.solver.infeasible_count
