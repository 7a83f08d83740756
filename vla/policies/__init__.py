"""Learned policies (``act``, ``token``, ``tiny``), their encoders, normalization and checkpoints.

Public API (see each module): :class:`VLAPolicy`, :class:`LearnedPolicy`, :class:`Policy`,
:class:`PolicyFeatures`, :class:`Normalization`, :func:`make_policy`, :func:`policy_config_from_dict`,
:func:`save_checkpoint`, :func:`load_policy`, :func:`average_checkpoints`, :func:`unaveraged_checkpoint`,
:func:`quantize_dynamic_int8`.
"""

from vla.policies.base import LearnedPolicy, Policy, PolicyFeatures, VLAPolicy, collate_observations
from vla.policies.checkpoint import (
    average_checkpoints,
    load_policy,
    load_train_state,
    read_features,
    read_meta,
    resolve_checkpoint_dir,
    save_checkpoint,
    state_dict_from_safetensors,
    state_dict_to_safetensors,
    unaveraged_checkpoint,
)
from vla.policies.factory import make_policy, policy_config_from_dict
from vla.policies.normalize import Normalization
from vla.policies.quantize import quantize_dynamic_int8

__all__ = [
    "LearnedPolicy",
    "Normalization",
    "Policy",
    "PolicyFeatures",
    "VLAPolicy",
    "average_checkpoints",
    "collate_observations",
    "load_policy",
    "load_train_state",
    "make_policy",
    "policy_config_from_dict",
    "quantize_dynamic_int8",
    "read_features",
    "read_meta",
    "resolve_checkpoint_dir",
    "save_checkpoint",
    "state_dict_from_safetensors",
    "state_dict_to_safetensors",
    "unaveraged_checkpoint",
]
