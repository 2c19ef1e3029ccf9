#!/usr/bin/env python3
"""Independent 40-digit evaluation of the exact-profile geometry kernels' reference values.

Run once (python3 tests/data/exact_kernels_reference.py, needs `pip install mpmath`); its
output is pasted into the tests of src/geometry/exact*.rs (B*: body spheres in exact_body.rs,
M*/I*: three-sphere MS-P roots and inscribed circles in exact_msp.rs, W*: wall facets in
exact_wall_msp.rs). The roots are bracketed within 1e-9 of the binary64 result, so a wrong
formula on either side shows up as a failure to converge or a mismatch. It re-implements, from the formulas
in the doc comments (not from the Rust code): the tangent pore-body sphere (walls as planes),
the inscribed circle of a facet, Yade's MS-P force balance ΔF(r) for three spheres
(docs/yade-2pfv.md §4.2) and the MS-P force balance of the wall cross-sections
(src/geometry/exact_wall_msp.rs), and solves each to 40 digits. Inputs are the exact binary64
values the Rust tests use.
"""
from mpmath import mp, mpf, sqrt, acos, atan2, sin, pi, findroot, matrix

mp.dps = 40


def v(x):
    return [mpf(c) for c in x]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def nrm(a):
    return sqrt(dot(a, a))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


# ---- tangent sphere: |P - c| = r + R (spheres), n.P - w = R (planes) -------------------
def body(spheres, planes, start, rstart):
    def eqs(x, y, z, R):
        P = [x, y, z]
        out = [nrm(sub(P, v(c))) - mpf(r) - R for c, r in spheres]
        out += [dot(v(n), P) - mpf(w) - R for n, w in planes]
        return out
    sol = findroot(eqs, [mpf(start[0]), mpf(start[1]), mpf(start[2]), mpf(rstart)])
    return sol[3]


# ---- inscribed circle of three spheres in their plane -------------------------------------
def inscribed(p, r, start):
    a, b, c = [v(x) for x in p]
    nrml = cross(sub(b, a), sub(c, a))
    def eqs(x, y, z, R):
        P = [x, y, z]
        out = [nrm(sub(P, q)) - mpf(rq) - R for q, rq in zip((a, b, c), r)]
        out.append(dot(nrml, sub(P, a)))
        return out
    g = [(a[i] + b[i] + c[i]) / 3 for i in range(3)]
    return findroot(eqs, [g[0], g[1], g[2], mpf(start)])[3]


def ang(s, u, w):
    c = (u * u + w * w - s * s) / (2 * u * w)
    c = max(mpf(-1), min(mpf(1), c))
    return acos(c)


def angle(u, w):
    return atan2(nrm(cross(u, w)), dot(u, w))


# ---- Yade's three-sphere ΔF (docs/yade-2pfv.md §4.2) ---------------------------------------
def msp3(p, r, guess):
    A, B, C = [v(x) for x in p]
    ra, rb, rc = [mpf(x) for x in r]
    e0, e1, e2 = nrm(sub(B, C)), nrm(sub(C, A)), nrm(sub(B, A))
    tA = angle(sub(B, A), sub(C, A))
    tB = angle(sub(C, B), sub(A, B))
    tC = angle(sub(A, C), sub(B, C))
    area = nrm(cross(sub(A, C), sub(B, C))) / 2

    def dF(x):
        RA, RB, RC = ra + x, rb + x, rc + x
        phia, phib, phic = ang(e0, RB, RC), ang(e1, RA, RC), ang(e2, RA, RB)
        ba, ga = ang(RC, e0, RB), ang(RB, e0, RC)
        ab, gb = ang(RC, e1, RA), ang(RA, e1, RC)
        ac, bc = ang(RB, e2, RA), ang(RA, e2, RB)
        L = x * (phia + phib + phic) + ra * (tA - ab - ac) + rb * (tB - bc - ba) + rc * (tC - gb - ga)
        sw = (RB * RC * sin(phia) - phia * x**2 - ba * rb**2 - ga * rc**2) / 2
        sw += (RA * RC * sin(phib) - phib * x**2 - ab * ra**2 - gb * rc**2) / 2
        sw += (RA * RB * sin(phic) - phic * x**2 - ac * ra**2 - bc * rb**2) / 2
        svoid = area - (tA * ra**2 + tB * rb**2 + tC * rc**2) / 2
        return L - (svoid - sw) / x

    g = mpf(guess)
    return findroot(dF, (g * (1 - mpf('1e-9')), g * (1 + mpf('1e-9'))), solver='anderson')


# ---- wall cross-sections (src/geometry/exact_wall_msp.rs) ---------------------------------
def wall_meniscus(h, rs, x):
    w = sqrt(max(mpf(0), (rs + h) * (rs + 2 * x - h)))
    al = atan2(w, h - x)
    ps = pi - al
    return w, al, ps, (h + x) * w / 2 - ps * x**2 / 2 - al * rs**2 / 2


