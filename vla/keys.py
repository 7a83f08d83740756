"""The canonical key schema, used by every stage (LeRobot naming).

Observation dicts, HDF5 datasets (see ``docs/data_format.md``), LeRobot features and
batched training tensors all use these names.
"""

OBS_HEAD = "observation.images.head"
"""Head camera image, uint8 (H, W, 3) RGB."""
OBS_WRIST = "observation.images.wrist"
"""Right-wrist camera image, uint8 (H, W, 3) RGB."""
OBS_STATE = "observation.state"
"""The 31 upper-body joint positions, float32, radians (order: ``vla.sim.robots.UPPER_BODY_JOINTS``)."""
ACTION = "action"
"""The 31 upper-body joint position targets, float32, radians (same order as the state)."""
TASK = "task"
"""The typed instruction, a str."""
TIMESTAMP = "timestamp"
"""Episode time, float32 seconds since the episode's start (control step t / fps; LeRobot's per-frame
``timestamp``). In every environment observation and training batch; only a policy built with
``time_input`` (``vla.policies.tiny``) reads it."""
TARGET_XY = "aux.target_xy"
"""The task's target object's start position on the table, float32 (2,): world-frame x, y in metres, from
the episode's ``randomization`` (the same in every frame of an episode). A training label (the auxiliary
localization loss, ``policy.aux_target_weight``), never a policy input: not an ``observation.*`` key, so
LeRobot's policies skip it too."""
DRIVEN = "aux.driven"
"""Whether a trained policy drove the episode up to this frame (DAgger collection, the HDF5 attribute
``driven_steps``), bool (1,). There ``action`` is the expert's correction from a state the policy reached,
so the frame's later chunk steps a_t+1.. are the expert's answers along the policy's path, not the
expert's own continuation from s_t (``vla train driven_chunk``). A training label, never a policy input."""
TASK_FEATURES = "task.features"
"""Internal batch key, never stored: the language encoder's output for the batch's instructions, float32
(B, encoder out_dim). A policy given it skips encoding ``task`` (the traced inference graph of
``vla.policies.graph`` takes it as an input, so the instruction is not baked into the graph)."""

CAMERAS = ("head", "wrist")
IMAGE_KEYS = (OBS_HEAD, OBS_WRIST)
STATE_DIM = 31
ACTION_DIM = 31
