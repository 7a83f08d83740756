"""The analytic expert: a task-space plan tracked by the whole-body IK at the control rate.

:class:`ExpertPolicy` implements the runner's policy interface (``reset``, ``predict_chunk`` with
``chunk_size = 1``). On :meth:`~ExpertPolicy.reset` it reads the env's task and the sampled scene
(object pose, table height) from the simulator's ``MjData`` and writes a plan
(:mod:`vla.expert.planner`) with per-seed timing jitter and approach offsets. Each
:meth:`~ExpertPolicy.predict_chunk` samples the plan one control step ahead, runs the grasp state
machine (:mod:`vla.expert.grasp`; a failed check re-plans a re-grasp once), seeds the IK
(:mod:`vla.expert.ik`) from the measured joint state and returns its 31-D joint solution as the
action: waist and right arm from the IK, left arm held at home, left hand open, right fingers at the
plan's closure. The expert is privileged: it reads object poses and contacts from the env's ``data``.

Units: metres, radians, seconds; positions in the world frame.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import mujoco
import numpy as np

from vla.errors import ConfigError
from vla.expert.grasp import GraspCheckConfig, GraspMachine, GraspState
from vla.expert.ik import HandIK, IKConfig
from vla.expert.planner import (
    GraspGeometry,
    Plan,
    Pose,
    Timing,
    approach_segments,
    grasp_geometry,
    move_tail,
    pick_tail,
    quat_mul,
    regrasp_segments,
    yaw_quat,
)
from vla.sim.config import TaskConfig
from vla.sim.objects import OBJECT_BY_NAME, OBJECTS, TABLE_GEOM
from vla.sim.robots import (
    GRASP_SITE,
    LEFT_ARM_SLICE,
    LEFT_HAND_SLICE,
    RIGHT_HAND_SLICE,
    UPPER_BODY_JOINTS,
    joint_index,
)

CLOSED_FINGERS = (0.0, 0.5, -1.3, 1.3, 1.4, 1.3, 1.4)
"""Right-hand closed targets (rad), order thumb_0/1/2, index_0/1, middle_0/1 (FACTS: weaker failed)."""

_JITTERED = (
    "via",
    "over",
    "descend",
    "close",
    "lift",
    "hold",
    "carry_lift",
    "carry",
    "lower",
    "release",
    "retreat",
)


def _check(cond: bool, msg: str) -> None:
    if not cond:
        raise ConfigError(msg)


@dataclass
class ExpertConfig:
    """Knobs of the analytic expert (validated at construction).

    - ik / grasp: see :class:`IKConfig` and :class:`GraspCheckConfig`.
    - timing_jitter: each segment's duration is scaled by a factor drawn uniformly from
      [1 - j, 1 + j] per episode (seeded). approach_offset (m): the grasp point is shifted by a uniform
      offset in [-a, a] in world x and y per episode.
    - grasp_yaw (rad) / grasp_height (m above the table top): the hand's yaw about world z and the
      grasp site's height per object (FACTS, measured). yaw_alternatives (rad): offsets from
      grasp_yaw tried, in order, for the round objects (cup, bottle) when the nominal yaw would bring
      the wrist or forearm within min_clearance (m) of another object or miss the grasp pose by more
      than reach_tolerance (m) (a kinematic IK check at reset).
    - closed_fingers: right-hand closed targets (rad). pick_lift (m): how far a pick lifts.
    - carry_height / place_above / retreat_height (m): a move's lift, release height above the grasp
      height and retreat. carry_distances / carry_pullbacks (m) / carry_turns (rad): a move tries
      carry distances along its direction (longest first), pull-backs toward the robot (negative:
      away from it; smallest first; success only counts the sideways displacement) and hand turns
      about the vertical (smallest first, toward the carry direction), and takes the first whose
      place pose the IK reaches within reach_tolerance (far-right box spots need it; FACTS: reach
      ends near y -0.4). A shifted spot must keep place_clearance (m, centre to centre) from the
      other objects.
    - via_x / via_dy / via_max_y / via_height (m): the via point (x, min(grasp y + dy, max y), table +
      height). hover_clearance / min_hover / hover_height (m): the pre-grasp point above the object
      (clearance over its top, at least min_hover above the grasp, at least hover_height above the
      table, so the hand travels to it above every object). Of the three objects only the bottle is
      tall enough for hover_clearance to decide; at 0.07 the standing G1's lagging hand caught the
      bottle's top with its wrist and fingers on the way over and down (pick_green_bottle standing 18/20,
      and falls when the wrist then pressed on the bottle), at 0.10 it did not (19/20, no falls).
    - settle_seconds: the expert reports ``done`` this long after its plan ends.
    - close_tolerance (m) / close_max_wait (s): the close gate. When the plan is about to start closing
      the fingers and the measured grasp site is farther than close_tolerance from the grasp position,
      the plan's clock holds (the hand keeps tracking the grasp pose, open) until it is within it, for at
      most close_max_wait per grasp attempt (0: never wait). A hand that lags its plan (the standing G1's
      slower waist left the cup's grasp site 3-4 cm short when the fingers closed) closes where the plan
      meant it to, instead of wherever it has got to.
    - block_tolerance (m): a blocked descent. While the hand comes down to the object (``descend``),
      if it touches the object and the measured grasp site is more than block_tolerance above the
      plan's height, the hand has landed on the object instead of around it (a finger on the bottle's
      top); the expert stops pushing and re-grasps as after a failed check (rise, come down over the
      re-measured object), or gives up when its retries are spent. On the standing G1 the push tipped the
      robot over backwards.
    """

    ik: IKConfig = field(default_factory=IKConfig)
    grasp: GraspCheckConfig = field(default_factory=GraspCheckConfig)
    timing_jitter: float = 0.10
    approach_offset: float = 0.005
    grasp_yaw: dict[str, float] = field(default_factory=lambda: {"cup": 0.35, "box": 0.0, "bottle": 0.35})
    grasp_height: dict[str, float] = field(
        default_factory=lambda: {"cup": 0.05, "box": 0.047, "bottle": 0.11}
    )
    closed_fingers: list[float] = field(default_factory=lambda: list(CLOSED_FINGERS))
    pick_lift: float = 0.10
    carry_height: float = 0.04
    place_above: float = 0.003
    retreat_height: float = 0.24
    via_x: float = 0.20
    via_dy: float = -0.05
    via_max_y: float = -0.12
    via_height: float = 0.26
    hover_clearance: float = 0.10
    min_hover: float = 0.10
    hover_height: float = 0.26
    carry_distances: list[float] = field(default_factory=lambda: [0.165, 0.145, 0.125])
    carry_pullbacks: list[float] = field(default_factory=lambda: [0.0, 0.04, -0.04, 0.08, -0.08])
    carry_turns: list[float] = field(default_factory=lambda: [0.0, 0.3, 0.6])
    place_clearance: float = 0.09
    reach_tolerance: float = 0.005
    yaw_alternatives: list[float] = field(default_factory=lambda: [-0.35, 0.35, -0.7, 0.7, -1.05, -1.4])
    min_clearance: float = 0.02
    settle_seconds: float = 0.5
    close_tolerance: float = 0.015
    close_max_wait: float = 1.0
    block_tolerance: float = 0.03

    def __post_init__(self) -> None:
        if isinstance(self.ik, dict):
            self.ik = IKConfig(**self.ik)
        if isinstance(self.grasp, dict):
            self.grasp = GraspCheckConfig(**self.grasp)
        _check(
            0 <= self.timing_jitter < 0.5,
            f"expert.timing_jitter must be in [0, 0.5), got {self.timing_jitter}",
        )
        _check(
            0 <= self.approach_offset <= 0.02,
            f"expert.approach_offset must be in [0, 0.02] m, got {self.approach_offset}",
        )
        for name in ("grasp_yaw", "grasp_height"):
            d = {str(k): float(v) for k, v in dict(getattr(self, name)).items()}
            missing = sorted(set(OBJECT_BY_NAME) - set(d))
            _check(not missing, f"expert.{name} lacks objects {missing}")
            setattr(self, name, d)
        for k, v in self.grasp_height.items():
            _check(0.0 < v < 0.3, f"expert.grasp_height[{k}] must be in (0, 0.3) m above the table, got {v}")
        for k, v in self.grasp_yaw.items():
            _check(abs(v) <= np.pi / 2, f"expert.grasp_yaw[{k}] must be within +-pi/2 rad, got {v}")
        self.closed_fingers = [float(v) for v in self.closed_fingers]
        _check(
            len(self.closed_fingers) == 7,
            f"expert.closed_fingers needs 7 values, got {len(self.closed_fingers)}",
        )
        for name in (
            "pick_lift",
            "carry_height",
            "retreat_height",
            "via_height",
            "min_hover",
        ):
            v = getattr(self, name)
            _check(0 < v < 0.5, f"expert.{name} must be in (0, 0.5) m, got {v}")
        _check(
            0 <= self.place_above < 0.05, f"expert.place_above must be in [0, 0.05) m, got {self.place_above}"
        )
        _check(self.hover_clearance > 0, f"expert.hover_clearance must be > 0 m, got {self.hover_clearance}")
        _check(
            0 <= self.hover_height < 0.5,
            f"expert.hover_height must be in [0, 0.5) m, got {self.hover_height}",
        )
        self.carry_distances = [float(v) for v in self.carry_distances]
        self.carry_turns = [float(v) for v in self.carry_turns]
        _check(
            len(self.carry_distances) > 0 and all(0.1 <= v < 0.3 for v in self.carry_distances),
            f"expert.carry_distances needs values in [0.1, 0.3) m, got {self.carry_distances}",
        )
        _check(
            len(self.carry_turns) > 0 and all(0 <= v <= 1.0 for v in self.carry_turns),
            f"expert.carry_turns needs values in [0, 1] rad, got {self.carry_turns}",
        )
        _check(0 < self.reach_tolerance < 0.05, "expert.reach_tolerance must be in (0, 0.05) m")
        self.carry_pullbacks = [float(v) for v in self.carry_pullbacks]
        _check(
            len(self.carry_pullbacks) > 0 and all(abs(v) <= 0.15 for v in self.carry_pullbacks),
            f"expert.carry_pullbacks needs values in [-0.15, 0.15] m, got {self.carry_pullbacks}",
        )
        _check(0 <= self.place_clearance < 0.3, "expert.place_clearance must be in [0, 0.3) m")
        self.yaw_alternatives = [float(v) for v in self.yaw_alternatives]
        _check(
            all(abs(v) <= 1.5 for v in self.yaw_alternatives),
            f"expert.yaw_alternatives must be within +-1.5 rad, got {self.yaw_alternatives}",
        )
        _check(
            0 <= self.min_clearance < 0.1,
            f"expert.min_clearance must be in [0, 0.1) m, got {self.min_clearance}",
        )
        _check(
            0 <= self.settle_seconds <= 5,
            f"expert.settle_seconds must be in [0, 5] s, got {self.settle_seconds}",
        )
        _check(
            0 < self.close_tolerance < 0.1,
            f"expert.close_tolerance must be in (0, 0.1) m, got {self.close_tolerance}",
        )
        _check(
            0 <= self.close_max_wait <= 3,
            f"expert.close_max_wait must be in [0, 3] s, got {self.close_max_wait}",
        )
        _check(
            0 < self.block_tolerance < 0.2,
            f"expert.block_tolerance must be in (0, 0.2) m, got {self.block_tolerance}",
        )


def env_task(env) -> TaskConfig:
    """The env's current (single) task config."""
    task = getattr(env, "task", None)
    if not isinstance(task, TaskConfig) or task.is_multi:
        raise ConfigError(
            "the expert needs an env whose `task` is a single pick or move TaskConfig (call env.reset first)"
        )
    return task


