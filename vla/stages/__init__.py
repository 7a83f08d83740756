"""Thin Hydra stage entry points: each wires shared pieces from vla.sim, vla.data, vla.policies, vla.rollout."""
