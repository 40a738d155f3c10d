//! Files of native builds: bed CSVs `x,y,z,radius[,vx,vy,vz,wx,wy,wz]` in SI units,
//! and scenario TOML on top of a preset.

use crate::grains::{ContactRecord, GrainRecord};
use crate::params::{Scale, Scenario};
use glam::DVec3;
use std::path::Path;
use thiserror::Error;

/// A bed file that cannot be read or written.
#[derive(Debug, Error)]
pub enum BedFileError {
    /// The file cannot be opened or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The content is not a bed.
    #[error("{path}, line {line}: {message}")]
    Format {
        /// The file.
        path: String,
        /// 1-based line number.
        line: u64,
        /// What is wrong.
        message: String,
    },
}

/// The columns of a bed CSV, in order (m, m, m, m, m/s × 3, rad/s × 3, and an
/// optional `fixed`, 0 or 1).
const COLUMNS: [&str; 11] = [
    "x", "y", "z", "radius", "vx", "vy", "vz", "wx", "wy", "wz", "fixed",
];

/// Reads a bed CSV with a header row; columns 5–10 (velocities) are optional. Errors
/// name the line and, for a bad value, the column. Whether the grains fit the
/// scenario (inside the groove, no deep overlaps, speeds in range) is checked by
/// [`crate::bed::check_grains`].
pub fn read_bed(path: &Path) -> Result<Vec<GrainRecord>, BedFileError> {
    read_bed_with_fixed(path).map(|(grains, _)| grains)
}

/// Reads a bed CSV as [`read_bed`] does, and also its optional 11th column `fixed`
/// (0 or 1): returns the grains and the rows of the fixed ones (see
/// [`crate::World::fix_grains`]).
pub fn read_bed_with_fixed(path: &Path) -> Result<(Vec<GrainRecord>, Vec<u32>), BedFileError> {
    let p = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| BedFileError::Io {
        path: p.clone(),
        source: e,
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(file);
    // A file without the header would silently lose its first grain: require it.
    let header = rdr.headers().map_err(|e| BedFileError::Format {
        path: p.clone(),
        line: 1,
        message: e.to_string(),
    })?;
    let names: Vec<&str> = header.iter().map(str::trim).collect();
    if names.len() < 4 || names[..4] != ["x", "y", "z", "radius"] {
        return Err(BedFileError::Format {
            path: p,
            line: 1,
            message: format!(
                "expected the header x,y,z,radius[,vx,vy,vz,wx,wy,wz[,fixed]], found {:?}",
                names.join(",")
            ),
        });
    }
    let mut out = Vec::new();
    let mut fixed = Vec::new();
    for (k, rec) in rdr.records().enumerate() {
        let line = k as u64 + 2;
        let fmt = |message: String| BedFileError::Format {
            path: p.clone(),
            line,
            message,
        };
        let rec = rec.map_err(|e| fmt(e.to_string()))?;
        if rec.len() != 4 && rec.len() != 10 && rec.len() != 11 {
            return Err(fmt(format!(
                "expected 4 columns (x,y,z,radius), 10 (with vx..wz) or 11 (with fixed), found {}",
                rec.len()
            )));
        }
        let mut v = [0.0f64; 11];
        for (c, field) in rec.iter().enumerate() {
            v[c] = field
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    fmt(format!(
                        "column {} (`{}`) is not a finite number: {field:?}",
                        c + 1,
                        COLUMNS[c]
                    ))
                })?;
        }
        if v[3] <= 0.0 {
            return Err(fmt(format!(
                "column 4 (`radius`) must be > 0 m, found {}",
                v[3]
            )));
        }
        if v[10] != 0.0 && v[10] != 1.0 {
            return Err(fmt(format!(
                "column 11 (`fixed`) must be 0 or 1, found {}",
                v[10]
            )));
        }
        if v[10] == 1.0 {
            fixed.push(out.len() as u32);
        }
        out.push(GrainRecord {
            pos: DVec3::new(v[0], v[1], v[2]),
            radius: v[3],
            vel: DVec3::new(v[4], v[5], v[6]),
            omega: DVec3::new(v[7], v[8], v[9]),
        });
    }
    if out.is_empty() {
        return Err(BedFileError::Format {
            path: p,
            line: 1,
            message: "no grains".into(),
        });
    }
    Ok((out, fixed))
}

