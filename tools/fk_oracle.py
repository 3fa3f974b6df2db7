#!/usr/bin/env python3
"""An independent forward-kinematics oracle for the golden tests (rust-core/tests/fk.rs).

Plain Python, 3×3 matrices in the row-vector form that the Acclaim/CMU viewers use
(L = C⁻¹·M·C with row vectors, i.e. the transpose of the core's column-vector quaternions),
its own minimal ASF/AMC reader. It shares no code with the Rust core, so agreement checks
the conventions, not just a regression.

    python3 tools/fk_oracle.py ASF AMC FRAME[,FRAME…] JOINT[,JOINT…]

prints `(frame, "joint", [x, y, z])` rows in metres for pasting into the golden table.
"""
import math
import sys


def rot(axis, deg):
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == "y":
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(a):
    return [list(r) for r in zip(*a)]


def apply(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def euler(pairs):
    """Column-vector matrix for rotations applied in list order about fixed axes."""
    m = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    for axis, deg in pairs:
        m = mul(rot(axis, deg), m)
    return m


def read_asf(path):
    bones, hier, scale, section, cur = {}, [], 1.0, None, None
    order = []
    root_axis = "XYZ"
    orientation = [0, 0, 0]
    for raw in open(path):
        t = raw.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0].startswith(":"):
            section = t[0]
            continue
        if section == ":units" and t[0] == "length":
            scale = 0.0254 / float(t[1])
        elif section == ":root":
            if t[0] == "order":
                order = [x.lower() for x in t[1:]]
            elif t[0] == "axis":
                root_axis = t[1]
            elif t[0] == "orientation":
                orientation = [float(x) for x in t[1:4]]
        elif section == ":bonedata":
            if t[0] == "begin":
                cur = {"dof": []}
            elif t[0] == "end":
                bones[cur["name"]] = cur
            elif t[0] == "name":
                cur["name"] = t[1]
            elif t[0] == "direction":
                cur["dir"] = [float(x) for x in t[1:4]]
            elif t[0] == "length":
                cur["len"] = float(t[1]) * scale
            elif t[0] == "axis":
                cur["axis"] = list(zip(t[4].lower(), [float(x) for x in t[1:4]]))
            elif t[0] == "dof":
                cur["dof"] = t[1:]
        elif section == ":hierarchy" and t[0] not in ("begin", "end"):
            hier.append((t[0], t[1:]))
    root_c = euler(list(zip(root_axis.lower(), orientation)))
    return bones, hier, scale, order, root_c


def read_frames(path, wanted):
    frames, cur, n = {}, None, None
    for raw in open(path):
        t = raw.split()
        if not t or t[0].startswith("#") or t[0].startswith(":"):
            continue
        if len(t) == 1 and t[0].isdigit():
            n = int(t[0])
            cur = frames.setdefault(n, {}) if n in wanted else None
        elif cur is not None:
            cur[t[0]] = [float(x) for x in t[1:]]
    return frames


def pose(bones, hier, scale, order, root_c, frame):
    r = frame["root"]
    chan = dict(zip(order, r))
    pos = {"root": [chan.get("tx", 0) * scale, chan.get("ty", 0) * scale, chan.get("tz", 0) * scale]}
    m_root = euler([(c[1], chan[c]) for c in order if c.startswith("r")])
    # Row-vector form: a point's global rotation is v·(C⁻¹ M C)… ; we carry the transpose.
    glob = {"root": tr(mul(mul(root_c, m_root), tr(root_c)))}
    children = {p: cs for p, cs in hier}
    stack = ["root"]
    while stack:
        p = stack.pop()
        for c in children.get(p, []):
            b = bones[c]
            vals = frame.get(c, [])
            m = euler([(d[1], v) for d, v in zip(b["dof"], vals)])
            cm = euler(b["axis"])
            local_row = tr(mul(mul(cm, m), tr(cm)))  # (C·M·C⁻¹)ᵀ: the row-vector local rotation
            g_row = mul(local_row, glob[p])  # row vectors: child first, then parent
            glob[c] = g_row
            d = b["dir"]
            step = [sum(d[k] * g_row[k][i] for k in range(3)) for i in range(3)]
            pos[c] = [pos[p][i] + b["len"] * step[i] for i in range(3)]
            stack.append(c)
    return pos


def main():
    asf, amc, frames, joints = sys.argv[1:5]
    frames = [int(f) for f in frames.split(",")]
    joints = joints.split(",")
    model = read_asf(asf)
    data = read_frames(amc, {f + 1 for f in frames})
    for f in frames:
        p = pose(*model, data[f + 1])
        for j in joints:
            x, y, z = p[j]
            print(f'    ({f}, "{j}", [{x:.6f}, {y:.6f}, {z:.6f}]),')


if __name__ == "__main__":
    main()
