#!/usr/bin/env python3
"""Writes the calibration files of the two simulated fingers (docs/tactile.md).

For each finger a taxel response P (25 x 6, volts per N and N*m, slot order) is made from smooth
patterns over a 5x5 grid plus a fixed pseudo-random spread, and the shipped linear calibration is
C = pinv(P) = (P^T P)^-1 P^T (6 x 25). The emulator (tools/sim/tactile) loads C and uses
V = pinv(C) w + rest, so C . pinv(C) = I and the pair is consistent by construction. sim2 also gets
a NET_FILE.txt (map-min-max -> linear layer -> reverse map-min-max) that computes exactly C . v.

Plain Python (no numpy) so that it runs on the build image; deterministic, run from this folder:
    python3 generate_sim_fingers.py
"""
import os

RANGE = [20.0, 20.0, 40.0, 0.5, 0.5, 0.1]  # NET_FILE output scaling, N and N*m
LSB = 3.3 / 4096


def lcg(seed):
    state = seed
    while True:
        state = (state * 6364136223846793005 + 1442695040888963407) % (1 << 64)
        yield ((state >> 11) / float(1 << 53)) * 2.0 - 1.0  # uniform in [-1, 1)


def response(seed):
    rnd = lcg(seed)
    rows = []
    for k in range(25):
        x = (k % 5) - 2.0
        y = (k // 5) - 2.0
        base = [
            0.010 * (x + 0.3 * x ** 3),         # Fx: shear shifts pressure along x
            0.010 * (y + 0.3 * y ** 3),         # Fy
            -(0.025 + 0.002 * (x * x + y * y)),  # Fz: pressing (Fz < 0) raises every taxel
            0.40 * y,                            # Mx: pressure gradient along y
            -0.40 * x,                           # My
            0.60 * x * y,                        # Mz: twist
        ]
        rows.append([b * (1.0 + 0.1 * next(rnd)) + 0.002 * next(rnd) for b in base])
    return rows


def transpose(a):
    return [list(r) for r in zip(*a)]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def inverse(a):
    n = len(a)
    m = [row[:] + [1.0 if i == j else 0.0 for j in range(n)] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        piv = m[c][c]
        m[c] = [v / piv for v in m[c]]
        for r in range(n):
            if r != c:
                f = m[r][c]
                m[r] = [vr - f * vc for vr, vc in zip(m[r], m[c])]
    return [row[n:] for row in m]


def fmt(v):
    return "%.10E" % v


def write_linear(path, c):
    with open(path, "w") as f:
        for row in c:
            f.write(" ".join(fmt(v) for v in row) + "\n")


def write_network(path, c):
    half = 1.65
    lines = ["2", "25"] + [fmt(-half)] * 25 + [fmt(half)] * 25
    lines += ["4", "25", "6", "2"]
    for i in range(6):
        lines += [fmt(c[i][j] * half / RANGE[i]) for j in range(25)]
    lines += [fmt(0.0)] * 6
    lines += ["3", "6"] + [fmt(-r) for r in RANGE] + [fmt(r) for r in RANGE]
    lines += ["0"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    for name, seed, net in (("sim1", 11, False), ("sim2", 22, True)):
        p = response(seed)
        pt = transpose(p)
        c = matmul(inverse(matmul(pt, p)), pt)
        folder = os.path.join(here, name)
        os.makedirs(folder, exist_ok=True)
        write_linear(os.path.join(folder, "K_%s.txt" % name), c)
        if net:
            write_network(os.path.join(folder, "NET_FILE.txt"), c)
        bound = [sum(abs(v) for v in row) * LSB for row in c]
        print(name, "quantisation bound per axis:", " ".join("%.4g" % b for b in bound))


if __name__ == "__main__":
    main()
