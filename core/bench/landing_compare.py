"""Compares each detector's first impact in tetherdem's and LAMMPS's trajectories
(see landing.sh) and prints duration, rebound and speed kept side by side.

Usage: python3 landing_compare.py TETHERDEM.csv LAMMPS.csv BED.csv RADIUS_M GRAVITY_M_S2 TOL [PERTURBED.csv ...]

Both files have t_s, {a,b}_{x,y,z}_m and {a,b}_v{x,y,z}_m_s, one row per step.
- On a bed of fixed grains only, contact is geometric: the gap between the detector
  and its nearest grain, with the crossings interpolated between rows.
- On a loose bed, a detector touches the bed in a step whose velocity change is not
  gravity's alone (|dv/dt - g| > 3e-3 m/s^2, well above the CSV's rounding); touches
  less than 0.02 s apart are one impact (as tetherdem's events.csv).
The first impact: its duration (s), the outgoing vertical velocity (m/s), the
restitution e = -vy_out/vy_in and the horizontal speed kept |vh_out|/|vh_in|.
Exits 1 when duration, rebound velocity or speed kept differ by more than TOL
(relative), or, when PERTURBED runs are given (tetherdem again with its step changed
by a part in 10^4), by more than twice tetherdem's own spread against them,
whichever is larger: a landing on a frictional bed is chaotic, and a difference
below what a 1e-4 change of the step makes is not a difference of the models.
"""
import csv, math, sys

THRESHOLD = 3e-3
MIN_FLIGHT_S = 0.02


def load(path):
    with open(path) as f:
        r = csv.DictReader(f)
        return [{k: float(v) for k, v in row.items()} for row in r]


def first_impact_loose(rows, k, g):
    t = [r["t_s"] for r in rows]
    v = [[r[f"{k}_v{c}_m_s"] for c in "xyz"] for r in rows]
    touch = []
    for i in range(len(rows) - 1):
        h = t[i + 1] - t[i]
        a = [(v[i + 1][c] - v[i][c]) / h - (g if c == 1 else 0.0) for c in range(3)]
        touch.append(math.sqrt(sum(x * x for x in a)) > THRESHOLD)
    start = next((i for i, x in enumerate(touch) if x), None)
    if start is None:
        return None
    end = start
    i = start
    while i < len(touch):
        if touch[i]:
            end = i
        elif t[i] - t[end + 1] >= MIN_FLIGHT_S:
            break
        i += 1
    else:
        return None  # still touching (or not yet flown 0.02 s) at the end
    return t[start], t[end + 1], v[start], v[end + 1]


def first_impact_fixed(rows, k, grains, radius):
    t = [r["t_s"] for r in rows]
    p = [[r[f"{k}_{c}_m"] for c in "xyz"] for r in rows]
    v = [[r[f"{k}_v{c}_m_s"] for c in "xyz"] for r in rows]

    def gap(i):
        return min(math.dist(p[i], q[:3]) - radius - q[3] for q in grains)

    gaps = [gap(i) for i in range(len(rows))]
    s = next((i for i in range(1, len(rows)) if gaps[i] < 0 <= gaps[i - 1]), None)
    if s is None:
        return None
    e = next((i for i in range(s + 1, len(rows)) if gaps[i] >= 0 > gaps[i - 1]), None)
    if e is None:
        return None

    def cross(i):  # time the gap crosses 0 between rows i-1 and i
        f = gaps[i - 1] / (gaps[i - 1] - gaps[i])
        return t[i - 1] + f * (t[i] - t[i - 1])

    return cross(s), cross(e), v[s - 1], v[e]


def summary(imp):
    t0, t1, vin, vout = imp
    hin, hout = math.hypot(vin[0], vin[2]), math.hypot(vout[0], vout[2])
    return {
        "duration_s": t1 - t0,
        "vy_out_m_s": vout[1],
        "restitution": -vout[1] / vin[1],
        "speed_kept": hout / hin if hin > 0 else float("nan"),
    }


def main():
    td, lm, bed, radius, g, tol = sys.argv[1:7]
    perturbed = sys.argv[7:]
    radius, g, tol = float(radius), float(g), float(tol)
    with open(bed) as f:
        grains = [[float(x) for x in r] for r in list(csv.reader(f))[1:] if r]
    all_fixed = all(len(q) > 10 and q[10] != 0 for q in grains)
    rows = {"tetherdem": load(td), "LAMMPS": load(lm)}
    for k, path in enumerate(perturbed):
        rows[f"perturbed {k}"] = load(path)
    worst = 0.0
    failed = []
    for k in "ab":
        res = {}
        for name, r in rows.items():
            imp = (first_impact_fixed(r, k, [q[:4] for q in grains], radius) if all_fixed
                   else first_impact_loose(r, k, g))
            if imp is None:
                sys.exit(f"detector {k}: no complete first impact in the {name} run; run longer")
            res[name] = summary(imp)
        spread_head = f" {'own spread':>10} {'allowed':>9}" if perturbed else ""
        print(f"detector {k}: {'':12} {'tetherdem':>14} {'LAMMPS':>14} {'rel. diff':>10}{spread_head}")
        for q in ["duration_s", "vy_out_m_s", "restitution", "speed_kept"]:
            a, b = res["tetherdem"][q], res["LAMMPS"][q]
            rel = abs(a - b) / abs(b) if b != 0 else (0.0 if a == 0 else math.inf)
            spread = max((abs(res[n][q] - a) / abs(a) for n in res if n.startswith("perturbed")),
                         default=0.0)
            allowed = max(tol, 2 * spread)
            checked = q != "restitution"  # e is vy_out / vy_in: the rebound, again
            if checked and not (rel <= allowed):  # NaN fails too
                failed.append(f"{k} {q}")
            if checked:
                worst = max(worst, rel) if rel == rel else math.inf
            extra = f" {spread:10.2e} {allowed:9.2e}" if perturbed else ""
            print(f"  {q:12} {a:14.7g} {b:14.7g} {rel:10.2e}{extra}")
    print(f"largest relative difference {worst:.2e} (tolerance {tol:g})")
    if failed:
        print("differ beyond the tolerance: " + ", ".join(failed))
        sys.exit(1)


if __name__ == "__main__":
    main()
