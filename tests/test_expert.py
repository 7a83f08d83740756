"""The analytic expert: IK accuracy and limits, minimum-jerk segments, the grasp retry, full episodes.

All on the real simulator (``G1TableEnv``, physics only: no cameras) and the real mink QP.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from vla.errors import ConfigError
from vla.expert import ExpertConfig, ExpertPolicy
from vla.expert.grasp import GraspCheckConfig, GraspState
from vla.expert.ik import HandIK, IKConfig
from vla.expert.planner import Plan, Pose, Segment, min_jerk, min_jerk_velocity, yaw_quat
from vla.rollout.executor import ExecutorConfig, make_executor
from vla.rollout.runner import run_episode
from vla.sim.config import SimConfig
from vla.sim.env import G1TableEnv
from vla.sim.objects import TABLE_GEOM
from vla.sim.randomization import load_condition
from vla.sim.robots import RIGHT_ARM_JOINTS, WAIST_JOINTS, joint_index, load_robot
from vla.sim.tasks import load_task

DT = 1.0 / 30.0


@pytest.fixture(scope="module")
def env():
    e = G1TableEnv(
        SimConfig(cameras=[]),
        load_robot("g1_fixed"),
        load_task("pick_red_cup"),
        load_condition("nominal"),
        render=False,
    )
    yield e
    e.close()


def _kinematic_track(ik: HandIK, qpos: np.ndarray, ticks: int) -> list[np.ndarray]:
    """Feed the IK's solution back as the next state (no physics): the IK's own convergence."""
    out = []
    q = qpos.copy()
    for _ in range(ticks):
        q = ik.solver.solve(q, DT)
        out.append(q.copy())
    return out


def _rot_angle(wxyz_a: np.ndarray, wxyz_b: np.ndarray) -> float:
    return float(2.0 * np.arccos(min(1.0, abs(float(np.dot(wxyz_a, wxyz_b))))))


def test_ik_reaches_a_reachable_target_within_2mm(env):
    env.reset(0)
    ik = HandIK(env.model, IKConfig())
    ik.set_posture(env.data.qpos)
    target, wxyz = np.array([0.40, -0.15, 0.82]), yaw_quat(0.35)
    ik.set_target(target, wxyz)
    _kinematic_track(ik, env.data.qpos, 90)
    pos, got = ik.frame_pose()
    assert np.linalg.norm(pos - target) < 0.002
    assert _rot_angle(got, wxyz) < 0.02


def test_ik_respects_joint_position_and_velocity_limits(env):
    env.reset(0)
    cfg = IKConfig(arm_max_velocity=2.0, waist_max_velocity=1.0)
    ik = HandIK(env.model, cfg)
    ik.set_posture(env.data.qpos)
    ik.set_target(np.array([0.95, -0.7, 1.4]), yaw_quat(1.2))  # far out of reach: limits must bind
    arm = joint_index(env.model, RIGHT_ARM_JOINTS)
    waist = joint_index(env.model, WAIST_JOINTS)
    prev = env.data.qpos.copy()
    hit_limit = False
    for q in _kinematic_track(ik, env.data.qpos, 120):
        for idx, vmax in ((arm, cfg.arm_max_velocity), (waist, cfg.waist_max_velocity)):
            v = q[idx.qpos]
            assert np.all(v >= idx.range[:, 0] - 1e-6) and np.all(v <= idx.range[:, 1] + 1e-6)
            assert np.all(np.abs(v - prev[idx.qpos]) <= vmax * DT + 1e-6)
            hit_limit |= bool(
                np.any(np.isclose(v, idx.range[:, 0], atol=0.03) | np.isclose(v, idx.range[:, 1], atol=0.03))
            )
        prev = q
    assert hit_limit, "the unreachable target should drive some joint to its limit"


def test_ik_keeps_palm_and_forearm_off_the_table(env):
    env.reset(0)
    cfg = IKConfig()
    ik = HandIK(env.model, cfg)
    ik.set_posture(env.data.qpos)
    ik.set_target(np.array([0.42, -0.15, 0.70]), yaw_quat(0.0))  # 5 cm below the table top
    _kinematic_track(ik, env.data.qpos, 120)
    d = ik.solver.configuration.data
    table = env.model.geom(TABLE_GEOM).id
    fromto = np.zeros(6)
    for lim, margin in zip(ik.collision_limits, (cfg.collision_min_distance, cfg.palm_min_distance)):
        for g1, g2 in lim.geom_id_pairs:
            other = g1 if g2 == table else g2
            dist = mujoco.mj_geomDistance(env.model, d, other, table, 0.5, fromto)
            assert dist >= margin - 0.003, (other, dist)
    pos, _ = ik.frame_pose()
    assert pos[2] > 0.74  # the site stopped above the table instead of following the target


def test_min_jerk_segments_start_and_end_at_rest():
    assert min_jerk(0.0) == 0.0 and min_jerk(1.0) == pytest.approx(1.0)
    assert min_jerk_velocity(0.0) == 0.0 and min_jerk_velocity(1.0) == 0.0
    a = Pose(np.array([0.2, -0.2, 1.0]), yaw_quat(0.0))
    b = Pose(np.array([0.4, -0.1, 0.8]), yaw_quat(0.35))
    seg = Segment("over", 2.0, a, b, 0.0, 1.0)
    assert np.allclose(seg.velocity(0.0), 0.0) and np.allclose(seg.velocity(2.0), 0.0)
    assert np.linalg.norm(seg.velocity(1.0)) > 0.1  # it does move in between
    # finite differences agree with the analytic velocity and vanish at both ends
    eps = 1e-4
    for tau in (0.0, 0.5, 1.0, 1.5, 2.0):
        lo, hi = max(tau - eps, 0.0), min(tau + eps, 2.0)
        fd = (seg.sample(hi)[0] - seg.sample(lo)[0]) / (hi - lo)
        assert np.allclose(fd, seg.velocity(tau), atol=1e-3)
    p0, q0, g0 = seg.sample(0.0)
    p1, q1, g1 = seg.sample(2.0)
    assert np.allclose(p0, a.pos) and np.allclose(p1, b.pos) and g0 == 0.0 and g1 == 1.0
    assert np.allclose(q1, b.wxyz, atol=1e-9)
    plan = Plan([seg, Segment("close", 1.0, b, b, 1.0, 1.0)], t0=0.5)
    assert plan.t_end == pytest.approx(3.5)
    assert plan.sample(2.49)[3] == "over" and plan.sample(2.51)[3] == "close"
    assert np.allclose(plan.sample(2.5 - 1e-9)[0], plan.sample(2.5 + 1e-9)[0], atol=1e-6)  # continuous


def test_expert_config_is_validated():
    with pytest.raises(ConfigError):
        ExpertConfig(timing_jitter=0.9)
    with pytest.raises(ConfigError):
        ExpertConfig(grasp_height={"cup": 0.05})
    with pytest.raises(ConfigError):
        ExpertConfig(closed_fingers=[0.0] * 3)
    with pytest.raises(ConfigError):
        IKConfig(solver="no_such_solver")
    with pytest.raises(ConfigError):
        GraspCheckConfig(retries=-1)


def _run(env, task: str, seed: int, record: bool = False, max_steps: int | None = None):
    policy = ExpertPolicy(env)
    executor = make_executor(ExecutorConfig(name="receding", replan_interval=1))
    result = run_episode(
        env, policy, executor, seed, task=load_task(task), record=record, max_steps=max_steps
    )
    return result, policy


@pytest.mark.parametrize("task", ["pick_red_cup", "move_cup_left"])
def test_full_expert_episode_succeeds(env, task):
    result, policy = _run(env, task, seed=3)
    assert result.success, (result.failure_mode, policy.failure, [c.reason for c in policy.grasp.checks])
    assert policy.grasp.state == GraspState.SECURED and policy.grasp.attempts == 1
    assert result.policy_stats["ik_ms_per_tick"] > 0
    if task == "move_cup_left":
        assert result.episode_stats["final"]["displacement"][1] >= 0.10


def test_same_seed_gives_identical_actions_and_seeds_vary(env):
    # 150 steps (5 s): through the via point and over the cup, where the seeds' jitter shows
    a, _ = _run(env, "pick_red_cup", seed=11, record=True, max_steps=150)
    b, _ = _run(env, "pick_red_cup", seed=11, record=True, max_steps=150)
    assert a.actions.shape == (150, 31) and np.array_equal(a.actions, b.actions)
    assert np.array_equal(a.states, b.states)
    # the same scene (env seed 11) with the expert seeded 12: its timing and approach offset differ
    env.reset(11, task=load_task("pick_red_cup"))
    policy = ExpertPolicy(env)
    policy.reset(12)
    other = []
    for _ in range(150):
        other.append(policy.predict_chunk(None)[0])
        env.step(other[-1])
    diff = np.abs(np.asarray(other) - a.actions).max()
    assert diff > 1e-3


def test_failed_grasp_is_retried_from_above(env):
    """The cup is moved 5 cm to the left while the hand descends: the first grasp closes on air, the
    check fails, and the re-grasp over the cup's new spot lifts it."""
    env.reset(5, task=load_task("pick_red_cup"))
    policy = ExpertPolicy(env)
    policy.reset(5)
    j = env.model.joint("cup_joint")
    adr, dof = env.model.jnt_qposadr[j.id], env.model.jnt_dofadr[j.id]
    moved = False
    success = False
    for _ in range(env.max_steps):
        if policy.phase == "descend" and not moved:
            env.data.qpos[adr + 1] += 0.05
            env.data.qvel[dof : dof + 6] = 0.0
            mujoco.mj_forward(env.model, env.data)
            moved = True
        _, _, terminated, truncated, info = env.step(policy.predict_chunk(None)[0])
        success = info["success"]
        if terminated or truncated:
            break
    assert moved and policy.retried
    assert not policy.grasp.checks[0].ok and policy.grasp.checks[-1].ok
    assert success


