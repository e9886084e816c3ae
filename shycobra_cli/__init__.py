"""shycobra: SHY-COBRA planning under uncertainty (PDDL + constraints → Fast Downward → PMPNBP)."""

from .planner import PlannerConfig
from .planner.symbolic import plan_skeleton
from .task import Task, load_task

__all__ = ["PlannerConfig", "Task", "load_task", "plan_skeleton"]
__version__ = "0.1.0"
