#!/usr/bin/env python3
"""A 40-digit arbiter of the ideal gear as the model is written: the forcing period and the mesh
period are exactly 2π, the stiffness switches at 2πj and 2π(j + d), and the strobe points at
2πn (scripts/exact_arbiter.py, by contrast, used the f64 period and f64 switch times, and so
modelled the same drift as the engine then had). Each piece is solved in closed form the
textbook way (particular solution plus homogeneous modes) in mpmath at --dps digits, where the
cancellations of the double-precision forms cannot hurt; crossings are bracketed on a fine sample
of each piece and solved to full precision.

    python3 scripts/real_arbiter.py fig4 crates/model/tests/data/real-fig4.txt
    python3 scripts/real_arbiter.py resonant crates/model/tests/data/real-resonant.txt

`fig4`: the strobe points n = 1 ... 300 from [-9, 1] at the paper's parameters, and the
period-3 orbit they settle on, to 40 digits by Newton's method on the three-period map (the
reference after 10^4 periods). `resonant`: omega = 1 (so the high stiffness is at resonance,
k/omega^2 = 1) and zeta = 1e-6, 1e-8, 1e-12, three periods from [-9, 1]: the strobe points,
and the largest x and the share of the time with x > 0 over the three periods.
"""
import sys
import mpmath as mp


class Model:
    def __init__(self, omega="1.5", zeta="0.08", b0=1, b1=4, eta=10, duty="0.6", kmax=1, kmin="0.5"):
        self.omega, self.zeta = mp.mpf(omega), mp.mpf(zeta)
        self.b0, self.b1, self.eta = mp.mpf(b0), mp.mpf(b1), mp.mpf(eta)
        self.duty, self.kmax, self.kmin = mp.mpf(duty), mp.mpf(kmax), mp.mpf(kmin)
        self.c = 2 * self.zeta / self.omega
        self.w2 = self.omega ** 2


def piece(m, k, contact, tau0, x0, v0):
    """The solution t after tau0 on one piece, as a function t -> (x, v)."""
    a = k / m.w2 if contact != "gap" else mp.mpf(0)
    f0 = m.b0 / m.w2 - (k / m.w2 * m.eta if contact == "back" else 0)
    f1 = m.b1 / m.w2
    c = m.c
    den = (a - 1) ** 2 + c ** 2
    al, be = f1 * (a - 1) / den, f1 * c / den
    cs, sn = mp.cos(tau0), mp.sin(tau0)
    # The harmonic part at tau0 + t from cos t and sin t (the phase tau0 fixed once).
    def harm(t):
        ct, st = mp.cos(t), mp.sin(t)
        cphi, sphi = cs * ct - sn * st, sn * ct + cs * st
        return al * cphi + be * sphi, -al * sphi + be * cphi
    xh0, vh0 = harm(0)
    if a > 0:
        xp = f0 / a
        disc = mp.sqrt(mp.mpc(c * c / 4 - a))
        r1, r2 = -c / 2 + disc, -c / 2 - disc
        u0, du0 = x0 - xp - xh0, v0 - vh0
        C1 = (du0 - r2 * u0) / (r1 - r2)
        C2 = u0 - C1
        def sol(t):
            e1, e2 = mp.exp(r1 * t), mp.exp(r2 * t)
            xh, vh = harm(t)
            return xp + xh + mp.re(C1 * e1 + C2 * e2), vh + mp.re(r1 * C1 * e1 + r2 * C2 * e2)
    else:
        D2 = -(v0 - vh0 - f0 / c) / c
        D1 = x0 - xh0 - D2
        def sol(t):
            e = mp.exp(-c * t)
            xh, vh = harm(t)
            return xh + f0 * t / c + D1 + D2 * e, vh + f0 / c - c * D2 * e
    return sol


def contact_of(m, x):
    return "drive" if x > 0 else ("back" if x < -m.eta else "gap")


