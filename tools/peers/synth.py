#!/usr/bin/env python3
"""Synthetic stand-in for the hardest case of issue 5 (python3 standard library only).

The best-mode goal must hold "including meshes of 40 000+ vertices with large motion between
frames, where the 1D DCT over a 120 000-long vector is at its weakest and both peers beat paper
mode by half or more". No shared sequence is like that (the largest, horse-gallop, has 8431
vertices), so this writes one: a deterministic creature of about 40 000 vertices and 60 frames.

Motion (all of it large between consecutive frames, and none of it rigid):
  - a body (an ellipsoid with seeded bumps) that translates about 0.1 body lengths per frame,
    turns (yaw rate up to 7 degrees/frame), bobs and pitches with the gait, breathes, and bends
    along its spine (arc bending up to about +-30 degrees at the ends, in a plane that rocks
    between sideways and vertical);
  - six limbs (four legs, a tail, a neck with a head), each a subdivided tube whose root is
    buried in the body and follows the body's bending; every limb has 2 to 4 joints whose
    angles swing through tens of degrees per frame (relative to its root, a limb's tip moves up
    to about half the limb's length per frame, 0.3 of it on average), plus a twist along it;
  - skinning by smooth weights: a ring at parameter t along a limb is rotated by
    prod_j Rot(axis_j, w_j(t) * angle_j) with w_j a smoothstep around joint j, so the joints
    bend rather than break, and the centreline is integrated from the rings' directions;
  - a travelling surface wave along the body (displacement along the normal) and a muscle
    ripple / bulge travelling along the limbs (ring radii).
Large articulated motion is what makes the frame-to-frame residual big and spatially varying;
a non-coherent vertex order is what keeps the 1D DCT over the residual vector from compacting it
(the peers reorder vertices or code each frame on its own, so order does not matter to them).

Vertex order, as a modelling tool might leave it: the body first (rings along its axis, i.e.
ring-major), then the limbs in a seeded order, each limb emitted part by part (the stretches
between its joints) in a seeded order, ring-major inside a part; then a fixed seeded
permutation of a fraction (--shuffle, default 0.02) of all vertex indices among themselves.
The paper mode is very sensitive to that fraction and much less to the motion (paper IPP bytes
at step E/512, 40 061 vertices x 60 frames; Draco per frame -qp 9 is about 1.53 MB, best-mode
IBP about 1.12 MB, neither depends on the order): shuffle 0: 2.18 MB, 0.005: 3.26 MB,
0.01: 3.63 MB, 0.02: 4.02 MB, 0.05: 4.53 MB, 0.25: 5.54 MB; at shuffle 0.25, --motion 0.5:
4.72 MB, 0.25: 3.90 MB. Without any permutation Draco is only about 30 % smaller than paper IPP
at that step, not half (issue 5's premise); 2 % of the indices out of place is enough for "by
half or more" (tools/peers/run.sh: gltfpack -54 %, Draco -64 % BD against paper IPP).
Connectivity (triangles, 1-based `f a b c`) is the same in every frame; the limbs are separate
closed components that intersect the body (as in many game meshes).

usage: synth.py OUT_DIR [--vertices N] [--frames F] [--seed S] [--shuffle FRACTION] [--motion A]
  writes OUT_DIR/0001.obj ... (`v x y z`, `f a b c`). --motion scales every amplitude (1 = the
  default motion above). Same arguments, same bytes.
"""
import argparse
import math
import os
import random
import sys
import time

TAU = 2.0 * math.pi
DEG = math.pi / 180.0


