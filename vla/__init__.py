"""vla: typed sentence -> Unitree G1 humanoid motion (collect, convert, train, grpo, eval)."""

__version__ = "0.1.0"
