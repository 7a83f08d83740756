"""The analytic expert that writes demonstrations: a mink whole-body IK QP (:mod:`vla.expert.ik`)
tracking minimum-jerk task-space plans (:mod:`vla.expert.planner`) with a grasp state machine
(:mod:`vla.expert.grasp`), wrapped as a runner policy (:class:`ExpertPolicy`)."""

from vla.expert.policy import ExpertConfig, ExpertPolicy

__all__ = ["ExpertConfig", "ExpertPolicy"]
