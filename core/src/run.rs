//! One run of a scenario with detectors: steps the world and records a [`Sample`]
//! every output interval (the rows of `oc{N}.csv`).

use crate::events::Events;
use crate::grains::{ContactRecord, GrainRecord};
use crate::params::{InvalidField, Scenario};
use crate::world::{StepError, World};
use glam::DVec3;

/// The state of the detectors and the tether at one output time.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// Centres of detectors a and b (m).
    pub pos: [DVec3; 2],
    /// Velocities of a and b (m/s).
    pub vel: [DVec3; 2],
    /// Attitudes of a and b as quaternions (w, x, y, z).
    pub attitude: [[f64; 4]; 2],
    /// Magnitude of the tether's connection force on a and b (N); 0 untethered.
    pub force_n: [f64; 2],
    /// Largest connection-force magnitude at either end over every step since the
    /// previous sample (N), so that a jerk between output times is not missed.
    pub peak_force_n: f64,
    /// Grain–rod contacts.
    pub tether_contacts: usize,
    /// Tether length along its nodes (m); 0 untethered.
    pub tether_length_m: f64,
    /// Kinetic energy of grains, detectors and tether (J).
    pub kinetic_energy_j: f64,
}

/// Column names of [`Sample::csv_row`], with units.
pub const CSV_HEADER: &str = "t_s,a_x_m,a_y_m,a_z_m,b_x_m,b_y_m,b_z_m,force_a_n,force_b_n,\
a_vx_m_s,a_vy_m_s,a_vz_m_s,b_vx_m_s,b_vy_m_s,b_vz_m_s,\
a_qw,a_qx,a_qy,a_qz,b_qw,b_qx,b_qy,b_qz,tether_contacts,tether_length_m,kinetic_energy_j,\
peak_force_n";

impl Sample {
    /// The sample of world `w` now.
    pub fn of(w: &World) -> Sample {
        let mut s = Sample {
            t_s: w.time_s,
            pos: [DVec3::ZERO; 2],
            vel: [DVec3::ZERO; 2],
            attitude: [[1.0, 0.0, 0.0, 0.0]; 2],
            force_n: [0.0; 2],
            peak_force_n: 0.0,
            tether_contacts: 0,
            tether_length_m: 0.0,
            kinetic_energy_j: w.kinetic_energy(),
        };
        for (k, d) in w.detectors.iter().take(2).enumerate() {
            s.pos[k] = d.position();
            s.vel[k] = d.velocity();
            let q = d.pose.real;
            s.attitude[k] = [q.w, q.x, q.y, q.z];
        }
        if let Some(t) = &w.tether {
            s.force_n = [
                t.connection_force[0].length(),
                t.connection_force[1].length(),
            ];
            s.peak_force_n = s.force_n[0].max(s.force_n[1]);
            s.tether_contacts = t.touching;
            s.tether_length_m = t.length();
        }
        s
    }

    /// One CSV row in the order of [`CSV_HEADER`].
    pub fn csv_row(&self) -> String {
        let [a, b] = self.pos;
        let [va, vb] = self.vel;
        let [qa, qb] = self.attitude;
        format!(
            "{:.6},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{},{:.9},{:.6e},{:.6e}",
            self.t_s, a.x, a.y, a.z, b.x, b.y, b.z, self.force_n[0], self.force_n[1],
            va.x, va.y, va.z, vb.x, vb.y, vb.z,
            qa[0], qa[1], qa[2], qa[3], qb[0], qb[1], qb[2], qb[3],
            self.tether_contacts, self.tether_length_m, self.kinetic_energy_j,
            self.peak_force_n
        )
    }
}

/// Number of columns of [`CSV_HEADER`].
const CSV_COLUMNS: usize = 27;

impl Sample {
    /// Reads the samples of a time series written by [`Run::csv`] (its header is
    /// checked). The values are those of the text, rounded as written. Errors name
    /// the line and the column.
    pub fn parse_csv(text: &str) -> Result<Vec<Sample>, String> {
        let mut lines = text.lines();
        match lines.next() {
            Some(h) if h.trim_end() == CSV_HEADER => {}
            Some(h) => {
                return Err(format!(
                    "line 1: header `{}` is not that of a tetherdem time series (`{CSV_HEADER}`)",
                    h.chars().take(120).collect::<String>()
                ))
            }
            None => return Err("empty file: no header".into()),
        }
        let names: Vec<&str> = CSV_HEADER.split(',').collect();
        let mut out = Vec::new();
        for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != CSV_COLUMNS {
                return Err(format!(
                    "line {}: {} values, expected {CSV_COLUMNS}",
                    k + 2,
                    cells.len()
                ));
            }
            let mut v = [0.0; CSV_COLUMNS];
            for (c, cell) in cells.iter().enumerate() {
                v[c] = cell.trim().parse::<f64>().map_err(|_| {
                    format!(
                        "line {}, column {}: `{cell}` is not a number",
                        k + 2,
                        names[c]
                    )
                })?;
            }
            let d = |i: usize| DVec3::new(v[i], v[i + 1], v[i + 2]);
            out.push(Sample {
                t_s: v[0],
                pos: [d(1), d(4)],
                force_n: [v[7], v[8]],
                vel: [d(9), d(12)],
                attitude: [[v[15], v[16], v[17], v[18]], [v[19], v[20], v[21], v[22]]],
                tether_contacts: v[23] as usize,
                tether_length_m: v[24],
                kinetic_energy_j: v[25],
                peak_force_n: v[26],
            });
        }
        Ok(out)
    }
}

