"""The collision world: a pymunk space holding the static scene, the ego car and the pedestrians.

Motion is kinematic (the bicycle model and the scripted walkers move the bodies); pymunk answers the contact
questions through space queries (``shape_query``), which behave the same on pymunk 6.6+ and 7. No collision handlers
are used (pymunk 7 changed that API).
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from .layout import KIND_VEHICLE, Box, Scene
from .pedestrians import PEDESTRIAN_RADIUS
from .vehicle import VehicleParams

# Collision types tell what the ego touched.
CT_EGO = 1
CT_VEHICLE = 2
CT_OBSTACLE = 3
CT_PEDESTRIAN = 4
CONTACT_NAMES = {CT_VEHICLE: "vehicle", CT_OBSTACLE: "obstacle", CT_PEDESTRIAN: "pedestrian"}


def _box_vertices(length: float, width: float) -> list[tuple[float, float]]:
    hl, hw = length / 2.0, width / 2.0
    return [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)]


class CollisionWorld:
    """Static scene + kinematic ego + kinematic pedestrians in one pymunk space."""

    def __init__(self, scene: Scene, params: VehicleParams, max_pedestrians: int) -> None:
        self.space = pymunk.Space()
        self._static: list[pymunk.Shape] = []
        for box in scene.boxes:
            self._add_static_box(box)
        self.ego_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.ego_shape = pymunk.Poly(self.ego_body, _box_vertices(params.length, params.width))
        self.ego_shape.collision_type = CT_EGO
        self.space.add(self.ego_body, self.ego_shape)
        self.ped_bodies: list[pymunk.Body] = []
        self.ped_shapes: list[pymunk.Circle] = []
        for _ in range(max_pedestrians):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            shape = pymunk.Circle(body, PEDESTRIAN_RADIUS)
            shape.collision_type = CT_PEDESTRIAN
            self.ped_bodies.append(body)
            self.ped_shapes.append(shape)
        self._ped_in_space = [False] * max_pedestrians

    def _add_static_box(self, box: Box) -> None:
        body = self.space.static_body
        c, s = math.cos(box.yaw), math.sin(box.yaw)
        verts = [
            (box.x + c * vx - s * vy, box.y + s * vx + c * vy)
            for vx, vy in _box_vertices(box.length, box.width)
        ]
        shape = pymunk.Poly(body, verts)
        shape.collision_type = CT_VEHICLE if box.kind == KIND_VEHICLE else CT_OBSTACLE
        self.space.add(shape)
        self._static.append(shape)

    def set_ego(self, x: float, y: float, yaw: float) -> None:
        self.ego_body.position = (x, y)
        self.ego_body.angle = yaw
        self.space.reindex_shapes_for_body(self.ego_body)

    def set_pedestrians(self, positions: list[np.ndarray | None]) -> None:
        """Place pedestrian ``k`` at ``positions[k]``, or take it out of the world when None."""
        for k, pos in enumerate(positions):
            body, shape = self.ped_bodies[k], self.ped_shapes[k]
            if pos is None:
                if self._ped_in_space[k]:
                    self.space.remove(body, shape)
                    self._ped_in_space[k] = False
                continue
            body.position = (float(pos[0]), float(pos[1]))
            if not self._ped_in_space[k]:
                self.space.add(body, shape)
                self._ped_in_space[k] = True
            else:
                self.space.reindex_shapes_for_body(body)

    def ego_contacts(self) -> list[str]:
        """Names of what the ego's footprint touches now ([] when nothing)."""
        hits = self.space.shape_query(self.ego_shape)
        return sorted(
            {CONTACT_NAMES.get(h.shape.collision_type, "obstacle") for h in hits if h.shape is not None}
        )

    def pedestrian_gap(self, xy: np.ndarray) -> float:
        """Distance (m) from a pedestrian disc centred at ``xy`` to the ego footprint; negative when they overlap."""
        q = self.ego_shape.point_query((float(xy[0]), float(xy[1])))
        return q.distance - PEDESTRIAN_RADIUS
