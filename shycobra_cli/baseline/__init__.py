"""Baselines bound on the same skeleton, network and world as SHY-COBRA: SS-Replan*."""

from .ss_replan import SSReplanConfig, bind

__all__ = ["SSReplanConfig", "bind"]