class ExpertPolicy:
    """Closed-loop analytic expert over a ``G1TableEnv`` (fixed pelvis; right hand).

    Attributes: ``chunk_size`` (1), ``phase`` (the plan segment being tracked, or ``done`` /
    ``failed``), ``done`` (plan finished plus ``settle_seconds``, or the grasp given up),
    ``failure`` (None or a one-line reason), ``grasp`` (the :class:`GraspMachine`), ``ik`` and the
    timing counters :attr:`ik_seconds` / :attr:`ik_calls`.
    """

    chunk_size = 1

    def __init__(self, env, cfg: ExpertConfig | None = None) -> None:
        self.env = env
        self.cfg = cfg or ExpertConfig()
        self.model = env.model
        self.dt = float(env.control_dt)
        rig = env.rig
        self.ik = HandIK(self.model, self.cfg.ik, max_velocities=rig.velocity_bounds)
        self.ik.bound_joints(rig.joint_bounds)  # the balance layer's waist pitch/roll bounds (standing G1)
        self.upper = joint_index(self.model, UPPER_BODY_JOINTS)
        self.site_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, GRASP_SITE)
        if self.site_id < 0:
            raise ConfigError(f"the env's model has no grasp site {GRASP_SITE!r}")
        self.table_geom = self.model.geom(TABLE_GEOM).id
        self.closed = np.asarray(self.cfg.closed_fingers)
        self.plan: Plan | None = None
        self.phase = "idle"
        self.done = False
        self.failure: str | None = None
        self.steps = 0
        self.retried = False

    # ----------------------------------------------------------------- scene
    def object_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (m) and rotation matrix (3, 3) of object ``name`` now."""
        b = self.model.body(self._object_body(name)).id
        data = self.env.data
        return data.xpos[b].copy(), data.xmat[b].reshape(3, 3).copy()

    def _object_body(self, name: str) -> int:
        j = self.model.joint(OBJECT_BY_NAME[name].joint_name).id
        return int(self.model.jnt_bodyid[j])

    def table_z(self) -> float:
        """World z (m) of the table top surface."""
        g = self.table_geom
        return float(self.env.data.geom_xpos[g, 2] + self.model.geom_size[g, 2])

    def site_pose(self) -> Pose:
        """The measured grasp-site pose (world)."""
        data = self.env.data
        wxyz = np.empty(4)
        mujoco.mju_mat2Quat(wxyz, data.site_xmat[self.site_id])
        return Pose(data.site_xpos[self.site_id].copy(), wxyz)

    def _geometry(self, name: str, yaw: float | None = None) -> GraspGeometry:
        spec = OBJECT_BY_NAME[name]
        pos, _ = self.object_pose(name)
        c = self.cfg
        return grasp_geometry(
            pos[:2],
            2 * spec.half_height,
            self.table_z(),
            c.grasp_height[name],
            self.grasp_yaw if yaw is None else yaw,
            self._offset,
            via_x=c.via_x,
            via_dy=c.via_dy,
            via_max_y=c.via_max_y,
            via_height=c.via_height,
            hover_clearance=c.hover_clearance,
            min_hover=c.min_hover,
            hover_height=c.hover_height,
        )

    def _tail(self, grasp: Pose) -> list:
        c = self.cfg
        if self.task.kind == "pick":
            return pick_tail(grasp, self.timing, c.pick_lift)
        # Carry to the spot planned at reset (a re-grasp starts from wherever the object is now).
        return move_tail(
            grasp,
            self.timing,
            self._goal_xy - grasp.pos[:2],
            carry_height=c.carry_height,
            place_above=c.place_above,
            retreat_height=c.retreat_height,
            turn=self.carry_turn,
        )

    def _choose_yaw(self, name: str) -> None:
        """The hand's yaw for this grasp: the object's nominal yaw unless the IK, converged kinematically
        onto that grasp pose (and halfway down to it), misses it or leaves the hand, wrist or forearm
        closer than ``min_clearance`` to another object; then the first alternative (round objects
        only) that does neither, else the candidate with the most clearance among those that reach."""
        c = self.cfg
        nominal = c.grasp_yaw[name]
        candidates = [nominal]
        if OBJECT_BY_NAME[name].shape == "cylinder":
            candidates += [nominal + d for d in c.yaw_alternatives]
        best: tuple[float, float] | None = None  # (clearance, yaw) among candidates that reach
        self.grasp_yaw = nominal
        for yaw in candidates:
            geo = self._geometry(name, yaw)
            err = self.ik.residual(self.env.data.qpos, geo.grasp.pos, geo.grasp.wxyz)
            if err > c.reach_tolerance:
                continue
            clearance = self.ik.obstacle_clearance()
            q_grasp = self.ik.solver.configuration.data.qpos.copy()
            mid = 0.5 * (geo.grasp.pos + geo.hover.pos)  # halfway down: tall neighbours (the bottle)
            self.ik.residual(q_grasp, mid, geo.grasp.wxyz, steps=4)
            clearance = min(clearance, self.ik.obstacle_clearance())
            if clearance >= c.min_clearance:
                self.grasp_yaw = yaw
                break
            if best is None or clearance > best[0]:
                best = (clearance, yaw)
        else:
            if best is not None:
                self.grasp_yaw = best[1]

    def _choose_carry(self, grasp: Pose) -> None:
        """Pick the move's carry: the longest distance, then the smallest pull-back (toward the robot;
        negative: away), then the smallest hand turn, whose place pose the IK reaches (kinematically,
        from the current state) within ``reach_tolerance`` with the arm at least ``min_clearance`` from
        the other objects; a shifted spot must also stay ``place_clearance`` (m, centre to centre)
        from them. Falls back to the reaching candidate with the most clearance, else the closest
        reach."""
        c = self.cfg
        direction = 1.0 if self.task.direction == "left" else -1.0
        others = [self.object_pose(o.name)[0][:2] for o in OBJECTS if o.name != self.task.object]
        best_key, best = (False, -np.inf), (np.inf, (0.0, direction * c.carry_distances[0]), 0.0)
        for dist, back, mag in itertools.product(c.carry_distances, c.carry_pullbacks, c.carry_turns):
            offset = np.array([-back, direction * dist])
            spot = grasp.pos[:2] - self._offset + offset  # the object's centre when placed
            if back != 0 and any(np.linalg.norm(spot - o) < c.place_clearance for o in others):
                continue
            turn = direction * mag
            pos = grasp.pos + np.array([offset[0], offset[1], c.place_above])
            err = self.ik.residual(self.env.data.qpos, pos, quat_mul(yaw_quat(turn), grasp.wxyz))
            reaches = err <= c.reach_tolerance
            clearance = self.ik.obstacle_clearance() if reaches else -np.inf
            key = (reaches, clearance if reaches else -err)
            if key > best_key:
                best_key, best = key, (err, (float(offset[0]), float(offset[1])), turn)
            if reaches and clearance >= c.min_clearance:
                break
        self.reach_error, carry, self.carry_turn = best
        self.carry_offset = np.asarray(carry)
        self._goal_xy = grasp.pos[:2] + self.carry_offset

    # ---------------------------------------------------------------- policy
    def reset(self, seed: int) -> None:
        """Plan for the env's current task and scene (call after ``env.reset(seed)``)."""
        self.task = env_task(self.env)
        self._ik_seconds0 = self.ik.seconds  # IK time counts the planning checks below too
        self._ik_calls0 = self.ik.calls
        self._ik_infeasible0 = self.ik.infeasible
        rig = getattr(self.env, "rig", None)
        self._balance0 = (rig.solve_seconds, rig.ticks) if hasattr(rig, "solve_seconds") else None
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0xE4E7]))
        j = self.cfg.timing_jitter
        self.timing = Timing().scaled({k: float(rng.uniform(1 - j, 1 + j)) for k in _JITTERED})
        a = self.cfg.approach_offset
        self._offset = rng.uniform(-a, a, size=2)
        data = self.env.data
        self.home = data.qpos[self.upper.qpos].copy()
        self.ik.set_posture(data.qpos)
        self.ik.set_obstacles([o.name for o in OBJECTS if o.name != self.task.object])
        self._choose_yaw(self.task.object)
        geo = self._geometry(self.task.object)
        self.carry_offset, self.carry_turn, self.reach_error = np.zeros(2), 0.0, 0.0
        if self.task.kind == "move":
            self._choose_carry(geo.grasp)
        self.plan = Plan(approach_segments(self.site_pose(), geo, self.timing) + self._tail(geo.grasp))
        self.grasp = GraspMachine(
            self.model,
            self.model.geom(OBJECT_BY_NAME[self.task.object].geom_name).id,
            self._object_body(self.task.object),
            self.cfg.grasp,
        )
        self.phase = self.plan.segments[0].name
        self.done = False
        self.failure = None
        self.retried = False
        self.steps = 0
        self._t_end = self.plan.t_end
        self._grip = 0.0
        self._clock = 0.0
        self._wait_left = self.cfg.close_max_wait
        self.waited = 0.0
        self.blocked = 0

    @property
    def time(self) -> float:
        """Episode time (s) of the current control step."""
        return self.steps * self.dt

    @property
    def plan_time(self) -> float:
        """The plan's clock (s): episode time less the seconds held at the close gate (:attr:`waited`)."""
        return self._clock

    def _gate(self, t: float, t_next: float) -> float:
        """The plan time to track next: ``t_next``, or the start of the ``close`` segment while the step
        from ``t`` would enter it with the grasp site (measured, world) more than ``close_tolerance`` (m)
        from the grasp position and this attempt's wait budget is not spent."""
        plan = self.plan
        try:
            i = plan.find("close")
        except ValueError:
            return t_next
        t_close = plan.segment_start(i)
        if not (t <= t_close < t_next) or self._wait_left <= 0:
            return t_next
        target = plan.sample(t_close)[0]
        if np.linalg.norm(self.env.data.site_xpos[self.site_id] - target) <= self.cfg.close_tolerance:
            return t_next
        self._wait_left -= self.dt
        self.waited += t_next - t_close
        return t_close

    def _update_grasp(self, t: float) -> None:
        """Run the grasp state machine for the segment tracked at plan time ``t`` (s, :attr:`plan_time`)."""
        plan = self.plan
        i = plan.index(t)
        name = plan.segments[i].name
        g = self.grasp
        if name == "descend" and g.state == GraspState.APPROACH and self._blocked(t):
            self.blocked += 1
            self._retry_or_give_up(t, "the hand landed on the object on the way down")
            return
        if name == "close" and g.state == GraspState.APPROACH:
            g.begin_close()
        elif name in ("lift", "carry_lift") and g.state == GraspState.CLOSING:
            g.begin_lift(self.env.data, self.env.data.site_xpos[self.site_id, 2])
        if g.state != GraspState.CHECKING:
            return
        seg_t0 = plan.segment_start(i)
        frac = (t - seg_t0) / plan.segments[i].duration
        hand_z = float(self.env.data.site_xpos[self.site_id, 2])
        if not g.due(frac, hand_z):
            return
        result = g.check(self.env.data, hand_z)
        if result.ok:
            return
        self._retry_or_give_up(t, result.reason)

    def _blocked(self, t: float) -> bool:
        """Whether the descending hand sits on the object: touching it with the grasp site (measured)
        more than ``block_tolerance`` (m) above the plan's height at plan time ``t``."""
        lag = float(self.env.data.site_xpos[self.site_id, 2] - self.plan.sample(t)[0][2])
        return lag > self.cfg.block_tolerance and bool(self.grasp.touching(self.env.data))

    def _retry_or_give_up(self, t: float, reason: str) -> None:
        """After a failed grasp (at plan time ``t``): re-plan a re-grasp from the plan's pose, or give up
        (``done`` with ``failure``) when the retries are spent."""
        g = self.grasp
        if g.on_failed_check():
            self.retried = True
            pos, wxyz, grip, _ = self.plan.sample(t)
            geo = self._geometry(self.task.object)
            segs = regrasp_segments(Pose(pos, wxyz), grip, geo, self.timing) + self._tail(geo.grasp)
            self.plan = Plan(segs, t0=t)
            self._t_end = self.plan.t_end
            self._wait_left = self.cfg.close_max_wait
        else:
            # every approach counts, closed or blocked on the way down: the first one plus the retries
            self.failure = f"grasp failed after {g.retries_used + 1} attempts: {reason}"
            self.done = True

    def predict_chunk(self, obs=None) -> np.ndarray:
        """The next action, shape (1, 31) float32 joint targets (rad, ``UPPER_BODY_JOINTS`` order).
        ``obs`` is not used: the expert reads the measured state from the env's ``data``."""
        if self.plan is None:
            raise ConfigError(
                "ExpertPolicy.reset(seed) must be called after env.reset and before predict_chunk"
            )
        t = self._clock
        if not self.done:
            self._update_grasp(t)
        t_next = t + self.dt if self.done else self._gate(t, t + self.dt)
        pos, wxyz, grip, phase = self.plan.sample(t_next)
        if self.done and self.failure:
            grip = self._grip  # gave up: hold the hand where it is
        self.ik.set_target(pos, wxyz)
        q = self.ik.solve(self.env.data.qpos, self.dt)
        action = q.copy()
        action[LEFT_ARM_SLICE] = self.home[LEFT_ARM_SLICE]
        action[LEFT_HAND_SLICE] = 0.0
        action[RIGHT_HAND_SLICE] = grip * self.closed
        self._grip = grip
        self.steps += 1
        self._clock = t_next
        if not self.done and self._clock >= self._t_end + self.cfg.settle_seconds:
            self.done = True
        self.phase = "failed" if self.failure else ("done" if self.done else phase)
        return action.astype(np.float32)[None, :]

    @property
    def ik_seconds(self) -> float:
        """Wall time (s) spent in the IK since the last reset."""
        return self.ik.seconds - self._ik_seconds0

    @property
    def ik_calls(self) -> int:
        """IK solves (control ticks) since the last reset."""
        return self.ik.calls - self._ik_calls0

    def stats(self) -> dict:
        """Episode counters: steps, IK seconds, IK ms per tick, grasp attempts, retried, failure."""
        calls = max(self.ik_calls, 1)
        return {
            "steps": self.steps,
            "ik_seconds": self.ik_seconds,
            "ik_ms_per_tick": 1000.0 * self.ik_seconds / calls,
            "grasp_attempts": self.grasp.attempts,
            "retried": self.retried,
            "close_wait_seconds": self.waited,
            "blocked_descents": self.blocked,
            "failure": self.failure,
            "ik_infeasible": self.ik.infeasible - self._ik_infeasible0,
            "grasp_yaw": self.grasp_yaw,
            "carry_offset": [round(float(v), 4) for v in self.carry_offset],
            "carry_turn": self.carry_turn,
            **self._balance_stats(),
        }

    def _balance_stats(self) -> dict:
        """``balance_ms_per_tick``: the env's balance layer's QP time per control step this episode (free
        pelvis only; empty for the fixed pelvis)."""
        if getattr(self, "_balance0", None) is None:
            return {}
        rig = self.env.rig
        ticks = rig.ticks - self._balance0[1]
        return {"balance_ms_per_tick": 1000.0 * (rig.solve_seconds - self._balance0[0]) / max(ticks, 1)}
