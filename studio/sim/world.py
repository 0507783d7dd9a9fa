"""The pybullet world of a scene: table, twins and the UR-10 with its gripper.

DIRECT mode, no window, one private client per world (tests build many). Grasps
are physical: friction 1.0 on pads and graspable objects (pybullet multiplies
the two, FIELD_NOTES), link inertias as in the URDF, fingers geared together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as pb
import pybullet_data
from pybullet_utils.bullet_client import BulletClient

from studio.geometry import color_rgba, open_box_parts, open_cylinder_parts, shelving_parts
from studio.pose import Pose
from studio.scene import Scene, Twin, resolve_mesh
from studio.sim import native_output_silenced
from studio.ur10.model import ARM_JOINTS, FINGER_JOINTS, HOME_JOINTS, TCP_LINK, resolved_urdf

TIME_STEP = 1.0 / 240.0
_IDENTITY = Pose((0.0, 0.0, 0.0))
OBJECT_FRICTION = 1.0
FLOOR_Z = -0.75


@dataclass
class TwinBody:
    """A twin's pybullet body and the fixed transform from body frame to twin frame."""

    twin: Twin
    body: int
    body_to_twin: Pose


class World:
    """A pybullet simulation of one scene."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        with native_output_silenced():
            self._build()

    def _build(self) -> None:
        scene = self.scene
        self.client = BulletClient(connection_mode=pb.DIRECT)
        # bound once: the client builds a new partial on every attribute access, and this
        # one is called 240 times a simulated second
        self._step_simulation = self.client.stepSimulation
        c = self.client
        c.setAdditionalSearchPath(pybullet_data.getDataPath())
        c.setGravity(0, 0, -9.81)
        c.setTimeStep(TIME_STEP)
        c.setPhysicsEngineParameter(numSolverIterations=20, deterministicOverlappingPairs=1)
        self.floor = c.loadURDF("plane.urdf", [0, 0, FLOOR_Z])
        self._static_poses: dict[str, Pose] = {}
        self._poses_now: dict[str, Pose] = {}  # moving twins, until the next step
        self.bodies: dict[str, TwinBody] = {t.id: self._add_twin(t) for t in scene.twins}
        self.body_to_id = {tb.body: tid for tid, tb in self.bodies.items()}
        self.robot = self._add_robot()
        self.time = 0.0

    # ----- building -------------------------------------------------------
    def _add_robot(self) -> int:
        c = self.client
        base = self.scene.robot_base
        w, x, y, z = base.wxyz
        rid = c.loadURDF(
            str(resolved_urdf()),
            base.position,
            [x, y, z, w],
            useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
        )
        names = {c.getJointInfo(rid, i)[1].decode(): i for i in range(c.getNumJoints(rid))}
        links = {c.getJointInfo(rid, i)[12].decode(): i for i in range(c.getNumJoints(rid))}
        self.arm_joints = [names[n] for n in ARM_JOINTS]
        self.finger_joints = [names[n] for n in FINGER_JOINTS]
        self.tcp_link = links[TCP_LINK]
        for j in self.finger_joints:
            c.changeDynamics(rid, j, lateralFriction=1.0, spinningFriction=0.002, frictionAnchor=1)
        gear = c.createConstraint(
            rid,
            self.finger_joints[0],
            rid,
            self.finger_joints[1],
            pb.JOINT_GEAR,
            [0, 1, 0],
            [0, 0, 0],
            [0, 0, 0],
        )
        c.changeConstraint(gear, gearRatio=-1, erp=0.2, maxForce=200)
        for j, q in zip(self.arm_joints, HOME_JOINTS, strict=True):
            c.resetJointState(rid, j, q)
        for j in self.finger_joints:
            c.resetJointState(rid, j, 0.05)
        # the links that may touch the table without harm are only the fingers' business
        return rid

    def _add_twin(self, t: Twin) -> TwinBody:
        if t.shape == "mesh" and t.mesh and t.mesh.lower().endswith(".urdf"):
            return self._add_urdf_twin(t)
        c = self.client
        if t.container and t.shape in ("box", "cylinder"):
            col, vis = self._open_box_shapes(t)
        elif t.shelving:
            halves, offsets = shelving_parts(t)
            col, vis = self._compound_shapes(
                t, halves, offsets, [[0.0, 0.0, 0.0, 1.0]] * len(halves)
            )
        else:
            col, vis = self._primitive_shapes(t)
        mass = 0.0 if t.static else t.mass
        body = c.createMultiBody(mass, col, vis, t.position, _xyzw_yaw(t.yaw))
        self._set_friction(body, t)
        return TwinBody(t, body, _IDENTITY)

    def _primitive_shapes(self, t: Twin) -> tuple[int, int]:
        c = self.client
        rgba = color_rgba(t.color)
        sx, sy, sz = t.size
        if t.shape == "sphere":
            return c.createCollisionShape(pb.GEOM_SPHERE, radius=sx / 2), c.createVisualShape(
                pb.GEOM_SPHERE, radius=sx / 2, rgbaColor=rgba
            )
        if t.shape == "cylinder":
            return (
                c.createCollisionShape(pb.GEOM_CYLINDER, radius=sx / 2, height=sz),
                c.createVisualShape(pb.GEOM_CYLINDER, radius=sx / 2, length=sz, rgbaColor=rgba),
            )
        if t.shape == "mesh" and t.mesh:
            path = str(resolve_mesh(t.mesh, self.scene.base_file_dir()))
            scale = [t.mesh_scale] * 3
            return (
                c.createCollisionShape(pb.GEOM_MESH, fileName=path, meshScale=scale),
                c.createVisualShape(pb.GEOM_MESH, fileName=path, meshScale=scale, rgbaColor=rgba),
            )
        half = [sx / 2, sy / 2, sz / 2]
        return c.createCollisionShape(pb.GEOM_BOX, halfExtents=half), c.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba
        )

    def _open_box_shapes(self, t: Twin) -> tuple[int, int]:
        """An open box: a floor and four walls, as one compound body."""
        if t.shape == "cylinder":
            halves, offsets, turns = open_cylinder_parts(t.size, t.wall)
        else:
            halves, offsets = open_box_parts(t.size, t.wall)
            turns = [[0.0, 0.0, 0.0, 1.0]] * len(halves)
        return self._compound_shapes(t, halves, offsets, turns)

    def _compound_shapes(
        self,
        t: Twin,
        halves: list[list[float]],
        offsets: list[list[float]],
        turns: list[list[float]],
    ) -> tuple[int, int]:
        """Boxes (in the twin's frame) as one compound body's collision and visual shapes."""
        c = self.client
        n = len(halves)
        col = c.createCollisionShapeArray(
            [pb.GEOM_BOX] * n,
            halfExtents=halves,
            collisionFramePositions=offsets,
            collisionFrameOrientations=turns,
        )
        vis = c.createVisualShapeArray(
            [pb.GEOM_BOX] * n, halfExtents=halves, visualFramePositions=offsets, visualFrameOrientations=turns,
            rgbaColors=[color_rgba(t.color)] * n,
        )  # fmt: skip
        return col, vis

    def _add_urdf_twin(self, t: Twin) -> TwinBody:
        """A URDF twin (e.g. pybullet_data's duck): placed so its bounding-box centre is the twin's position."""
        c = self.client
        path = resolve_mesh(t.mesh or "", self.scene.base_file_dir())
        mesh_rot = _quat_from_rpy_deg(t.mesh_rpy)
        body = c.loadURDF(
            str(path), [0, 0, 0], mesh_rot, globalScaling=t.mesh_scale, useFixedBase=t.static
        )
        c.performCollisionDetection()  # refresh the AABB for the orientation just set
        lo, hi = c.getAABB(body, -1)
        centre = Pose(tuple((np.asarray(lo) + np.asarray(hi)) / 2.0))
        pos0, orn0 = c.getBasePositionAndOrientation(
            body
        )  # pybullet's base frame is the inertial frame
        body_at_origin = Pose(tuple(pos0), _wxyz(orn0))
        # the twin frame (bounding-box centre, z up) seen from the body frame
        body_to_twin = centre.relative_to(body_at_origin)
        body_pose = t.pose.compose(body_to_twin.inverse())
        c.resetBasePositionAndOrientation(body, body_pose.position, _xyzw(body_pose.wxyz))
        if not t.static:
            c.changeDynamics(body, -1, mass=t.mass)
        c.changeVisualShape(body, -1, rgbaColor=color_rgba(t.color))
        self._set_friction(body, t)
        return TwinBody(t, body, body_to_twin)

    def _set_friction(self, body: int, t: Twin) -> None:
        rolling = 0.002 if t.shape in ("sphere", "cylinder") else 0.0
        self.client.changeDynamics(
            body,
            -1,
            lateralFriction=OBJECT_FRICTION,
            spinningFriction=0.002,
            rollingFriction=rolling,
        )

    # ----- queries --------------------------------------------------------
    def twin_pose(self, twin_id: str) -> Pose:
        """The twin's frame in the world (bounding-box centre, turned by its yaw).

        Static twins never move and primitive twins need no offset: both skip the
        pose composition, since front ends ask for every twin at 30 Hz. A moving twin's pose
        is kept until the physics steps (or a twin is placed, or the state restored): one
        dialogue turn asks for each twin a dozen times between two steps.
        """
        if (known := self._static_poses.get(twin_id)) is not None:
            return known
        if (now := self._poses_now.get(twin_id)) is not None:
            return now
        tb = self.bodies[twin_id]
        pos, orn = self.client.getBasePositionAndOrientation(tb.body)
        pose = Pose(tuple(pos), _wxyz(orn))
        if tb.body_to_twin != _IDENTITY:
            pose = pose.compose(tb.body_to_twin)
        (self._static_poses if tb.twin.static else self._poses_now)[twin_id] = pose
        return pose

    def place_twin(self, twin_id: str, pose: Pose) -> None:
        """Teleport a twin's frame to ``pose`` (world), at rest."""
        tb = self.bodies[twin_id]
        body = pose.compose(tb.body_to_twin.inverse())
        self.client.resetBasePositionAndOrientation(tb.body, body.position, _xyzw(body.wxyz))
        self.client.resetBaseVelocity(tb.body, [0, 0, 0], [0, 0, 0])
        self._static_poses.pop(twin_id, None)
        self._poses_now.clear()

    def twin_poses(self) -> dict[str, Pose]:
        return {tid: self.twin_pose(tid) for tid in self.bodies}

    def contacts(self, body_a: int, body_b: int | None = None, link_a: int | None = None) -> list:
        kwargs = {"bodyA": body_a}
        if body_b is not None:
            kwargs["bodyB"] = body_b
        if link_a is not None:
            kwargs["linkIndexA"] = link_a
        return list(self.client.getContactPoints(**kwargs))

    def snapshot(self) -> int:
        """Save the whole physics state (restored by :meth:`restore`)."""
        return self.client.saveState()

    def restore(self, state_id: int) -> None:
        self.client.restoreState(stateId=state_id)
        self._static_poses.clear()
        self._poses_now.clear()

    def step(self) -> None:
        self._step_simulation()
        self._poses_now.clear()
        self.time += TIME_STEP

    def close(self) -> None:
        try:
            self.client.disconnect()
        except pb.error:
            pass


def _xyzw_yaw(yaw_deg: float) -> list[float]:
    h = math.radians(yaw_deg) / 2
    return [0.0, 0.0, math.sin(h), math.cos(h)]


def _quat_from_rpy_deg(rpy: tuple[float, float, float]) -> list[float]:
    return list(pb.getQuaternionFromEuler([math.radians(v) for v in rpy]))


def _wxyz(xyzw) -> tuple[float, float, float, float]:
    x, y, z, w = xyzw
    return (float(w), float(x), float(y), float(z))


def _xyzw(wxyz) -> list[float]:
    w, x, y, z = wxyz
    return [x, y, z, w]


__all__ = ["World", "TwinBody", "TIME_STEP"]
