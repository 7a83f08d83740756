"""The simulation package: configs, scene, randomization, rendering, detectors, the environment API.

Real MuJoCo and real EGL rendering at 64x64; objects are placed by hand through qpos to check the
detectors on exact states.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from vla.errors import ConfigError
from vla.keys import OBS_HEAD, OBS_STATE, OBS_WRIST, TASK, TIMESTAMP
from vla.sim import objects as obj
from vla.sim import randomization
from vla.sim.assets import decimated_mesh, read_stl, weld
from vla.sim.config import ConditionConfig, RobotConfig, SimConfig, TaskConfig, from_dict, to_dict
from vla.sim.env import G1TableEnv
from vla.sim.render import render_reset_png
from vla.sim.robots import UPPER_BODY_JOINTS, joint_index, load_robot
from vla.sim.tasks import (
    FAILURE_MODES,
    EpisodeStats,
    ObjectState,
    classify_failure,
    expand_tasks,
    load_task,
    move_condition,
    pick_condition,
    task_for_episode,
    task_names,
)

SINGLE_TASKS = ["pick_red_cup", "pick_blue_box", "pick_green_bottle", "move_cup_left", "move_box_right"]
SIM64 = SimConfig(image_size=64)


@pytest.fixture(scope="module")
def env():
    e = G1TableEnv(
        SIM64, load_robot("g1_fixed"), load_task("pick_red_cup"), randomization.load_condition("nominal")
    )
    yield e
    e.close()


@pytest.fixture(scope="module")
def phys_env():
    e = G1TableEnv(SimConfig(cameras=[]), task=load_task("all"))
    yield e
    e.close()


# ------------------------------------------------------------------------------------------------
# configs


def test_task_configs_load_with_paraphrases():
    assert set(SINGLE_TASKS) | {"all"} == set(task_names())
    for name in SINGLE_TASKS:
        t = load_task(name)
        assert t.name == name and t.kind in ("pick", "move")
        assert 5 <= len(t.paraphrases) <= 8 and len(set(t.paraphrases)) == len(t.paraphrases)
        assert t.instruction not in t.paraphrases
    assert load_task("pick_red_cup").instruction == "pick up the red cup"
    assert load_task("move_cup_left").direction == "left"
    assert load_task("move_box_right").direction == "right"
    assert [t.name for t in expand_tasks(load_task("all"))] == SINGLE_TASKS
    assert task_for_episode(load_task("all"), 7).name == SINGLE_TASKS[2]


def test_bad_configs_raise_config_error_with_one_line():
    with pytest.raises(ConfigError, match="valid: all, move_box_right") as e:
        load_task("pick_purple_cup")
    assert "\n" not in str(e.value)
    with pytest.raises(ConfigError, match="direction"):
        TaskConfig(name="x", kind="pick", object="cup", direction="left")
    with pytest.raises(ConfigError, match="object"):
        TaskConfig(name="x", kind="pick", object="plate")
    with pytest.raises(ConfigError, match="render_quality"):
        SimConfig(render_quality="ultra")
    with pytest.raises(ConfigError, match="cameras"):
        SimConfig(cameras=["head", "tail"])
    with pytest.raises(ConfigError, match="hue_offset_deg"):
        ConditionConfig(hue_offset_deg=[10.0, -10.0])
    with pytest.raises(ConfigError, match="min_offset"):
        ConditionConfig(position_jitter=[0.1, 0.1], min_offset=0.1)
    with pytest.raises(ConfigError, match="unknown robot"):
        load_robot("g2")
    with pytest.raises(ConfigError, match="robot.collisions must be one of"):
        RobotConfig(collisions="none")
    with pytest.raises(ConfigError):  # unknown key
        from_dict(SimConfig, {"image_sise": 64}, "sim")
    with pytest.raises(ConfigError):  # wrong type
        from_dict(SimConfig, {"image_size": "big"}, "sim")
    assert from_dict(SimConfig, {"image_size": 96}, "sim").image_size == 96


def test_joint_order_matches_the_model_actuators(phys_env):
    m = phys_env.model
    names = [m.actuator(i).name for i in range(12, 43)]
    assert tuple(names) == UPPER_BODY_JOINTS
    idx = joint_index(m)
    assert np.array_equal(idx.actuator, np.arange(12, 43))
    assert phys_env.control_dt == pytest.approx(1 / 30)


# ------------------------------------------------------------------------------------------------
# scene, reset, determinism


@pytest.mark.parametrize("name", SINGLE_TASKS)
def test_scene_builds_and_resets_for_every_task(phys_env, name):
    task = load_task(name)
    obs = phys_env.reset(11, task=task)
    assert phys_env.task.name == name and obs[TASK] == task.instruction
    assert obs[OBS_STATE].shape == (31,) and obs[OBS_STATE].dtype == np.float32
    assert OBS_HEAD not in obs  # physics only
    assert obs[TIMESTAMP] == 0.0 and obs[TIMESTAMP].dtype == np.float32
    cond = phys_env.condition
    xy = {}
    for o in obj.OBJECTS:
        pos, quat = phys_env.object_pose(o.name)
        assert pos[2] == pytest.approx(o.rest_z) and np.allclose(quat, [1, 0, 0, 0])
        assert cond.workspace_x[0] <= pos[0] <= cond.workspace_x[1]
        assert cond.workspace_y[0] <= pos[1] <= cond.workspace_y[1]
        xy[o.name] = pos[:2]
    for a in xy:
        for b in xy:
            if a < b:
                assert np.linalg.norm(xy[a] - xy[b]) >= cond.min_separation
    # a second of holding the home posture disturbs nothing
    for _ in range(30):
        obs, reward, terminated, truncated, info = phys_env.step(phys_env.home_posture)
    assert obs[TIMESTAMP] == pytest.approx(30 * phys_env.control_dt) == pytest.approx(info["time"])
    assert reward == 0.0 and not terminated and not truncated and not info["success"]
    assert all(not ev for ev in info["events"].values())
    assert np.allclose(phys_env.state(), phys_env.home_posture, atol=0.05)


def test_same_seed_same_scene_and_images_different_seed_differs(env):
    a = env.reset(5)
    pose_a = [env.object_pose(n)[0] for n in env.object_names]
    rand_a = env.randomization
    b = env.reset(5)
    pose_b = [env.object_pose(n)[0] for n in env.object_names]
    assert rand_a == env.randomization
    assert all(np.array_equal(p, q) for p, q in zip(pose_a, pose_b))
    for k in (OBS_HEAD, OBS_WRIST, OBS_STATE):
        assert np.array_equal(a[k], b[k])
    # stepping the same actions stays identical
    act = env.home_posture + 0.1
    for _ in range(5):
        oa = env.step(act)[0]
    env.reset(5)
    for _ in range(5):
        ob = env.step(act)[0]
    assert np.array_equal(oa[OBS_STATE], ob[OBS_STATE]) and np.array_equal(oa[OBS_HEAD], ob[OBS_HEAD])
    c = env.reset(6)
    pose_c = [env.object_pose(n)[0] for n in env.object_names]
    assert not any(np.allclose(p, q) for p, q in zip(pose_a, pose_c))
    assert not np.array_equal(a[OBS_HEAD], c[OBS_HEAD])
    assert not np.array_equal(a[OBS_WRIST], c[OBS_WRIST])


def test_observation_shapes_dtypes_and_colours(env):
    obs = env.reset(0)
    for k in (OBS_HEAD, OBS_WRIST):
        assert obs[k].shape == (64, 64, 3) and obs[k].dtype == np.uint8
        assert obs[k].std() > 5  # not a blank image
    assert obs[OBS_STATE].shape == (31,) and obs[OBS_STATE].dtype == np.float32
    assert obs[TASK] == "pick up the red cup"
    head = obs[OBS_HEAD].astype(int)
    red = (head[..., 0] > 120) & (head[..., 1] < 90) & (head[..., 2] < 90)
    assert red.sum() >= 5  # the red cup is in the head camera's view
    # the sampled colours are in the model
    g = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_GEOM, "cup_geom")
    assert np.allclose(env.model.geom_rgba[g, :3], env.randomization["objects"]["cup"]["rgb"])


def test_render_reset_png_writes_side_by_side(env, tmp_path):
    import cv2

    out = render_reset_png(env, 3, tmp_path / "scene.png")
    img = cv2.imread(str(out))
    assert img.shape == (64, 128, 3)
    assert [p.name for p in tmp_path.iterdir()] == ["scene.png"]
    with pytest.raises(ConfigError):
        render_reset_png(env, 3, tmp_path / "scene.jpg")


def test_action_clipping_and_validation(env):
    env.reset(0)
    idx = env.upper_index
    env.step(np.full(31, 100.0))
    assert np.allclose(env.data.ctrl[idx.actuator], idx.range[:, 1])
    env.step(np.full(31, -100.0))
    assert np.allclose(env.data.ctrl[idx.actuator], idx.range[:, 0])
    assert np.allclose(env.clip_action(np.full(31, 100.0)), env.joint_high)
    with pytest.raises(ValueError):
        env.step(np.zeros(30))
    with pytest.raises(ValueError):
        env.step(np.full(31, np.nan))
    with pytest.raises(ConfigError):
        env.reset(-1)


def test_instruction_override_and_task_switch(env):
    env.instruction = "grab the scarlet mug"
    assert env.reset(1)[TASK] == "grab the scarlet mug"
    env.instruction = None
    assert env.reset(1)[TASK] == "pick up the red cup"
    obs = env.reset(2, task=load_task("move_box_right"))
    assert obs[TASK] == "move the box to the right" and env.max_steps == math.ceil(18.0 * 30)
    env.reset(2, task=load_task("pick_red_cup"))
    assert env.task.name == "pick_red_cup"


def test_multi_task_cycles_by_seed(phys_env):
    phys_env.reset(0, task=load_task("all"))
    names = []
    for s in range(5):
        phys_env.reset(s)
        names.append(phys_env.task.name)
    assert names == SINGLE_TASKS


def test_truncation_at_max_steps(phys_env):
    short = TaskConfig(
        name="short_pick",
        kind="pick",
        object="box",
        instruction="pick up the blue box",
        max_seconds=0.2,
        hold_seconds=0.1,
    )
    phys_env.reset(4, task=short)
    assert phys_env.max_steps == 6
    for i in range(6):
        _, _, terminated, truncated, info = phys_env.step(phys_env.home_posture)
        assert not terminated and truncated == (i == 5)
    assert info["failure_mode"] == "no_grasp"
    phys_env.reset(0, task=load_task("all"))


# ------------------------------------------------------------------------------------------------
# randomization


def _spot_offsets(recs):
    """(dx, dy) of each object in ``randomization.sample`` records from its nominal spot (m), one row each."""
    return np.array(
        [
            np.subtract(o["xy"], obj.OBJECT_BY_NAME[k].nominal_xy)
            for r in recs
            for k, o in r["objects"].items()
        ]
    )


def test_nominal_and_randomized_sample_disjoint_ranges():
    nominal = randomization.load_condition("nominal")
    rand = randomization.load_condition("randomized")
    recs = {
        c.name: [randomization.sample(np.random.default_rng(s), c) for s in range(150)]
        for c in (nominal, rand)
    }

    def values(name, f):
        return np.array([v for r in recs[name] for v in f(r)])

    hue_n = values("nominal", lambda r: [o["hue_offset_deg"] for o in r["objects"].values()])
    hue_r = values("randomized", lambda r: [o["hue_offset_deg"] for o in r["objects"].values()])
    assert np.all(np.abs(hue_n) <= 30) and np.all(np.abs(hue_r) >= 30) and np.all(np.abs(hue_r) <= 60)
    assert (hue_r > 0).any() and (hue_r < 0).any()
    for key in ("diffuse", "ambient", "azimuth_deg", "elevation_deg"):
        n = values("nominal", lambda r, k=key: [r["light"][k]])
        r = values("randomized", lambda r, k=key: [r["light"][k]])
        assert not any(randomization.in_bands(v, getattr(nominal, f"light_{key}")) for v in r), key
        assert all(randomization.in_bands(v, getattr(rand, f"light_{key}")) for v in r), key
        assert n.std() > 0
    for name, cond in (("nominal", nominal), ("randomized", rand)):
        off = _spot_offsets(recs[name])
        assert np.all(np.abs(off) <= np.array(cond.position_jitter) + 1e-12)
        cam = values(name, lambda r: [v for c in r["cameras"].values() for v in c["rot_deg"]])
        assert np.all(np.abs(cam) <= max(abs(v) for v in cond.camera_rot_deg))
    off_r = _spot_offsets(recs["randomized"])
    assert np.abs(off_r).max() > 0.10  # randomized reaches beyond nominal's +-10 cm
    import json

    json.dumps(recs["randomized"][0])  # serializable for HDF5 attrs


def test_min_offset_draws_only_the_far_band_and_leaves_other_conditions_unchanged():
    rand = randomization.load_condition("randomized")
    edge = randomization.load_condition("randomized_edge")
    assert edge.min_offset == 0.10 and edge.position_jitter == rand.position_jitter

    def offsets(c, seeds):
        return _spot_offsets([randomization.sample(np.random.default_rng(s), c) for s in seeds])

    off = np.abs(offsets(edge, range(100))).max(axis=1)
    assert off.min() >= 0.10 and off.max() <= 0.15 + 1e-12
    assert (np.abs(offsets(rand, range(100))).max(axis=1) < 0.10).any()
    # min_offset = 0 is one draw per object, as randomized draws: the same seeds give the same layouts
    no_min = ConditionConfig(**{**to_dict(edge), "min_offset": 0.0})
    assert np.array_equal(offsets(no_min, range(20)), offsets(rand, range(20)))


def test_target_only_min_offset_moves_the_task_object_alone():
    target_edge = randomization.load_condition("randomized_target_edge")
    assert target_edge.min_offset_objects == "target"
    names = list(obj.OBJECT_BY_NAME)
    far = {name: [] for name in names}
    for s in range(60):
        target = names[s % len(names)]
        rec = randomization.sample(np.random.default_rng(s), target_edge, target=target)
        for name, off in zip(rec["objects"], np.abs(_spot_offsets([rec])).max(axis=1)):
            far[name].append((name == target, off))
    for name, rows in far.items():
        assert all(off >= 0.10 for is_target, off in rows if is_target), name
        assert any(off < 0.10 for is_target, off in rows if not is_target), name
    with pytest.raises(ConfigError, match="min_offset_objects=target needs the episode's target"):
        randomization.sample(np.random.default_rng(0), target_edge)
    with pytest.raises(ConfigError, match="min_offset_objects"):
        ConditionConfig(position_jitter=[0.15, 0.15], min_offset=0.1, min_offset_objects="every")
    # the environment passes its task's object: the bottle task's bottle lies in the band
    env = G1TableEnv(SimConfig(cameras=[]), task=load_task("pick_green_bottle"), condition=target_edge)
    try:
        for seed in range(4):
            env.reset(seed, render=False)
            off = np.abs(_spot_offsets([env.randomization])).max(axis=1)
            assert dict(zip(env.randomization["objects"], off))["bottle"] >= 0.10
    finally:
        env.close()


def test_condition_files_inherit_through_their_defaults_as_hydra_composes_them(tmp_path, monkeypatch):
    from vla.config import paths
    from vla.config.compose import compose_stage
    from vla.sim.config import load_group

    edge = randomization.load_condition("randomized_edge")
    target_edge = randomization.load_condition("randomized_target_edge")
    rand = to_dict(randomization.load_condition("randomized"))
    # the edge files set only what differs; every other field comes from randomized
    assert to_dict(edge) == {**rand, "name": "randomized_edge", "min_offset": 0.10}
    assert to_dict(target_edge) == {
        **to_dict(edge),
        "name": "randomized_target_edge",
        "min_offset_objects": "target",
    }
    # the loader and the Hydra apps give the same config for every condition file
    for name in randomization.condition_names():
        assert to_dict(compose_stage("collect", [f"condition={name}"]).condition) == to_dict(
            randomization.load_condition(name)
        ), name
    # _self_ first lets the base win; a loop and an unknown base are refused in one line
    (tmp_path / "condition").mkdir()
    (tmp_path / "condition" / "base.yaml").write_text("name: base\nmin_separation: 0.2\n")
    (tmp_path / "condition" / "under.yaml").write_text(
        "defaults: [_self_, base]\nname: under\nmin_separation: 0.1\n"
    )
    (tmp_path / "condition" / "a.yaml").write_text("defaults: [b]\nname: a\n")
    (tmp_path / "condition" / "b.yaml").write_text("defaults: [a]\nname: b\n")
    (tmp_path / "condition" / "orphan.yaml").write_text("defaults: [missing]\nname: orphan\n")
    monkeypatch.setattr(paths, "CONFIG_DIR", tmp_path)
    under = load_group("condition", "under", ConditionConfig)
    assert under.name == "base" and under.min_separation == 0.2
    with pytest.raises(ConfigError, match="condition defaults loop: a -> b -> a"):
        load_group("condition", "a", ConditionConfig)
    with pytest.raises(
        ConfigError, match="unknown condition 'missing' \\(in the defaults of condition/orphan.yaml\\)"
    ):
        load_group("condition", "orphan", ConditionConfig)


def test_camera_pose_jitter_is_small_and_applied(env):
    env.reset(9)
    defaults = env._defaults
    for name in ("head", "wrist"):
        c = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        q0, q1 = defaults.cam_quat[c], env.model.cam_quat[c]
        angle = 2 * math.degrees(math.acos(min(1.0, abs(float(np.dot(q0, q1))))))
        assert 0 < angle <= 2.0 * math.sqrt(3) + 1e-6


# ------------------------------------------------------------------------------------------------
# detectors, on states placed by hand


def _raise_right_arm(env):
    """Joint positions with the right hand well above the table (no physics)."""
    q = env.home_posture.copy()
    j = {n: i for i, n in enumerate(UPPER_BODY_JOINTS)}
    q[j["right_shoulder_pitch_joint"]] = -1.2
    q[j["right_shoulder_roll_joint"]] = -0.2
    q[j["right_elbow_joint"]] = -0.2
    q[j["right_wrist_roll_joint"]] = 1.5
    env.data.qpos[env.upper_index.qpos] = q


def _place(env, name, pos, quat=(1.0, 0.0, 0.0, 0.0)):
    j = mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_JOINT, f"{name}_joint")
    a = env.model.jnt_qposadr[j]
    env.data.qpos[a : a + 3] = pos
    env.data.qpos[a + 3 : a + 7] = quat
    env.data.qvel[env.model.jnt_dofadr[j] : env.model.jnt_dofadr[j] + 6] = 0.0


def _updates(env, n):
    mujoco.mj_forward(env.model, env.data)
    return [env.monitor.update(env.data, env.control_dt)[0] for _ in range(n)]


def _object_in_hand(env, name):
    _raise_right_arm(env)
    mujoco.mj_forward(env.model, env.data)
    palm, _ = env.site_pose(env.palm_site)
    _place(env, name, palm)
    mujoco.mj_forward(env.model, env.data)


def test_pick_detector_lifted_in_hand_holds_for_half_a_second(phys_env):
    phys_env.reset(3, task=load_task("pick_red_cup"))
    _object_in_hand(phys_env, "cup")
    states = phys_env.monitor.object_states(phys_env.data)
    cup = states[0]
    assert cup.hand_contact and not cup.table_contact and cup.height >= 0.05
    flags = _updates(phys_env, 15)
    assert flags == [False] * 14 + [True]  # 15 control steps = 0.5 s
    assert phys_env.failure_mode() is None


def test_pick_detector_resting_object_is_not_success(phys_env):
    phys_env.reset(3, task=load_task("pick_red_cup"))
    assert not any(_updates(phys_env, 30))
    assert phys_env.failure_mode() == "no_grasp"
    # lifted in the air but not touching the hand: not success either
    _place(phys_env, "cup", (0.4, 0.0, 0.95))
    assert not any(_updates(phys_env, 30))


def test_pick_detector_wrong_object_lifted_reports_event(phys_env):
    phys_env.reset(3, task=load_task("pick_red_cup"))
    _object_in_hand(phys_env, "box")
    assert not any(_updates(phys_env, 30))
    stats = phys_env.episode_stats()
    assert "lifted" in stats["events"]["box"] and "moved" in stats["events"]["box"]
    assert stats["events"]["bottle"] == []
    assert phys_env.failure_mode() == "wrong_object"


def test_move_detector_displaced_upright_released(phys_env):
    task = load_task("move_cup_left")
    phys_env.reset(8, task=task)
    start = phys_env.object_start("cup")
    z = obj.OBJECT_BY_NAME["cup"].rest_z - 5e-4  # resting: pressed 0.5 mm into the table top
    # 6 cm to the left: not far enough
    _place(phys_env, "cup", (start[0], start[1] + 0.06, z))
    assert not any(_updates(phys_env, 20))
    assert phys_env.failure_mode() == "stopped_short"
    # 12 cm to the RIGHT: wrong way
    phys_env.reset(8, task=task)
    _place(phys_env, "cup", (start[0], start[1] - 0.12, z))
    assert not any(_updates(phys_env, 20))
    # 12 cm left but lying on its side: knocked over
    phys_env.reset(8, task=task)
    r = obj.OBJECT_BY_NAME["cup"].size[0]
    s = math.sin(math.pi / 4)
    _place(phys_env, "cup", (start[0], start[1] + 0.12, obj.TABLE_TOP_Z + r - 5e-4), (s, s, 0.0, 0.0))
    assert not any(_updates(phys_env, 20))
    assert phys_env.failure_mode() == "knocked_over"
    # 12 cm left, upright, resting, released: success after the hold
    phys_env.reset(8, task=task)
    _place(phys_env, "cup", (start[0], start[1] + 0.12, z))
    flags = _updates(phys_env, 15)
    assert flags[-1] and not any(flags[:-1])
    # the box moves right (-y)
    phys_env.reset(8, task=load_task("move_box_right"))
    bstart = phys_env.object_start("box")
    _place(phys_env, "box", (bstart[0], bstart[1] - 0.12, obj.OBJECT_BY_NAME["box"].rest_z - 5e-4))
    assert _updates(phys_env, 15)[-1]


def test_move_condition_needs_the_hand_released():
    task = load_task("move_cup_left")
    s = ObjectState(
        height=0.0,
        displacement=np.array([0.0, 0.12]),
        tilt_deg=2.0,
        speed=0.0,
        hand_contact=False,
        table_contact=True,
        z=0.8,
    )
    assert move_condition(task, s)
    s.hand_contact = True
    assert not move_condition(task, s)
    s.hand_contact, s.speed = False, 0.2
    assert not move_condition(task, s)
    pick = load_task("pick_red_cup")
    p = ObjectState(
        height=0.06,
        displacement=np.zeros(2),
        tilt_deg=0.0,
        speed=0.0,
        hand_contact=True,
        table_contact=True,
        z=0.9,
    )
    assert not pick_condition(pick, p)  # still touching the table
    p.table_contact = False
    assert pick_condition(pick, p)


def test_failure_classifier_modes():
    pick = load_task("pick_blue_box")
    move = load_task("move_box_right")
    final_rest = {"hand_contact": False, "tilt_deg": 0.0, "displacement": [0.0, 0.0]}
    assert classify_failure(pick, EpisodeStats(target="box", success=True)) is None
    assert classify_failure(pick, EpisodeStats(target="box", fell=True, final=final_rest)) == "fell"
    assert (
        classify_failure(pick, EpisodeStats(target="box", wrong_object=True, final=final_rest))
        == "wrong_object"
    )
    assert classify_failure(pick, EpisodeStats(target="box", final=final_rest)) == "no_grasp"
    assert classify_failure(pick, EpisodeStats(target="box", grasped=True, final=final_rest)) == "dropped"
    held = dict(final_rest, hand_contact=True)
    assert classify_failure(pick, EpisodeStats(target="box", grasped=True, final=held)) == "stopped_short"
    tipped = dict(final_rest, tilt_deg=80.0)
    assert classify_failure(pick, EpisodeStats(target="box", final=tipped)) == "knocked_over"
    knocked = EpisodeStats(target="box", final=final_rest, events={"cup": ["knocked_over"], "bottle": []})
    assert classify_failure(pick, knocked) == "knocked_over"
    fallen = dict(final_rest, tilt_deg=90.0)
    assert (
        classify_failure(pick, EpisodeStats(target="box", grasped=True, off_table=["box"], final=fallen))
        == "dropped"
    )
    assert (
        classify_failure(pick, EpisodeStats(target="box", off_table=["box"], final=fallen)) == "knocked_over"
    )
    short = dict(final_rest, displacement=[0.0, -0.05])
    assert classify_failure(move, EpisodeStats(target="box", touched=True, final=short)) == "stopped_short"
    far_held = dict(final_rest, displacement=[0.0, -0.15], hand_contact=True)
    assert classify_failure(move, EpisodeStats(target="box", grasped=True, final=far_held)) == "timeout"
    assert set(FAILURE_MODES) >= {
        "wrong_object",
        "dropped",
        "no_grasp",
        "stopped_short",
        "knocked_over",
        "timeout",
    }


# ------------------------------------------------------------------------------------------------
# assets, render quality, free pelvis


def test_decimation_welds_and_caches(tmp_path):
    from vla.sim.assets import load_g1_spec, mesh_path

    spec = load_g1_spec()
    src = mesh_path(spec, spec.mesh("right_hand_index_1_link"))
    tris = read_stl(src)
    verts, faces = weld(tris, 1e-4)
    assert len(verts) < len(tris) * 3 / 2  # shared vertices were merged
    v, f = decimated_mesh(src, 0.05, 20, 1e-4, tmp_path)
    assert 20 <= len(f) <= 0.1 * len(tris) and v.dtype == np.float32 and f.max() < len(v)
    cached = list((tmp_path / "meshes").glob("*.npz"))
    assert len(cached) == 1 and not list((tmp_path / "meshes").glob("*.tmp"))
    mtime = cached[0].stat().st_mtime_ns
    v2, f2 = decimated_mesh(src, 0.05, 20, 1e-4, tmp_path)
    assert np.array_equal(v, v2) and np.array_equal(f, f2) and cached[0].stat().st_mtime_ns == mtime


def test_fast_quality_decimates_visuals_only(phys_env):
    from vla.sim.scene import build_model

    fast = phys_env.model
    full, info = build_model(SimConfig(render_quality="full", cameras=[]), RobotConfig())
    assert phys_env.scene_info.visual_faces < 0.05 * info.visual_faces

    def collision_faces(m):
        return sorted(
            int(m.mesh_facenum[m.geom_dataid[g]])
            for g in range(m.ngeom)
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH and m.geom_contype[g] != 0
        )

    assert collision_faces(fast) == collision_faces(full)
    assert fast.vis.quality.shadowsize == 0 and full.vis.quality.shadowsize > 0


def _limb_pairs(m) -> set[tuple[str, str]]:
    """Limb pairs (by body-name class) whose geoms MuJoCo's contype/conaffinity rule lets collide."""

    def limb(g):
        b = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[g])
        for side in ("left", "right"):
            if b.startswith((f"{side}_shoulder", f"{side}_elbow", f"{side}_wrist", f"{side}_hand")):
                return f"{side}_arm"
        if b.startswith(("left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle")):
            return "legs"
        return "body" if b in ("pelvis", "torso_link") else "world"

    geoms = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    pairs = set()
    for i, a in enumerate(geoms):
        for b in geoms[i + 1 :]:
            if (m.geom_contype[a] & m.geom_conaffinity[b]) or (m.geom_contype[b] & m.geom_conaffinity[a]):
                if m.geom_bodyid[a] != m.geom_bodyid[b]:
                    pairs.add(tuple(sorted((limb(a), limb(b)))))
    return pairs