def run(m, x, v, periods, samples=256, stats=None):
    """The strobe points n = 1 ... periods from (x, v) at tau = 0. With `stats` (a dict), also the
    largest x and the time with x > 0."""
    two_pi = 2 * mp.pi
    contact = contact_of(m, x)
    strobe = []
    x_max, drive_time = x, mp.mpf(0)
    for n in range(periods):
        base = n * two_pi
        for (s0, s1, k) in ((0, m.duty, m.kmax), (m.duty, 1, m.kmin)):
            t0, t1 = base + s0 * two_pi, base + s1 * two_pi
            tau = t0
            while tau < t1:
                sol = piece(m, k, contact, tau, x, v)
                edges = {"drive": [(1, 0)], "gap": [(-1, 0), (1, -m.eta)], "back": [(-1, -m.eta)]}[contact]
                L = t1 - tau
                hit = None
                prev = [s * (x - e) for s, e in edges]
                xs = [(mp.mpf(0), x, v)]
                for i in range(1, samples + 1):
                    dt = L * i / samples
                    xi, vi = sol(dt)
                    xs.append((dt, xi, vi))
                    cur = [s * (xi - e) for s, e in edges]
                    for j, (hv, pv) in enumerate(zip(cur, prev)):
                        if hv < 0 and pv >= 0:
                            s_, e_ = edges[j]
                            r = mp.findroot(lambda d: s_ * (sol(d)[0] - e_), (L * (i - 1) / samples, dt),
                                            solver="anderson")
                            if hit is None or r < hit[0]:
                                hit = (r, j)
                    if hit:
                        break
                    prev = cur
                end = hit[0] if hit else L
                if stats is not None:
                    # Interior maxima of x: where v falls through zero between samples.
                    for (ta, xa, va), (tb, xb, vb) in zip(xs, xs[1:]):
                        if tb > end:
                            tb, (xb, vb) = end, sol(end)
                        if va > 0 and vb <= 0:
                            r = mp.findroot(lambda d: sol(d)[1], (ta, tb), solver="anderson")
                            x_max = max(x_max, sol(r)[0])
                        x_max = max(x_max, xb)
                        if tb >= end:
                            break
                    if contact == "drive":
                        drive_time += end
                x, v = sol(end)
                if hit is None:
                    tau = t1
                else:
                    tau = tau + end
                    s_, e_ = edges[hit[1]]
                    contact = "gap" if contact != "gap" else ("drive" if e_ == 0 else "back")
        strobe.append((x, v))
    if stats is not None:
        stats["x_max"] = x_max
        stats["contact_fraction"] = drive_time / (periods * two_pi)
    return strobe


def orbit(m, x, v, q):
    """The period-q orbit through the strobe point nearest (x, v), by Newton's method on the
    q-period map (its Jacobian by central differences at the working precision)."""
    for _ in range(8):
        p = run(m, x, v, q)[-1]
        fx, fv = p[0] - x, p[1] - v
        h = mp.mpf(10) ** (-(mp.mp.dps // 2))
        cols = []
        for dx, dv in ((h, 0), (0, h)):
            a = run(m, x + dx, v + dv, q)[-1]
            b = run(m, x - dx, v - dv, q)[-1]
            cols.append(((a[0] - b[0]) / (2 * h) - (1 if dx else 0), (a[1] - b[1]) / (2 * h) - (1 if dv else 0)))
        (j11, j21), (j12, j22) = cols
        det = j11 * j22 - j12 * j21
        sx = (fx * j22 - fv * j12) / det
        sv = (j11 * fv - j21 * fx) / det
        x, v = x - sx, v - sv
        if max(abs(sx), abs(sv)) < mp.mpf(10) ** (-(mp.mp.dps - 5)):
            break
    return run(m, x, v, q)


def fig4(path):
    mp.mp.dps = 40
    m = Model()
    pts = run(m, mp.mpf(-9), mp.mpf(1), 300)
    # The orbit through strobe point 300: its points at n ≡ 300 + 1, + 2, + 3 (mod 3).
    mp.mp.dps = 50
    orb = orbit(m, pts[-1][0], pts[-1][1], 3)
    mp.mp.dps = 40
    with open(path, "w") as f:
        f.write("# scripts/real_arbiter.py fig4: the ideal gear at the paper's parameters, period exactly 2*pi,\n")
        f.write("# from [-9, 1]: 'n x v' for the strobe points n = 1 ... 300, then 'orbit r x v' for the\n")
        f.write("# period-3 orbit they settle on, its point at every n with n mod 3 = r\n")
        for n, (x, v) in enumerate(pts, 1):
            f.write(f"{n} {mp.nstr(x, 30)} {mp.nstr(v, 30)}\n")
        for i, (x, v) in enumerate(orb, 1):
            f.write(f"orbit {(300 + i) % 3} {mp.nstr(x, 30)} {mp.nstr(v, 30)}\n")


def resonant(path):
    mp.mp.dps = 60
    with open(path, "w") as f:
        f.write("# scripts/real_arbiter.py resonant: omega = 1, from [-9, 1], three periods, 60 digits:\n")
        f.write("# 'zeta n x v' for the strobe points, 'zeta x_max X' and 'zeta contact_fraction F' over them\n")
        for zeta in ("1e-6", "1e-8", "1e-12"):
            m = Model(omega=1, zeta=zeta)
            stats = {}
            pts = run(m, mp.mpf(-9), mp.mpf(1), 3, samples=1024, stats=stats)
            for n, (x, v) in enumerate(pts, 1):
                f.write(f"{zeta} {n} {mp.nstr(x, 30)} {mp.nstr(v, 30)}\n")
            f.write(f"{zeta} x_max {mp.nstr(stats['x_max'], 30)}\n")
            f.write(f"{zeta} contact_fraction {mp.nstr(stats['contact_fraction'], 30)}\n")


if __name__ == "__main__":
    {"fig4": fig4, "resonant": resonant}[sys.argv[1]](sys.argv[2])
