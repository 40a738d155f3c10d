//! SVG plots of one comparison (plotters): the top view of the tracks, the
//! displacements, their differences, and the connection force.

use plotters::prelude::*;
use std::path::{Path, PathBuf};
use tetherdem::metrics::{delta, displacement};
use tetherdem::run::Sample;

const COLORS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
const NAMES: [&str; 2] = ["a", "b"];

/// A named component of a displacement vector.
type Component = (&'static str, fn(glam::DVec3) -> f64);

fn err(e: impl std::fmt::Display) -> String {
    format!("plot: {e}")
}

fn range(vals: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad)..(hi + pad)
}

/// Writes the four SVG plots of comparison `id` into `dir`; returns their paths.
pub fn comparison_plots(
    dir: &Path,
    id: u8,
    ocs: (u8, u8),
    untethered: &[Sample],
    tethered: &[Sample],
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let n = untethered.len().min(tethered.len());
    let (u, t) = (&untethered[..n], &tethered[..n]);
    let title = format!(
        "comparison {id}: OC{} (untethered, dashed) vs OC{} (tethered, solid)",
        ocs.0, ocs.1
    );
    let mut out = Vec::new();

    // Top view X–Z with a mark every 5 s.
    let p = dir.join(format!("comparison{id}_top_view.svg"));
    {
        let root = SVGBackend::new(&p, (800, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let xs = range(u.iter().chain(t).flat_map(|s| [s.pos[0].x, s.pos[1].x]));
        let zs = range(u.iter().chain(t).flat_map(|s| [s.pos[0].z, s.pos[1].z]));
        let mut c = ChartBuilder::on(&root)
            .caption(format!("{title} — top view"), ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(xs, zs)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("x (m)")
            .y_desc("z (m)")
            .draw()
            .map_err(err)?;
        for k in 0..2 {
            let col = COLORS[k];
            c.draw_series(LineSeries::new(
                t.iter().map(|s| (s.pos[k].x, s.pos[k].z)),
                col.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("{} tethered", NAMES[k]))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
            c.draw_series(DashedLineSeries::new(
                u.iter().map(|s| (s.pos[k].x, s.pos[k].z)),
                6,
                4,
                col.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("{} untethered", NAMES[k]))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(1)));
            for series in [t, u] {
                let marks = series
                    .iter()
                    .filter(|s| is_mark(s.t_s))
                    .map(|s| Circle::new((s.pos[k].x, s.pos[k].z), 4, col.filled()));
                c.draw_series(marks).map_err(err)?;
                let labels = series
                    .iter()
                    .filter(|s| is_mark(s.t_s) && s.t_s > 0.0)
                    .map(|s| {
                        Text::new(
                            format!("{:.0} s", s.t_s),
                            (s.pos[k].x, s.pos[k].z),
                            ("sans-serif", 11),
                        )
                    });
                c.draw_series(labels).map_err(err)?;
            }
        }
        c.configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    out.push(p);

    // Displacement X, Y, Z and total against time.
    let p = dir.join(format!("comparison{id}_displacement.svg"));
    {
        let root = SVGBackend::new(&p, (1000, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (head, body) = root.split_vertically(30);
        head.titled(
            &format!("{title} — displacement from start"),
            ("sans-serif", 16),
        )
        .map_err(err)?;
        let panels = body.split_evenly((2, 2));
        let comps: [Component; 4] = [
            ("X", |d| d.x),
            ("Y", |d| d.y),
            ("Z", |d| d.z),
            ("total", |d| d.length()),
        ];
        for (panel, (name, f)) in panels.iter().zip(comps) {
            let ys = range((0..n).flat_map(|i| {
                (0..2).flat_map(move |k| [f(displacement(u, k, i)), f(displacement(t, k, i))])
            }));
            let ts = range(u.iter().map(|s| s.t_s));
            let mut c = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(56)
                .build_cartesian_2d(ts, ys)
                .map_err(err)?;
            c.configure_mesh()
                .x_desc("t (s)")
                .y_desc(format!("D{name} (m)"))
                .draw()
                .map_err(err)?;
            for k in 0..2 {
                let col = COLORS[k];
                c.draw_series(LineSeries::new(
                    (0..n).map(|i| (t[i].t_s, f(displacement(t, k, i)))),
                    col.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("{} tethered", NAMES[k]))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                });
                c.draw_series(DashedLineSeries::new(
                    (0..n).map(|i| (u[i].t_s, f(displacement(u, k, i)))),
                    6,
                    4,
                    col.stroke_width(1),
                ))
                .map_err(err)?
                .label(format!("{} untethered", NAMES[k]))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(1))
                });
            }
            c.configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    out.push(p);

    // ΔX, ΔY, ΔZ against time.
    let p = dir.join(format!("comparison{id}_difference.svg"));
    {
        let root = SVGBackend::new(&p, (1000, 820)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (head, body) = root.split_vertically(30);
        head.titled(
            &format!("{title} — tethered minus untethered displacement"),
            ("sans-serif", 16),
        )
        .map_err(err)?;
        let panels = body.split_evenly((3, 1));
        let comps: [Component; 3] = [("X", |d| d.x), ("Y", |d| d.y), ("Z", |d| d.z)];
        for (panel, (name, f)) in panels.iter().zip(comps) {
            let ys = range((0..n).flat_map(|i| (0..2).map(move |k| 1000.0 * f(delta(u, t, k, i)))));
            let ts = range(u.iter().map(|s| s.t_s));
            let mut c = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(56)
                .build_cartesian_2d(ts, ys)
                .map_err(err)?;
            c.configure_mesh()
                .x_desc("t (s)")
                .y_desc(format!("Δ{name} (mm)"))
                .draw()
                .map_err(err)?;
            for k in 0..2 {
                let col = COLORS[k];
                c.draw_series(LineSeries::new(
                    (0..n).map(|i| (t[i].t_s, 1000.0 * f(delta(u, t, k, i)))),
                    col.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("detector {}", NAMES[k]))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                });
            }
            c.configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    out.push(p);

    // Connection force against time.
    let p = dir.join(format!("comparison{id}_connection_force.svg"));
    {
        let root = SVGBackend::new(&p, (1000, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let ys = range(t.iter().flat_map(|s| [0.0, s.force_n[0], s.force_n[1]]));
        let ts = range(t.iter().map(|s| s.t_s));
        let mut c = ChartBuilder::on(&root)
            .caption(
                format!("comparison {id}: OC{} connection force", ocs.1),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(ts, ys)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("t (s)")
            .y_desc("connection force (N)")
            .draw()
            .map_err(err)?;
        for k in 0..2 {
            let col = COLORS[k];
            c.draw_series(LineSeries::new(
                t.iter().map(|s| (s.t_s, s.force_n[k])),
                col.stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("attachment {}", NAMES[k]))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        }
        c.configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    out.push(p);
    Ok(out)
}

/// True at the 5 s marks (within half an output interval of 0.05 s).
fn is_mark(t: f64) -> bool {
    let r = t / 5.0;
    (r - r.round()).abs() * 5.0 < 0.024
}
