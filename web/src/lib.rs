//! Browser bindings of tetherdem: a thin wasm-bindgen wrapper that owns one core
//! [`Run`] of the reduced preset and hands its state to JavaScript.
//!
//! No physics lives here. Parameters cross as plain objects (serde-wasm-bindgen),
//! the grains as one `f32` buffer rebuilt every frame that JavaScript views through
//! a pointer and a length (rebuild the view each frame: memory growth invalidates
//! it), everything else as small copied arrays. Every fallible export returns
//! `Result<_, JsValue>` with a readable message.

use serde::{Deserialize, Serialize};
use tetherdem::run::{Run, Sample, CSV_HEADER};
use tetherdem::{ContactRecord, GrainRecord, OperatingCondition, Scale, Scenario};
use wasm_bindgen::prelude::*;

/// The settings the page controls.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoParams {
    /// Forward speed Vx of both detectors (mm/s), 0 to 400.
    pub vx_mm_s: f64,
    /// Vertical speed Vy (mm/s), −300 to 0 (negative is down).
    pub vy_mm_s: f64,
    /// Whether the tether joins the detectors.
    pub tethered: bool,
}

impl Default for DemoParams {
    /// OC 2: Vx = 300 mm/s, Vy = −100 mm/s, tethered.
    fn default() -> Self {
        DemoParams {
            vx_mm_s: 300.0,
            vy_mm_s: -100.0,
            tethered: true,
        }
    }
}

impl DemoParams {
    /// Checks the ranges of the page's controls.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.vx_mm_s.is_finite() && (0.0..=400.0).contains(&self.vx_mm_s)) {
            return Err(format!(
                "invalid setting: vx_mm_s = {}; allowed: 0 to 400 mm/s",
                self.vx_mm_s
            ));
        }
        if !(self.vy_mm_s.is_finite() && (-300.0..=0.0).contains(&self.vy_mm_s)) {
            return Err(format!(
                "invalid setting: vy_mm_s = {}; allowed: −300 to 0 mm/s",
                self.vy_mm_s
            ));
        }
        Ok(())
    }

    /// The reduced preset with these settings.
    pub fn scenario(&self) -> Scenario {
        let oc = OperatingCondition {
            id: if self.tethered { 2 } else { 1 },
            tethered: self.tethered,
            vx_m_s: self.vx_mm_s / 1000.0,
            vy_m_s: self.vy_mm_s / 1000.0,
        };
        let mut s = Scenario::for_condition(Scale::Reduced, &oc);
        s.name = "demo".into();
        s.duration_s = 1e5;
        s
    }
}