def rot(axis, angle):
    """3x3 rotation (row-major tuple of rows) about a unit axis."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return ((c + x * x * C, x * y * C - z * s, x * z * C + y * s),
            (y * x * C + z * s, c + y * y * C, y * z * C - x * s),
            (z * x * C - y * s, z * y * C + x * s, c + z * z * C))


def mul(a, b):
    return tuple(tuple(a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)) for i in range(3))


def apply(m, v):
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


def norm(v):
    n = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    return (v[0] / n, v[1] / n, v[2] / n)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def smoothstep(x):
    x = min(1.0, max(0.0, x))
    return x * x * (3.0 - 2.0 * x)


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
EX, EY, EZ = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)

# Body: x forward, y up, z to the left; semi-axes of the ellipsoid.
BODY_A, BODY_B, BODY_C = 1.0, 0.42, 0.38
GAIT = 10.0  # frames per stride: with ~45 degree swings, ~28 degrees/frame at the hips


class Creature:
    def __init__(self, vertices, seed, motion):
        self.rng = random.Random(seed)
        self.m = motion
        rng = self.rng
        self.bumps = [(rng.randint(2, 5), rng.randint(1, 4), rng.uniform(0, TAU), rng.uniform(0.02, 0.05))
                      for _ in range(4)]
        # (name, share of the vertices, root in the body frame, rest direction, swing axis, length,
        #  radius profile, joints [(t, width, axis, angle(frame))], twist(frame), part boundaries)
        m = motion
        limbs = []
        for i, (lx, lz, phase) in enumerate(((0.62, 0.22, 0.0), (0.62, -0.22, 0.12),
                                             (-0.6, 0.22, 0.5), (-0.6, -0.22, 0.62))):
            front = lx > 0
            ph = phase + rng.uniform(-0.03, 0.03)
            limbs.append(dict(
                name=f"leg{i}", share=0.12, root=(lx, -0.12, lz), dir=norm((0.0, -1.0, 0.12 if lz > 0 else -0.12)),
                swing=EZ, length=1.05, radius=lambda t: 0.13 * (1.0 - 0.55 * t) + 0.05 * math.exp(-((t - 0.97) / 0.05) ** 2),
                joints=[(0.04, 0.12, EZ, lambda f, ph=ph: m * 48 * DEG * math.sin(TAU * (f / GAIT + ph))),
                        (0.45, 0.14, EZ, lambda f, ph=ph, s=(-1 if front else 1):
                            s * m * (35 * DEG + 40 * DEG * math.sin(TAU * (f / GAIT + ph) + 1.3))),
                        (0.82, 0.1, EZ, lambda f, ph=ph: m * 35 * DEG * math.sin(TAU * (f / GAIT + ph) + 2.4)),
                        (0.2, 0.3, EX, lambda f, ph=ph, s=(1 if lz > 0 else -1):
                            s * m * 12 * DEG * math.sin(TAU * (f / (2 * GAIT) + ph)))],
                twist=lambda f, ph=ph: m * 20 * DEG * math.sin(TAU * (f / GAIT + ph)),
                parts=[0.45, 0.82]))
        limbs.append(dict(
            name="tail", share=0.10, root=(-0.9, 0.1, 0.0), dir=norm((-1.0, 0.25, 0.0)), swing=EY, length=1.3,
            radius=lambda t: 0.11 * (1.0 - 0.85 * t) + 0.008,
            joints=[(0.1 + 0.25 * j, 0.22, EY, lambda f, j=j: m * 32 * DEG * math.sin(TAU * f / 14.0 - 0.9 * j))
                    for j in range(4)] +
                   [(0.3, 0.4, EZ, lambda f: m * 25 * DEG * math.sin(TAU * f / 9.0))],
            twist=lambda f: m * 30 * DEG * math.sin(TAU * f / 14.0),
            parts=[0.35, 0.6, 0.85]))
        limbs.append(dict(
            name="neck", share=0.16, root=(0.85, 0.12, 0.0), dir=norm((1.0, 0.9, 0.0)), swing=EZ, length=1.1,
            radius=lambda t: max(0.17 * (1.0 - 0.35 * t) * (1.0 - smoothstep((t - 0.7) / 0.25)),
                                 0.25 * math.sqrt(max(0.0, 1.0 - ((t - 0.85) / 0.155) ** 2)), 0.01),
            joints=[(0.08, 0.2, EZ, lambda f: m * 28 * DEG * math.sin(TAU * f / GAIT + 0.7)),
                    (0.62, 0.16, EZ, lambda f: m * 40 * DEG * math.sin(TAU * f / GAIT + 2.0) - m * 30 * DEG),
                    (0.3, 0.3, EY, lambda f: m * 35 * DEG * math.sin(TAU * f / 23.0))],
            twist=lambda f: m * 25 * DEG * math.sin(TAU * f / 17.0),
            parts=[0.62]))
        self.limbs = limbs
        self.build(vertices)

    # -- rest geometry -------------------------------------------------------------------------

    def body_radius_factor(self, u, v):
        return 1.0 + sum(a * math.sin(k * v + p) * math.sin(l * u) for k, l, p, a in self.bumps)

    def build(self, vertices):
        """Rest positions, per-vertex attributes, faces, and the emission order."""
        rng = self.rng
        self.body = []     # (rest point, rest normal)
        self.limb_verts = []
        faces = []
        chunks = []        # lists of internal vertex ids, in the order they are emitted
        # Body: nlat rings from the front pole (+x) to the rear pole (-x), nlon around.
        nb = int(vertices * (1.0 - sum(l["share"] for l in self.limbs)))
        nlat = max(4, round(math.sqrt(nb * 2.4 / 2.7)))
        nlon = max(6, round(nb / nlat))
        pts = [(BODY_A, 0.0, 0.0)]
        for i in range(1, nlat + 1):
            u = math.pi * i / (nlat + 1)
            for j in range(nlon):
                v = TAU * j / nlon
                s = self.body_radius_factor(u, v)
                pts.append((BODY_A * math.cos(u), BODY_B * s * math.sin(u) * math.cos(v), BODY_C * s * math.sin(u) * math.sin(v)))
        pts.append((-BODY_A, 0.0, 0.0))
        for p in pts:
            self.body.append((p, norm((p[0] / BODY_A ** 2, p[1] / BODY_B ** 2, p[2] / BODY_C ** 2))))
        ring = lambda i, j: 1 + (i * nlon + j % nlon)
        last = len(pts) - 1
        for j in range(nlon):
            faces.append((0, ring(0, j), ring(0, j + 1)))
            faces.append((last, ring(nlat - 1, j + 1), ring(nlat - 1, j)))
        for i in range(nlat - 1):
            for j in range(nlon):
                a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)
                faces += [(a, d, b), (b, d, c)]
        chunks.append(list(range(len(pts))))
        nbody = len(pts)

        # Limbs: tubes of nring rings x nseg segments, a pole at each end.
        self.limb_rings = []
        base = nbody
        limb_chunks = []
        for L in self.limbs:
            n = int(vertices * L["share"])
            circ = TAU * sum(L["radius"](k / 20) for k in range(21)) / 21
            nseg = max(6, round(math.sqrt(n * circ / L["length"])))
            nring = max(4, round(n / nseg))
            d = L["dir"]
            e1 = norm(cross(L["swing"], d)) if abs(sum(a * b for a, b in zip(L["swing"], d))) < 0.99 else norm(cross(EX, d))
            e2 = cross(d, e1)
            ts = [0.0] + [(i + 0.5) / nring for i in range(nring)] + [1.0]
            rings = []  # (t, first vertex id, count)
            verts = []  # rest offset from the ring centre (limb rest frame = body frame)
            ids = base
            for k, t in enumerate(ts):
                if k == 0 or k == len(ts) - 1:
                    verts.append((0.0, 0.0, 0.0))
                    rings.append((t, ids, 1))
                    ids += 1
                    continue
                r = L["radius"](t)
                for j in range(nseg):
                    a = TAU * j / nseg
                    ca, sa = math.cos(a) * r, math.sin(a) * r
                    verts.append((ca * e1[0] + sa * e2[0], ca * e1[1] + sa * e2[1], ca * e1[2] + sa * e2[2]))
                rings.append((t, ids, nseg))
                ids += nseg
            self.limb_rings.append(rings)
            self.limb_verts.append(verts)
            # faces
            first, tip = rings[0][1], rings[-1][1]
            r0, rl = rings[1][1], rings[-2][1]
            for j in range(nseg):
                faces.append((first, r0 + (j + 1) % nseg, r0 + j))
                faces.append((tip, rl + j, rl + (j + 1) % nseg))
            for k in range(1, len(rings) - 2):
                a0, b0 = rings[k][1], rings[k + 1][1]
                for j in range(nseg):
                    a, b = a0 + j, a0 + (j + 1) % nseg
                    c, dd = b0 + (j + 1) % nseg, b0 + j
                    faces += [(a, b, dd), (b, c, dd)]
            # parts: stretches between the joints, ring-major inside each, emitted in a seeded order
            bounds = [0.0] + L["parts"] + [1.01]
            parts = []
            for lo, hi in zip(bounds, bounds[1:]):
                part = []
                for t, s0, cnt in rings:
                    if lo <= t < hi:
                        part += range(s0, s0 + cnt)
                parts.append(part)
            rng.shuffle(parts)
            limb_chunks.append([v for p in parts for v in p])
            base = ids
        rng.shuffle(limb_chunks)
        chunks += limb_chunks
        order = [v for c in chunks for v in c]           # emitted position -> internal id
        self.nvert = base
        assert sorted(order) == list(range(base))
        self.order = order
        self.faces_internal = faces

    def permute(self, fraction):
        """A fixed seeded permutation of a fraction of the emitted indices among themselves."""
        rng = self.rng
        n = self.nvert
        picked = sorted(rng.sample(range(n), int(round(fraction * n))))
        moved = picked[:]
        rng.shuffle(moved)
        order = self.order[:]
        for a, b in zip(picked, moved):
            order[a] = self.order[b]
        self.order = order
        inv = [0] * n
        for pos, v in enumerate(order):
            inv[v] = pos
        # faces stay in construction order (body, then the limbs), renumbered, 1-based
        self.faces = [(inv[a] + 1, inv[b] + 1, inv[c] + 1) for a, b, c in self.faces_internal]

    # -- motion --------------------------------------------------------------------------------

    def globals(self, f):
        """Body bending (curvature, bend direction), breathing, and the global rotation/translation."""
        m = self.m
        # heading: integrate a varying turn rate (degrees/frame); position: integrate the velocity
        psi, pos = 0.0, [0.0, 0.0, 0.0]
        for k in range(f):
            rate = m * (2.5 + 4.5 * math.sin(TAU * k / 37.0)) * DEG
            psi += rate
            v = 0.1 * (1.0 + 0.3 * math.sin(TAU * k / GAIT)) * 2 * BODY_A * min(1.0, m)
            pos[0] += v * math.cos(psi)
            pos[2] -= v * math.sin(psi)
        bob = m * 0.12 * math.sin(TAU * f / GAIT * 2 + 0.4)
        pitch = m * 9 * DEG * math.sin(TAU * f / GAIT + 1.0)
        roll = m * 7 * DEG * math.sin(TAU * f / (2 * GAIT))
        G = mul(rot(EY, psi), mul(rot(EZ, pitch), rot(EX, roll)))
        T = (pos[0], pos[1] + bob, pos[2])
        kappa = m * (0.32 * math.sin(TAU * f / 31.0) + 0.22 * math.sin(TAU * f / GAIT + 0.5))
        beta = 0.6 * math.sin(TAU * f / 19.0)          # bend plane rocks from sideways towards vertical
        breathe = m * 0.05 * math.sin(TAU * f / 13.0)
        return G, T, kappa, (0.0, math.sin(beta), math.cos(beta)), breathe

    @staticmethod
    def bend(p, kappa, b):
        """Arc bending of the body along x with curvature kappa in the plane of x and b; returns
        the point and (for the limb roots) the local rotation."""
        x = p[0]
        qb = p[1] * b[1] + p[2] * b[2]
        qp = (0.0, p[1] - qb * b[1], p[2] - qb * b[2])
        a = kappa * x
        ca, sa = math.cos(a), math.sin(a)
        if abs(kappa) > 1e-12:
            sx, sb = sa / kappa, 2.0 * math.sin(a / 2) ** 2 / kappa
        else:
            sx, sb = x, 0.0
        return (sx - qb * sa, (sb + qb * ca) * b[1] + qp[1], (sb + qb * ca) * b[2] + qp[2]), a

    def frame(self, f):
        """Positions of frame f, by internal vertex id."""
        G, T, kappa, b, breathe = self.globals(f)
        out = [None] * self.nvert
        m = self.m
        wave_amp = m * 0.035
        lam, period = 0.7, 8.0
        ph = TAU * f / period
        g00, g01, g02 = G[0]
        g10, g11, g12 = G[1]
        g20, g21, g22 = G[2]
        tx, ty, tz = T
        bend = self.bend
        sin = math.sin
        # body: surface wave along the normal, breathing, bending, then the global transform
        for i, (p, n) in enumerate(self.body):
            w = wave_amp * sin(TAU * p[0] / lam - ph) * (1.0 - (p[0] / BODY_A) ** 2) ** 0.5
            q = (p[0] + w * n[0], (p[1] + w * n[1]) * (1 + breathe), (p[2] + w * n[2]) * (1 + breathe))
            (x, y, z), _ = bend(q, kappa, b)
            out[i] = (g00 * x + g01 * y + g02 * z + tx, g10 * x + g11 * y + g12 * z + ty, g20 * x + g21 * y + g22 * z + tz)
        # limbs
        axis_b = cross(EX, b)
        for L, rings, verts in zip(self.limbs, self.limb_rings, self.limb_verts):
            root_pt, a = bend(L["root"], kappa, b)
            Rb = rot(axis_b, a)
            GR = mul(G, Rb)
            angles = [(t, w, ax, fn(f)) for t, w, ax, fn in L["joints"]]
            twist = L["twist"](f)
            d = L["dir"]
            c = (0.0, 0.0, 0.0)
            prev_dir = None
            prev_t = 0.0
            first = rings[0][1]
            bulge = m * 0.18 * sin(TAU * f / GAIT)
            for t, s0, cnt in rings:
                R = IDENTITY
                for tj, wj, ax, ang in angles:
                    wt = smoothstep((t - tj) / wj + 0.5)
                    if wt > 0.0:
                        R = mul(R, rot(ax, wt * ang))
                R = mul(R, rot(d, twist * t))
                dirv = apply(R, d)
                if prev_dir is not None:  # centreline: integrate the rings' directions
                    h = (t - prev_t) * L["length"] * 0.5
                    c = (c[0] + h * (dirv[0] + prev_dir[0]), c[1] + h * (dirv[1] + prev_dir[1]), c[2] + h * (dirv[2] + prev_dir[2]))
                prev_dir, prev_t = dirv, t
                # ring radius: a ripple travelling along the limb and a bulge of the upper part
                s = 1.0 + m * 0.06 * sin(TAU * (t / 0.3) - ph) + bulge * math.exp(-((t - 0.25) / 0.12) ** 2)
                M = mul(GR, R)
                cw = apply(GR, c)
                cx = g00 * root_pt[0] + g01 * root_pt[1] + g02 * root_pt[2] + tx + cw[0]
                cy = g10 * root_pt[0] + g11 * root_pt[1] + g12 * root_pt[2] + ty + cw[1]
                cz = g20 * root_pt[0] + g21 * root_pt[1] + g22 * root_pt[2] + tz + cw[2]
                (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = M
                m00, m01, m02, m10, m11, m12, m20, m21, m22 = (s * m00, s * m01, s * m02, s * m10, s * m11, s * m12,
                                                               s * m20, s * m21, s * m22)
                for k in range(s0, s0 + cnt):
                    ox, oy, oz = verts[k - first]
                    out[k] = (cx + m00 * ox + m01 * oy + m02 * oz, cy + m10 * ox + m11 * oy + m12 * oz,
                              cz + m20 * ox + m21 * oy + m22 * oz)
        return out


def main(argv=None):
    ap = argparse.ArgumentParser(description="Write a synthetic creature OBJ sequence (see the module docstring).")
    ap.add_argument("out_dir")
    ap.add_argument("--vertices", type=int, default=40000, help="approximate vertex count (default 40000)")
    ap.add_argument("--frames", type=int, default=60, help="frame count (default 60)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the shape, the vertex order and the phases (default 1)")
    ap.add_argument("--shuffle", type=float, default=0.02,
                    help="fraction of vertex indices permuted among themselves (default 0.02)")
    ap.add_argument("--motion", type=float, default=1.0, help="scale of every motion amplitude (default 1)")
    a = ap.parse_args(argv)
    if a.vertices < 500 or a.frames < 1 or not 0.0 <= a.shuffle <= 1.0:
        ap.error("need --vertices >= 500, --frames >= 1, 0 <= --shuffle <= 1")
    t0 = time.time()
    cr = Creature(a.vertices, a.seed, a.motion)
    cr.permute(a.shuffle)
    os.makedirs(a.out_dir, exist_ok=True)
    face_text = "".join(f"f {x} {y} {z}\n" for x, y, z in cr.faces)
    width = max(4, len(str(a.frames)))
    order = cr.order
    for f in range(a.frames):
        pos = cr.frame(f)
        lines = ["v %.6f %.6f %.6f\n" % pos[v] for v in order]
        path = os.path.join(a.out_dir, f"{f + 1:0{width}d}.obj")
        with open(path + ".tmp", "w") as fh:
            fh.write(f"# synth.py creature seed {a.seed} frame {f + 1}/{a.frames}\n")
            fh.write("".join(lines))
            fh.write(face_text)
        os.replace(path + ".tmp", path)
    print(f"synth.py: {a.frames} frames x {cr.nvert} vertices, {len(cr.faces)} triangles -> {a.out_dir} "
          f"({time.time() - t0:.1f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
