"""Closed, outward-wound triangle meshes for the robot visuals, and binary STL read/write.

Every shape here is built as an indexed mesh whose surface is closed (every edge is shared by
exactly two triangles, with opposite directions) and wound counter-clockwise seen from outside
(normals out, positive signed volume). A link's visual is a list of such shells (they may overlap;
each shell is closed on its own). Units: metres, in the link frame.

Shapes:
  lathe(profile, n)          surface of revolution about z of a profile [(r, z), ...] that starts
                             and ends on the axis (r = 0): cylinders, capsules, domes, fillets.
  rounded_box(h, eps, ...)   superellipsoid x_i = h_i sgn(s_i)|s_i|^eps of a UV sphere s: a box of
                             half-extents h with rounded edges (eps -> 0 gives a sharp box).
Helpers build the common profiles (rounded cylinder, capsule, sensor dome).
"""

import math
import struct

import numpy as np


class Mesh:
    """Indexed triangle mesh: vertices (N, 3) float64, faces (M, 3) int."""

    def __init__(self, vertices, faces):
        self.vertices = np.asarray(vertices, dtype=float).reshape(-1, 3)
        self.faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)

    def transformed(self, rotation=None, translation=(0.0, 0.0, 0.0)):
        """Rigid transform p -> R p + t (R proper, so the winding stays outward)."""
        r = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
        if np.linalg.det(r) <= 0.0:
            raise ValueError("transformed: rotation must be proper (det > 0)")
        return Mesh(self.vertices @ r.T + np.asarray(translation, dtype=float), self.faces.copy())


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)


def lathe(profile, n=32):
    """Revolve profile [(r0 = 0, z0), (r1, z1), ..., (rk = 0, zk)] about z with n segments."""
    if len(profile) < 3 or profile[0][0] != 0.0 or profile[-1][0] != 0.0:
        raise ValueError("lathe: profile must start and end on the axis (r = 0)")
    rings = profile[1:-1]
    if any(r <= 0.0 for r, _ in rings):
        raise ValueError("lathe: interior profile points need r > 0")
    phi = 2.0 * math.pi * np.arange(n) / n
    verts = [(0.0, 0.0, profile[0][1])]
    for r, z in rings:
        verts.extend((r * math.cos(p), r * math.sin(p), z) for p in phi)
    top = len(verts)
    verts.append((0.0, 0.0, profile[-1][1]))

    def ring(i, j):  # vertex index of ring i (0-based among interior rings), angle j
        return 1 + i * n + (j % n)

    faces = []
    for j in range(n):  # bottom fan, normal -z
        faces.append((0, ring(0, j + 1), ring(0, j)))
    for i in range(len(rings) - 1):
        for j in range(n):
            a, b = ring(i, j), ring(i, j + 1)
            c, d = ring(i + 1, j + 1), ring(i + 1, j)
            faces.append((a, b, c))
            faces.append((a, c, d))
    last = len(rings) - 1
    for j in range(n):  # top fan, normal +z
        faces.append((ring(last, j), ring(last, j + 1), top))
    return Mesh(verts, faces)


def _arc(cr, cz, radius, a0, a1, steps):
    """Points on a circle arc in the (r, z) plane, angles measured from +r toward +z, a0 -> a1."""
    return [(cr + radius * math.cos(a), cz + radius * math.sin(a))
            for a in np.linspace(a0, a1, steps + 1)]


def rounded_cylinder(radius, z0, z1, fillet, n=32, fillet_steps=4):
    """Cylinder about z from z0 to z1 with its two rim edges rounded by `fillet`."""
    f = min(fillet, 0.49 * radius, 0.49 * (z1 - z0))
    prof = [(0.0, z0)]
    prof += _arc(radius - f, z0 + f, f, -math.pi / 2, 0.0, fillet_steps)
    prof += _arc(radius - f, z1 - f, f, 0.0, math.pi / 2, fillet_steps)
    prof.append((0.0, z1))
    return lathe(_dedupe(prof), n)


def capsule(radius, z0, z1, n=24, cap_steps=6):
    """Cylinder of `radius` between z0 and z1 closed by hemispheres (total length z1 - z0 + 2r)."""
    prof = _arc(0.0, z0, radius, -math.pi / 2, 0.0, cap_steps)
    prof += _arc(0.0, z1, radius, 0.0, math.pi / 2, cap_steps)
    prof[0] = (0.0, z0 - radius)
    prof[-1] = (0.0, z1 + radius)
    return lathe(_dedupe(prof), n)


def tapered(points, n=32):
    """Lathe of a flat-ended profile given by its rim points [(r, z), ...] (z increasing)."""
    prof = [(0.0, points[0][1])] + list(points) + [(0.0, points[-1][1])]
    return lathe(_dedupe(prof), n)