fn js_err(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// Floats per grain in the frame buffer: x, y, z (m), radius (m), speed (m/s).
pub const FRAME_STRIDE: usize = 5;

/// One demo: a bed, the current settings, and the run on them.
#[wasm_bindgen]
pub struct Demo {
    bed: Vec<GrainRecord>,
    contacts: Vec<ContactRecord>,
    params: DemoParams,
    run: Run,
    frame: Vec<f32>,
}

#[wasm_bindgen]
impl Demo {
    /// A demo on `bed` (10 values per grain: x,y,z,radius,vx,vy,vz,wx,wy,wz, SI)
    /// with settings `params` ({vx_mm_s, vy_mm_s, tethered}; undefined for OC 2).
    #[wasm_bindgen(constructor)]
    pub fn new(bed: &[f64], params: JsValue) -> Result<Demo, JsValue> {
        console_error_panic_hook::set_once();
        let bed = GrainRecord::from_flat(bed).map_err(js_err)?;
        let params = if params.is_undefined() || params.is_null() {
            DemoParams::default()
        } else {
            serde_wasm_bindgen::from_value(params).map_err(js_err)?
        };
        params.validate().map_err(js_err)?;
        tetherdem::bed::check_grains(&params.scenario(), &bed).map_err(js_err)?;
        let run = Run::new(&params.scenario(), &bed).map_err(js_err)?;
        Ok(Demo {
            bed,
            contacts: Vec::new(),
            params,
            run,
            frame: Vec::new(),
        })
    }

    /// Replaces the settings and restarts from the same bed. Invalid settings are
    /// refused and the current run goes on.
    pub fn set_params(&mut self, params: JsValue) -> Result<(), JsValue> {
        let p: DemoParams = serde_wasm_bindgen::from_value(params).map_err(js_err)?;
        p.validate().map_err(js_err)?;
        let run = Run::with_contacts(&p.scenario(), &self.bed, &self.contacts).map_err(js_err)?;
        self.params = p;
        self.run = run;
        Ok(())
    }

    /// The current settings.
    pub fn params(&self) -> Result<JsValue, JsValue> {
        serde_wasm_bindgen::to_value(&self.params).map_err(js_err)
    }

    /// Restarts the current settings from t = 0 on the same bed.
    pub fn reset(&mut self) -> Result<(), JsValue> {
        self.run = Run::with_contacts(&self.params.scenario(), &self.bed, &self.contacts)
            .map_err(js_err)?;
        Ok(())
    }

    /// Sets the bed's saved contact histories (5 values per contact: i, j, ξx, ξy, ξz
    /// as in `bed.contacts.csv`, SI; j < 0 is wall −1 − j) and restarts from t = 0, so
    /// the bed starts in its frictional equilibrium and its grains asleep.
    pub fn set_contacts(&mut self, flat: &[f64]) -> Result<(), JsValue> {
        if flat.len() % 5 != 0 {
            return Err(js_err(format!(
                "contacts need 5 values each (i,j,xi_x_m,xi_y_m,xi_z_m), got {}",
                flat.len()
            )));
        }
        let mut contacts = Vec::with_capacity(flat.len() / 5);
        for (row, v) in flat.chunks_exact(5).enumerate() {
            if !v.iter().all(|x| x.is_finite())
                || v[0] < 0.0
                || v[0].fract() != 0.0
                || v[1].fract() != 0.0
            {
                return Err(js_err(format!("contact {row}: bad values {v:?}")));
            }
            contacts.push(ContactRecord {
                i: v[0] as u32,
                j: v[1] as i64,
                xi: tetherdem::DVec3::new(v[2], v[3], v[4]),
            });
        }
        let run =
            Run::with_contacts(&self.params.scenario(), &self.bed, &contacts).map_err(js_err)?;
        self.contacts = contacts;
        self.run = run;
        Ok(())
    }

    /// Share of the grains awake (0–1).
    pub fn awake_fraction(&self) -> f64 {
        self.run.world.awake_fraction()
    }

    /// Steps until `sim_s` more seconds are simulated or `max_steps` steps are taken;
    /// returns the steps taken. A run that blows up stops with its message and keeps
    /// its samples.
    pub fn advance(&mut self, sim_s: f64, max_steps: u32) -> Result<u32, JsValue> {
        let target = self.run.world.time_s + sim_s;
        let mut n = 0;
        while n < max_steps && self.run.world.time_s < target {
            self.run.step().map_err(|e| {
                let msg = e.to_string();
                web_sys::console::error_1(&JsValue::from_str(&msg));
                JsValue::from_str(&msg)
            })?;
            n += 1;
        }
        Ok(n)
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.run.world.time_s
    }

    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.run.world.dt
    }

    /// Number of grains.
    pub fn grain_count(&self) -> usize {
        self.run.world.grains.len()
    }

    /// Groove length along X, width along Z and bed depth (m).
    pub fn groove(&self) -> Vec<f64> {
        let s = &self.run.world.scenario;
        vec![s.groove.length_x_m, s.groove.width_z_m, s.bed.depth_m]
    }

    /// Rebuilds the grain frame buffer ([`FRAME_STRIDE`] floats per grain); returns
    /// its length in floats. Read it at [`Demo::frame_ptr`].
    pub fn update_frame(&mut self) -> usize {
        let g = &self.run.world.grains;
        self.frame.clear();
        for i in 0..g.len() {
            let (p, v) = (g.pos[i], g.vel[i]);
            self.frame.extend_from_slice(&[
                p.x as f32,
                p.y as f32,
                p.z as f32,
                g.radius[i] as f32,
                v.length() as f32,
            ]);
        }
        self.frame.len()
    }

    /// Pointer to the frame buffer in wasm memory.
    pub fn frame_ptr(&self) -> *const f32 {
        self.frame.as_ptr()
    }

    /// Detectors: centre of a, centre of b (m), then the attitudes of a and b as
    /// quaternions (w, x, y, z) and their radii (m): 16 values.
    pub fn detectors(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(16);
        for d in &self.run.world.detectors {
            out.extend_from_slice(&d.position().to_array());
        }
        for d in &self.run.world.detectors {
            let q = d.pose.real;
            out.extend_from_slice(&[q.w, q.x, q.y, q.z]);
        }
        for d in &self.run.world.detectors {
            out.push(d.radius);
        }
        out
    }

    /// Tether node positions, x, y, z per node (m); empty when untethered.
    pub fn tether(&self) -> Vec<f64> {
        self.run.world.tether.as_ref().map_or_else(Vec::new, |t| {
            t.pos.iter().flat_map(|p| p.to_array()).collect()
        })
    }

    /// Number of samples recorded (one per 0.05 s).
    pub fn sample_count(&self) -> usize {
        self.run.samples.len()
    }

    /// Samples from index `from` on, 9 values each: t (s), a x y z, b x y z (m),
    /// connection force on a and b (N).
    pub fn samples_since(&self, from: usize) -> Vec<f64> {
        let s: &[Sample] = self.run.samples.get(from..).unwrap_or(&[]);
        s.iter()
            .flat_map(|s| {
                let [a, b] = s.pos;
                [
                    s.t_s,
                    a.x,
                    a.y,
                    a.z,
                    b.x,
                    b.y,
                    b.z,
                    s.force_n[0],
                    s.force_n[1],
                ]
            })
            .collect()
    }

    /// The run so far as CSV, the columns of `tetherdem paper`'s oc files.
    pub fn csv(&self) -> String {
        self.run.csv()
    }

    /// The CSV header (units in the column names).
    pub fn csv_header() -> String {
        CSV_HEADER.to_string()
    }

    /// FNV-1a hash of the full state, as 16 hex digits.
    pub fn state_hash(&self) -> String {
        format!("{:016x}", self.run.world.state_hash())
    }
}

/// Steps a bed (10 values per grain) `steps` times in a box of side `side` (m) with
/// walls, gravity `gravity` (m/s²) along −Y and step `dt` (s), as `tetherdem bench`
/// does; returns the grain count. The caller times it.
#[wasm_bindgen]
pub fn bench_steps(
    bed: &[f64],
    side: f64,
    steps: u32,
    gravity: f64,
    dt: f64,
) -> Result<usize, JsValue> {
    let grains = GrainRecord::from_flat(bed).map_err(js_err)?;
    let s = Scenario::bench_box(side, gravity, dt);
    let mut w = tetherdem::World::new(&s, &grains).map_err(js_err)?;
    for _ in 0..steps {
        w.step().map_err(js_err)?;
    }
    Ok(w.grains.len())
}

/// The golden determinism hash (see `tetherdem::golden`), as 16 hex digits.
#[wasm_bindgen]
pub fn golden_hash() -> String {
    format!("{:016x}", tetherdem::golden::reduced_oc2_hash())
}
