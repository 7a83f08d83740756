"""The config nodes every simulated stage shares: task, robot, condition (randomization) and sim."""

from __future__ import annotations

from dataclasses import dataclass, field

from vla.sim.config import ConditionConfig, RobotConfig, SimConfig, TaskConfig


@dataclass
class SceneStageConfig:
    """Base of the collect, eval, grpo and render configs (Hydra groups ``task/``, ``robot/``, ``condition/``)."""

    task: TaskConfig = field(default_factory=TaskConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    condition: ConditionConfig = field(default_factory=ConditionConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    seed: int = 0
