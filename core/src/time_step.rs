//! Choice and checks of the time step: a fraction of the Rayleigh step, refused when
//! it exceeds the Rayleigh limit or resolves a binary Hertz contact at the scenario's
//! largest speed in fewer than the required number of steps.

use crate::material::PairConstants;
use crate::params::InvalidField;

/// One pair type to check: its constants, effective radius (m) and mass (kg).
#[derive(Clone, Copy, Debug)]
pub struct PairCheck<'a> {
    /// Name used in the error message, e.g. "grain–grain".
    pub name: &'a str,
    /// The pair's contact constants.
    pub constants: PairConstants,
    /// Effective radius R* (m).
    pub r_eff: f64,
    /// Effective mass m* (kg).
    pub m_eff: f64,
}

/// The chosen step and what it was checked against.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepChoice {
    /// The time step (s).
    pub dt: f64,
    /// The Rayleigh step of the smallest grain (s).
    pub rayleigh: f64,
    /// The shortest binary contact at the largest speed among the checked pairs (s).
    pub shortest_contact: f64,
}

/// Chooses `dt` (explicit, or `fraction` × `rayleigh`) and checks it.
pub fn choose(
    dt_explicit: Option<f64>,
    fraction: f64,
    rayleigh: f64,
    max_speed: f64,
    min_steps: f64,
    pairs: &[PairCheck],
) -> Result<StepChoice, InvalidField> {
    let (dt, field) = match dt_explicit {
        Some(dt) => (dt, "time_step.dt_s"),
        None => (fraction * rayleigh, "time_step.rayleigh_fraction"),
    };
    let shown = |x: f64| match dt_explicit {
        Some(_) => format!("{x:.4e} s"),
        None => format!("{fraction} (dt = {x:.4e} s)"),
    };
    if dt > rayleigh {
        return Err(InvalidField {
            field: field.into(),
            value: shown(dt),
            allowed: format!("dt ≤ the Rayleigh step {rayleigh:.4e} s"),
        });
    }
    let mut shortest = f64::INFINITY;
    for p in pairs {
        let tc = p
            .constants
            .hertz_contact_duration(p.r_eff, p.m_eff, max_speed);
        shortest = shortest.min(tc);
        if tc < min_steps * dt {
            return Err(InvalidField {
                field: field.into(),
                value: shown(dt),
                allowed: format!(
                    "dt ≤ {:.4e} s: a {} contact at {max_speed} m/s lasts {tc:.4e} s and must span ≥ {min_steps} steps",
                    tc / min_steps,
                    p.name
                ),
            });
        }
    }
    Ok(StepChoice {
        dt,
        rayleigh,
        shortest_contact: shortest,
    })
}
