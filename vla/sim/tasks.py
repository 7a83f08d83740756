"""The five language tasks: loading their configs, success detectors, events and failure modes.

Tasks live in ``configs/task/<name>.yaml`` (``all.yaml`` lists all five as ``kind: multi``).

Success rules (world frame = robot frame for the fixed pelvis; left = +y):

- pick (``pick_red_cup``, ``pick_blue_box``, ``pick_green_bottle``): the named object's lowest point at
  least ``lift_height`` (5 cm) above the table top, touching the right hand and not the table, held for
  ``hold_seconds`` (0.5 s).
- move (``move_cup_left``, ``move_box_right``): the named object displaced at least ``move_distance``
  (10 cm) in the named direction from where it started, upright (tilt < ``max_tilt_deg``), resting on the
  table (touching it, lowest point within 1 cm of the top, speed < 5 cm/s) and not touched by the hand,
  held for ``hold_seconds``.

Events on the other objects (sticky per episode): ``lifted`` (lowest point > 2 cm above the table),
``moved`` (> 2 cm from its start in the plane), ``knocked_over`` (tilt > 15 deg).

Failure modes of an ended episode (:func:`classify_failure`): ``fell`` (free pelvis only),
``wrong_object``, ``knocked_over``, ``dropped``, ``stopped_short``, ``no_grasp``, ``timeout``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vla.errors import ConfigError
from vla.sim import objects as obj
from vla.sim.config import TaskConfig, group_names, load_group
from vla.sim.robots import RIGHT_HAND_ROOT_BODY, subtree_mask

ALL_TASKS = "all"
EVENT_HEIGHT = 0.02
EVENT_DISPLACEMENT = 0.02
EVENT_TILT_DEG = 15.0
REST_HEIGHT = 0.01
REST_SPEED = 0.05
OFF_TABLE_DROP = 0.10
FAILURE_MODES = ("fell", "wrong_object", "knocked_over", "dropped", "stopped_short", "no_grasp", "timeout")

DIRECTION_VECTORS = {"left": np.array([0.0, 1.0]), "right": np.array([0.0, -1.0])}


def task_names() -> list[str]:
    """Every task config name in ``configs/task/`` (including ``all``)."""
    return group_names("task")


def load_task(name: str) -> TaskConfig:
    """``configs/task/<name>.yaml`` as a TaskConfig; an unknown name raises ConfigError listing the valid
    ones."""
    return load_group("task", name, TaskConfig)


def expand_tasks(task: TaskConfig) -> list[TaskConfig]:
    """The single tasks a config stands for: itself, or each task listed by a ``kind: multi`` config."""
    if not task.is_multi:
        return [task]
    out = []
    for name in task.tasks:
        t = load_task(name)
        if t.is_multi:
            raise ConfigError(f"task {task.name}: lists {name!r}, which is itself a multi-task")
        out.append(t)
    return out


def task_for_episode(task: TaskConfig, index: int) -> TaskConfig:
    """The task of episode ``index`` (0-based) of a run: a multi-task cycles through its list."""
    tasks = expand_tasks(task)
    return tasks[index % len(tasks)]


# ----------------------------------------------------------------------------------------------------
# Detectors


GEOM_OTHER, GEOM_HAND, GEOM_TABLE = -1, -2, -3  # objects use their index 0..2


@dataclass
class ObjectState:
    """One object's state at one instant: ``height`` (m, its lowest point above the table top),
    ``displacement`` (m, xy from its reset spot, world), ``tilt_deg`` (its z axis from vertical),
    ``speed`` (m/s), contacts with the right hand and the table."""

    height: float
    displacement: np.ndarray
    tilt_deg: float
    speed: float
    hand_contact: bool
    table_contact: bool
    z: float

    def as_dict(self) -> dict:
        return {
            "height": round(self.height, 5),
            "displacement": [round(float(v), 5) for v in self.displacement],
            "tilt_deg": round(self.tilt_deg, 3),
            "speed": round(self.speed, 5),
            "hand_contact": self.hand_contact,
            "table_contact": self.table_contact,
        }


@dataclass
class EpisodeStats:
    """What an episode did to the objects, accumulated step by step (for events and failure modes)."""

    target: str = ""
    touched: bool = False
    grasped: bool = False  # target lifted > 2 cm while touching the hand
    max_height: float = 0.0
    max_progress: float = 0.0  # largest displacement along the move direction (m)
    final: dict = field(default_factory=dict)  # the target's last ObjectState as a dict
    events: dict = field(default_factory=dict)  # other object -> sorted list of events
    wrong_object: bool = False  # another object lifted while touching the hand
    off_table: list = field(default_factory=list)  # objects that fell off the table
    success: bool = False
    fell: bool = False

    def as_dict(self) -> dict:
        return {
            "target": self.target,
            "touched": self.touched,
            "grasped": self.grasped,
            "max_height": round(self.max_height, 5),
            "max_progress": round(self.max_progress, 5),
            "final": self.final,
            "events": {k: list(v) for k, v in self.events.items()},
            "wrong_object": self.wrong_object,
            "off_table": list(self.off_table),
            "success": self.success,
            "fell": self.fell,
        }


def pick_condition(task: TaskConfig, s: ObjectState) -> bool:
    """The instantaneous pick rule: high enough, in the hand, off the table."""
    return s.height >= task.lift_height and s.hand_contact and not s.table_contact


def move_progress(task: TaskConfig, s: ObjectState) -> float:
    """Displacement (m) along the task's direction (left = +y, right = -y)."""
    return float(DIRECTION_VECTORS[task.direction] @ s.displacement)


