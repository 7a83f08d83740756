"""DAgger collection (``vla.rollout.driver``): a trained checkpoint drives the real environment until the
episode's handover step while the real expert labels every step from the measured state."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from policy_helpers import save_tiny_checkpoint

from vla.errors import ConfigError
from vla.rollout.driver import DriverConfig, PolicyDriver
from vla.rollout.executor import RecedingExecutor
from vla.rollout.runner import run_episode
from vla.rollout.workers import checkpoint_policy

IMAGE = 32
STEPS = 40


@pytest.fixture(scope="module")
def env():
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv
    from vla.sim.tasks import load_task

    e = G1TableEnv(SimConfig(image_size=IMAGE), task=load_task("pick_red_cup"))
    yield e
    e.close()


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory) -> Path:
    return save_tiny_checkpoint(tmp_path_factory.mktemp("driver") / "ckpt", IMAGE, seed=0)


def _episode(env, checkpoint: Path, handover: float, seed: int = 3):
    from vla.expert.policy import ExpertPolicy

    cfg = DriverConfig(checkpoint=str(checkpoint), handover=[handover, handover])
    driver = PolicyDriver(cfg, checkpoint_policy(env, str(checkpoint)), env.control_dt)
    expert = ExpertPolicy(env)
    return run_episode(env, expert, RecedingExecutor(None), seed, record=True, max_steps=STEPS, driver=driver)


def _expert_alone(env, seed: int = 3):
    from vla.expert.policy import ExpertPolicy

    return run_episode(env, ExpertPolicy(env), RecedingExecutor(None), seed, record=True, max_steps=STEPS)


def test_the_policy_drives_until_the_handover_and_the_expert_labels_every_step(env, checkpoint):
    r = _episode(env, checkpoint, handover=0.5)  # 15 control steps at 30 Hz
    assert r.driven_steps == 15 and r.steps == STEPS
    ex, labels = r.executed_actions, r.actions
    assert ex is not None and ex.shape == labels.shape == (STEPS, 31)
    # the untrained policy's targets are not the expert's; from the handover on the expert's are executed
    assert np.abs(ex[:15] - labels[:15]).max() > 0.05
    np.testing.assert_array_equal(ex[15:], labels[15:])
    # the robot went where the policy sent it: the expert alone from the same seed visits other states
    alone = _expert_alone(env)
    assert alone.executed_actions is None and alone.driven_steps == 0
    np.testing.assert_array_equal(alone.states[0], r.states[0])
    assert np.abs(alone.states[15] - r.states[15]).max() > 0.01
    # and the expert's labels answer the states the policy reached (they differ from its own path's)
    assert np.abs(alone.actions[14] - labels[14]).max() > 1e-3
    # the same seed gives the same episode
    again = _episode(env, checkpoint, handover=0.5)
    np.testing.assert_array_equal(again.executed_actions, ex)
    np.testing.assert_array_equal(again.actions, labels)


def test_handover_at_zero_is_the_expert_alone(env, checkpoint):
    r = _episode(env, checkpoint, handover=0.0)
    alone = _expert_alone(env)
    assert r.driven_steps == 0
    np.testing.assert_array_equal(r.executed_actions, alone.actions)
    np.testing.assert_array_equal(r.states, alone.states)


def test_handover_times_are_drawn_per_episode_from_the_seed(checkpoint):
    cfg = DriverConfig(checkpoint=str(checkpoint), handover=[1.0, 4.0])

    class Hold:
        chunk_size = 1

        def reset(self):
            pass

        def predict_chunk(self, obs):
            return np.zeros((1, 31), np.float32)

    d = PolicyDriver(cfg, Hold(), 1.0 / 30.0)
    steps = []
    for seed in range(40):
        d.reset(seed)
        steps.append(d.handover_step)
    assert min(steps) >= 30 and max(steps) <= 120 and len(set(steps)) > 20
    d.reset(7)
    first = d.handover_step
    d.reset(7)
    assert d.handover_step == first
    assert [cfg.applies_to(i) for i in range(4)] == [True] * 4
    half = DriverConfig(checkpoint=str(checkpoint), episodes_fraction=0.5)
    assert abs(sum(half.applies_to(i) for i in range(100)) - 50) <= 1  # balanced (low discrepancy)
    assert not DriverConfig().enabled and not DriverConfig().applies_to(0)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"handover": [2.0, 1.0]}, "driver.handover"),
        ({"handover": [-1.0, 1.0]}, "driver.handover"),
        ({"handover": [1.0]}, "driver.handover"),
        ({"handover": [0.0, float("nan")]}, "driver.handover"),
        ({"episodes_fraction": 1.5}, "driver.episodes_fraction"),
        ({"checkpoint": "expert"}, "the expert already labels"),
        ({"checkpoint": "/nonexistent/run"}, "driver.checkpoint=/nonexistent/run does not exist"),
    ],
)
def test_bad_driver_configs_are_refused(kwargs, needle, checkpoint):
    with pytest.raises(ConfigError, match=needle):
        DriverConfig(**{"checkpoint": str(checkpoint), **kwargs})
