"""The standing G1 (``robot=g1_standing``): free pelvis, legs actuated, whole-body balance layer.

Real MuJoCo and real mink, physics only (no cameras).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vla.errors import ConfigError
from vla.expert import ExpertPolicy
from vla.rollout.executor import ExecutorConfig, make_executor
from vla.rollout.runner import run_episode
from vla.sim.balance import (
    WAIST_PITCH_BOUND,
    WAIST_ROLL_BOUND,
    WholeBodyBalance,
    make_rig,
)
from vla.sim.config import RobotConfig, SimConfig
from vla.sim.env import G1TableEnv
from vla.sim.randomization import load_condition
from vla.sim.robots import LEG_JOINTS, RIGHT_ARM_SLICE, RobotRig, joint_index, load_robot
from vla.sim.tasks import load_task


@pytest.fixture(scope="module")
def env():
    e = G1TableEnv(
        SimConfig(cameras=[]),
        load_robot("g1_standing"),
        load_task("pick_red_cup"),
        load_condition("nominal"),
        render=False,
    )
    yield e
    e.close()


def _tilt_deg(data, body: int) -> float:
    return float(np.degrees(np.arccos(np.clip(data.xmat[body, 8], -1.0, 1.0))))


def test_standing_config_is_free_pelvis_with_the_balance_layer(env):
    cfg = load_robot("g1_standing")
    assert not cfg.fixed_base and cfg.balance == "wholebody" and cfg.leg_kp == 1000.0
    assert isinstance(env.rig, WholeBodyBalance)
    legs = joint_index(env.model, LEG_JOINTS)
    assert np.allclose(env.model.actuator_gainprm[legs.actuator, 0], 1000.0)
    with pytest.raises(ConfigError):
        RobotConfig(balance="no_such_layer")
    with pytest.raises(ConfigError):  # the balance layer needs the free joint
        fixed = G1TableEnv(SimConfig(cameras=[]), load_robot("g1_fixed"), render=False)
        make_rig(RobotConfig(balance="wholebody"), fixed.model, 1 / 30)
    fixed.close()
    assert type(make_rig(load_robot("g1_fixed"), fixed.model, 1 / 30)) is RobotRig


def test_standing_still_for_3_s_does_not_fall(env):
    env.reset(seed=0)
    rig = env.rig
    home = env.home_posture
    feet0 = [env.site_pose(s)[0] for s in ("left_foot", "right_foot")]
    for _ in range(int(round(3.0 / env.control_dt))):
        _, _, terminated, _, info = env.step(home, render=False)
        assert not info["fell"] and not terminated
    d = env.data
    assert d.xpos[rig.pelvis_body, 2] > 0.77  # pelvis height (m) barely changes from 0.79
    assert _tilt_deg(d, rig.pelvis_body) < 3.0
    for site, p0 in zip(("left_foot", "right_foot"), feet0):
        assert np.linalg.norm(env.site_pose(site)[0] - p0) < 0.005  # feet stay put
    # The measured CoM ends over the support polygon with at least 3 cm to spare in x.
    com = d.subtree_com[rig.pelvis_body]
    lo_x, hi_x, lo_y, hi_y = rig.support_box
    assert lo_x + 0.03 < com[0] < hi_x - 0.03 and lo_y + 0.05 < com[1] < hi_y - 0.05
    assert abs(com[0] - rig.support_centre[0]) < 0.02
    assert rig.infeasible == 0


def test_balance_layer_bounds_the_waist_and_passes_the_arms(env):
    env.reset(seed=0)
    target = env.home_posture
    target[1] = 0.4  # waist roll far past the bound
    target[2] = 0.4  # waist pitch far past the bound
    target[17] = -0.3  # right shoulder pitch
    for _ in range(30):
        env.step(target, render=False)
    ctrl = env.data.ctrl[env.rig.upper.actuator]
    assert abs(ctrl[1]) <= WAIST_ROLL_BOUND + 1e-6 and abs(ctrl[2]) <= WAIST_PITCH_BOUND + 1e-6
    assert ctrl[17] == pytest.approx(-0.3)
    assert not env.rig.fallen(env.data)


def test_standing_expert_plans_within_the_balance_layers_waist_speed(env):
    """The expert's IK moves the waist no faster than the balance layer asks (rad/s); the fixed-pelvis
    expert keeps its configured speed. A bound on a joint the IK does not move is refused."""
    from vla.expert.ik import HandIK, IKConfig
    from vla.sim.robots import WAIST_JOINTS, WAIST_SLICE

    standing = ExpertPolicy(env)
    speeds = env.rig.cfg.waist_max_velocity
    assert len(speeds) == 3
    assert env.rig.velocity_bounds == dict(zip(WAIST_JOINTS, speeds, strict=True))
    for n, v in zip(WAIST_JOINTS, speeds, strict=True):
        assert standing.ik.max_velocities[n] == v < IKConfig().waist_max_velocity
    # one tick toward a hand target far forward and low: the waist moves at most bound x dt per joint
    env.reset(seed=0)
    q0 = env.data.qpos.copy()
    waist = joint_index(env.model, WAIST_JOINTS)
    standing.ik.set_posture(q0)
    standing.ik.set_target(np.array([0.62, -0.13, 0.80]), np.array([1.0, 0.0, 0.0, 0.0]))
    q1 = standing.ik.solve(q0, env.control_dt)
    step = np.abs(q1[WAIST_SLICE] - q0[waist.qpos])
    bound = np.asarray(speeds) * env.control_dt
    assert np.any(step > 0.5 * bound)  # it does move the waist
    assert np.all(step <= bound * 1.01)
    fixed = G1TableEnv(SimConfig(cameras=[]), load_robot("g1_fixed"), render=False)
    assert fixed.rig.velocity_bounds == {} and fixed.rig.joint_bounds == {}
    assert ExpertPolicy(fixed).ik.max_velocities["waist_pitch_joint"] == IKConfig().waist_max_velocity
    with pytest.raises(ConfigError, match="not an active joint"):
        HandIK(fixed.model, IKConfig(), max_velocities={"left_knee_joint": 0.5})
    fixed.close()


def test_expert_picks_the_red_cup_standing_without_falling(env):
    policy = ExpertPolicy(env)
    executor = make_executor(ExecutorConfig(name="receding", replan_interval=1))
    result = run_episode(env, policy, executor, seed=3, task=load_task("pick_red_cup"))
    assert result.success, (result.failure_mode, policy.failure)
    assert result.failure_mode is None
    assert not env.rig.fallen(env.data)
    assert _tilt_deg(env.data, env.rig.pelvis_body) < 5.0
    assert result.policy_stats["balance_ms_per_tick"] > 0


def test_a_fall_ends_the_episode_with_failure_mode_fell(env):
    env.reset(seed=0)
    cfg = env.rig.cfg
    saved = cfg.fall_height
    _, _, terminated, _, info = env.step(env.home_posture, render=False)
    assert not info["fell"] and not terminated
    try:  # a fall height above the standing pelvis (0.79 m): the detector must fire and end the episode
        cfg.fall_height = 0.85
        _, reward, terminated, _, info = env.step(env.home_posture, render=False)
    finally:
        cfg.fall_height = saved
    assert info["fell"] and terminated and reward == 0.0
    assert info["failure_mode"] == "fell"


def test_balance_layer_slows_a_fast_waist_command(env):
    """A policy's waist command that jumps 0.25 rad in one step reaches the actuators at most
    ``robot.waist_max_velocity`` x dt per step (rad), and does get there; the fixed-pelvis rig has no
    such bound. A malformed bound is refused at construction."""
    from vla.sim.robots import WAIST_SLICE

    env.reset(seed=0)
    bound = np.asarray(env.rig.cfg.waist_max_velocity) * env.control_dt
    target = env.home_posture
    start = target[WAIST_SLICE].copy()
    target[WAIST_SLICE] = start + np.array([0.25, -0.25, 0.25])
    prev = start.copy()
    for _ in range(int(0.25 / bound.min()) + 10):
        env.step(target, render=False)
        ctrl = env.data.ctrl[env.rig.upper.actuator][WAIST_SLICE]
        assert np.all(np.abs(ctrl - prev) <= bound * 1.01 + 1e-9)
        prev = ctrl.copy()
    assert np.allclose(prev, target[WAIST_SLICE], atol=0.03)
    assert not env.rig.fallen(env.data)
    with pytest.raises(ConfigError, match="waist_max_velocity needs 3 speeds"):
        RobotConfig(name="x", fixed_base=False, balance="wholebody", waist_max_velocity=[0.5, 0.5])
    with pytest.raises(ConfigError, match="waist_max_velocity needs 3 speeds"):
        RobotConfig(name="x", fixed_base=False, balance="wholebody", waist_max_velocity=[0.5, 0.0, 0.5])
    with pytest.raises(ConfigError, match="set robot.balance=wholebody"):
        RobotConfig(name="x", waist_max_velocity=[0.5, 0.5, 0.5])  # balance none would ignore it


def test_close_gate_holds_the_plan_until_the_hand_reaches_the_grasp(env):
    """The standing G1's slow waist leaves the hand lagging its plan. At the start of ``close`` the gate
    holds the plan's clock until the measured grasp site is within ``close_tolerance`` (m) of the grasp
    position, for at most ``close_max_wait`` (s) per attempt; ``close_max_wait=0`` never holds."""
    from vla.expert.policy import ExpertConfig

    def closing_error(cfg: ExpertConfig) -> tuple[float, ExpertPolicy]:
        ex = ExpertPolicy(env, cfg)
        env.reset(seed=4)
        ex.reset(4)
        while True:
            t = ex.plan_time
            t_close = ex.plan.segment_start(ex.plan.find("close"))
            before = env.data.site_xpos[ex.site_id].copy()
            ex.env.step(ex.predict_chunk()[0], render=False)
            if ex.plan_time > t_close >= t:  # this step left the gate
                err = float(np.linalg.norm(before - ex.plan.sample(t_close)[0]))
                return err, ex
            assert ex.time < 10.0, "the plan never reached its close segment"

    err_off, off = closing_error(ExpertConfig(close_max_wait=0.0))
    assert off.waited == 0.0 and off.plan_time == pytest.approx(off.time)
    cfg = ExpertConfig(close_tolerance=0.012, close_max_wait=2.0)
    err_on, on = closing_error(cfg)
    assert err_off > cfg.close_tolerance  # without the gate the fingers start closing short of the cup
    assert on.waited > 0.1 and on.plan_time == pytest.approx(on.time - on.waited)
    assert err_on < err_off
    assert err_on <= cfg.close_tolerance or on.waited >= cfg.close_max_wait - env.control_dt
    assert on.stats()["close_wait_seconds"] == on.waited
    with pytest.raises(ConfigError, match="close_tolerance"):
        ExpertConfig(close_tolerance=0.0)
    with pytest.raises(ConfigError, match="close_max_wait"):
        ExpertConfig(close_max_wait=-1.0)


def test_balance_layer_lets_the_com_lean_sideways_within_its_band(env):
    """The CoM target is the support polygon's centre (ramp) plus the sideways CoM shift of the commanded
    upper body on the reset legs, clipped to COM_Y_BAND (m); the home posture shifts nothing. A lean to
    the right moves the target right, and the robot stands through it."""
    from vla.sim.balance import COM_Y_BAND

    env.reset(seed=0)
    rig = env.rig
    target = env.home_posture
    assert np.allclose(rig.com_lean(target), 0.0, atol=1e-9)
    target[1] = 0.3  # waist roll: positive leans the torso to the robot's right (-y), as far-right reaches do
    target[17] = -0.8  # right arm forward
    lean = rig.com_lean(target)
    assert lean[0] == 0.0 and lean[2] == 0.0 and -COM_Y_BAND - 1e-12 <= lean[1] < -0.005
    for _ in range(45):
        env.step(target, render=False)
    goal = rig.com_task.target_com
    assert goal == pytest.approx(rig.com_target(rig._t) + lean)
    assert abs(rig.reference_com()[1] - goal[1]) < 0.01  # the QP reaches it
    assert not env.rig.fallen(env.data)


def test_a_blocked_descent_re_grasps_instead_of_pushing(env):
    """On this seed the standing G1's hand lands on the bottle's top on the way down. The expert sees the
    grasp site held above its plan while touching the bottle, re-plans a re-grasp from there (the hand
    re-opens and rises) instead of pushing on, and the robot does not fall. With a block tolerance no
    lag reaches, the same descent pushes on into the bottle."""
    from vla.expert.policy import ExpertConfig

    executor = make_executor(ExecutorConfig(name="receding", replan_interval=1))
    bottle = load_task("pick_green_bottle")
    policy = ExpertPolicy(env)
    result = run_episode(env, policy, executor, seed=7, task=bottle)
    assert policy.blocked >= 1 and policy.retried
    assert result.policy_stats["blocked_descents"] == policy.blocked
    assert result.failure_mode != "fell" and not env.rig.fallen(env.data)
    assert [s.name for s in policy.plan.segments[:2]] == ["reopen", "rise"]
    blind = ExpertPolicy(env, ExpertConfig(block_tolerance=0.19))
    run_episode(env, blind, executor, seed=7, task=bottle, max_steps=int(5.5 / env.control_dt))
    assert blind.blocked == 0
    lag = env.data.site_xpos[blind.site_id, 2] - blind.plan.sample(blind.plan_time)[0][2]
    assert lag > ExpertConfig().block_tolerance  # it pressed on while held above its plan
    with pytest.raises(ConfigError, match="block_tolerance"):
        ExpertConfig(block_tolerance=0.0)


def _standing(ankle_feedback) -> RobotConfig:
    """The standing robot with these ankle gains and the arm yield off (the ankle strategy alone, as its
    measurements were made)."""
    return dataclasses.replace(
        load_robot("g1_standing"), ankle_feedback=list(ankle_feedback), arm_yield_margin=0.0
    )


def test_ankle_strategy_adds_the_measured_pelvis_pitch_to_the_ankle_targets(env):
    """From the same state, the rig with ``ankle_feedback [kp, kd]`` writes ankle pitch targets that
    differ from the rig without it by kp * pitch + kd * pitch rate (rad, the pelvis's measured pitch and
    its body-frame rate), clipped to ANKLE_FEEDBACK_LIMIT; every other actuator target is the same."""
    import copy

    import mujoco

    from vla.sim.balance import ANKLE_FEEDBACK_LIMIT, ANKLE_PITCH

    kp, kd = 1.5, 0.1
    on = make_rig(_standing([kp, kd]), env.model, env.control_dt)
    off = make_rig(_standing([0.0, 0.0]), env.model, env.control_dt)
    env.reset(seed=0)
    home = env.home_posture
    for pitch, rate in ((0.02, 0.1), (-0.01, -0.3), (0.2, 0.0)):
        data = [copy.copy(env.data), copy.copy(env.data)]
        for rig, d in zip((on, off), data):
            rig.reset(d)
            quat = np.empty(4)
            mujoco.mju_axisAngle2Quat(quat, np.array([0.0, 1.0, 0.0]), pitch)
            d.qpos[rig.free_qpos + 3 : rig.free_qpos + 7] = quat
            d.qvel[rig.free_dof + 4] = rate
            tilt, omega = rig.pelvis_tilt(d)
            assert tilt == pytest.approx([0.0, pitch, 0.0], abs=1e-9)
            assert omega == pytest.approx([0.0, rate, 0.0])
            rig.command(d, home)
        diff = data[0].ctrl - data[1].ctrl
        expect = np.clip(kp * pitch + kd * rate, -ANKLE_FEEDBACK_LIMIT, ANKLE_FEEDBACK_LIMIT)
        ankles = on.legs.actuator[list(ANKLE_PITCH)]
        assert diff[ankles] == pytest.approx([expect, expect])
        assert np.allclose(np.delete(diff, ankles), 0.0)
    with pytest.raises(ConfigError, match="ankle_feedback needs"):
        _standing([1.5])
    with pytest.raises(ConfigError, match="ankle_feedback needs"):
        _standing([-1.0, 0.0])
    with pytest.raises(ConfigError, match="ankle_feedback needs"):
        _standing(["stiff", 0.0])
    with pytest.raises(ConfigError, match="set robot.balance=wholebody"):
        RobotConfig(name="x", ankle_feedback=[1.5, 0.1])  # balance none would ignore it


def test_ankle_strategy_damps_a_backward_push():
    """A 30 N backward push on the torso for 0.3 s (world -x): with the ankle strategy the pelvis tilts
    less than half as far as with the kinematic reference alone (measured: 0.68 against 1.93 deg), and
    both stand through it."""
    peaks = []
    for gains in ((1.5, 0.1), (0.0, 0.0)):
        e = G1TableEnv(SimConfig(cameras=[]), _standing(gains), load_task("pick_red_cup"), render=False)
        e.reset(seed=0)
        torso = e.model.body("torso_link").id
        peak = 0.0
        for k in range(int(round(3.0 / e.control_dt))):
            t = k * e.control_dt
            e.data.xfrc_applied[torso, :3] = (-30.0, 0.0, 0.0) if 1.0 <= t < 1.3 else (0.0, 0.0, 0.0)
            _, _, _, _, info = e.step(e.home_posture, render=False)
            assert not info["fell"]
            peak = max(peak, _tilt_deg(e.data, e.rig.pelvis_body))
        peaks.append(peak)
        e.close()
    assert peaks[0] < 0.5 * peaks[1] and peaks[1] > 1.0


def _arms_into_the_table(e: G1TableEnv) -> np.ndarray:
    """The home posture with the waist pitched 0.3 rad forward and both shoulders pitched 0.6 rad
    forward: the hands press down into the table in front of the feet (31 targets, rad)."""
    from vla.sim.robots import UPPER_BODY_JOINTS

    cmd = e.home_posture.copy()
    for name, delta in (("left_shoulder_pitch_joint", -0.6), ("right_shoulder_pitch_joint", -0.6)):
        cmd[UPPER_BODY_JOINTS.index(name)] += delta
    cmd[UPPER_BODY_JOINTS.index("waist_pitch_joint")] = 0.3
    return cmd


def test_arm_yield_keeps_the_robot_standing_when_its_hands_press_on_the_table():
    """Arms driven down into the table over 1 s (:func:`_arms_into_the_table`) tip the robot backward
    over its heels with the kinematic reference alone (measured: a fall after 83 control steps). With
    ``arm_yield_margin`` 0.03 the arms yield once the centre of pressure nears the heels and the robot
    stands through 5 s of the same command (measured: 0.1 deg of pelvis pitch); the episode statistics
    count the yielding steps."""
    outcomes = []
    for margin in (0.0, 0.03):
        robot = dataclasses.replace(load_robot("g1_standing"), arm_yield_margin=margin)
        e = G1TableEnv(SimConfig(cameras=[]), robot, load_task("pick_red_cup"), render=False)
        e.reset(seed=0)
        home, cmd = e.home_posture, _arms_into_the_table(e)
        fell, peak = False, 0.0
        for k in range(int(round(5.0 / e.control_dt))):
            _, _, _, _, info = e.step(home + min(1.0, k * e.control_dt) * (cmd - home), render=False)
            peak = max(peak, _tilt_deg(e.data, e.rig.pelvis_body))
            if info["fell"]:
                fell = True
                break
        cop, touching = e.rig.contacts(e.data)
        inside = e.rig.edge_distance(cop)
        outcomes.append((fell, peak, e.episode_stats().get("arm_yield_steps"), touching.all(), inside))
        e.close()
    (fell_off, _, steps_off, _, _), (fell_on, peak_on, steps_on, touching_on, inside_on) = outcomes
    assert fell_off and steps_off is None
    assert not fell_on and peak_on < 2.0 and steps_on > 0 and touching_on and inside_on > 0


def test_arm_yield_leaves_the_command_alone_while_no_arm_touches_anything(env):
    """From the reset state (nothing pressed, the centre of pressure well inside), the rig with the arm
    yield writes the same actuator targets as the rig without it, for the home posture and for a reach;
    and the yield's margin is checked at construction."""
    import copy

    standing = load_robot("g1_standing")
    assert standing.arm_yield_margin == 0.03  # on by default (configs/robot/g1_standing.yaml)
    on = make_rig(standing, env.model, env.control_dt)
    off = make_rig(dataclasses.replace(standing, arm_yield_margin=0.0), env.model, env.control_dt)
    env.reset(seed=0)
    reach = env.home_posture.copy()
    reach[RIGHT_ARM_SLICE.start] -= 0.3  # right shoulder pitch forward, in the air
    for target in (env.home_posture, reach):
        data = [copy.copy(env.data), copy.copy(env.data)]
        for rig, d in zip((on, off), data, strict=True):
            rig.reset(d)
            rig.command(d, target)
        assert np.array_equal(data[0].ctrl, data[1].ctrl)
        assert on.arm_share.tolist() == [1.0, 1.0] and on.episode_stats() == {"arm_yield_steps": 0}
        assert off.episode_stats() == {}
    for bad in (-0.01, 0.05, float("nan")):
        with pytest.raises(ConfigError, match="arm_yield_margin must be"):
            dataclasses.replace(load_robot("g1_standing"), arm_yield_margin=bad)
    with pytest.raises(ConfigError, match="set robot.balance=wholebody"):
        RobotConfig(name="x", arm_yield_margin=0.03)


