//! SVG plots of one comparison (plotters): the top view of the tracks, the
//! displacements, their differences, and the connection force.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use tetherdem::metrics::{delta, displacement};
use tetherdem::run::Sample;

const COLORS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
const NAMES: [&str; 2] = ["a", "b"];

/// A named component of a displacement vector.
type Component = (&'static str, fn(glam::DVec3) -> f64);
const XYZ: [Component; 3] = [("X", |d| d.x), ("Y", |d| d.y), ("Z", |d| d.z)];

fn err(e: impl std::fmt::Display) -> String {
    format!("plot: {e}")
}

/// One curve of a chart.
struct Line {
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    dashed: bool,
    label: String,
    /// Points (x, y, text) marked with a dot and a label.
    marks: Vec<(f64, f64, String)>,
}

impl Line {
    fn new(points: Vec<(f64, f64)>, k: usize, dashed: bool, label: String) -> Line {
        Line {
            points,
            colour: COLORS[k],
            dashed,
            label,
            marks: Vec::new(),
        }
    }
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

/// Draws `lines` on `area` with axes labelled `x_desc` and `y_desc`, a legend, and
/// an optional caption.
fn chart(
    area: &DrawingArea<SVGBackend, Shift>,
    caption: Option<&str>,
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
) -> Result<(), String> {
    let xs = range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
    let ys = range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
    let mut b = ChartBuilder::on(area);
    if let Some(c) = caption {
        b.caption(c, ("sans-serif", 16));
    }
    let mut c = b
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(xs, ys)
        .map_err(err)?;
    c.configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(err)?;
    for l in lines {
        let (col, width) = (l.colour, if l.dashed { 1 } else { 2 });
        let legend = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(width))
        };
        if l.dashed {
            c.draw_series(DashedLineSeries::new(
                l.points.iter().copied(),
                6,
                4,
                col.stroke_width(width),
            ))
            .map_err(err)?
            .label(&l.label)
            .legend(legend);
        } else {
            c.draw_series(LineSeries::new(
                l.points.iter().copied(),
                col.stroke_width(width),
            ))
            .map_err(err)?
            .label(&l.label)
            .legend(legend);
        }
        c.draw_series(
            l.marks
                .iter()
                .map(|m| Circle::new((m.0, m.1), 4, col.filled())),
        )
        .map_err(err)?;
        c.draw_series(
            l.marks
                .iter()
                .map(|m| Text::new(m.2.clone(), (m.0, m.1), ("sans-serif", 11))),
        )
        .map_err(err)?;
    }
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(err)?;
    Ok(())
}

/// A figure of `panels` stacked charts (rows × columns) under a title.
fn figure(
    path: &Path,
    size: (u32, u32),
    title: &str,
    grid: (usize, usize),
    panels: Vec<(String, String, Vec<Line>)>,
) -> Result<(), String> {
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (head, body) = root.split_vertically(30);
    head.titled(title, ("sans-serif", 16)).map_err(err)?;
    for (area, (x_desc, y_desc, lines)) in body.split_evenly(grid).iter().zip(panels) {
        chart(area, None, &x_desc, &y_desc, &lines)?;
    }
    root.present().map_err(err)
}

/// True at the 5 s marks (within half an output interval of 0.05 s).
fn is_mark(t: f64) -> bool {
    let r = t / 5.0;
    (r - r.round()).abs() * 5.0 < 0.024
}

/// Writes the four SVG plots of comparison `id` into `dir`; returns their paths.
pub fn comparison_plots(
    dir: &Path,
    id: u8,
    ocs: (u8, u8),
    untethered: &[Sample],
    tethered: &[Sample],
    first_wall_s: Option<f64>,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let n = untethered.len().min(tethered.len());
    let (u, t) = (&untethered[..n], &tethered[..n]);
    // A run that touched a side or front wall is flagged in every title.
    let wall = first_wall_s.map_or(String::new(), |w| {
        format!(" [a detector touches a wall at {w:.2} s]")
    });
    let title = format!(
        "comparison {id}: OC{} (untethered, dashed) vs OC{} (tethered, solid){wall}",
        ocs.0, ocs.1
    );
    let runs = [(t, false, "tethered"), (u, true, "untethered")];
    let path = |kind: &str| dir.join(format!("comparison{id}_{kind}.svg"));

    // Top view X–Z, a mark every 5 s.
    let mut lines = Vec::new();
    for (k, name) in NAMES.iter().enumerate() {
        for (s, dashed, what) in runs {
            let mut l = Line::new(
                s.iter().map(|p| (p.pos[k].x, p.pos[k].z)).collect(),
                k,
                dashed,
                format!("{name} {what}"),
            );
            l.marks = s
                .iter()
                .filter(|p| is_mark(p.t_s))
                .map(|p| (p.pos[k].x, p.pos[k].z, format!("{:.0} s", p.t_s)))
                .collect();
            lines.push(l);
        }
    }
    let top = path("top_view");
    let root = SVGBackend::new(&top, (800, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    chart(
        &root,
        Some(&format!("{title} — top view")),
        "x (m)",
        "z (m)",
        &lines,
    )?;
    root.present().map_err(err)?;

    // Displacement X, Y, Z and total against time.
    let comps: [Component; 4] = [XYZ[0], XYZ[1], XYZ[2], ("total", |d| d.length())];
    let panels = comps
        .iter()
        .map(|(name, f)| {
            let lines = (0..2)
                .flat_map(|k| {
                    runs.map(|(s, dashed, what)| {
                        Line::new(
                            (0..n)
                                .map(|i| (s[i].t_s, f(displacement(s, k, i))))
                                .collect(),
                            k,
                            dashed,
                            format!("{} {what}", NAMES[k]),
                        )
                    })
                })
                .collect();
            ("t (s)".to_string(), format!("D{name} (m)"), lines)
        })
        .collect();
    figure(
        &path("displacement"),
        (1000, 760),
        &format!("{title} — displacement from start"),
        (2, 2),
        panels,
    )?;

    // ΔX, ΔY, ΔZ against time.
    let panels = XYZ
        .iter()
        .map(|(name, f)| {
            let lines = (0..2)
                .map(|k| {
                    Line::new(
                        (0..n)
                            .map(|i| (t[i].t_s, 1000.0 * f(delta(u, t, k, i))))
                            .collect(),
                        k,
                        false,
                        format!("detector {}", NAMES[k]),
                    )
                })
                .collect();
            ("t (s)".to_string(), format!("Δ{name} (mm)"), lines)
        })
        .collect();
    figure(
        &path("difference"),
        (1000, 820),
        &format!("{title} — tethered minus untethered displacement"),
        (3, 1),
        panels,
    )?;

    // Connection force against time.
    let lines = (0..2)
        .map(|k| {
            Line::new(
                t.iter().map(|s| (s.t_s, s.force_n[k])).collect(),
                k,
                false,
                format!("attachment {}", NAMES[k]),
            )
        })
        .collect();
    figure(
        &path("connection_force"),
        (1000, 420),
        &format!("comparison {id}: OC{} connection force", ocs.1),
        (1, 1),
        vec![("t (s)".into(), "connection force (N)".into(), lines)],
    )?;

    Ok(
        ["top_view", "displacement", "difference", "connection_force"]
            .iter()
            .map(|k| path(k))
            .collect(),
    )
}
