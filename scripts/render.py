#!/usr/bin/env python3
"""Renders a mesh with its loops and the foliation's zeros to a PNG (no third-party packages).

usage: render.py MESH.obj LOOPS.json REPORT.json OUT.png [--view AZIMUTH ELEVATION]

Faces are shaded grey-blue, loop edges drawn orange, zeros (cone points) as blue discs, poles as
red discs.  A small z-buffer rasterizer: fine for meshes up to ~20k faces.
"""
import json
import math
import struct
import sys
import zlib

W, H = 900, 560


def read_obj(path):
    V, F = [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == 'v':
            V.append(tuple(map(float, t[1:4])))
        elif t[0] == 'f':
            idx = [int(x.split('/')[0]) - 1 for x in t[1:]]
            for k in range(1, len(idx) - 1):
                F.append((idx[0], idx[k], idx[k + 1]))
    return V, F


def main():
    args = sys.argv[1:]
    az, el = 25.0, -60.0
    if '--view' in args:
        i = args.index('--view')
        az, el = float(args[i + 1]), float(args[i + 2])
        del args[i:i + 3]
    mesh, loops_path, report_path, out = args
    V, F = read_obj(mesh)
    loops = json.load(open(loops_path))['loops']
    report = json.load(open(report_path))
    a, e = math.radians(az), math.radians(el)

    def rot(p):
        x, y, z = p
        x, y = x * math.cos(a) - y * math.sin(a), x * math.sin(a) + y * math.cos(a)
        y, z = y * math.cos(e) - z * math.sin(e), y * math.sin(e) + z * math.cos(e)
        return x, y, z

    R = [rot(p) for p in V]
    xs = [p[0] for p in R]
    ys = [p[1] for p in R]
    s = min((W - 40) / (max(xs) - min(xs)), (H - 40) / (max(ys) - min(ys)))
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2

    def screen(p):
        return W / 2 + (p[0] - cx) * s, H / 2 - (p[1] - cy) * s, p[2]

    S = [screen(p) for p in R]
    zb = [-1e30] * (W * H)
    img = bytearray(b'\xff' * (W * H * 3))
    light = (0.3, 0.4, 0.87)
    n = math.sqrt(sum(c * c for c in light))
    light = tuple(c / n for c in light)
    for f in F:
        p0, p1, p2 = R[f[0]], R[f[1]], R[f[2]]
        u = [p1[i] - p0[i] for i in range(3)]
        v = [p2[i] - p0[i] for i in range(3)]
        nn = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        ln = math.sqrt(sum(x * x for x in nn)) or 1.0
        nn = tuple(x / ln for x in nn)
        shade = abs(sum(nn[i] * light[i] for i in range(3)))
        col = (int(60 + 170 * shade), int(75 + 160 * shade), int(100 + 150 * shade))
        P = [S[f[0]], S[f[1]], S[f[2]]]
        x0, x1 = max(0, int(min(q[0] for q in P))), min(W - 1, int(max(q[0] for q in P)) + 1)
        y0, y1 = max(0, int(min(q[1] for q in P))), min(H - 1, int(max(q[1] for q in P)) + 1)
        (ax, ay, az_), (bx, by, bz), (qx, qy, qz) = P
        den = (by - qy) * (ax - qx) + (qx - bx) * (ay - qy)
        if abs(den) < 1e-12:
            continue
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                l1 = ((by - qy) * (x - qx) + (qx - bx) * (y - qy)) / den
                l2 = ((qy - ay) * (x - qx) + (ax - qx) * (y - qy)) / den
                l3 = 1 - l1 - l2
                if l1 < 0 or l2 < 0 or l3 < 0:
                    continue
                z = l1 * az_ + l2 * bz + l3 * qz
                k = y * W + x
                if z > zb[k]:
                    zb[k] = z
                    img[3 * k:3 * k + 3] = bytes(col)

    def visible(x, y, z):
        k = int(y) * W + int(x)
        return 0 <= int(x) < W and 0 <= int(y) < H and z >= zb[k] - 0.02 * (max(xs) - min(xs))

    def dot(x, y, r, col):
        for yy in range(int(y - r), int(y + r) + 1):
            for xx in range(int(x - r), int(x + r) + 1):
                if 0 <= xx < W and 0 <= yy < H and (xx - x) ** 2 + (yy - y) ** 2 <= r * r:
                    img[3 * (yy * W + xx):3 * (yy * W + xx) + 3] = bytes(col)

    for loop in loops:
        vs = loop['vertices']
        for i in range(len(vs)):
            pa, pb = S[vs[i]], S[vs[(i + 1) % len(vs)]]
            steps = int(max(abs(pb[0] - pa[0]), abs(pb[1] - pa[1]))) + 1
            for t in range(steps + 1):
                w = t / steps
                x, y, z = (pa[j] + w * (pb[j] - pa[j]) for j in range(3))
                if visible(x, y, z):
                    dot(x, y, 1.6, (240, 140, 20))
    fol = report['foliation']
    for items, col in ((fol['zeros'], (20, 70, 230)), (fol['poles'], (220, 30, 30))):
        for z in items:
            x, y, d = screen(rot(z['position']))
            if visible(x, y, d):
                dot(x, y, 5, col)

    raw = b''.join(b'\x00' + bytes(img[y * W * 3:(y + 1) * W * 3]) for y in range(H))

    def chunk(tag, data):
        return struct.pack('>I', len(data)) + tag + data + struct.pack('>I', zlib.crc32(tag + data) & 0xffffffff)

    png = b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', W, H, 8, 2, 0, 0, 0))
    png += chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b'')
    open(out, 'wb').write(png)


if __name__ == '__main__':
    main()