def move_condition(task: TaskConfig, s: ObjectState) -> bool:
    """The instantaneous move rule: far enough that way, upright, resting on the table, released."""
    return (
        move_progress(task, s) >= task.move_distance
        and s.tilt_deg < task.max_tilt_deg
        and s.table_contact
        and s.height <= REST_HEIGHT
        and s.speed < REST_SPEED
        and not s.hand_contact
    )


def success_condition(task: TaskConfig, s: ObjectState) -> bool:
    """The instantaneous success rule of ``task`` for its object's state ``s``."""
    return pick_condition(task, s) if task.kind == "pick" else move_condition(task, s)


def classify_failure(task: TaskConfig, stats: EpisodeStats) -> str | None:
    """Why an ended episode failed (None when it succeeded). Checked in this order: ``fell``,
    ``wrong_object``, ``knocked_over`` (the target or another object tipped over, or the target was
    pushed off the table), ``dropped`` (grasped, then not in the hand and not placed, or fallen off the
    table), ``stopped_short`` (some progress, not enough), ``no_grasp`` (the target was never lifted or
    moved), ``timeout`` (anything else)."""
    if stats.success:
        return None
    if stats.fell:
        return "fell"
    if stats.wrong_object:
        return "wrong_object"
    f = stats.final
    in_hand = bool(f.get("hand_contact", False))
    tilt = float(f.get("tilt_deg", 0.0))
    others_knocked = any("knocked_over" in ev for ev in stats.events.values())
    if stats.target in stats.off_table:
        return "dropped" if stats.grasped else "knocked_over"
    if others_knocked or (tilt >= task.max_tilt_deg and not in_hand):
        return "knocked_over"
    if task.kind == "pick":
        if stats.grasped and not in_hand:
            return "dropped"
        if stats.grasped:
            return "stopped_short"
        return "no_grasp"
    progress = float(np.dot(DIRECTION_VECTORS[task.direction], f.get("displacement", [0.0, 0.0])))
    if progress >= task.move_distance:
        return "timeout"  # far enough but still held, moving or off the table top
    if progress >= EVENT_DISPLACEMENT:
        return "stopped_short"
    if stats.grasped and not in_hand:
        return "dropped"
    if stats.grasped or stats.touched:
        return "stopped_short" if stats.max_progress >= EVENT_DISPLACEMENT else "no_grasp"
    return "no_grasp"


