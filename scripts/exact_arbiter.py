#!/usr/bin/env python3
"""A 40-digit arbiter for the ideal gear: the same piecewise-linear closed forms as the exact
method, written the textbook way (particular solution plus homogeneous modes) in mpmath, where
cancellation cannot hurt. Crossings are bracketed on a fine sample of each piece and solved to
full precision. Prints the final state and the last strobe points as JSON; --strobe-out FILE
also writes every strobe point n = 1 ... periods to 25 digits (the oracle of
crates/model/tests/arbiter.rs, crates/model/tests/data/arbiter-fig4-300.txt).

    python3 scripts/exact_arbiter.py --x0 -9 --v0 1 --periods 300
"""
import argparse, json
import mpmath as mp

mp.mp.dps = 40

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--x0", type=float, required=True)
    ap.add_argument("--v0", type=float, required=True)
    ap.add_argument("--periods", type=int, required=True)
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--strobe-out", help="also write every strobe point (n x v, 25 digits) to this file")
    args = ap.parse_args()
    omega, zeta, b0, b1, eta = mp.mpf("1.5"), mp.mpf("0.08"), mp.mpf(1), mp.mpf(4), mp.mpf(10)
    duty, kmax, kmin = mp.mpf("0.6"), mp.mpf(1), mp.mpf("0.5")
    c = 2 * zeta / omega
    w2 = omega ** 2
    two_pi = 2 * mp.pi
    # The time grid as f64 sees it (strobe and switch times are f64 values in gearbif).
    def f64(x):
        return mp.mpf(float(x))
    # The f64 model computes the start of the high phase as j*P and its end as start + d*P.
    switches = []
    P = 2 * 3.141592653589793
    for j in range(args.periods + 1):
        start = j * P
        switches.append((f64(start), kmax))
        switches.append((f64(start + 0.6 * P), kmin))
    x, v = mp.mpf(args.x0), mp.mpf(args.v0)
    tau = mp.mpf(0)
    contact = "drive" if x > 0 else ("back" if x < -eta else "gap")
    strobe = []
    digits = []
    events = 0
    k = kmax
    for idx in range(len(switches) - 1):
        t0, k = switches[idx]
        t1 = switches[idx + 1][0]
        if t1 > f64(args.periods * P):
            t1 = f64(args.periods * P)
        tau = t0
        while tau < t1:
            a = k / w2 if contact != "gap" else mp.mpf(0)
            f0 = b0 / w2 - (k / w2 * eta if contact == "back" else 0)
            f1 = b1 / w2
            sol = piece(a, c, f0, f1, tau, x, v)
            edges = {"drive": [(1, 0)], "gap": [(-1, 0), (1, -eta)], "back": [(-1, -eta)]}[contact]
            L = t1 - tau
            hit = None
            n = args.samples
            prev = [s * (x - e) for s, e in edges]
            for i in range(1, n + 1):
                dt = L * i / n
                xi, _ = sol(dt)
                cur = [s * (xi - e) for s, e in edges]
                for j, (hv, pv) in enumerate(zip(cur, prev)):
                    if hv < 0 and pv >= 0:
                        s_, e_ = edges[j]
                        r = mp.findroot(lambda d: s_ * (sol(d)[0] - e_), (L * (i - 1) / n, dt), solver="anderson")
                        if hit is None or r < hit[0]:
                            hit = (r, j)
                if hit:
                    break
                prev = cur
            if hit is None:
                x, v = sol(L)
                tau = t1
            else:
                r, j = hit
                x, v = sol(r)
                tau = tau + r
                events += 1
                s_, e_ = edges[j]
                if contact == "drive":
                    contact = "gap"
                elif contact == "back":
                    contact = "gap"
                else:
                    contact = "drive" if e_ == 0 else "back"
        if t1 == f64(args.periods * P) or idx % 2 == 1:
            strobe.append([float(x), float(v)])
            digits.append([mp.nstr(x, 25), mp.nstr(v, 25)])
        if t1 == f64(args.periods * P):
            break
    out = {"final": {"x": mp.nstr(x, 25), "v": mp.nstr(v, 25)}, "events": events, "strobe_tail": strobe[-8:]}
    if args.strobe_out:
        with open(args.strobe_out, "w") as f:
            f.write(f"# scripts/exact_arbiter.py --x0 {args.x0} --v0 {args.v0} --periods {args.periods}: n x v\n")
            for n, (xs, vs) in enumerate(digits, 1):
                f.write(f"{n} {xs} {vs}\n")
    print(json.dumps(out))

def piece(a, c, f0, f1, tau0, x0, v0):
    den = (a - 1) ** 2 + c ** 2
    al, be = f1 * (a - 1) / den, f1 * c / den
    xh = lambda t: al * mp.cos(t) + be * mp.sin(t)
    vh = lambda t: -al * mp.sin(t) + be * mp.cos(t)
    if a > 0:
        xp = f0 / a
        disc = mp.sqrt(mp.mpc(c * c / 4 - a))
        r1, r2 = -c / 2 + disc, -c / 2 - disc
        u0 = x0 - xp - xh(tau0)
        du0 = v0 - vh(tau0)
        C1 = (du0 - r2 * u0) / (r1 - r2)
        C2 = u0 - C1
        def sol(t):
            e1, e2 = mp.exp(r1 * t), mp.exp(r2 * t)
            return (xp + xh(tau0 + t) + mp.re(C1 * e1 + C2 * e2), vh(tau0 + t) + mp.re(r1 * C1 * e1 + r2 * C2 * e2))
    else:
        D2 = -(v0 - vh(tau0) - f0 / c) / c
        D1 = x0 - xh(tau0) - D2
        def sol(t):
            e = mp.exp(-c * t)
            return (xh(tau0 + t) + f0 * t / c + D1 + D2 * e, vh(tau0 + t) + f0 / c - c * D2 * e)
    return sol

if __name__ == "__main__":
    main()
