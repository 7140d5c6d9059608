"""What the cameras see where the robot would be: the colours of each camera's thumbnail at
the projections of fixed points on the hand and the arm at a tool configuration.

A global image code (`model.Projection`) says which scene this is, not where its objects
stand, and a few dozen training layouts are too few for a head to learn the second from the
first. The glimpse gives the head the pictures *at* the configuration: points on the hand's
box and fingers (in the tool frame, turned with the yaw) and on the arm above and behind the
tool (toward the base, as the executor's posture holds it), projected with each camera's
calibration into its thumbnail. One camera cannot tell a point in front of an object from a
point on it; the front and the two side cameras together can, as a visual hull does: a point
is likely inside an object when every camera sees an object's colour there. It is part of
the image encoder (the documented departure from LAPP's CLIP embedding,
docs/architecture.md) and reads nothing but the pictures and the cameras' calibrations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

THUMBNAIL_SCALE = 0.25  # thumbnail pixels per camera pixel (impact.lapp.data.thumbnail, 4x4)


# The fingers and the hand's box in the tool frame [m]: x across the hand, y along the finger
# opening, z up from the tool centre; (M_h, 3).
HAND_POINTS = np.array(
    [
        (x, y, z)
        for z in (0.0, 0.05, 0.10)
        for y in (-0.09, -0.03, 0.03, 0.09)
        for x in (-0.025, 0.025)
    ],
    dtype=np.float64,
)


# The arm over and behind the tool: (distance back toward the base [m], height above the
# tool [m]); the wrist stands over the tool, the forearm climbs toward the elbow.
ARM_POINTS = ((0.0, 0.20), (0.08, 0.26), (0.16, 0.32))


def camera_projection(intrinsics: np.ndarray, world_from_camera: np.ndarray) -> np.ndarray:
    """(3, 4) thumbnail-pixel projection of world points [m] for a camera with 3x3
    `intrinsics` (camera pixels) and 4x4 `world_from_camera` (OpenCV axes)."""
    scale = np.diag([THUMBNAIL_SCALE, THUMBNAIL_SCALE, 1.0])
    camera_from_world = np.linalg.inv(np.asarray(world_from_camera, dtype=np.float64))
    return scale @ np.asarray(intrinsics, dtype=np.float64) @ camera_from_world[:3]


@dataclass(frozen=True)
class Glimpse:
    """Tool configurations (N, 4) and one thumbnail per camera -> (N, C * 3 M) colours in
    [-0.5, 0.5] at M points in each of C cameras (zeros where a point falls outside a
    picture), camera by camera in the order of `projections`."""

    projections: np.ndarray  # (C, 3, 4) float64: world [m] -> homogeneous thumbnail pixels

    def __post_init__(self) -> None:
        p = np.asarray(self.projections, dtype=np.float64)
        if p.ndim == 2:  # one camera
            p = p[None]
        if p.ndim != 3 or p.shape[1:] != (3, 4) or len(p) < 1:
            raise ValueError(f"glimpse projections must be (C, 3, 4), got {p.shape}")
        object.__setattr__(self, "projections", p)

    @property
    def cameras(self) -> int:
        return len(self.projections)

    @property
    def points(self) -> int:
        return len(HAND_POINTS) + len(ARM_POINTS)

    @property
    def size(self) -> int:
        return self.cameras * 3 * self.points

    def world_points(self, configs: np.ndarray) -> np.ndarray:
        """(N, 4) [x, y, z m, yaw rad] -> (N, M, 3) world points [m]."""
        c = np.asarray(configs, dtype=np.float64)
        hand = HAND_POINTS
        cos, sin = np.cos(c[:, 3])[:, None], np.sin(c[:, 3])[:, None]
        hx = c[:, None, 0] + cos * hand[None, :, 0] - sin * hand[None, :, 1]
        hy = c[:, None, 1] + sin * hand[None, :, 0] + cos * hand[None, :, 1]
        hz = c[:, None, 2] + hand[None, :, 2]
        bearing = np.arctan2(c[:, 1], c[:, 0])[:, None]
        back = np.array([d for d, _ in ARM_POINTS])[None, :]
        up = np.array([h for _, h in ARM_POINTS])[None, :]
        ax = c[:, None, 0] - back * np.cos(bearing)
        ay = c[:, None, 1] - back * np.sin(bearing)
        az = c[:, None, 2] + up
        xs = np.concatenate([hx, ax], axis=1)
        ys = np.concatenate([hy, ay], axis=1)
        zs = np.concatenate([hz, az], axis=1)
        return np.stack([xs, ys, zs], axis=-1)

    def pixels(self, configs: np.ndarray, camera: int = 0) -> np.ndarray:
        """(N, 4) -> (N, M, 3) homogeneous thumbnail pixels of `world_points` in one camera."""
        return np.stack(self._uvw(configs, camera), axis=-1)

    def _uvw(self, configs: np.ndarray, camera: int, dtype=np.float64) -> tuple[np.ndarray, ...]:
        """Homogeneous pixel coordinates u, v, w, each (N, M), without the world points: the
        projection is linear, so the images of every point are one matrix product of
        [cos yaw, sin yaw, cos bearing, sin bearing, x, y, z, 1] (`_terms`)."""
        uvw = self._uvw_matrix(configs, camera, dtype)
        m = self.points
        return uvw[:, :m], uvw[:, m : 2 * m], uvw[:, 2 * m :]

    def _uvw_matrix(self, configs: np.ndarray, camera: int, dtype) -> np.ndarray:
        """(N, 3 M): every point's u, then every v, then every w (`_uvw`)."""
        c = np.asarray(configs, dtype=np.float64)
        bearing = np.arctan2(c[:, 1], c[:, 0])
        trig = [np.cos(c[:, 3]), np.sin(c[:, 3]), np.cos(bearing), np.sin(bearing)]
        features = np.column_stack([*trig, c[:, :3], np.ones(len(c))]).astype(dtype)
        return features @ self._terms(camera).astype(dtype)

    def _terms(self, camera: int) -> np.ndarray:
        """(8, 3 M): rows cos yaw, sin yaw, cos bearing, sin bearing, x, y, z, 1; columns u
        of every point (hand, then arm), then v, then w. A hand point (a, b, h) of the tool
        frame sits at (x + a cos yaw - b sin yaw, y + a sin yaw + b cos yaw, z + h); an arm
        point (back, up) at (x - back cos bearing, y - back sin bearing, z + up)."""
        p3, p4 = self.projections[camera][:, :3], self.projections[camera][:, 3]
        a, b, h = HAND_POINTS[:, 0], HAND_POINTS[:, 1], HAND_POINTS[:, 2]
        back = np.array([d for d, _ in ARM_POINTS])
        up = np.array([u for _, u in ARM_POINTS])
        zh, za = np.zeros(len(a)), np.zeros(len(back))
        columns = []
        for k in range(3):  # u, v, w
            hand = [a * p3[k, 0] + b * p3[k, 1], a * p3[k, 1] - b * p3[k, 0], zh, zh]
            arm = [za, za, -back * p3[k, 0], -back * p3[k, 1]]
            hand += [zh + p3[k, j] for j in range(3)] + [h * p3[k, 2] + p4[k]]
            arm += [za + p3[k, j] for j in range(3)] + [up * p3[k, 2] + p4[k]]
            columns.append(np.concatenate([np.array(hand), np.array(arm)], axis=1))
        return np.concatenate(columns, axis=1)

    def __call__(self, thumbnails: np.ndarray, configs: np.ndarray) -> np.ndarray:
        """thumbnails: (C', H, W, 3) uint8 with C' >= C, camera by camera as `projections`
        (the first C are read), or one (H, W, 3) for a one-camera glimpse; configs (N, 4)
        -> (N, C * 3 M) float32."""
        pictures = np.asarray(thumbnails)
        if pictures.ndim == 3:
            pictures = pictures[None]
        if pictures.ndim != 4 or len(pictures) < self.cameras:
            raise ValueError(
                f"this glimpse reads {self.cameras} camera picture(s), got {pictures.shape}"
            )
        n, m = len(configs), self.points
        out = np.empty((n, self.cameras, m, 3), dtype=np.float32)
        for k in range(self.cameras):
            out[:, k] = self._colours(pictures[k], configs, k)
        return out.reshape(n, self.size)

    def _colours(self, thumbnail: np.ndarray, configs: np.ndarray, camera: int) -> np.ndarray:
        """(N, M, 3) float32 colours of one camera's thumbnail at the points' pixels: one
        gather from the picture's colours with a zero row appended for points outside it
        (compiled, `impact.lapp.compiled.glimpse_colours`)."""
        from impact.lapp.compiled import glimpse_colours

        h, w = thumbnail.shape[:2]
        uvw = np.ascontiguousarray(self._uvw_matrix(configs, camera, np.float32))
        table = np.zeros((h * w + 1, 3), dtype=np.float32)
        table[: h * w] = thumbnail.reshape(h * w, 3).astype(np.float32) / np.float32(255.0) - 0.5
        out = np.empty((len(uvw), self.points, 3), dtype=np.float32)
        glimpse_colours(uvw, table, int(h), int(w), out)
        return out


def default_glimpse(cameras: int | None = None) -> Glimpse:
    """The glimpse of the simulator's default cameras (every LAPP data view's), the first
    `cameras` of them (front, left, right), or all when None."""
    from impact.sim.cameras import intrinsics_of, world_from_camera
    from impact.sim.config import SimConfig

    rig = SimConfig().cameras[: cameras if cameras is not None else None]
    if not rig:
        raise ValueError(f"a glimpse needs at least one camera, got {cameras}")
    return Glimpse(
        np.stack([camera_projection(intrinsics_of(c).matrix, world_from_camera(c)) for c in rig])
    )
