"""The kitchen scene (paper Fig. 5), described in one place: every dimension is here.

Metres, world frame, z up, floor at z = 0. Four stations, one per area; the mobile base stands
at a station's base pose and the robot's arm works from there (the base pose is chosen per
region, not inferred: see docs/kitchen.md).

    dining (A) ◄── -x ── [robot start] ── +x ──► grocery cabinet (B)
                         +y: sink (D)   -y: stove (C)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

COUNTER_HEIGHT = 0.90
TABLE_HEIGHT = 0.75
# m above its placement that a released object starts falling from (both the validation and
# the executor): clear of the surface, without a drop that makes a load jump on its carrier
RELEASE_HEIGHT = 0.003
# m each finger opens by to let go of what it holds (both the validation and the executor):
# flung wide open at once, the inner finger of a hand holding the tray's rim hit the load
RELEASE_OPENING = 0.01
# top of the mobile base, where the robot's root link frame stands (``RobotSpec.mount`` from
# its centre: robot.py places the arm so)
BASE_HEIGHT = 0.40
HANDLE_STANDOFF = 0.06  # a drawer's handle bar reaches this far out of its front
HANDLE_DEPTH = 0.01  # m the hand's grasp point is sent in from a handle bar's end
# m the closed fingertips are sent into a button's top to press it; the guarded move stops
# them on contact. The Panda's fingertips reach 9.5 mm beyond its grasp point, which was sent
# to the top; a gripper whose fingertips reach further is sent as much higher (``press_height``):
# with the xArm's (20 mm open, 32.4 closed) at the top, the open fingers straddling the
# button reached down to the counter, and every IK solution was 4.8 mm into it (the model)
PRESS_DEPTH = 0.0095
SPOUT = (-0.12, 1.86, COUNTER_HEIGHT + 0.28)  # the tap's mouth, over the basin's left side
LOAD_MARGIN = 0.01  # m a load keeps from the edge of a flat (rimless) carrier
PLATES = {"plate1": (-1.8, 0.34), "plate2": (-1.8, -0.34)}  # 4 cm clear of the tray


@dataclass(frozen=True)
class Block:
    """An axis-aligned box: centre and full size (m), RGBA colour."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)

    @property
    def top(self) -> float:
        return self.center[2] + self.size[2] / 2

    def xy_bounds(self, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        c, s = np.array(self.center[:2]), np.array(self.size[:2]) / 2 - margin
        return c - s, c + s


@dataclass(frozen=True)
class Container:
    """An open box (basin, saucepan, drawer, tray): inner floor centre, inner size, wall."""

    floor: tuple[float, float, float]  # centre of the inner floor surface
    inner: tuple[float, float, float]  # inner width (x), depth (y), wall height (z)
    wall: float = 0.01
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0)


