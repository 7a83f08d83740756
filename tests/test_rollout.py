"""The shared rollout core: chunk executors, the episode loop and the worker pool (real MuJoCo env)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vla.errors import ConfigError, VLAError
from vla.keys import OBS_HEAD, OBS_STATE, OBS_WRIST, TASK, TIMESTAMP
from vla.rollout.executor import EnsembleExecutor, ExecutorConfig, RecedingExecutor, make_executor
from vla.rollout.runner import EpisodeResult, run_episode
from vla.rollout.workers import EpisodeJob, PolicySpec, RolloutError, RolloutPool, RolloutSpec, run_jobs


class CountingPolicy:
    """Test input: chunk row i predicted at call c is the constant 100 * c + i in every joint, so an
    executed action names the call and the row it came from."""

    def __init__(self, k: int) -> None:
        self.chunk_size = k
        self.calls = 0
        self.resets = 0
        self.seen: list[dict] = []

    def reset(self) -> None:
        self.resets += 1

    def predict_chunk(self, obs):
        self.seen.append(obs)
        c = self.calls
        self.calls += 1
        return np.stack([np.full(31, 100.0 * c + i, np.float32) for i in range(self.chunk_size)])

    def chunk_info(self):
        return {"call": self.calls - 1}


def _drive(executor, policy, steps: int) -> list[float]:
    return [float(executor.act({"t": t}, policy)[0]) for t in range(steps)]


def test_receding_open_loop_runs_whole_chunks():
    ex, p = RecedingExecutor(None), CountingPolicy(4)
    ex.reset()
    assert _drive(ex, p, 6) == [0, 1, 2, 3, 100, 101]
    assert ex.policy_calls == 2 == p.calls


def test_receding_r1_replans_every_step_and_r2_in_between():
    ex, p = RecedingExecutor(1), CountingPolicy(4)
    ex.reset()
    assert _drive(ex, p, 4) == [0, 100, 200, 300]
    assert ex.policy_calls == 4
    ex, p = RecedingExecutor(2), CountingPolicy(4)
    ex.reset()
    assert _drive(ex, p, 5) == [0, 1, 100, 101, 200]
    assert ex.policy_calls == 3


def test_receding_reset_replans_and_counts_from_zero():
    ex, p = RecedingExecutor(None, record=True), CountingPolicy(4)
    ex.reset()
    _drive(ex, p, 2)
    ex.reset()
    assert ex.policy_calls == 0 and ex.records == []
    assert _drive(ex, p, 1) == [100]  # a fresh chunk, not row 2 of the old one


def test_receding_interval_longer_than_chunk_is_refused():
    ex = RecedingExecutor(5)
    ex.reset()
    with pytest.raises(ConfigError, match="exceeds the policy's chunk size 4"):
        ex.act({}, CountingPolicy(4))


def test_ensemble_weights_match_act_formula():
    m, k = 0.5, 3
    ex, p = EnsembleExecutor(m, record=True), CountingPolicy(k)
    ex.reset()
    got = _drive(ex, p, 4)
    # step t is covered by the chunks of calls max(0, t-k+1)..t (oldest first), row t - call
    for t, a in enumerate(got):
        calls = list(range(max(0, t - k + 1), t + 1))
        vals = np.array([100.0 * c + (t - c) for c in calls])
        w = np.exp(-m * np.arange(len(calls)))
        assert a == pytest.approx(float((w * vals).sum() / w.sum()), rel=1e-6)
    assert ex.policy_calls == 4
    # records: call 0 contributed rows 0, 1, 2 (steps 0..2) with the oldest-first weights
    r0 = ex.records[0]
    assert r0.executed == [0, 1, 2]
    w2 = np.exp(-m * np.arange(2))
    w3 = np.exp(-m * np.arange(3))
    assert r0.weights == pytest.approx([1.0, w2[0] / w2.sum(), w3[0] / w3.sum()])
    assert r0.executed_mask.tolist() == [True, True, True]
    assert ex.records[3].executed == [0] and ex.records[3].executed_mask.tolist() == [True, False, False]
    assert ex.records[2].info == {"call": 2}


def test_ensemble_m0_is_plain_mean():
    ex, p = EnsembleExecutor(0.0), CountingPolicy(2)
    ex.reset()
    assert _drive(ex, p, 2) == [0.0, pytest.approx((1.0 + 100.0) / 2)]


def test_receding_records_executed_rows_and_observations():
    ex, p = RecedingExecutor(3, keep_observations=True), CountingPolicy(4)
    ex.reset()
    obs = {"x": np.zeros(2)}
    for _ in range(4):
        ex.act(obs, p)
        obs["x"] += 1  # the record keeps a copy of what the policy saw
    assert [r.executed for r in ex.records] == [[0, 1, 2], [0]]
    assert ex.records[0].executed_mask.tolist() == [True, True, True, False]
    assert ex.records[1].step == 3 and ex.records[1].observation["x"].tolist() == [3, 3]


def test_bad_chunks_and_configs_are_one_line_errors():
    class Bad(CountingPolicy):
        def predict_chunk(self, obs):
            return np.zeros((2, 7), np.float32)

    with pytest.raises(VLAError, match=r"returned shape \(2, 7\)"):
        RecedingExecutor().act({}, Bad(2))
    with pytest.raises(ConfigError):
        ExecutorConfig(name="nope")
    with pytest.raises(ConfigError):
        ExecutorConfig(replan_interval=0)
    with pytest.raises(ConfigError):
        ExecutorConfig(name="ensemble", m=-1.0)
    assert isinstance(make_executor(ExecutorConfig(name="ensemble", m=0.1)), EnsembleExecutor)


def test_executor_configs_compose_through_hydra():
    from hydra import compose, initialize_config_dir
    from hydra.core.config_store import ConfigStore
    from omegaconf import OmegaConf

    from vla.config import CONFIG_DIR

    ConfigStore.instance().store(group="executor", name="executor_schema", node=ExecutorConfig)
    with initialize_config_dir(config_dir=str(CONFIG_DIR / "executor"), version_base=None):
        for name, expect in (("receding", RecedingExecutor), ("ensemble", EnsembleExecutor)):
            raw = compose(config_name=name)
            cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(ExecutorConfig), raw))
            assert isinstance(make_executor(cfg), expect)


# ----------------------------------------------------------------------------------------------------
# the episode loop on the real environment


@pytest.fixture(scope="module")
def env():
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv
    from vla.sim.tasks import load_task

    e = G1TableEnv(SimConfig(image_size=16), task=load_task("all"))
    yield e
    e.close()


class HomeWavePolicy:
    """Test input: chunks of the home posture plus a small seeded wave in the waist, k rows."""

    def __init__(self, home: np.ndarray, k: int = 5) -> None:
        self.home = home.astype(np.float32)
        self.chunk_size = k
        self.seed = None
        self.steps = 0

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.steps = 0

    def predict_chunk(self, obs):
        rows = []
        for i in range(self.chunk_size):
            a = self.home.copy()
            a[0] = 0.2 * np.sin(0.1 * (self.steps + i) + self.seed)
            rows.append(a)
        self.steps += 1
        return np.stack(rows)


def test_run_episode_records_obs_t_and_action_t(env):
    from vla.sim.tasks import load_task

    policy = HomeWavePolicy(env.home_posture, k=4)
    ex = RecedingExecutor(2, record=True)
    r = run_episode(env, policy, ex, seed=3, task=load_task("pick_blue_box"), record=True, max_steps=7)
    assert isinstance(r, EpisodeResult)
    assert r.task == "pick_blue_box" and r.seed == 3 and policy.seed == 3
    assert r.steps == 7 and not r.success and r.failure_mode is not None
    assert r.instruction == load_task("pick_blue_box").instruction
    assert r.actions.shape == (7, 31) and r.states.shape == (7, 31) and r.actions.dtype == np.float32
    assert r.images["head"].shape == (7, 16, 16, 3) and r.images["wrist"].dtype == np.uint8
    # frame 0 is the reset observation: the home posture; action t is the one the executor gave at t
    np.testing.assert_allclose(r.states[0], env.home_posture, atol=1e-5)
    assert r.policy_calls == 4 and [c.executed for c in r.chunks] == [[0, 1], [0, 1], [0, 1], [0]]
    assert len(r.call_seconds) == 4 and all(s >= 0 for s in r.call_seconds)
    np.testing.assert_array_equal(r.actions[2], r.chunks[1].chunk[0])
    assert r.randomization["seed"] == 3 and r.randomization["task"] == "pick_blue_box"
    assert {"env", "policy", "total"} <= set(r.timings) and r.timings["total"] >= r.timings["env"]
    assert r.row()["steps"] == 7 and r.without_arrays().actions is None


def test_run_episode_same_seed_same_frames(env):
    from vla.sim.tasks import load_task

    task = load_task("move_cup_left")

    def once(seed):
        policy = HomeWavePolicy(env.home_posture)
        return run_episode(
            env, policy, RecedingExecutor(None), seed=seed, task=task, record=True, max_steps=6
        )

    a, _, b = once(5), once(6), once(5)
    np.testing.assert_array_equal(a.actions, b.actions)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.images["head"], b.images["head"])
    assert a.randomization == b.randomization
    # policy_seed reseeds only the policy (GRPO: several rollouts from one initial state)
    policy = HomeWavePolicy(env.home_posture)
    c = run_episode(env, policy, RecedingExecutor(), 5, task, record=True, max_steps=6, policy_seed=99)
    assert policy.seed == 99 and c.randomization == a.randomization
    np.testing.assert_array_equal(c.states[0], a.states[0])
    assert not np.array_equal(c.actions, a.actions)


class RecordingPolicy:
    """Test input: holds the home posture and keeps a copy of every observation it is given."""

    chunk_size = 1

    def __init__(self, home: np.ndarray) -> None:
        self.home = home.astype(np.float32)
        self.seen: list[dict] = []

    def reset(self) -> None:
        pass

    def predict_chunk(self, obs):
        self.seen.append(dict(obs))
        return self.home[None]


def test_instruction_override_reaches_the_policy(env):
    policy = RecordingPolicy(env.home_posture)
    r = run_episode(env, policy, RecedingExecutor(), seed=0, instruction="grab the scarlet mug", max_steps=3)
    assert r.instruction == "grab the scarlet mug"
    assert [o[TASK] for o in policy.seen] == ["grab the scarlet mug"] * 3
    assert {OBS_HEAD, OBS_WRIST, OBS_STATE} <= set(policy.seen[0])
    r = run_episode(env, policy, RecedingExecutor(), seed=0, max_steps=1)
    assert r.instruction == env.task.instruction  # the override does not leak into the next episode


# ----------------------------------------------------------------------------------------------------
# the worker pool (the real expert, truncated episodes)


def _spec(**kw) -> RolloutSpec:
    from vla.sim.config import SimConfig
    from vla.sim.tasks import load_task

    return RolloutSpec(sim=SimConfig(image_size=16), task=load_task("all"), **kw)


def _jobs(n: int, steps: int = 8) -> list[EpisodeJob]:
    from vla.sim.tasks import load_task, task_for_episode

    return [
        EpisodeJob(i, 10 + i, task=task_for_episode(load_task("all"), i), max_steps=steps) for i in range(n)
    ]


def test_two_workers_match_in_process_and_are_reused(env):
    from vla.expert.policy import ExpertPolicy

    jobs = _jobs(3)
    with RolloutPool(_spec(record=True), workers=2) as pool:
        pids = [p.pid for p in pool._procs]
        two = sorted(pool.imap(jobs), key=lambda r: r.index)
        assert [r.index for r in two] == [0, 1, 2]
        assert [r.task for r in two] == ["pick_red_cup", "pick_blue_box", "pick_green_bottle"]
        expert = ExpertPolicy(env)
        for job, b in zip(jobs, two):
            a = run_episode(
                env, expert, RecedingExecutor(), job.seed, task=job.task, record=True, max_steps=8
            )
            assert a.seed == b.seed and a.steps == b.steps == 8
            np.testing.assert_array_equal(a.actions, b.actions)
            np.testing.assert_array_equal(a.states, b.states)
            np.testing.assert_array_equal(a.images["wrist"], b.images["wrist"])
            assert b.timings["ik"] > 0  # the expert's IK time is reported
        # a second batch (a GRPO iteration) runs on the same worker processes
        again = list(pool.imap(_jobs(2, steps=3)))
        assert sorted(r.index for r in again) == [0, 1] and [p.pid for p in pool._procs] == pids
        # the consumer walks away mid-batch (e.g. Ctrl-C): the workers are stopped, not leaked
        procs = list(pool._procs)
        it = pool.imap(_jobs(4, steps=4))
        assert next(it).steps == 4
        it.close()
        assert all(not p.is_alive() and p.exitcode is not None for p in procs)


def test_a_job_can_record_its_frames_alone():
    """EpisodeJob.record overrides the spec's (eval records only its video episodes): the other episodes
    keep no frames and are otherwise the same episodes."""
    jobs = _jobs(2, steps=4)
    jobs[1] = dataclasses.replace(jobs[1], record=True)
    lean = {r.index: r for r in run_jobs(_spec(), jobs, workers=1, progress=False)}
    full = {r.index: r for r in run_jobs(_spec(record=True), _jobs(2, steps=4), workers=1, progress=False)}
    assert lean[0].actions is None and not lean[0].images
    assert lean[1].images["head"].shape[0] == 4
    np.testing.assert_array_equal(lean[1].images["head"], full[1].images["head"])
    np.testing.assert_array_equal(lean[1].actions, full[1].actions)
    assert lean[0].steps == full[0].steps and lean[0].success == full[0].success


def test_worker_error_is_one_line_and_pool_stops():
    bad = _jobs(2)
    bad[1] = EpisodeJob(1, -5, task=bad[1].task, max_steps=5)
    pool = RolloutPool(_spec(render=False), workers=2)
    with pytest.raises(RolloutError) as info:
        with pool:
            procs = list(pool._procs)
            list(pool.imap(bad))
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("episode 1 (task pick_blue_box, seed -5) failed in worker")
    assert "seed must be a non-negative integer" in msg
    assert all(not p.is_alive() for p in procs)


def test_policy_factories_outside_vla_are_refused():
    with pytest.raises(VLAError, match="only vla code") as info:
        run_jobs(_spec(policy=PolicySpec("os:system"), render=False), _jobs(1), workers=1, progress=False)
    assert str(info.value).startswith("episode 0 (task pick_red_cup, seed 10) failed")
    with pytest.raises(ConfigError, match="only vla code"):
        _spec(handler="builtins:print")


class SeeingWavePolicy(HomeWavePolicy):
    """Test input: :class:`HomeWavePolicy` that keeps a copy of every observation it is given."""

    def __init__(self, home: np.ndarray, k: int = 5) -> None:
        super().__init__(home, k)
        self.seen: list[dict] = []

    def predict_chunk(self, obs):
        self.seen.append({k: np.array(v, copy=True) for k, v in obs.items() if k != TASK})
        return super().predict_chunk(obs)


def test_cameras_render_only_for_the_policy_calls(env):
    """Between the calls of a receding chunk the env renders nothing; the policy sees the same images
    and the episode is the same as when every frame is recorded (rendered)."""
    from vla.sim.tasks import load_task

    task = load_task("pick_red_cup")

    def once(record: bool):
        policy = SeeingWavePolicy(env.home_posture, k=5)
        env.renderer.reset_timings()
        r = run_episode(env, policy, RecedingExecutor(5), seed=2, task=task, record=record, max_steps=12)
        return r, policy.seen, env.renderer.timings["frames"]

    lazy, seen_lazy, frames_lazy = once(False)
    full, seen_full, frames_full = once(True)
    assert lazy.policy_calls == full.policy_calls == 3  # steps 0, 5 and 10
    cams = len(env.cameras)
    assert frames_lazy == 3 * cams  # the reset observation and the two re-plan steps
    assert frames_full == 13 * cams  # reset + every one of the 12 steps
    for a, b in zip(seen_lazy, seen_full, strict=True):
        assert set(a) == set(b) == {OBS_HEAD, OBS_WRIST, OBS_STATE, TIMESTAMP}
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    # the calls at steps 0, 5 and 10 see the episode time of those steps
    assert [float(o[TIMESTAMP]) for o in seen_lazy] == pytest.approx(
        [0.0, 5 * env.control_dt, 10 * env.control_dt]
    )
    ra, rb = lazy.row(), full.row()
    ra.pop("timings"), rb.pop("timings")
    assert ra == rb
    # the ensemble executor queries every step, so every step is rendered
    env.renderer.reset_timings()
    run_episode(env, HomeWavePolicy(env.home_posture), EnsembleExecutor(0.1), 2, task, max_steps=4)
    assert env.renderer.timings["frames"] == 5 * cams
