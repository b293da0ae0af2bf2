"""One pybullet DIRECT client holding N arenas, and batched lidar ray casting in it.

Each arena's static obstacles are ONE concave triangle mesh (side faces of boxes and of
polygonal cylinders), which casts 2-3x faster than separate box bodies. Arenas sit on a grid of
offsets far enough apart that no ray of one arena reaches another; callers always speak in the
arena's own world frame and never see the offsets.
"""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np

from hmrl.envs.scenarios import Arena, MapError


def _import_pybullet_quietly():
    """pybullet prints its build time on stderr (from C) when imported: swallow that line,
    which otherwise opens the output of every hmrl command (import errors still raise)."""
    import ctypes
    import os
    import sys

    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no real stderr: nothing to protect
        import pybullet

        return pybullet
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            import pybullet

            ctypes.CDLL(None).fflush(None)  # C stdio may hold the line in its buffer
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return pybullet


pybullet = _import_pybullet_quietly()

__all__ = ["MAX_MESH_VERTICES", "MAX_RAYS_PER_CALL", "ArenaWorld", "arena_mesh"]

#: pybullet's ``rayTestBatch`` silently drops the 16,384th ray and rejects more: stay below.
MAX_RAYS_PER_CALL = 16_383
#: pybullet's ``createCollisionShape(GEOM_MESH)`` takes at most this many vertices (measured:
#: 131,072 works, 131,080 fails with "createCollisionShape failed"); a box needs 8.
MAX_MESH_VERTICES = 131_072

_hit_fraction = itemgetter(2)


def _prism(outline: np.ndarray, height: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertical faces of prisms: ``outline`` ``[P, n, 2]`` -> vertices, triangle indices."""
    num, n, _ = outline.shape
    vertices = np.zeros((num, 2, n, 3))
    vertices[..., :2] = outline[:, None]
    vertices[:, 1, :, 2] = height
    k = np.arange(n)
    a, b = k, (k + 1) % n  # bottom ring; the top ring is offset by n
    quads = np.stack((a, b, b + n, a, b + n, a + n), axis=-1).reshape(-1)
    indices = (np.arange(num)[:, None] * 2 * n + quads).reshape(-1)
    return vertices.reshape(-1, 3), indices


def arena_mesh(
    arena: Arena, height: float, cylinder_segments: int
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``[V, 3]`` and triangle indices ``[T * 3]`` of the arena's vertical faces.

    Cylinders become regular polygons circumscribing the circle (the polygon touches the circle
    at its edge midpoints), so a ray stops at most ``r (1 / cos(pi / n) - 1)`` short of the true
    surface (1.4 mm for r = 0.3 m, n = 32) and never passes through it.
    """
    parts = []
    if len(arena.boxes):
        cx, cy, hx, hy, yaw = arena.boxes.T
        signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)
        lx, ly = signs[:, 0] * hx[:, None], signs[:, 1] * hy[:, None]
        c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        parts.append(_prism(np.stack((cx[:, None] + c * lx - s * ly,
                                      cy[:, None] + s * lx + c * ly), axis=-1), height))
    if len(arena.cylinders):
        theta = np.arange(cylinder_segments) * 2 * math.pi / cylinder_segments
        cx, cy, r = arena.cylinders.T
        rv = (r / math.cos(math.pi / cylinder_segments))[:, None]
        parts.append(_prism(np.stack((cx[:, None] + rv * np.cos(theta),
                                      cy[:, None] + rv * np.sin(theta)), axis=-1), height))
    vertices, indices, base = [], [], 0
    for v, i in parts:
        vertices.append(v)
        indices.append(i + base)
        base += len(v)
    if not vertices:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    return np.concatenate(vertices), np.concatenate(indices)


class _MeshLists:
    """Reusable Python lists for ``createCollisionShape(GEOM_MESH, ...)``.

    pybullet 3.2.x keeps a reference to the vertex and index lists it is given (and to every
    inner vertex list) and never releases them: passing fresh lists per episode leaks ~330 objects
    per arena and slows the garbage collector down as the leaked lists pile up. Refilling the
    same list objects in place (one set per mesh size) leaks nothing; pybullet copies the
    values when it builds the mesh.
    """

    def __init__(self) -> None:
        self._vertices: dict[int, list[list[float]]] = {}
        self._indices: dict[int, list[int]] = {}

    def fill(self, vertices: np.ndarray, indices: np.ndarray) -> tuple[list, list]:
        vbuf = self._vertices.get(len(vertices))
        if vbuf is None:
            vbuf = self._vertices[len(vertices)] = [[0.0, 0.0, 0.0] for _ in vertices]
        for dst, src in zip(vbuf, vertices.tolist(), strict=True):
            dst[:] = src
        ibuf = self._indices.get(len(indices))
        if ibuf is None:
            ibuf = self._indices[len(indices)] = [0] * len(indices)
        ibuf[:] = indices.tolist()
        return vbuf, ibuf


