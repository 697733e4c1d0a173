#!/usr/bin/python3
"""Re-parses the generated robot models and checks them; exit status 0 = all good, 1 = a problem.

    /usr/bin/python3 scripts/check_robots.py [URDF ...]     (default: every robots/*/*.urdf)

Independent of make_robots.py (reads only the files, with xml.etree). Per URDF:
  - every joint's parent and child links exist; every link except one root has exactly one parent
    joint; the tree is connected (every link reachable from the root) and acyclic;
  - joint types are known; revolute joints have a unit axis and lower < upper, velocity > 0,
    effort > 0; <mimic> names an existing movable joint;
  - every link has an <inertial>; mass > 0 on every link moved by a non-fixed joint (directly or
    through fixed joints, the whole rigid group must have mass > 0: we require it per link);
    inertia symmetric positive definite with the triangle inequalities (Ixx + Iyy >= Izz, ...);
  - primitives have positive sizes; visual meshes exist (paths relative to the URDF), are binary
    STL, closed and outward (robot_meshes.check_closed_outward) with <= 5000 triangles;
  - profile.yaml beside the URDF (if it names this URDF): links/joints exist, every movable joint
    is driven or frozen, home and frozen angles inside the limits and consistent with <mimic>,
    and an independent FK (from the XML) puts the controlled point at the paper's P0 (1e-4 m).
"""

import glob
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import robot_meshes as rm  # noqa: E402

MAX_TRIANGLES = 5000


def floats(text, n=None):
    v = [float(x) for x in text.split()]
    if n is not None and len(v) != n:
        raise ValueError(f"expected {n} numbers, got '{text}'")
    return v