def dome(radius, z_base, n=32, steps=8):
    """Sensor: a short cylinder from z_base to 0 capped by a hemisphere of `radius` centred at 0."""
    prof = [(0.0, z_base), (radius, z_base)]
    prof += _arc(0.0, 0.0, radius, 0.0, math.pi / 2, steps)
    prof[-1] = (0.0, radius)
    return lathe(_dedupe(prof), n)


def sphere(radius, n=24, steps=12):
    prof = _arc(0.0, 0.0, radius, -math.pi / 2, math.pi / 2, steps)
    prof[0], prof[-1] = (0.0, -radius), (0.0, radius)
    return lathe(prof, n)


def rounded_box(half_extents, eps=0.25, n=32, rings=16, center=(0.0, 0.0, 0.0)):
    """Superellipsoid of half-extents h: per component x_i = h_i sgn(s_i)|s_i|^eps, s on a sphere.

    The map is a diagonal, component-wise increasing function, so it keeps the sphere's outward
    winding; eps = 0.25 gives a box with well rounded edges.
    """
    base = sphere(1.0, n=n, steps=rings)
    s = base.vertices
    v = np.sign(s) * np.abs(s) ** eps * np.asarray(half_extents, dtype=float)
    return Mesh(v + np.asarray(center, dtype=float), base.faces)


def _dedupe(prof):
    out = []
    for p in prof:
        p = (abs(p[0]) if abs(p[0]) > 1e-15 else 0.0, p[1])
        if not out or abs(out[-1][0] - p[0]) > 1e-12 or abs(out[-1][1] - p[1]) > 1e-12:
            out.append(p)
    return out


# ---------------------------------------------------------------------------------------------
# STL I/O and checks (used by make_robots.py and check_robots.py)

_HEADER = b"refshape generated mesh (scripts/robot_meshes.py); units m".ljust(80, b" ")


def write_stl(path, shells):
    """Write shells (list of Mesh) as one binary STL, facet normals from the winding."""
    tris = []
    for m in shells:
        tris.append(m.vertices[m.faces])
    tri = np.concatenate(tris, axis=0).astype(np.float32)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]).astype(np.float64)
    lengths = np.linalg.norm(normals, axis=1)
    if np.any(lengths <= 0.0):
        raise ValueError(f"write_stl: degenerate triangle in {path}")
    normals = (normals / lengths[:, None]).astype(np.float32)
    with open(path, "wb") as f:
        f.write(_HEADER)
        f.write(struct.pack("<I", tri.shape[0]))
        rec = np.zeros(tri.shape[0], dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
        rec["n"], rec["v"] = normals, tri
        f.write(rec.tobytes())
    return tri.shape[0]


def read_stl(path):
    """Binary STL -> (triangles (M, 3, 3) float32, normals (M, 3) float32)."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 84:
        raise ValueError(f"{path}: too short for a binary STL")
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * count:
        raise ValueError(f"{path}: size {len(data)} does not match {count} triangles (binary STL)")
    rec = np.frombuffer(data, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")],
                        count=count, offset=84)
    return rec["v"].copy(), rec["n"].copy()


def check_closed_outward(tri):
    """Checks a triangle soup (M, 3, 3) made of closed shells; returns a list of problems.

    Closed and consistently wound: every directed edge (a, b) occurs exactly once and its reverse
    (b, a) exactly once. Outward: each connected shell has positive signed volume
    V = sum over its triangles of v0 . (v1 x v2) / 6.
    """
    problems = []
    keys = {}
    idx = np.empty(tri.shape[:2], dtype=np.int64)
    for t in range(tri.shape[0]):
        for k in range(3):
            key = tri[t, k].tobytes()
            idx[t, k] = keys.setdefault(key, len(keys))
    directed = {}
    for t in range(tri.shape[0]):
        a, b, c = idx[t]
        if a == b or b == c or a == c:
            problems.append(f"triangle {t} is degenerate")
        for e in ((a, b), (b, c), (c, a)):
            directed[e] = directed.get(e, 0) + 1
    bad = [e for e, n in directed.items() if n != 1 or directed.get((e[1], e[0]), 0) != 1]
    if bad:
        problems.append(f"{len(bad)} directed edges are not matched exactly once by their reverse "
                        "(open or inconsistently wound surface)")
    # Connected shells by union-find over vertices, then the signed volume of each.
    parent = list(range(len(keys)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b, c in idx:
        for u, v in ((a, b), (b, c)):
            ru, rv = find(u), find(v)
            if ru != rv:
                parent[ru] = rv
    t64 = tri.astype(np.float64)
    vol = np.einsum("ij,ij->i", t64[:, 0], np.cross(t64[:, 1], t64[:, 2])) / 6.0
    shells = {}
    for t in range(tri.shape[0]):
        r = find(idx[t, 0])
        shells[r] = shells.get(r, 0.0) + vol[t]
    for r, v in shells.items():
        if v <= 0.0:
            problems.append(f"a shell has non-positive signed volume {v:.3e} m^3 (inward normals)")
    return problems
