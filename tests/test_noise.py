"""DART noise injection (``vla.rollout.noise``): the process itself, and in the episode loop on the real
environment (executed actions recorded apart from the clean labels, and they reproduce the states)."""

from __future__ import annotations

import numpy as np
import pytest

from vla.errors import ConfigError
from vla.rollout.executor import RecedingExecutor
from vla.rollout.noise import ActionNoise, ActionNoiseConfig
from vla.rollout.runner import run_episode
from vla.sim.robots import LEFT_HAND_SLICE, RIGHT_ARM_SLICE, RIGHT_HAND_SLICE

DT = 1.0 / 30.0


def _trace(noise: ActionNoise, steps: int, phase: str | None = "via") -> np.ndarray:
    zero = np.zeros(31, np.float32)
    return np.stack([noise(zero, phase) for _ in range(steps)])


def test_ou_noise_has_the_configured_std_and_correlation_and_spares_the_fingers():
    cfg = ActionNoiseConfig(std=0.05, tau=0.3)
    noise = ActionNoise(cfg, DT)
    noise.reset(seed=1)
    x = _trace(noise, 20000)
    arm = x[200:, RIGHT_ARM_SLICE]
    assert arm.std() == pytest.approx(0.05, rel=0.1)
    lag1 = np.mean([np.corrcoef(arm[:-1, j], arm[1:, j])[0, 1] for j in range(7)])
    assert lag1 == pytest.approx(np.exp(-DT / 0.3), abs=0.02)
    assert np.all(x[:, LEFT_HAND_SLICE] == 0) and np.all(x[:, RIGHT_HAND_SLICE] == 0)
    white = ActionNoise(ActionNoiseConfig(std=0.05, tau=0.0), DT)
    white.reset(seed=1)
    w = _trace(white, 5000)[:, RIGHT_ARM_SLICE]
    assert abs(np.corrcoef(w[:-1, 0], w[1:, 0])[0, 1]) < 0.05


def test_noise_is_seeded_and_decays_outside_its_phases():
    cfg = ActionNoiseConfig(std=0.05, tau=0.3, phases=["via"])
    a, b = ActionNoise(cfg, DT), ActionNoise(cfg, DT)
    a.reset(seed=7)
    b.reset(seed=7)
    np.testing.assert_array_equal(_trace(a, 50), _trace(b, 50))
    b.reset(seed=8)
    a.reset(seed=7)
    assert not np.array_equal(_trace(a, 50), _trace(b, 50))
    a.reset(seed=7)
    on = _trace(a, 60, "via")
    off = _trace(a, 60, "descend")  # no new noise: the perturbation only decays
    assert np.abs(on[-1]).max() > 0.01
    ratio = np.abs(off[1:]).sum(1) / np.abs(off[:-1]).sum(1)
    np.testing.assert_allclose(ratio, np.exp(-DT / 0.3), rtol=1e-6)
    assert np.abs(off[-1]).max() < 1e-3


def test_episode_split_and_bad_configs():
    cfg = ActionNoiseConfig(std=0.05, episodes_fraction=0.75)
    share = np.mean([cfg.applies_to(i) for i in range(1000)])
    assert share == pytest.approx(0.75, abs=0.01)
    assert np.mean([cfg.applies_to(i) for i in range(8)]) == pytest.approx(0.75, abs=0.13)
    assert not ActionNoiseConfig().enabled and not ActionNoiseConfig().applies_to(0)
    for bad, word in (
        ({"std": -0.1}, "noise.std"),
        ({"std": float("nan")}, "noise.std"),
        ({"tau": -1.0}, "noise.tau"),
        ({"joints": "legs"}, "noise.joints"),
        ({"episodes_fraction": 1.5}, "noise.episodes_fraction"),
    ):
        with pytest.raises(ConfigError, match=word):
            ActionNoiseConfig(**bad)


@pytest.fixture(scope="module")
def env():
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv
    from vla.sim.tasks import load_task

    e = G1TableEnv(SimConfig(image_size=16, cameras=[]), task=load_task("pick_red_cup"))
    yield e
    e.close()


class HoldPolicy:
    """Test input: holds the home posture (one-row chunks), always in the ``via`` phase."""

    chunk_size = 1
    phase = "via"

    def __init__(self, home: np.ndarray) -> None:
        self.home = home.astype(np.float32)

    def reset(self) -> None:
        pass

    def predict_chunk(self, obs):
        return self.home[None]


def test_run_episode_executes_noisy_actions_and_records_clean_labels(env):
    noise = ActionNoise(ActionNoiseConfig(std=0.05, tau=0.3), env.control_dt)
    policy = HoldPolicy(env.home_posture)
    ex = RecedingExecutor(None)
    r = run_episode(env, policy, ex, seed=2, record=True, max_steps=40, action_noise=noise)
    assert r.executed_actions is not None and r.executed_actions.shape == r.actions.shape == (40, 31)
    np.testing.assert_allclose(r.actions, np.repeat(policy.home[None], 40, 0))  # the labels are clean
    diff = r.executed_actions - r.actions
    assert np.abs(diff[:, RIGHT_ARM_SLICE]).max() > 0.01 and np.all(diff[:, RIGHT_HAND_SLICE] == 0)
    # the arm really moved off the posture it was told to hold
    assert np.abs(r.states[-1, RIGHT_ARM_SLICE] - policy.home[RIGHT_ARM_SLICE]).max() > 0.005
    # replaying the executed actions reproduces the states exactly; replaying the labels does not
    clean = run_episode(env, policy, RecedingExecutor(None), seed=2, record=True, max_steps=40)
    assert clean.executed_actions is None
    assert np.abs(clean.states - r.states).max() > 0.005
    env.reset(seed=2)
    states = []
    for a in r.executed_actions:
        states.append(env.state())
        env.step(a, render=False)
    np.testing.assert_array_equal(np.stack(states).astype(np.float32), r.states)