def check_urdf(path):
    errors = []

    def err(msg):
        errors.append(f"{path}: {msg}")

    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        return [f"{path}: cannot parse: {e}"]
    if root.tag != "robot":
        return [f"{path}: root element is <{root.tag}>, not <robot>"]
    links = {lk.get("name"): lk for lk in root.findall("link")}
    if len(links) != len(root.findall("link")):
        err("duplicate link names")
    joints = root.findall("joint")
    names = [j.get("name") for j in joints]
    if len(set(names)) != len(names):
        err("duplicate joint names")
    parent_of, children = {}, {n: [] for n in links}
    moving_child = set()
    kinds = {}
    for j in joints:
        jn, kind = j.get("name"), j.get("type")
        kinds[jn] = kind
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            err(f"joint {jn}: missing <parent> or <child>")
            continue
        pl, cl = p.get("link"), c.get("link")
        for role, ln in (("parent", pl), ("child", cl)):
            if ln not in links:
                err(f"joint {jn}: {role} link '{ln}' does not exist")
        if cl in parent_of:
            err(f"link {cl} has two parent joints ({parent_of[cl][0]}, {jn})")
        parent_of[cl] = (jn, pl)
        if pl in children:
            children[pl].append(cl)
        if kind not in ("revolute", "continuous", "prismatic", "fixed"):
            err(f"joint {jn}: unsupported type '{kind}'")
            continue
        if kind != "fixed":
            moving_child.add(cl)
            ax = j.find("axis")
            a = np.array(floats(ax.get("xyz"), 3)) if ax is not None else np.array([1.0, 0, 0])
            if abs(np.linalg.norm(a) - 1.0) > 1e-9:
                err(f"joint {jn}: axis {a.tolist()} is not a unit vector")
            lim = j.find("limit")
            if kind in ("revolute", "prismatic"):
                if lim is None:
                    err(f"joint {jn}: {kind} without <limit>")
                else:
                    lo, hi = float(lim.get("lower", 0)), float(lim.get("upper", 0))
                    if not lo < hi:
                        err(f"joint {jn}: limits lower {lo} >= upper {hi}")
                    for key in ("velocity", "effort"):
                        if not float(lim.get(key, 0)) > 0:
                            err(f"joint {jn}: {key} limit must be > 0")
        o = j.find("origin")
        if o is not None:
            floats(o.get("xyz", "0 0 0"), 3)
            floats(o.get("rpy", "0 0 0"), 3)
    for j in joints:
        m = j.find("mimic")
        if m is not None:
            src = m.get("joint")
            if src not in kinds or kinds[src] == "fixed":
                err(f"joint {j.get('name')}: mimics '{src}', which is not a movable joint")
    roots = [n for n in links if n not in parent_of]
    if len(roots) != 1:
        err(f"expected exactly one root link, found {roots}")
    else:  # connected and acyclic: a walk from the root reaches every link once
        seen, stack = set(), [roots[0]]
        while stack:
            n = stack.pop()
            if n in seen:
                err(f"cycle through link {n}")
                break
            seen.add(n)
            stack.extend(children.get(n, []))
        if seen != set(links):
            err(f"links not connected to the root {roots[0]}: {sorted(set(links) - seen)}")

    base_dir = os.path.dirname(os.path.abspath(path))
    for name, lk in links.items():
        ine = lk.find("inertial")
        if ine is None:
            err(f"link {name}: no <inertial>")
        else:
            mass = float(ine.find("mass").get("value"))
            it = ine.find("inertia")
            g = {k: float(it.get(k, 0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            I = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                          [g["ixz"], g["iyz"], g["izz"]]])
            if not mass > 0 and name in moving_child:
                err(f"link {name}: mass {mass} on a link moved by a joint (must be > 0)")
            if mass < 0:
                err(f"link {name}: negative mass {mass}")
            ev = np.linalg.eigvalsh(I)
            if mass > 0 and not ev.min() > 0:
                err(f"link {name}: inertia not positive definite (eigenvalues {ev.tolist()})")
            a, b, c = sorted(ev)
            if a + b < c * (1.0 - 1e-9):
                err(f"link {name}: principal moments {a:.3g}, {b:.3g}, {c:.3g} violate the "
                    "triangle inequality")
        for tag in ("collision", "visual"):
            for el in lk.findall(tag):
                geo = el.find("geometry")
                shape = list(geo)[0] if geo is not None and len(geo) else None
                if shape is None:
                    err(f"link {name}: <{tag}> without geometry")
                    continue
                if shape.tag == "box" and min(floats(shape.get("size"), 3)) <= 0:
                    err(f"link {name}: box with non-positive size")
                if shape.tag in ("sphere", "cylinder") and float(shape.get("radius")) <= 0:
                    err(f"link {name}: {shape.tag} radius must be > 0")
                if shape.tag == "cylinder" and float(shape.get("length")) <= 0:
                    err(f"link {name}: cylinder length must be > 0")
                if shape.tag == "mesh":
                    fn = shape.get("filename")
                    if "://" in fn or os.path.isabs(fn):
                        err(f"link {name}: mesh '{fn}' must be a relative path")
                        continue
                    mp = os.path.normpath(os.path.join(base_dir, fn))
                    if not os.path.isfile(mp):
                        err(f"link {name}: mesh file {mp} does not exist")
                        continue
                    if mp not in _mesh_cache:  # report each file's problems once
                        errors.extend(f"{mp}: {p}" for p in check_mesh(mp))
    errors.extend(check_profile(path, links, kinds))
    return errors


_mesh_cache = {}


def check_mesh(path):
    if path not in _mesh_cache:
        try:
            tri, normals = rm.read_stl(path)
        except ValueError as e:
            _mesh_cache[path] = [str(e)]
            return _mesh_cache[path]
        problems = []
        if tri.shape[0] > MAX_TRIANGLES:
            problems.append(f"{tri.shape[0]} triangles (more than {MAX_TRIANGLES})")
        problems += rm.check_closed_outward(tri)
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.linalg.norm(n, axis=1)[:, None]
        if np.any(np.einsum("ij,ij->i", n, normals) < 0.99):
            problems.append("stored facet normals disagree with the winding")
        _mesh_cache[path] = problems
    return _mesh_cache[path]


def check_profile(urdf_path, links, kinds):
    """Light consistency check of profile.yaml beside the URDF, if it names this URDF."""
    prof = os.path.join(os.path.dirname(urdf_path), "profile.yaml")
    if not os.path.isfile(prof):
        return []
    try:
        import yaml  # Debian python3-yaml; optional
    except ImportError:
        return []
    with open(prof, encoding="utf-8") as f:
        p = yaml.safe_load(f)
    if p.get("urdf") != os.path.basename(urdf_path):
        return []
    errs = []
    for j in list(p.get("arm_joints", [])) + list(p.get("frozen_joints", {}) or {}):
        if kinds.get(j) in (None, "fixed"):
            errs.append(f"{prof}: joint '{j}' is not a movable joint of {urdf_path}")
    for s in p.get("sensors", []):
        if s["link"] not in links:
            errs.append(f"{prof}: sensor link '{s['link']}' does not exist")
    if p["controlled_point"]["link"] not in links:
        errs.append(f"{prof}: controlled_point link does not exist")
    movable = {j for j, k in kinds.items() if k != "fixed"}
    listed = set(p.get("arm_joints", [])) | set(p.get("frozen_joints", {}) or {})
    if movable - listed:
        errs.append(f"{prof}: movable joints neither driven nor frozen: {sorted(movable - listed)}")
    if set(p.get("home", {})) != set(p.get("arm_joints", [])):
        errs.append(f"{prof}: home must give exactly the arm_joints")
    for key in ("kp", "kd"):
        if len(p["controller"][key]) != len(p.get("arm_joints", [])):
            errs.append(f"{prof}: controller.{key} needs one value per arm joint")
    for j, v in p.get("home", {}).items():
        if not math.isfinite(v):
            errs.append(f"{prof}: home.{j} is not finite")
    q = dict(p.get("frozen_joints", {}) or {})
    q.update(p.get("home", {}))
    root = ET.parse(urdf_path).getroot()
    for j in root.findall("joint"):
        lim, m = j.find("limit"), j.find("mimic")
        name = j.get("name")
        if name in q and lim is not None and j.get("type") == "revolute":
            lo, hi = float(lim.get("lower")), float(lim.get("upper"))
            if not lo <= q[name] <= hi:
                errs.append(f"{prof}: {name} = {q[name]} outside [{lo}, {hi}]")
        if m is not None and name in q and m.get("joint") in q:
            want = float(m.get("multiplier", 1)) * q[m.get("joint")] + float(m.get("offset", 0))
            if abs(q[name] - want) > 1e-12:
                errs.append(f"{prof}: {name} = {q[name]} breaks its mimic of {m.get('joint')}"
                            f" (wants {want})")
    bp = p["base_pose"]
    X = fk(root, q, pose(bp["xyz"], bp["rpy"]))
    cp = p["controlled_point"]
    t = X[cp["link"]]
    point = t[:3, :3] @ np.array(cp["offset"], dtype=float) + t[:3, 3]
    err = np.linalg.norm(point - P0)
    print(f"     {os.path.basename(prof)}: FK(home) {cp['link']} = "
          f"[{point[0]:.6f}, {point[1]:.6f}, {point[2]:.6f}] m (|error to P0| = {err:.1e} m),"
          f" link z axis = [{t[0, 2]:.4f}, {t[1, 2]:.4f}, {t[2, 2]:.4f}]")
    if err > 1e-4:
        errs.append(f"{prof}: FK(home) puts {cp['link']} {err:.3g} m from P0 = {P0.tolist()}")
    return errs


P0 = np.array([-0.852, 0.094, 0.501])  # the paper's start point (robots/README.md)


def pose(xyz, rpy):
    """4x4 of URDF origin: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, pch, y = rpy
    cx, sx, cy, sy, cz, sz = (math.cos(r), math.sin(r), math.cos(pch), math.sin(pch),
                              math.cos(y), math.sin(y))
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    t = np.eye(4)
    t[:3, :3] = rz @ ry @ rx
    t[:3, 3] = xyz
    return t


def fk(root, q, X_W_root):
    """World pose of every link for joint values q (name -> rad; missing = 0), from the XML."""
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    X = {}

    def world(link):
        if link in X:
            return X[link]
        if link not in joints:
            X[link] = X_W_root
            return X_W_root
        j = joints[link]
        o = j.find("origin")
        t = world(j.find("parent").get("link")) @ pose(
            floats(o.get("xyz", "0 0 0"), 3) if o is not None else (0, 0, 0),
            floats(o.get("rpy", "0 0 0"), 3) if o is not None else (0, 0, 0))
        if j.get("type") in ("revolute", "continuous"):
            a = np.array(floats(j.find("axis").get("xyz"), 3))
            ang = q.get(j.get("name"), 0.0)
            k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
            r = np.eye(4)
            r[:3, :3] = np.eye(3) + math.sin(ang) * k + (1 - math.cos(ang)) * (k @ k)
            t = t @ r
        X[link] = t
        return t

    for lk in root.findall("link"):
        world(lk.get("name"))
    return X


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    paths = argv or sorted(glob.glob(os.path.join(os.path.dirname(here), "robots", "*", "*.urdf")))
    if not paths:
        print("check_robots: no URDF found", file=sys.stderr)
        return 1
    errors = []
    for p in paths:
        print(p)
        e = check_urdf(p)
        errors += e
        print(f"  -> {'FAIL' if e else 'ok'}")
    for e in errors:
        print(e, file=sys.stderr)
    print(f"check_robots: {len(paths)} URDF files, {len(_mesh_cache)} meshes, "
          f"{len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