class ArenaWorld:
    """N arenas in one pybullet DIRECT client, with one batched lidar cast for all robots.

    Args:
        num_arenas: N.
        max_range: lidar range (m); also sets the spacing between arenas.
        lidar_height: height of the scan plane (m); obstacles are ``2 * lidar_height`` tall.
        num_threads: pybullet ``rayTestBatch`` threads (0 = all cores).
        cylinder_segments: polygon sides used for cylinders in the mesh.
    """

    def __init__(self, num_arenas: int, max_range: float, lidar_height: float = 0.2,
                 num_threads: int = 0, cylinder_segments: int = 32) -> None:
        self.num_arenas = num_arenas
        self.max_range = max_range
        self.lidar_height = lidar_height
        self.num_threads = num_threads
        self.cylinder_segments = cylinder_segments
        self.client = pybullet.connect(pybullet.DIRECT)
        self._bodies: list[int | None] = [None] * num_arenas
        self._shapes_created = 0
        self._mesh_lists = _MeshLists()
        #: meshes built before the client is reset to free removed ones (pybullet keeps them)
        self.shape_budget = max(1024, 4 * num_arenas)
        self._extent = 0.0
        self._offsets = np.zeros((num_arenas, 2))
        self.arenas: list[Arena | None] = [None] * num_arenas

    def close(self) -> None:
        if self.client is not None and pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)
        self.client = None

    def __del__(self) -> None:  # pragma: no cover - best effort at interpreter shutdown
        try:
            self.close()
        except Exception:
            pass

    @property
    def offsets(self) -> np.ndarray:
        """``[N, 2]`` pybullet-frame offsets of the arenas' world-frame origins (m)."""
        return self._offsets

    def _layout(self, extent: float) -> None:
        """Grid the arenas so that rays (max_range) from one never reach another."""
        spacing = 2 * extent + 2 * self.max_range + 1.0
        cols = math.ceil(math.sqrt(self.num_arenas))
        idx = np.arange(self.num_arenas)
        self._offsets = np.stack((idx % cols, idx // cols), axis=1) * spacing
        self._extent = extent

    def set_arena(self, index: int, arena: Arena) -> None:
        """Replace arena ``index``'s obstacles by ``arena``'s (builds one mesh body)."""
        self.arenas[index] = arena
        xmin, ymin, xmax, ymax = arena.bounds
        extent = max(abs(xmin), abs(xmax), abs(ymin), abs(ymax)) + 1.0
        if len(arena.boxes):
            reach = np.abs(arena.boxes[:, :2]).max() + arena.boxes[:, 2:4].max()
            extent = max(extent, float(reach))
        if extent > self._extent:  # a bigger map: re-grid every arena
            self._layout(max(extent, 2 * self._extent))
            self._rebuild_all()
        elif self._shapes_created >= self.shape_budget:
            self._rebuild_all()
        else:
            self._build(index)

    def _rebuild_all(self) -> None:
        """pybullet frees a removed body's mesh only on ``resetSimulation``: start afresh."""
        pybullet.resetSimulation(physicsClientId=self.client)
        self._bodies = [None] * self.num_arenas
        self._shapes_created = 0
        for i, arena in enumerate(self.arenas):
            if arena is not None:
                self._build(i)

    def _build(self, index: int) -> None:
        if self._bodies[index] is not None:
            pybullet.removeBody(self._bodies[index], physicsClientId=self.client)
            self._bodies[index] = None
        vertices, indices = arena_mesh(self.arenas[index], 2 * self.lidar_height,
                                       self.cylinder_segments)
        if not len(indices):
            return
        if len(vertices) > MAX_MESH_VERTICES:
            arena = self.arenas[index]
            raise MapError(
                f"arena {arena.name!r} has {len(arena.boxes):,} boxes and {len(arena.cylinders):,} "
                f"cylinders, a mesh of {len(vertices):,} vertices; pybullet takes at most "
                f"{MAX_MESH_VERTICES:,} (about {MAX_MESH_VERTICES // 8:,} boxes): simplify the "
                "map (a coarser map_server resolution, cleaned speckle, merged obstacles)")
        vertex_list, index_list = self._mesh_lists.fill(vertices, indices)
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_MESH, vertices=vertex_list, indices=index_list,
            flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=self.client,
        )
        ox, oy = self._offsets[index]
        self._bodies[index] = pybullet.createMultiBody(
            baseMass=0, baseCollisionShapeIndex=shape, basePosition=[ox, oy, 0.0],
            physicsClientId=self.client,
        )
        self._shapes_created += 1

    def cast(self, arena_index: np.ndarray, origins: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """Ranges (m) of rays from world-frame ``origins`` along world-frame ``angles``.

        ``arena_index`` ``[R]``, ``origins`` ``[R, 2]``, ``angles`` ``[R, B]`` -> ``[R, B]``,
        ``max_range`` where nothing is hit. All rays go through as few ``rayTestBatch`` calls
        as pybullet allows (``MAX_RAYS_PER_CALL`` rays each).
        """
        num_robots, num_beams = angles.shape
        start = origins + self._offsets[arena_index]
        start_xyz = np.empty((num_robots, num_beams, 3))
        start_xyz[..., :2] = start[:, None, :]
        start_xyz[..., 2] = self.lidar_height
        end_xyz = start_xyz.copy()
        end_xyz[..., 0] += self.max_range * np.cos(angles)
        end_xyz[..., 1] += self.max_range * np.sin(angles)
        start_xyz = start_xyz.reshape(-1, 3)
        end_xyz = end_xyz.reshape(-1, 3)
        total = len(start_xyz)
        fractions = np.empty(total)
        for lo in range(0, total, MAX_RAYS_PER_CALL):
            hi = min(lo + MAX_RAYS_PER_CALL, total)
            hits = pybullet.rayTestBatch(
                start_xyz[lo:hi], end_xyz[lo:hi], numThreads=self.num_threads,
                physicsClientId=self.client,
            )
            fractions[lo:hi] = np.fromiter(map(_hit_fraction, hits), dtype=np.float64,
                                           count=hi - lo)
        return fractions.reshape(num_robots, num_beams) * self.max_range
