"""The config nodes every simulated stage shares: task, robot, condition (randomization) and sim."""

from __future__ import annotations

from dataclasses import dataclass, field

from vla.errors import ConfigError
from vla.sim.config import ConditionConfig, RobotConfig, SimConfig, TaskConfig


@dataclass
class SceneStageConfig:
    """Base of the collect, eval, grpo and render configs (Hydra groups ``task/``, ``robot/``,
    ``condition/``)."""

    task: TaskConfig = field(default_factory=TaskConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    condition: ConditionConfig = field(default_factory=ConditionConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    seed: int = 0

    def check_run_fields(self) -> None:
        """The fields collect and eval share: episodes >= 1, seed >= 0, workers >= 1, 0 <= shard < shards."""
        if int(self.episodes) < 1:
            raise ConfigError(f"episodes must be >= 1, got {self.episodes}")
        if int(self.seed) < 0:
            raise ConfigError(f"seed must be >= 0, got {self.seed}")
        if int(self.workers) < 1:
            raise ConfigError(f"workers must be >= 1, got {self.workers}")
        if int(self.shards) < 1 or not 0 <= int(self.shard) < int(self.shards):
            raise ConfigError(f"need 0 <= shard < shards, got shard={self.shard} shards={self.shards}")