@dataclass(frozen=True)
class Station:
    """Where the mobile base stands: x, y, yaw (the arm faces +x of this frame)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Movable:
    """An object the robot moves: a cylinder (pear approximated, cup, tray, plate) of radius
    and height, with its grasp family and the band of heights (from its bottom) where the
    fingers may close. Families: ``top`` (hand pointing down over the axis, the fingers
    closing across the body, or across the handle of an object that has one), ``side`` (hand
    horizontal, fingers closing across the body). ``spread``: how far (rad) the direction the
    hand comes from, about the object's axis, may turn from the object's front (its +x); pi
    for any direction. A cup is held by its front (where a handle would be), the tray by the
    handle in its middle, the fingers across it."""

    radius: float
    height: float
    mass: float
    grasp_band: tuple[float, float]
    color: tuple[float, float, float, float]
    grasp: str = "top"
    spread: float = float(np.pi)
    # Coulomb friction (PyBullet's default is 0.5): with 0.5 a pear on the tray slid 11-13 mm
    # when the tray was put down on the table; fruit skin, a tray's mat, rubber feet: 1.0
    friction: float = 1.0
    # a carrier (the tray) is a floor with a raised rim that keeps its load on it: the rim's
    # wall thickness and the floor's (m); 0 for a solid body
    rim: float = 0.0
    floor: float = 0.0
    # the rim is a regular polygon of this many straight sides, ``radius`` to their middles
    # (PyBullet's compound shapes hold 16 parts: the floor, the sides and the handle)
    sides: int = 14
    # a handle standing in the middle of a carrier's floor, the hand pinching it from above:
    # (length along x, thickness along y, top above the bottom) (m). Pinched by its rim a
    # tray tilted about the pinch when lifted (its weight 15 cm out: 6 degrees at 10 N a
    # finger, 1.3 at 40 N); held over its centre of mass it rises level with the hand
    handle: tuple[float, float, float] | None = None
    # N each finger closes with
    grip_force: float = 40.0
    # where loads stand, (x, y, radius) in the object's frame (None: anywhere on its top)
    load_area: tuple[float, float, float] | None = None

    def held_opening(self, pad_inset: float) -> float:
        """Each pad's distance (m) from the hand's centre line when the hand holds the
        object, a pad staying ``pad_inset`` beyond the surface (``Gripper.pad_inset``):
        across its handle if it has one, across the body otherwise."""
        return (self.handle[1] / 2 if self.handle else self.radius) + pad_inset

    @property
    def load_height(self) -> float:
        """Height above the object's bottom where things stood on it rest."""
        return self.floor if self.rim else self.height

    def load_disc(self) -> tuple[float, float, float]:
        """(x, y, radius) in the object's frame of the disc a load's footprint must stay in:
        ``load_area``, else all the top but a margin."""
        return self.load_area or (0.0, 0.0, self.radius - LOAD_MARGIN)


@dataclass(frozen=True)
class Scene:
    stations: dict[str, Station]
    fixtures: dict[str, Block]  # cabinet body, counters, stove, table
    drawers: dict[str, Container]  # closed-position geometry; they slide along -x
    drawer_travel: float
    containers: dict[str, Container]  # basin, saucepan
    surfaces: dict[str, Block]  # where things can stand: counters, table, plates, tray
    buttons: dict[str, Block]  # tap, cook
    movables: dict[str, Movable]
    spout: tuple[float, float, float]  # where the tap's water comes out
    start_poses: dict[str, tuple[float, ...]] = field(default_factory=dict)


def press_height(pressing_fingertip: float) -> float:
    """m above a button's top the grasp point is sent to press it, for closed fingertips
    reaching ``pressing_fingertip`` beyond it (``Gripper.pressing_fingertip``): those
    PRESS_DEPTH into the button."""
    return pressing_fingertip - PRESS_DEPTH


def drawers_holding(scene: Scene, positions: np.ndarray, pulled: bool = True) -> list[str | None]:
    """Per position (N, >=3, world), the drawer whose inside (footprint, floor to rim) holds
    it with the drawer pulled out (``pulled=False``: closed), or None."""
    positions = np.atleast_2d(np.asarray(positions, dtype=float))
    out: list[str | None] = [None] * len(positions)
    for name, d in scene.drawers.items():
        centre = np.array([d.floor[0] - (scene.drawer_travel if pulled else 0.0), d.floor[1]])
        inside = np.all(np.abs(positions[:, :2] - centre) <= np.array(d.inner[:2]) / 2, axis=1)
        z = positions[:, 2]
        inside &= (d.floor[2] - 0.01 <= z) & (z <= d.floor[2] + d.inner[2])
        for i in np.flatnonzero(inside):
            out[i] = name
    return out


def container_parts(
    c: Container,
) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
    """(centre, full size) of the floor and the four walls of an open box."""
    fx, fy, fz = c.floor
    w, d, h = c.inner
    t = c.wall
    return [
        ((fx, fy, fz - t / 2), (w + 2 * t, d + 2 * t, t)),
        ((fx - w / 2 - t / 2, fy, fz + h / 2), (t, d + 2 * t, h)),
        ((fx + w / 2 + t / 2, fy, fz + h / 2), (t, d + 2 * t, h)),
        ((fx, fy - d / 2 - t / 2, fz + h / 2), (w, t, h)),
        ((fx, fy + d / 2 + t / 2, fz + h / 2), (w, t, h)),
    ]