/// Writes a CSV with `header` and `rows` to a temporary file beside `path`, then
/// renames it into place, so a crash half-way never leaves a partial file (the data
/// are synced to disk before the rename).
fn write_csv_atomically<R, I>(path: &Path, header: &[&str], rows: R) -> Result<(), BedFileError>
where
    R: IntoIterator<Item = I>,
    I: IntoIterator<Item = String>,
{
    let p = path.display().to_string();
    let io = |e: std::io::Error| BedFileError::Io {
        path: p.clone(),
        source: e,
    };
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    let mut w = csv::Writer::from_path(&tmp).map_err(|e| io(e.into()))?;
    w.write_record(header).map_err(|e| io(e.into()))?;
    for row in rows {
        w.write_record(row).map_err(|e| io(e.into()))?;
    }
    let f = w.into_inner().map_err(|e| io(e.into_error()))?;
    f.sync_all().map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Writes a bed CSV with all ten columns, to a temporary file renamed into place (a
/// crash half-way leaves no partial bed).
pub fn write_bed(path: &Path, grains: &[GrainRecord]) -> Result<(), BedFileError> {
    write_bed_with_fixed(path, grains, &[])
}

/// Writes a bed CSV as [`write_bed`] does; when `fixed` (rows of fixed grains) is
/// not empty, with the 11th column `fixed`.
pub fn write_bed_with_fixed(
    path: &Path,
    grains: &[GrainRecord],
    fixed: &[u32],
) -> Result<(), BedFileError> {
    let columns = if fixed.is_empty() { 10 } else { 11 };
    let mut is_fixed = vec![false; grains.len()];
    for &i in fixed {
        if let Some(f) = is_fixed.get_mut(i as usize) {
            *f = true;
        }
    }
    let rows = grains.iter().enumerate().map(|(i, g)| {
        let mut row: Vec<String> = [
            g.pos.x, g.pos.y, g.pos.z, g.radius, g.vel.x, g.vel.y, g.vel.z, g.omega.x, g.omega.y,
            g.omega.z,
        ]
        .iter()
        .map(|x| format!("{x:e}"))
        .collect();
        if columns == 11 {
            row.push(if is_fixed[i] { "1" } else { "0" }.to_string());
        }
        row
    });
    write_csv_atomically(path, &COLUMNS[..columns], rows)
}

/// The contact-history file saved beside bed `path`: `NAME.csv` → `NAME.contacts.csv`.
pub fn contacts_path(path: &Path) -> std::path::PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!("{stem}.contacts.csv"))
}

/// Writes the contact histories of a bed (`i,j,xi_x_m,xi_y_m,xi_z_m`; j < 0 is wall
/// −1 − j), to a temporary file renamed into place.
pub fn write_contacts(path: &Path, contacts: &[ContactRecord]) -> Result<(), BedFileError> {
    let header = ["i", "j", "xi_x_m", "xi_y_m", "xi_z_m"];
    let rows = contacts.iter().map(|c| {
        [
            c.i.to_string(),
            c.j.to_string(),
            format!("{:e}", c.xi.x),
            format!("{:e}", c.xi.y),
            format!("{:e}", c.xi.z),
        ]
    });
    write_csv_atomically(path, &header, rows)
}

/// Reads the contact histories beside bed `bed_path`, if that file exists.
pub fn read_contacts(bed_path: &Path) -> Result<Option<Vec<ContactRecord>>, BedFileError> {
    let path = contacts_path(bed_path);
    if !path.exists() {
        return Ok(None);
    }
    let p = path.display().to_string();
    let mut r = csv::Reader::from_path(&path).map_err(|e| BedFileError::Io {
        path: p.clone(),
        source: e.into(),
    })?;
    let mut out = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let line = k as u64 + 2;
        let bad = |m: String| BedFileError::Format {
            path: p.clone(),
            line,
            message: m,
        };
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        if rec.len() != 5 {
            return Err(bad(format!(
                "expected 5 columns (i,j,xi_x_m,xi_y_m,xi_z_m), found {}",
                rec.len()
            )));
        }
        let i: u32 = rec[0]
            .trim()
            .parse()
            .map_err(|_| bad(format!("column i: not a grain index: {}", &rec[0])))?;
        let j: i64 = rec[1]
            .trim()
            .parse()
            .map_err(|_| bad(format!("column j: not an index: {}", &rec[1])))?;
        let mut xi = [0.0; 3];
        for (c, name) in ["xi_x_m", "xi_y_m", "xi_z_m"].iter().enumerate() {
            xi[c] = rec[2 + c]
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "column {name}: not a finite number: {}",
                        &rec[2 + c]
                    ))
                })?;
        }
        out.push(ContactRecord {
            i,
            j,
            xi: DVec3::from_array(xi),
        });
    }
    Ok(Some(out))
}

/// Parses a scenario: the optional top-level key `preset` ("reduced", the default,
/// or "full") picks the base, and every key given replaces the preset's value.
/// Unknown keys are errors.
pub fn scenario_from_toml(text: &str) -> Result<Scenario, String> {
    let mut user: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    let scale = match user.remove("preset") {
        None => Scale::Reduced,
        Some(toml::Value::String(s)) if s == "reduced" => Scale::Reduced,
        Some(toml::Value::String(s)) if s == "full" => Scale::Full,
        Some(v) => {
            return Err(format!(
                "invalid scenario: `preset` = {v}; allowed: \"reduced\" or \"full\""
            ))
        }
    };
    let mut base = toml::Table::try_from(Scenario::preset(scale)).map_err(|e| e.to_string())?;
    merge(&mut base, user);
    base.try_into().map_err(|e: toml::de::Error| e.to_string())
}

fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
