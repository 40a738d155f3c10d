//! Files of native builds: bed CSVs `x,y,z,radius[,vx,vy,vz,wx,wy,wz]` in SI units,
//! and scenario TOML on top of a preset.

use crate::grains::GrainRecord;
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

/// Reads a bed CSV with a header row; columns 5–10 (velocities) are optional.
pub fn read_bed(path: &Path) -> Result<Vec<GrainRecord>, BedFileError> {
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
                "expected the header x,y,z,radius[,vx,vy,vz,wx,wy,wz], found {:?}",
                names.join(",")
            ),
        });
    }
    let mut out = Vec::new();
    for (k, rec) in rdr.records().enumerate() {
        let line = k as u64 + 2;
        let fmt = |message: String| BedFileError::Format {
            path: p.clone(),
            line,
            message,
        };
        let rec = rec.map_err(|e| fmt(e.to_string()))?;
        if rec.len() != 4 && rec.len() != 10 {
            return Err(fmt(format!(
                "expected 4 columns (x,y,z,radius) or 10 (with vx..wz), found {}",
                rec.len()
            )));
        }
        let mut v = [0.0f64; 10];
        for (c, field) in rec.iter().enumerate() {
            v[c] = field
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    fmt(format!(
                        "column {} is not a finite number: {field:?}",
                        c + 1
                    ))
                })?;
        }
        if v[3] <= 0.0 {
            return Err(fmt(format!("radius must be > 0 m, found {}", v[3])));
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
    Ok(out)
}

/// Writes a bed CSV with all ten columns.
pub fn write_bed(path: &Path, grains: &[GrainRecord]) -> Result<(), BedFileError> {
    let p = path.display().to_string();
    let io = |e: std::io::Error| BedFileError::Io {
        path: p.clone(),
        source: e,
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| io(e.into()))?;
    w.write_record(["x", "y", "z", "radius", "vx", "vy", "vz", "wx", "wy", "wz"])
        .map_err(|e| io(e.into()))?;
    for g in grains {
        let row = [
            g.pos.x, g.pos.y, g.pos.z, g.radius, g.vel.x, g.vel.y, g.vel.z, g.omega.x, g.omega.y,
            g.omega.z,
        ];
        w.write_record(row.iter().map(|x| format!("{x:e}")))
            .map_err(|e| io(e.into()))?;
    }
    w.flush().map_err(io)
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
