#!/usr/bin/env python3
"""Midpoint (1-to-4) subdivision of a closed triangle mesh: the same surface, every edge split
at its midpoint, so every edge path of the input is one of the output (vertex ids kept, the
midpoints numbered after them).  Plain python3, no third-party packages.

usage: python3 scripts/subdivide.py IN.off|IN.obj OUT.off [--times N]

Used to tell a loop search's limits from a mesh's resolution (docs/algorithm-notes.md Sec. 8):
the refined mesh has twice the vertices across every region and the same geometry.
"""
import argparse
import sys


def read(path):
    """(vertices, triangles) of an OFF or OBJ file; exits with a one-line error otherwise."""
    V, F = [], []
    low = path.lower()
    if low.endswith(".off"):
        lines = [ln.split("#", 1)[0] for ln in open(path)]
        tok = " ".join(lines).split()
        if not tok or tok[0] != "OFF":
            sys.exit("subdivide.py: %s: not an OFF file" % path)
        try:
            nv, nf = int(tok[1]), int(tok[2])
            i = 4
            for _ in range(nv):
                V.append(tuple(float(x) for x in tok[i:i + 3]))
                i += 3
            for _ in range(nf):
                n = int(tok[i])
                F.append([int(x) for x in tok[i + 1:i + 1 + n]])
                i += 1 + n
        except (IndexError, ValueError):
            sys.exit("subdivide.py: %s: malformed OFF" % path)
    elif low.endswith(".obj"):
        for line in open(path):
            t = line.split()
            if t and t[0] == "v":
                V.append(tuple(float(x) for x in t[1:4]))
            elif t and t[0] == "f":
                # 1-based, or negative: relative to the vertices read so far.
                F.append([int(x.split("/")[0]) - 1 if int(x.split("/")[0]) > 0
                          else len(V) + int(x.split("/")[0]) for x in t[1:]])
    else:
        sys.exit("subdivide.py: %s: only .off and .obj files are read" % path)
    for f in F:
        if len(f) != 3:
            sys.exit("subdivide.py: %s: a face with %d corners (triangles only)" % (path, len(f)))
        if any(not 0 <= i < len(V) for i in f):
            sys.exit("subdivide.py: %s: a face refers to a vertex that is not there" % path)
    return V, F


def subdivide(V, F):
    V = list(V)
    mid = {}

    def m(a, b):
        k = (a, b) if a < b else (b, a)
        if k not in mid:
            mid[k] = len(V)
            V.append(tuple((p + q) / 2.0 for p, q in zip(V[a], V[b])))
        return mid[k]

    out = []
    for a, b, c in F:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        out += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    return V, out


def main(argv):
    p = argparse.ArgumentParser(prog="subdivide.py", description="Midpoint (1-to-4) subdivision.")
    p.add_argument("mesh", help="IN.off or IN.obj (triangles)")
    p.add_argument("out", help="OUT.off")
    p.add_argument("--times", type=int, default=1, help="how many times (default 1)")
    args = p.parse_args(argv)
    if args.times < 1:
        p.error("--times must be at least 1")
    V, F = read(args.mesh)
    for _ in range(args.times):
        V, F = subdivide(V, F)
    with open(args.out, "w") as fh:
        fh.write("OFF\n%d %d 0\n" % (len(V), len(F)))
        fh.writelines("%.17g %.17g %.17g\n" % p for p in V)
        fh.writelines("3 %d %d %d\n" % f for f in F)


if __name__ == "__main__":
    main(sys.argv[1:])
