"""The lab's perception: three RGB-D captures around an object merged into one segmented cloud.

The wrist camera (link ``wrist_camera`` of ``panda_hand16.urdf``: optical axis +z, image up -x)
renders 160 x 120 pixels with a 58 degree vertical field of view (near 0.05 m, far 2 m). With
the robot, the arm is placed at three poses that put the camera at :data:`VIEWPOINTS` around the
object (IK), and each image is rendered from the camera link's actual pose; without the robot
(the VR demonstrations) the same viewpoints are rendered by a camera alone. The simulator's
segmentation mask selects the object's pixels.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from kb.pose import matrix_from_pose
from sim.robot.grasplab.camera import VIEWPOINTS, crop_resized, deproject, look_at
from sim.robot.grasplab.world import HOME, GraspLab

__all__ = ["Capture", "render", "capture_object", "WIDTH", "HEIGHT", "FOV"]

WIDTH, HEIGHT, FOV, NEAR, FAR = 160, 120, 58.0, 0.05, 2.0


@dataclass(frozen=True)
class Capture:
    """The merged cloud (N, 3, map) of one object, its three 64 x 64 crops and the camera poses."""

    points: np.ndarray
    crops: list[np.ndarray]
    cameras: list[list[float]]


def render(lab: GraspLab, camera2map: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[float], list[float]]:
    """RGB (H, W, 3), depth buffer (H, W), segmentation (H, W) and the view/projection matrices."""
    p = lab.p
    m = matrix_from_pose(camera2map)
    eye, forward, up = m[:3, 3], m[:3, 2], -m[:3, 0]
    view = p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist(), physicsClientId=lab.client)
    proj = p.computeProjectionMatrixFOV(FOV, WIDTH / HEIGHT, NEAR, FAR, physicsClientId=lab.client)
    _, _, rgb, depth, seg = p.getCameraImage(WIDTH, HEIGHT, view, proj, renderer=p.ER_TINY_RENDERER,
                                             physicsClientId=lab.client)
    rgb = np.reshape(np.asarray(rgb, dtype=np.uint8), (HEIGHT, WIDTH, 4))[:, :, :3]
    return rgb, np.reshape(np.asarray(depth), (HEIGHT, WIDTH)), np.reshape(np.asarray(seg), (HEIGHT, WIDTH)), \
        list(view), list(proj)


def capture_object(lab: GraspLab, body: int, with_arm: bool = True) -> Capture:
    """Three captures of object ``body`` merged into one cloud (map) with their 64 x 64 crops.

    ValueError if a view does not see the object at all.
    """
    centre = lab.object_pose(body)[:3]
    target = [centre[0], centre[1], centre[2] + 0.04]
    clouds, crops, cameras = [], [], []
    for k, offset in enumerate(VIEWPOINTS):
        camera = look_at([c + o for c, o in zip(centre, offset)], target)
        if with_arm and lab.camera is not None:
            lab.set_arm(lab.ik(camera, lab.camera, refine=3), reset=True)
            camera = lab.link_pose(lab.camera)
        cameras.append(camera)
        rgb, depth, seg, view, proj = render(lab, camera)
        mask = (seg & ((1 << 24) - 1)) == body
        mask &= seg >= 0
        if not mask.any():
            raise ValueError(f"expected view {k} to see object {lab.objects.get(body, body)!r}, got no pixel of it")
        clouds.append(deproject(depth, view, proj, mask))
        crops.append(crop_resized(rgb, mask))
    if with_arm:
        lab.set_arm(HOME, reset=True)
    return Capture(np.concatenate(clouds), crops, cameras)