class TaskMonitor:
    """Tracks the objects through an episode: success (with its hold time), events, failure mode.

    Built once per compiled model; :meth:`reset` starts an episode for a task, :meth:`update` is called
    after every control step with the control period (s).
    """

    def __init__(self, model) -> None:
        import mujoco

        self.model = model
        self.names = [o.name for o in obj.OBJECTS]
        self.specs = list(obj.OBJECTS)
        self.body = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in self.names])
        self.dof = np.array(
            [
                model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, o.joint_name)]
                for o in self.specs
            ]
        )
        cat = np.full(model.ngeom, GEOM_OTHER, dtype=np.int64)
        cat[subtree_mask(model, [RIGHT_HAND_ROOT_BODY])[model.geom_bodyid]] = GEOM_HAND
        table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, obj.TABLE_BODY)
        cat[model.geom_bodyid == table] = GEOM_TABLE
        for i, b in enumerate(self.body):
            cat[model.geom_bodyid == b] = i
        self.geom_cat = cat
        self.task: TaskConfig | None = None
        self.target = 0
        self.init_xy = np.zeros((len(self.names), 2))
        self.held = 0.0
        self.stats = EpisodeStats()
        self._events: dict[str, set] = {}

    def reset(self, data, task: TaskConfig) -> None:
        """Start an episode: remember where every object starts."""
        self.task = task
        self.target = self.names.index(task.object)
        self.init_xy = data.xpos[self.body, :2].copy()
        self.held = 0.0
        self.stats = EpisodeStats(target=task.object)
        self._events = {n: set() for n in self.names if n != task.object}

    def object_states(self, data) -> list[ObjectState]:
        """Every object's :class:`ObjectState` now (needs kinematics and contacts up to date, as after
        ``mj_step``)."""
        n = len(self.names)
        ncon = data.ncon
        hand = np.zeros(n, dtype=bool)
        table = np.zeros(n, dtype=bool)
        if ncon:
            c1 = self.geom_cat[data.contact.geom1[:ncon]]
            c2 = self.geom_cat[data.contact.geom2[:ncon]]
            for a, b in ((c1, c2), (c2, c1)):
                obj_mask = a >= 0
                if obj_mask.any():
                    hand[a[obj_mask & (b == GEOM_HAND)]] = True
                    table[a[obj_mask & (b == GEOM_TABLE)]] = True
        out = []
        for i, spec in enumerate(self.specs):
            b = self.body[i]
            xmat = data.xmat[b]
            pos = data.xpos[b]
            height = float(pos[2] - spec.lowest_point_offset(xmat[6:9]) - obj.TABLE_TOP_Z)
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(xmat[8])))))
            v = data.qvel[self.dof[i] : self.dof[i] + 3]
            out.append(
                ObjectState(
                    height=height,
                    displacement=pos[:2] - self.init_xy[i],
                    tilt_deg=tilt,
                    speed=float(np.linalg.norm(v)),
                    hand_contact=bool(hand[i]),
                    table_contact=bool(table[i]),
                    z=float(pos[2]),
                )
            )
        return out

    def update(self, data, dt: float, fell: bool = False) -> tuple[bool, list[ObjectState]]:
        """Advance the episode by one control step of ``dt`` seconds. Returns (success so far, states)."""
        task = self.task
        assert task is not None, "TaskMonitor.reset() first"
        states = self.object_states(data)
        st = self.stats
        s = states[self.target]
        st.touched |= s.hand_contact
        st.grasped |= s.hand_contact and s.height > EVENT_HEIGHT
        st.max_height = max(st.max_height, s.height)
        if task.kind == "move":
            st.max_progress = max(st.max_progress, move_progress(task, s))
        st.final = s.as_dict()
        st.fell |= fell
        for i, name in enumerate(self.names):
            o = states[i]
            if o.z < obj.TABLE_TOP_Z - OFF_TABLE_DROP and name not in st.off_table:
                st.off_table.append(name)
            if i == self.target:
                continue
            ev = self._events[name]
            if o.height > EVENT_HEIGHT:
                ev.add("lifted")
                if o.hand_contact:
                    st.wrong_object = True
            if float(np.linalg.norm(o.displacement)) > EVENT_DISPLACEMENT:
                ev.add("moved")
            if o.tilt_deg > EVENT_TILT_DEG:
                ev.add("knocked_over")
        st.events = {k: sorted(v) for k, v in self._events.items()}
        if not st.success:
            if success_condition(task, s):
                self.held += dt
                if self.held >= task.hold_seconds - 1e-9:
                    st.success = True
            else:
                self.held = 0.0
        return st.success, states

    @property
    def hard_failure(self) -> bool:
        """An episode that cannot succeed any more: the robot fell or the target left the table."""
        return self.stats.fell or self.stats.target in self.stats.off_table

    def failure_mode(self) -> str | None:
        """The failure mode if the episode ended now (None after success)."""
        assert self.task is not None
        return classify_failure(self.task, self.stats)