def handle_bar(d: Container) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(centre relative to the drawer's floor centre, full size) of a drawer's handle: a bar
    standing HANDLE_STANDOFF proud of its front (-x) face, halfway up."""
    return (-d.inner[0] / 2 - d.wall - HANDLE_STANDOFF / 2, 0.0, d.inner[2] / 2), (
        HANDLE_STANDOFF,
        0.10,
        0.02,
    )


def counter_ring(scene: Scene) -> list[Block]:
    """The sink's counter top around the basin opening."""
    counter = scene.fixtures["sink-counter"]
    basin = scene.containers["basin"]
    (x0, y0), (x1, y1) = counter.xy_bounds()
    bx, by = basin.floor[0], basin.floor[1]
    hw, hd = basin.inner[0] / 2 + basin.wall, basin.inner[1] / 2 + basin.wall
    t = COUNTER_HEIGHT - counter.top
    z = counter.top + t / 2
    color = counter.color
    return [
        Block(((x0 + bx - hw) / 2, (y0 + y1) / 2, z), (bx - hw - x0, y1 - y0, t), color),
        Block(((bx + hw + x1) / 2, (y0 + y1) / 2, z), (x1 - bx - hw, y1 - y0, t), color),
        Block((bx, (y0 + by - hd) / 2, z), (2 * hw, by - hd - y0, t), color),
        Block((bx, (by + hd + y1) / 2, z), (2 * hw, y1 - by - hd, t), color),
    ]


def default_scene() -> Scene:
    drawer_inner = (0.36, 0.22, 0.10)
    drawer_floor_z = COUNTER_HEIGHT - 0.13
    drawers = {
        f"drawer{i + 1}": Container(
            (1.55, y, drawer_floor_z), drawer_inner, 0.01, (0.55, 0.35, 0.2, 1)
        )
        for i, y in enumerate((-0.26, 0.0, 0.26))
    }
    return Scene(
        stations={
            "start": Station(0.0, 0.0, 0.0),
            "cabinet": Station(0.72, 0.0, 0.0),
            "sink": Station(0.0, 1.25, np.pi / 2),
            "stove": Station(0.0, -1.36, -np.pi / 2),  # the base 4 cm from the counter
            "dining": Station(-1.28, 0.0, np.pi),  # 2 cm from the table
        },
        fixtures={
            "cabinet": Block(
                (1.75, 0.0, COUNTER_HEIGHT / 2 - 0.08),
                (0.5, 0.84, COUNTER_HEIGHT - 0.16),
                (0.45, 0.3, 0.18, 1),
            ),
            "cabinet-top": Block(
                (1.75, 0.0, COUNTER_HEIGHT - 0.01), (0.5, 0.84, 0.02), (0.45, 0.3, 0.18, 1)
            ),
            "sink-counter": Block(
                (0.0, 1.85, (COUNTER_HEIGHT - 0.12) / 2),
                (1.2, 0.6, COUNTER_HEIGHT - 0.12),
                (0.8, 0.8, 0.78, 1),
            ),
            "stove-counter": Block(
                (0.0, -1.95, COUNTER_HEIGHT / 2), (1.2, 0.6, COUNTER_HEIGHT), (0.3, 0.3, 0.32, 1)
            ),
            "dining-table": Block(
                (-1.95, 0.0, TABLE_HEIGHT / 2), (0.8, 1.2, TABLE_HEIGHT), (0.6, 0.45, 0.3, 1)
            ),
            # the tap's spout: a post at the back of the sink, an arm reaching over the basin
            "spout-post": Block(
                (SPOUT[0], 2.06, COUNTER_HEIGHT + 0.16), (0.03, 0.03, 0.32), (0.8, 0.8, 0.85, 1)
            ),
            "spout-arm": Block(
                (SPOUT[0], (SPOUT[1] + 2.075) / 2 - 0.01, SPOUT[2] + 0.015),
                (0.03, 2.075 - SPOUT[1] + 0.02, 0.03),
                (0.8, 0.8, 0.85, 1),
            ),
        },
        drawers=drawers,
        drawer_travel=0.28,
        containers={
            "basin": Container(
                (0.0, 1.82, COUNTER_HEIGHT - 0.10), (0.40, 0.30, 0.10), 0.02, (0.75, 0.78, 0.8, 1)
            ),
            "saucepan": Container(
                (0.15, -1.85, COUNTER_HEIGHT + 0.005),
                (0.22, 0.22, 0.09),
                0.008,
                (0.2, 0.2, 0.22, 1),
            ),
        },
        surfaces={
            # the counter left of the basin
            "sink-top": Block((-0.41, 1.85, COUNTER_HEIGHT - 0.01), (0.38, 0.6, 0.02)),
            # the free end of the stove counter, right of the saucepan (the tray, the cook
            # button and the saucepan take the rest)
            "stove-top": Block((0.44, -1.9, COUNTER_HEIGHT - 0.01), (0.28, 0.5, 0.02)),
            "table-top": Block((-1.95, 0.0, TABLE_HEIGHT - 0.01), (0.8, 1.2, 0.02)),
            # the part of the table between the plates, where the tray goes
            "table-middle": Block((-1.935, 0.0, TABLE_HEIGHT - 0.01), (0.73, 0.4, 0.02)),
            # the plates' tops (plates are not moved by any action)
            **{
                name: Block(
                    (PLATES[name][0], PLATES[name][1], TABLE_HEIGHT + 0.005), (0.14, 0.14, 0.02)
                )
                for name in PLATES
            },
        },
        buttons={
            "tap": Block(
                (0.32, 1.68, COUNTER_HEIGHT + 0.04), (0.04, 0.04, 0.08), (0.8, 0.8, 0.85, 1)
            ),
            "cook": Block(
                (-0.35, -1.75, COUNTER_HEIGHT + 0.01), (0.05, 0.05, 0.02), (0.9, 0.1, 0.1, 1)
            ),
        },
        movables={
            "pear": Movable(0.035, 0.09, 0.15, (0.05, 0.08), (0.75, 0.8, 0.2, 1)),
            "cup": Movable(0.035, 0.10, 0.10, (0.05, 0.08), (0.2, 0.4, 0.8, 1), "side", 0.6),
            # the hand pinches the handle from above, the fingertips 7 mm below the grasp
            # point (above the rim) and the palm 3.5 cm above it (above the handle)
            "tray": Movable(
                0.15,
                0.035,
                0.3,
                (0.04, 0.05),
                (0.65, 0.5, 0.35, 1),
                "top",
                0.0,  # the pads turn the tray to lie along its handle: the hand's yaw is fixed
                rim=0.008,
                floor=0.008,
                handle=(0.04, 0.008, 0.075),
                # loads stand behind the handle, clear of the hand (3.6 cm either side of
                # its fingers' plane, 21 cm across it) and of the rim
                load_area=(-0.094, 0.0, 0.048),
            ),
            "plate1": Movable(0.10, 0.015, 0.2, (0.005, 0.012), (0.95, 0.95, 0.95, 1)),
            "plate2": Movable(0.10, 0.015, 0.2, (0.005, 0.012), (0.95, 0.95, 0.95, 1)),
        },
        spout=SPOUT,
        start_poses={
            "cup": (-0.35, 1.72, COUNTER_HEIGHT, -np.pi / 2),  # its front towards the sink
            "tray": (-0.15, -1.81, COUNTER_HEIGHT, np.pi / 2),  # its front (+x) to the robot
            **{name: (x, y, TABLE_HEIGHT) for name, (x, y) in PLATES.items()},
        },
    )
