#!/usr/bin/env python3
"""Reads lamella's PLY export back with nothing but Python's standard
library and checks it against what the run says independently: the initial
thickness expression at the vertices and the min/max thickness of
diagnostics.csv at every exported step. Never with lamella's code:
tools/blender_load_films.py has a reader of its own, deliberately not
shared with this one.

Usage: ply_check.py PLY_FOLDER DIAGNOSTICS_CSV VERTICES TRIANGLES EXPRESSION
EXPRESSION is the scene's initial thickness in nm as a Python expression
of x, y, z (checked on the step-0 file). Prints one line per check and
exits 1 if any fails.
"""
import csv
import math
import os
import struct
import sys

TYPES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i",
         "uint": "I", "float": "f", "double": "d",
         "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
         "int32": "i", "uint32": "I", "float32": "f", "float64": "d"}


def read_ply(path):
    """Returns (format, {element: (properties, rows)})."""
    with open(path, "rb") as f:
        if f.readline() != b"ply\n":
            raise ValueError(path + ": not a PLY file")
        elements, fmt = [], None
        while True:
            words = f.readline().decode("ascii").split()
            if not words or words[0] in ("comment", "obj_info"):
                continue
            if words[0] == "end_header":
                break
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                elements.append((words[1], int(words[2]), []))
            elif words[0] == "property":
                elements[-1][2].append(words[1:])
        body = f.read()
    out, pos = {}, 0
    tokens = body.split() if fmt == "ascii" else None
    for name, count, props in elements:
        rows = []
        for _ in range(count):
            row = []
            for p in props:
                if p[0] == "list":
                    if tokens is not None:
                        n = int(tokens[pos]); pos += 1
                        row.append([int(t) for t in tokens[pos:pos + n]]); pos += n
                    else:
                        cf, vf = "<" + TYPES[p[1]], "<" + TYPES[p[2]]
                        (n,) = struct.unpack_from(cf, body, pos); pos += struct.calcsize(cf)
                        row.append(list(struct.unpack_from("<%d%s" % (n, TYPES[p[2]]), body, pos)))
                        pos += n * struct.calcsize(vf)
                else:
                    if tokens is not None:
                        row.append(float(tokens[pos])); pos += 1
                    else:
                        f = "<" + TYPES[p[0]]
                        (v,) = struct.unpack_from(f, body, pos); pos += struct.calcsize(f)
                        row.append(v)
            rows.append(row)
        out[name] = ([p[-1] for p in props], rows)
    rest = (len(tokens) - pos) if tokens is not None else (len(body) - pos)
    if rest != 0:
        raise ValueError("%s: %d bytes/tokens after the last element" % (path, rest))
    return fmt, out


def main():
    folder, diagnostics, n_vertices, n_triangles, expression = sys.argv[1:6]
    failed = 0

    def check(ok, what):
        nonlocal failed
        print(("PASS " if ok else "FAIL ") + what)
        failed += 0 if ok else 1

    with open(diagnostics) as f:
        rows = {int(r["step"]): r for r in csv.DictReader(f)}
    with open(os.path.join(folder, "index.csv")) as f:
        index = list(csv.DictReader(f))
    check(len(index) >= 2 and [int(r["step"]) for r in index] == sorted(int(r["step"]) for r in index),
          "index.csv lists %d files in step order" % len(index))
    for k, entry in enumerate(index):
        step = int(entry["step"])
        fmt, data = read_ply(os.path.join(folder, entry["file"]))
        names, vertices = data["vertex"]
        _, faces = data["face"]
        h = [v[names.index("thickness_nm")] for v in vertices]
        rgb = [tuple(int(v[names.index(c)]) for c in ("red", "green", "blue")) for v in vertices]
        ok = (len(vertices) == int(n_vertices) and len(faces) == int(n_triangles) and
              all(len(t[0]) == 3 and all(0 <= i < len(vertices) for i in t[0]) for t in faces))
        check(ok, "%s (%s): %d vertices, %d triangles" % (entry["file"], fmt, len(vertices), len(faces)))
        check(all(0 <= c <= 255 for c in sum(rgb, ())) and len(set(rgb)) > 1,
              "%s: %d distinct interference colours" % (entry["file"], len(set(rgb))))
        d = rows[step]
        lo, hi = float(d["min_thickness_nm"]), float(d["max_thickness_nm"])
        rel = max(abs(min(h) - lo) / lo, abs(max(h) - hi) / hi)
        check(rel < 1e-6 and abs(float(entry["time"]) - float(d["time"])) < 1e-12,
              "%s: thickness range %.9g..%.9g nm, diagnostics.csv %.9g..%.9g (rel %.2e); t %s s, there %s s"
              % (entry["file"], min(h), max(h), lo, hi, rel, entry["time"], d["time"]))
        if step == 0:
            worst = 0.0
            for v, hv in zip(vertices, h):
                x, y, z = v[names.index("x")], v[names.index("y")], v[names.index("z")]
                exact = eval(expression, {"math": math, "x": x, "y": y, "z": z})
                worst = max(worst, abs(hv - exact) / abs(exact))
            check(worst < 1e-6, "%s: thickness against the initial expression, rel %.2e" % (entry["file"], worst))
    print("%d failed" % failed)
    sys.exit(1 if failed else 0)


main()
