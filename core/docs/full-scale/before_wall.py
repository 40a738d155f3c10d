"""The signed findings of core/docs/full-scale.md up to the first wall contact of a
comparison (comparison.json gives them at the run's end): per detector, how much less
far forward the tethered one has travelled in X than its untethered twin at the last
sample before the wall (mm, and % of the untethered travel), and the Z gap between a
and b, tethered against untethered, at that sample (mm).

Usage: python3 before_wall.py DIR, where DIR is a merge of `tetherdem paper`
(its comparison.json and oc{N}.csv). Prints one Markdown row per comparison."""
import csv, json, sys
d = sys.argv[1]
c = json.load(open(f"{d}/comparison.json"))
def rows(oc):
    return [{k: float(v) for k, v in x.items()} for x in csv.DictReader(open(f"{d}/oc{oc}.csv"))]
print("| comparison | first wall (s) | tethered a travels less (mm, %) | tethered b travels less (mm, %) | Z gap a–b tethered / untethered (mm) | peak force before the wall (N) |")
print("|---|---|---|---|---|---|")
for x in c["comparisons"]:
    u, t = x["ocs"]
    ru, rt = rows(u), rows(t)
    wall = (x.get("first_wall_contact_s") or [None])[0]
    end = wall if wall is not None else ru[-1]["t_s"]
    k = max(i for i, r in enumerate(ru) if r["t_s"] <= end + 1e-9)
    k = min(k, len(rt) - 1)
    cells = []
    for det in "ab":
        du = ru[k][f"{det}_x_m"] - ru[0][f"{det}_x_m"]
        dt = rt[k][f"{det}_x_m"] - rt[0][f"{det}_x_m"]
        less = (du - dt) * 1e3
        cells.append(f"{less:+.1f} mm ({100 * less / (du * 1e3):+.1f} %)" if abs(du) > 0 else f"{less:+.1f} mm")
    gap = lambda r: abs(r[k]["b_z_m"] - r[k]["a_z_m"]) * 1e3
    wall_text = f"{wall:.2f}" if wall is not None else "none (20 s)"
    print(f"| {x['id']} | {wall_text} | {cells[0]} | {cells[1]} | {gap(rt):.0f} / {gap(ru):.0f} | {x['peak_connection_force_n_before_wall']:.2f} |")
