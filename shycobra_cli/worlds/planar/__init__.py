"""The planar world: a 2-link arm, discs, regions and pillars on a table seen from above."""

from .world import PlanarWorld

__all__ = ["PlanarWorld"]
