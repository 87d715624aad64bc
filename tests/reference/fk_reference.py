#!/usr/bin/env python3
"""Independent forward kinematics for BVH files, the reference for tests/io/skeleton_test.cpp.

It shares no code or method with duet's C++ FK: it parses the BVH text itself (line by line,
with a recursive descent), composes rotations as unit quaternions (duet uses 3x3 matrices) and
rotates each offset by q v q*. Positions are in millimetres (CMU units x 56.444), Y up.

Usage: fk_reference.py DATA_DIR > tests/reference/fk_reference_cmu.json
(DATA_DIR is ../shared/data; the files read are cmu/18_01.bvh and cmu/22_14.bvh, and the
fixture tests/data/bvh/mixed_orders_crlf.bvh, whose channel orders are not CMU's; it is taken
to be in CMU units too).
"""
import json
import math
import os
import sys

MM_PER_CMU_UNIT = 56.444
FILES = {"cmu/18_01.bvh": [0, 1, 150, 303], "cmu/22_14.bvh": [0, 1, 150, 400, 707]}
FIXTURES = {"bvh/mixed_orders_crlf.bvh": [0, 1, 2, 3]}
JOINTS = ["Hips", "LeftUpLeg", "Head", "Head_End", "LeftHand", "RightForeArm", "RightFoot",
          "LeftToeBase_End", "RThumb_End"]


def parse_bvh(path):
    with open(path, newline="") as f:
        words = f.read().split()
    pos = 0
    joints = []  # dicts: name, parent, offset, channels

    def take():
        nonlocal pos
        pos += 1
        return words[pos - 1]

    def joint(name, parent, end_site):
        index = len(joints)
        joints.append({"name": name, "parent": parent, "offset": None, "channels": []})
        assert take() == "{"
        while True:
            w = take()
            if w == "OFFSET":
                joints[index]["offset"] = [float(take()) for _ in range(3)]
            elif w == "CHANNELS":
                joints[index]["channels"] = [take() for _ in range(int(take()))]
            elif w == "JOINT":
                joint(take(), index, False)
            elif w == "End":
                assert take() == "Site"
                joint(name + "_End", index, True)
            elif w == "}":
                return
            else:
                raise ValueError("unexpected " + w)

    assert take() == "HIERARCHY"
    assert take() == "ROOT"
    joint(take(), -1, False)
    assert take() == "MOTION"
    assert take() == "Frames:"
    frames = int(take())
    assert take() == "Frame" and take() == "Time:"
    frame_time = float(take())
    count = sum(len(j["channels"]) for j in joints)
    values = [float(w) for w in words[pos:]]
    assert len(values) == frames * count, (len(values), frames, count)
    rows = [values[f * count:(f + 1) * count] for f in range(frames)]
    return joints, frame_time, rows


def q_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def q_axis(axis, degrees):
    half = math.radians(degrees) / 2.0
    q = [math.cos(half), 0.0, 0.0, 0.0]
    q["XYZ".index(axis) + 1] = math.sin(half)
    return tuple(q)


def q_rotate(q, v):
    w, x, y, z = q
    p = q_mul(q_mul(q, (0.0, v[0], v[1], v[2])), (w, -x, -y, -z))
    return p[1:]


def positions(joints, row):
    world_q, world_p, out = [], [], {}
    column = 0
    for j in joints:
        offset = list(j["offset"])
        q = (1.0, 0.0, 0.0, 0.0)
        for channel in j["channels"]:
            v = row[column]
            column += 1
            if channel.endswith("position"):
                offset["XYZ".index(channel[0])] += v
            else:
                q = q_mul(q, q_axis(channel[0], v))  # listed order, left to right
        if j["parent"] < 0:
            p, wq = offset, q
        else:
            parent_p, parent_q = world_p[j["parent"]], world_q[j["parent"]]
            r = q_rotate(parent_q, offset)
            p = [parent_p[k] + r[k] for k in range(3)]
            wq = q_mul(parent_q, q)
        world_q.append(wq)
        world_p.append(p)
        out[j["name"]] = [c * MM_PER_CMU_UNIT for c in p]
    return out


def reference(path, frames, names):
    joints, frame_time, rows = parse_bvh(path)
    entry = {"frame_time": frame_time, "frames": {}}
    for f in frames:
        pos = positions(joints, rows[f])
        entry["frames"][str(f)] = {name: pos[name] for name in (names or pos)}
    return entry


def main():
    data = sys.argv[1]
    fixtures = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
    result = {"mm_per_unit": MM_PER_CMU_UNIT, "files": {}, "fixtures": {}}
    for rel, frames in FILES.items():
        result["files"][rel] = reference(os.path.join(data, rel), frames, JOINTS)
    for rel, frames in FIXTURES.items():
        result["fixtures"][rel] = reference(os.path.join(fixtures, rel), frames, None)
    json.dump(result, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
