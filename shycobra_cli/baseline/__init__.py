"""Baselines bound on the same skeleton, network and world as SHY-COBRA: SS-Replan*."""

from .ss_replan import bind

__all__ = ["bind"]
