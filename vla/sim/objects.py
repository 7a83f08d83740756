"""The table and the three objects on it: sizes (m), masses (kg), nominal colours and spots.

World frame: origin on the floor under the pelvis, x forward, y to the robot's left, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TABLE_TOP_Z = 0.75
"""Height of the table top (m)."""
TABLE_FRONT_X = 0.25
"""x of the table's front edge, the edge nearest the robot (m)."""
TABLE_DEPTH = 0.60
TABLE_WIDTH = 1.10
TABLE_THICKNESS = 0.04
TABLE_CENTER_Y = -0.10
TABLE_BODY = "table"
TABLE_GEOM = "table_top"

FRICTION = (1.0, 0.01, 0.001)
CONDIM = 4


@dataclass(frozen=True)
class ObjectSpec:
    """One graspable object. shape ``cylinder`` (size = radius, half-height) or ``box`` (size = half
    extents); nominal_xy: spot on the table (world, m); rgb: nominal colour (0..1)."""

    name: str
    shape: str
    size: tuple[float, ...]
    mass: float
    rgb: tuple[float, float, float]
    nominal_xy: tuple[float, float]
    color_word: str

    @property
    def half_height(self) -> float:
        """Half the object's height (m) when upright."""
        return self.size[1] if self.shape == "cylinder" else self.size[2]

    @property
    def rest_z(self) -> float:
        """Centre height (m) of the object standing upright on the table."""
        return TABLE_TOP_Z + self.half_height

    def lowest_point_offset(self, rot_z: np.ndarray) -> float:
        """Depth (m) of the object's lowest point below its centre, given the world z row of its
        rotation (``xmat[6:9]``: the world-z components of its body axes)."""
        rz = np.abs(rot_z)
        if self.shape == "box":
            return float(rz @ np.asarray(self.size))
        r, h = self.size
        c = min(1.0, rz[2])
        return float(h * c + r * np.sqrt(max(0.0, 1.0 - c * c)))

    @property
    def geom_name(self) -> str:
        return f"{self.name}_geom"

    @property
    def joint_name(self) -> str:
        return f"{self.name}_joint"


OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("cup", "cylinder", (0.033, 0.05), 0.10, (0.85, 0.12, 0.10), (0.40, -0.02), "red"),
    ObjectSpec("box", "box", (0.025, 0.025, 0.025), 0.10, (0.12, 0.25, 0.85), (0.40, -0.24), "blue"),
    ObjectSpec("bottle", "cylinder", (0.03, 0.095), 0.15, (0.12, 0.70, 0.18), (0.52, -0.13), "green"),
)
OBJECT_BY_NAME: dict[str, ObjectSpec] = {o.name: o for o in OBJECTS}
