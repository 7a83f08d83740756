"""Thin Hydra stage entry points: each wires shared pieces of vla.sim, vla.data, vla.policies, vla.rollout."""