def test_limb_collision_masks_drop_only_contacts_inside_one_limb(phys_env):
    """``collisions=limbs``: the world touches everything, each arm touches the world, torso, legs and
    the other arm but not itself; ``model`` (the default) keeps every pair. The expert's IK collision
    limits see the same geom pairs in both modes."""
    from vla.expert.ik import HandIK
    from vla.sim.scene import build_model

    full = phys_env.model
    limbs_model, _ = build_model(SimConfig(cameras=[]), RobotConfig(collisions="limbs"))
    limbs = _limb_pairs(limbs_model)
    assert limbs == {
        ("world", "world"), ("body", "world"), ("legs", "world"), ("left_arm", "world"),
        ("right_arm", "world"), ("body", "left_arm"), ("body", "right_arm"), ("left_arm", "legs"),
        ("legs", "right_arm"), ("left_arm", "right_arm"),
    }  # fmt: skip
    assert {("left_arm", "left_arm"), ("right_arm", "right_arm"), ("body", "legs")} <= _limb_pairs(full)
    # the same colliding geoms, and the same pairs in every IK limit
    assert [bool(c) for c in full.geom_contype] == [bool(c) for c in limbs_model.geom_contype]
    ik_full, ik_limbs = HandIK(full), HandIK(limbs_model)
    for ik in (ik_full, ik_limbs):
        ik.set_obstacles(["box", "bottle"])
    pairs = [
        [sorted(lim.geom_id_pairs) for lim in ik.collision_limits]
        + [sorted(getattr(lim, "geom_id_pairs", [])) for ls in ik._runtime_limits.values() for lim in ls]
        for ik in (ik_full, ik_limbs)
    ]
    assert pairs[0] == pairs[1] and sum(len(p) for p in pairs[0]) > 0


def test_free_pelvis_robot_stands_with_the_same_action_space():
    robot = RobotConfig(name="g1_standing", fixed_base=False)
    e = G1TableEnv(SimConfig(cameras=[]), robot, load_task("pick_red_cup"))
    try:
        obs = e.reset(0)
        assert e.model.nq == 7 + 43 + 3 * 7 and obs[OBS_STATE].shape == (31,)
        for _ in range(30):
            _, _, terminated, _, info = e.step(e.home_posture)
        assert not info["fell"] and not terminated
        assert e.data.xpos[e.rig.pelvis_body][2] > 0.7
    finally:
        e.close()


def test_step_without_rendering_keeps_physics_identical(env):
    env.reset(12)
    act = env.home_posture + 0.05
    a = [env.step(act)[0] for _ in range(3)]
    env.reset(12)
    b = [env.step(act, render=(i == 2))[0] for i in range(3)]
    assert OBS_HEAD not in b[0] and OBS_HEAD in b[2]
    assert np.array_equal(a[2][OBS_STATE], b[2][OBS_STATE]) and np.array_equal(a[2][OBS_HEAD], b[2][OBS_HEAD])