def one_wall(ra, ha, rb, hb, d, guess):
    ra, ha, rb, hb, d = [mpf(t) for t in (ra, ha, rb, hb, d)]
    e = sqrt(d**2 + (hb - ha)**2)
    tA, tB = atan2(d, ha - hb), atan2(d, hb - ha)

    def dF(x):
        RA, RB = ra + x, rb + x
        phi, al, be = ang(e, RA, RB), ang(RB, e, RA), ang(RA, e, RB)
        sab = (RA * RB * sin(phi) - phi * x**2 - al * ra**2 - be * rb**2) / 2
        wa, aa, pa, sa = wall_meniscus(ha, ra, x)
        wb, ab, pb, sb = wall_meniscus(hb, rb, x)
        L = x * (phi + pa + pb) + ra * (tA - al - aa) + rb * (tB - be - ab) + (d - wa - wb)
        svoid = (ha + hb) * d / 2 - (tA * ra**2 + tB * rb**2) / 2
        return L - (svoid - sab - sa - sb) / x

    g = mpf(guess)
    return findroot(dF, (g * (1 - mpf('1e-9')), g * (1 + mpf('1e-9'))), solver='anderson')


def two_walls(rs, a, b, guess):
    rs, a, b = mpf(rs), mpf(a), mpf(b)

    def dF(x):
        wp, ap, pp, sp = wall_meniscus(a, rs, x)
        wq, aq, pq, sq = wall_meniscus(b, rs, x)
        L = x * (pp + pq + pi / 2) + rs * (pi / 2 - ap - aq) + (b - x - wp) + (a - x - wq)
        s = a * b - pi / 4 * rs**2 - sp - sq - (1 - pi / 4) * x**2
        return L - s / x

    g = mpf(guess)
    return findroot(dF, (g * (1 - mpf('1e-9')), g * (1 + mpf('1e-9'))), solver='anderson')


def show(name, x):
    print(f"{name:4s} {mp.nstr(x, 20)}")


if __name__ == "__main__":
    s3 = 3.0 ** 0.5
    a = 2.0
    h = (2.0 / 3.0) ** 0.5 * a
    zp = ([0.0, 0.0, 1.0], 0.0)
    xp = ([1.0, 0.0, 0.0], 0.0)
    yp = ([0.0, 1.0, 0.0], 0.0)
    show("B1", body([([0.0, 0.0, 0.0], 1.0), ([a, 0.0, 0.0], 1.0), ([a / 2.0, a * s3 / 2.0, 0.0], 1.0),
                     ([a / 2.0, a * s3 / 6.0, h], 1.0)], [], [1, 0.577, 0.408], 0.2247))
    show("B2", body([([0.0, 0.0, 0.0], 0.5), ([2.1, 0.1, -0.2], 0.7), ([0.8, 1.9, 0.3], 0.6),
                     ([0.9, 0.7, 1.8], 0.4)], [], [0.963, 0.5675, 0.627], 0.7815))
    show("B3", body([([0.5, 0.6, 0.55], 0.5), ([1.6, 0.7, 0.6], 0.6), ([1.0, 1.5, 0.5], 0.5)], [zp],
                    [0.979, 0.904, 0.178], 0.178))
    show("B4", body([([0.5, 0.5, 1.0], 0.5), ([0.6, 0.55, 2.1], 0.55)], [xp, yp], [0.2027, 0.2027, 1.563], 0.2027))
    show("B5", body([([0.6, 0.7, 0.8], 0.5)], [xp, yp, zp], [0.2656, 0.2656, 0.2656], 0.2656))

    def eq(s):
        return [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [s / 2.0, s * s3 / 2.0, 0.0]]
    t = 1.0 / 51.0
    ct = (1.0 - t * t) ** 0.5
    cases = [
        ("M1", eq(2.0), [1.0, 1.0, 1.0], 0.0883408),
        ("M2", eq(2.1), [1.0, 1.0, 1.0], 0.1220099),
        ("M3", eq(1.95), [1.0, 1.0, 1.0], 0.0716532),
        ("M4", [[0.0, 0.0, 0.0], [1.85, 0.0, 0.0], [1.0, 1.6, 0.1]], [1.0, 0.8, 0.9], 0.0975086),
        ("M5", [[0.0, 0.0, 0.0], [51.0 * ct, 1.0, 0.0], [51.0 * ct, -1.0, 0.0]], [50.0, 1.0, 1.0], 0.1413262),
        ("M6", eq(2.0 + 2e-12), [1.0, 1.0, 1.0], 0.0883408),
    ]
    for name, p, r, guess in cases:
        show(name, msp3(p, r, guess))
    for name, p, r, guess in [("I1", eq(2.0), [1.0] * 3, 0.1547), ("I3", eq(1.95), [1.0] * 3, 0.1258),
                              ("I4", cases[3][1], cases[3][2], 0.3)]:
        show(name, inscribed(p, r, guess))
    show("W1", one_wall(0.5, 0.5, 0.55, 0.65, ((1.55 - 0.5) ** 2 + (0.62 - 0.6) ** 2) ** 0.5, 0.08866614))
    show("W2", one_wall(0.5, 0.5, 0.5, 0.5, 1.0, 0.0717375))
    show("W3", two_walls(0.5, 0.5, 0.5, 0.0500757))
    show("W4", two_walls(0.5, 0.6, 0.55, 0.0765782))
