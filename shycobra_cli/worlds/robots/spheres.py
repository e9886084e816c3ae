"""A robot's collision geometry as spheres fixed in its links' frames (the VAMP idea: a few
spheres per link, fitted to the link's collision hull by ``scripts/fit_spheres.py`` and kept
as data in ``data/<robot>_spheres.json``), placed for whole batches of configurations."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .kinematics import LinkFrames
from .urdf import RobotDescription

DATA = Path(__file__).parent / "data"


@dataclass(frozen=True)
class SphereModel:
    """Spheres of a robot: ``link`` (S,) the PyBullet link index each sphere rides on,
    ``centre`` (S, 3) in that link's frame, ``radius`` (S,); ``overshoot`` (S,) how far on
    average its link's spheres stick out of the link's hull (the fit's ``mean_outside_m``)."""

    link: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    overshoot: np.ndarray
    # link pairs (PyBullet indices) that never touch within the joint limits
    # (``scripts/never_colliding.py``): the self-collision test skips them
    never: frozenset[tuple[int, int]] = frozenset()

    @classmethod
    def load(cls, description: RobotDescription, path: str | Path) -> SphereModel:
        data = json.loads(Path(path).read_text())
        link, centre, radius, overshoot = [], [], [], []
        fit = data.get("fit", {})
        for name, spheres in data["links"].items():
            index = description.index(name)
            for x, y, z, r in spheres:
                link.append(index)
                centre.append((x, y, z))
                radius.append(r)
                overshoot.append(fit.get(name, {}).get("mean_outside_m", 0.0))
        pairs = data.get("never_colliding", {}).get("pairs", [])
        never = frozenset(
            tuple(sorted((description.index(a), description.index(b)))) for a, b in pairs
        )
        return cls(
            np.array(link),
            np.array(centre, dtype=float),
            np.array(radius, dtype=float),
            np.array(overshoot, dtype=float),
            never,
        )

    def subset(self, keep: np.ndarray) -> SphereModel:
        return SphereModel(
            self.link[keep], self.centre[keep], self.radius[keep], self.overshoot[keep], self.never
        )

    def place(self, frames: LinkFrames) -> np.ndarray:
        """Root-frame centres (N, S, 3) of every sphere at each configuration (the root's
        spheres, link -1, stay where they are)."""
        n = len(frames.position)
        rotation = np.concatenate([np.broadcast_to(np.eye(3), (n, 1, 3, 3)), frames.rotation], 1)
        position = np.concatenate([np.zeros((n, 1, 3)), frames.position], axis=1)
        k = self.link + 1
        return np.einsum("nsij,sj->nsi", rotation[:, k], self.centre) + position[:, k]


__all__ = ["DATA", "SphereModel"]
