"""shycobra: SHY-COBRA planning under uncertainty (PDDL + constraints → Fast Downward → PMPNBP)."""

from .binding import BoundPlan, plan_task
from .inference import PMPNBPConfig
from .planner import PlannerConfig
from .planner.symbolic import plan_skeleton
from .task import Task, load_task

__all__ = [
    "BoundPlan",
    "PMPNBPConfig",
    "PlannerConfig",
    "Task",
    "load_task",
    "plan_skeleton",
    "plan_task",
]
__version__ = "0.1.0"