@pytest.mark.slow
def test_every_stage_runs_unchanged_with_the_standing_robot(tmp_path):
    """collect -> convert -> train -> eval -> grpo with ``robot=g1_standing`` (the real CLI, small sizes);
    the checkpoint carries its robot, so a fixed-pelvis eval refuses it even with the dataset gone."""
    import json
    import shutil

    from cli_helpers import ok, one_error_line, vla

    from vla.data.episodes import list_episodes, read_episode

    small = ["sim.image_size=32", "task=pick_red_cup", "progress=false"]
    raw, ds, ck = tmp_path / "raw", tmp_path / "ds", tmp_path / "ck"
    ok(vla("collect", "robot=g1_standing", "episodes=1", "seed=0", "workers=1", f"out={raw}", *small))
    (episode,) = list_episodes(raw)
    ep = read_episode(episode, images=False)
    assert ep.robot == "g1_standing" and ep.success
    ok(vla("convert", f"raw={raw}", f"out={ds}", "seed=0", "progress=false"))
    assert json.loads((ds / "meta/info.json").read_text())["robot_type"] == "g1_standing"
    train = ["policy=tiny", "policy.head=tokens", "steps=2", "batch_size=4", "val_episodes=0"]
    ok(vla("train", *train, f"dataset={ds}", f"out={ck}", "seed=0", "wandb.mode=disabled", "progress=false"))
    meta = json.loads((ck / "checkpoints/last/meta.json").read_text())
    assert meta["robot"] == "g1_standing" and meta["fps"] == 30

    # the untrained policy's arm sweeps knock the objects over within 2 s; the balance layer keeps it up
    run = ["task.max_seconds=2", "seed=100000", "workers=1", *small]
    ok(vla("eval", "robot=g1_standing", f"checkpoint={ck}", "episodes=1", f"out={tmp_path / 'ev'}", *run))
    (row,) = [json.loads(x) for x in (tmp_path / "ev/episodes.jsonl").read_text().splitlines()]
    assert row["failure_mode"] != "fell" and not row["stats"]["fell"], row
    grpo = ["iterations=1", "groups=1", "group_size=2", "group_budget=2", "wandb.mode=disabled"]
    ok(vla("grpo", "robot=g1_standing", f"checkpoint={ck}", f"out={tmp_path / 'grpo'}", *grpo, *run))
    assert json.loads((tmp_path / "grpo/checkpoints/last/meta.json").read_text())["robot"] == "g1_standing"

    shutil.rmtree(ds)  # the check must not depend on the dataset being there
    for src in (ck, tmp_path / "grpo"):
        line = one_error_line(vla("eval", f"checkpoint={src}", "episodes=1", f"out={tmp_path / 'x'}", *run))
        assert "robot g1_standing (checkpoint's dataset) vs robot=g1_fixed" in line, line
    assert not (tmp_path / "x").exists()