/// A scenario being run, with its recorded samples.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Run {
    /// The world.
    pub world: World,
    /// One sample per output interval, the first at t = 0.
    pub samples: Vec<Sample>,
    /// Steps between samples.
    pub every: u64,
    /// Steps of the whole duration.
    pub total_steps: u64,
    /// Share of the grains awake (0–1) at each sample.
    pub awake_share: Vec<f64>,
    /// The detectors' impacts on the bed and wall contacts so far.
    pub events: Events,
    /// Square of the largest connection force (N²) over the steps since the last sample.
    peak_sq_since_sample: f64,
}

impl Run {
    /// Builds the world of `scenario` on the bed `grains`.
    pub fn new(scenario: &Scenario, grains: &[GrainRecord]) -> Result<Run, InvalidField> {
        Run::with_contacts(scenario, grains, &[])
    }

    /// Builds the world of `scenario` on the bed `grains` with its saved contact
    /// histories `contacts` (see [`World::restore_contacts`]).
    pub fn with_contacts(
        scenario: &Scenario,
        grains: &[GrainRecord],
        contacts: &[ContactRecord],
    ) -> Result<Run, InvalidField> {
        let mut world = World::new(scenario, grains)?;
        world.restore_contacts(contacts).map_err(|e| InvalidField {
            field: "bed contacts".into(),
            value: e,
            allowed: "the contact histories saved with this bed".into(),
        })?;
        let every = ((scenario.output_interval_s / world.dt).round() as u64).max(1);
        let total_steps = (scenario.duration_s / world.dt).round() as u64;
        let samples = vec![Sample::of(&world)];
        Ok(Run {
            events: Events::new(&world),
            awake_share: vec![world.awake_fraction()],
            world,
            samples,
            every,
            total_steps,
            peak_sq_since_sample: 0.0,
        })
    }

    /// True once the scenario's duration is simulated.
    pub fn finished(&self) -> bool {
        self.world.steps >= self.total_steps
    }

    /// One step, recording a sample at each output interval. On error the samples
    /// up to the last good output are kept.
    pub fn step(&mut self) -> Result<(), StepError> {
        self.world.step()?;
        self.events.record(&self.world);
        if let Some(t) = &self.world.tether {
            let [fa, fb] = t.connection_force;
            self.peak_sq_since_sample = self
                .peak_sq_since_sample
                .max(fa.length_squared())
                .max(fb.length_squared());
        }
        if self.world.steps % self.every == 0 || self.world.steps == self.total_steps {
            let mut sample = Sample::of(&self.world);
            sample.peak_force_n = self.peak_sq_since_sample.sqrt();
            self.peak_sq_since_sample = 0.0;
            self.samples.push(sample);
            self.awake_share.push(self.world.awake_fraction());
        }
        Ok(())
    }

    /// Steps until the duration is simulated or `max_steps` steps were taken.
    pub fn advance(&mut self, max_steps: u64) -> Result<(), StepError> {
        for _ in 0..max_steps {
            if self.finished() {
                break;
            }
            self.step()?;
        }
        Ok(())
    }

    /// Minimum, median and maximum of the awake share over the samples (0–1).
    pub fn awake_summary(&self) -> [f64; 3] {
        let mut a = self.awake_share.clone();
        a.sort_by(f64::total_cmp);
        match a.len() {
            0 => [1.0; 3],
            n => [a[0], a[n / 2], a[n - 1]],
        }
    }

    /// The samples as CSV text with the header.
    pub fn csv(&self) -> String {
        let mut out = String::with_capacity(64 + self.samples.len() * 256);
        out.push_str(CSV_HEADER);
        out.push('\n');
        for s in &self.samples {
            out.push_str(&s.csv_row());
            out.push('\n');
        }
        out
    }
}