def _place(env, name: str, xy) -> None:
    """Teleport object ``name`` to ``xy`` (world, m), upright on the table, at rest."""
    j = env.model.joint(f"{name}_joint")
    adr, dof = env.model.jnt_qposadr[j.id], env.model.jnt_dofadr[j.id]
    env.data.qpos[adr : adr + 2] = xy
    env.data.qpos[adr + 3 : adr + 7] = (1.0, 0.0, 0.0, 0.0)
    env.data.qvel[dof : dof + 6] = 0.0
    mujoco.mj_forward(env.model, env.data)


def test_far_right_box_move_turns_or_shifts_the_carry_to_stay_reachable(env):
    """A box in the far-right corner cannot be carried 16.5 cm straight right (FACTS: reach ends near
    y -0.4): the expert picks a pull-back and/or a hand turn whose place pose the IK reaches."""
    env.reset(0, task=load_task("move_box_right"))
    _place(env, "box", (0.54, -0.36))
    policy = ExpertPolicy(env)
    policy.reset(0)
    assert policy.reach_error <= policy.cfg.reach_tolerance
    assert policy.carry_turn < 0 or policy.carry_offset[0] != 0.0
    assert policy.carry_offset[1] <= -0.12  # still far enough to the right for success (10 cm)
    env.reset(0, task=load_task("move_box_right"))
    _place(env, "box", (0.40, -0.20))  # an easy spot: the nominal straight carry
    policy.reset(0)
    assert policy.carry_turn == 0.0 and np.allclose(policy.carry_offset, (0.0, -0.165))


def test_grasp_yaw_moves_the_forearm_away_from_a_neighbour(env):
    """With the bottle where the wrist would be at the cup's nominal yaw (behind and to the right of
    the cup), the expert turns the hand to another yaw that leaves the arm clear of it."""
    env.reset(0, task=load_task("pick_red_cup"))
    _place(env, "cup", (0.50, 0.08))
    _place(env, "bottle", (0.39, 0.0))
    _place(env, "box", (0.45, -0.30))
    policy = ExpertPolicy(env)
    policy.reset(0)
    assert policy.grasp_yaw != policy.cfg.grasp_yaw["cup"]
    geo = policy._geometry("cup")
    assert policy.ik.residual(env.data.qpos, geo.grasp.pos, geo.grasp.wxyz) < 0.005
    assert policy.ik.obstacle_clearance() >= policy.cfg.min_clearance
