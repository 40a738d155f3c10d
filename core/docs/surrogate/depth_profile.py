"""How deep and how far the full bed's grains move under a landing (core/docs/surrogate.md).

Reads the ParaView frames of a full-bed run (`tetherdem paper --scale full --oc 1 --seed 1
--duration 1.5 --vtk-every 0.1`, its vtk/ folder: oc1_grains_NNNNN.vtk and
oc1_detectors_NNNNN.vtk) and writes, for every frame:
- the grains' speed against their distance from the nearer detector's surface (bins of
  20 mm): the share faster than 1 mm/s and 1 cm/s, and the 50th, 90th and 99th
  percentiles of the speed;
- the same against the depth below the bed's surface, in the column under the detectors'
  path (|z - z_detector| < 0.1 m, x from the start to the detector's x, ± 0.1 m).

Usage: python3 depth_profile.py VTK_DIR OUT_CSV [OUT_SVG]
Needs only the standard library."""
import glob, math, os, re, sys

vtk_dir, out_csv = sys.argv[1], sys.argv[2]
out_svg = sys.argv[3] if len(sys.argv) > 3 else None
BIN = 0.02
R_DET = 0.1


def read_frame(path):
    """(t, points, vectors) of a legacy ASCII POLYDATA file."""
    with open(path) as f:
        lines = f.read().split('\n')
    t = float(re.search(r't = ([0-9.eE+-]+) s', lines[1]).group(1))
    n = int(lines[4].split()[1])
    pts = [tuple(map(float, lines[5 + i].split())) for i in range(n)]
    k = next(i for i, l in enumerate(lines) if l.startswith('VECTORS'))
    vel = [tuple(map(float, lines[k + 1 + i].split())) for i in range(n)]
    return t, pts, vel


def pct(v, q):
    if not v:
        return float('nan')
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))]


rows = []
frames = sorted(glob.glob(os.path.join(vtk_dir, '*_grains_*.vtk')))
start = None
surface = None
for gpath in frames:
    dpath = gpath.replace('_grains_', '_detectors_')
    t, pos, vel = read_frame(gpath)
    _, det, _ = read_frame(dpath)
    if start is None:
        start = det
        surface = max(p[1] + 0.01 for p in pos)
    speed = [math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2) for v in vel]
    by_dist, by_depth = {}, {}
    for p, s in zip(pos, speed):
        d = min(math.dist(p, c) for c in det) - R_DET
        by_dist.setdefault(int(d // BIN), []).append(s)
        for c, c0 in zip(det, start):
            if abs(p[2] - c[2]) < 0.1 and min(c0[0], c[0]) - 0.1 < p[0] < max(c0[0], c[0]) + 0.1:
                by_depth.setdefault(int((surface - p[1]) // BIN), []).append(s)
                break
    for kind, bins in (('distance', by_dist), ('depth', by_depth)):
        for b in sorted(bins):
            v = bins[b]
            if b < 0 or b * BIN > 0.6:
                continue
            rows.append((t, kind, (b + 0.5) * BIN, len(v),
                         sum(s > 1e-3 for s in v) / len(v), sum(s > 1e-2 for s in v) / len(v),
                         pct(v, 0.5), pct(v, 0.9), pct(v, 0.99)))
    print(f"t = {t:.2f} s: {len(pos)} grains", file=sys.stderr)

with open(out_csv, 'w') as f:
    f.write('t_s,against,bin_centre_m,grains,share_above_1mm_s,share_above_10mm_s,'
            'speed_p50_m_s,speed_p90_m_s,speed_p99_m_s\n')
    for r in rows:
        f.write(','.join(f'{x:.6g}' if isinstance(x, float) else str(x) for x in r) + '\n')

if out_svg:
    # Two panels: the 90th-percentile speed against distance and against depth, one
    # line per frame (later frames darker).
    W, H, M = 900, 380, 60
    times = sorted({r[0] for r in rows})
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           '<rect width="100%" height="100%" fill="white"/>']
    lo, hi = -6.0, 0.0  # log10 speed, m/s
    for k, (kind, title, xl) in enumerate((('distance', 'against distance from the nearer detector', 'distance from the detector surface (m)'),
                                            ('depth', "against depth under the detectors' path", 'depth below the bed surface (m)'))):
        x0 = M + k * (W // 2)
        pw, ph = W // 2 - M - 20, H - 2 * M
        svg.append(f'<text x="{x0 + pw / 2}" y="{M - 25}" text-anchor="middle">90th-percentile grain speed {title}</text>')
        svg.append(f'<rect x="{x0}" y="{M}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
        xmax = 0.6 if kind == 'distance' else 0.3
        for j in range(0, 7):
            xv = xmax * j / 6
            svg.append(f'<text x="{x0 + pw * j / 6}" y="{M + ph + 15}" text-anchor="middle">{xv:.2g}</text>')
        for e in range(int(lo), int(hi) + 1):
            y = M + ph * (hi - e) / (hi - lo)
            svg.append(f'<line x1="{x0}" x2="{x0 + pw}" y1="{y}" y2="{y}" stroke="#ddd"/>')
            svg.append(f'<text x="{x0 - 5}" y="{y + 4}" text-anchor="end">1e{e}</text>')
        svg.append(f'<text x="{x0 + pw / 2}" y="{M + ph + 32}" text-anchor="middle">{xl}</text>')
        svg.append(f'<text x="{x0 - 45}" y="{M + ph / 2}" text-anchor="middle" transform="rotate(-90 {x0 - 45} {M + ph / 2})">speed (m/s)</text>')
        for i, t in enumerate(times):
            pts = [(r[2], r[7]) for r in rows if r[0] == t and r[1] == kind and r[2] <= xmax and r[7] > 0]
            if not pts:
                continue
            shade = int(200 - 200 * i / max(1, len(times) - 1))
            path = ' '.join(f'{x0 + pw * x / xmax:.1f},{M + ph * (hi - max(lo, math.log10(v))) / (hi - lo):.1f}' for x, v in pts)
            svg.append(f'<polyline points="{path}" fill="none" stroke="rgb({shade},{shade},255)" stroke-width="1.5"><title>t = {t:.2f} s</title></polyline>')
    svg.append(f'<text x="{W - 20}" y="{H - 8}" text-anchor="end" fill="#555">one line per 0.1 s frame, 0 to {times[-1]:.1f} s: light (early) to dark (late)</text>')
    svg.append('</svg>')
    open(out_svg, 'w').write('\n'.join(svg))
