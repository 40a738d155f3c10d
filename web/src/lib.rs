//! Browser bindings of tetherdem: a thin wasm-bindgen wrapper that owns a core
//! [`Run`] of the reduced preset (two in compare mode: the tethered run and its
//! untethered twin, in lockstep) and hands their state to JavaScript, with the page's
//! contract (buffer layouts, limits, defaults).
//!
//! No physics lives here. Parameters cross as plain objects (serde-wasm-bindgen),
//! the grains as one `f32` buffer rebuilt every frame that JavaScript views through
//! a pointer and a length (rebuild the view each frame: memory growth invalidates
//! it), everything else as small copied arrays. Every fallible export returns
//! `Result<_, JsValue>` with a readable message.

use serde::{Deserialize, Serialize};
use tetherdem::bed_csv::{parse_bed, parse_contacts};
use tetherdem::metrics::Metrics;
use tetherdem::run::{Run, Sample, CSV_HEADER};
use tetherdem::{ContactRecord, GrainRecord, OperatingCondition, Scale, Scenario};
use wasm_bindgen::prelude::*;

/// The range of the page's Vx slider (mm/s).
pub const VX_RANGE_MM_S: [f64; 2] = [0.0, 400.0];
/// The range of the page's Vy slider (mm/s); negative is down.
pub const VY_RANGE_MM_S: [f64; 2] = [-300.0, 0.0];
/// The sliders' step (mm/s).
pub const SLIDER_STEP_MM_S: f64 = 10.0;
/// Simulated time between the marks on the page's tracks (s).
pub const MARK_INTERVAL_S: f64 = 5.0;

/// The settings the page controls.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoParams {
    /// Forward speed Vx of both detectors (mm/s), 0 to 400.
    pub vx_mm_s: f64,
    /// Vertical speed Vy (mm/s), −300 to 0 (negative is down).
    pub vy_mm_s: f64,
    /// Whether the tether joins the detectors (single-run mode).
    pub tethered: bool,
    /// Compare mode (the default): a tethered and an untethered run on the same bed,
    /// in lockstep; `tethered` is then ignored.
    #[serde(default = "compare_by_default")]
    pub compare: bool,
}

fn compare_by_default() -> bool {
    true
}

impl Default for DemoParams {
    /// OC 2: Vx = 300 mm/s, Vy = −100 mm/s, tethered.
    fn default() -> Self {
        DemoParams {
            vx_mm_s: 300.0,
            vy_mm_s: -100.0,
            tethered: true,
            compare: true,
        }
    }
}

impl DemoParams {
    /// Checks the ranges of the page's controls.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v, [lo, hi]) in [
            ("vx_mm_s", self.vx_mm_s, VX_RANGE_MM_S),
            ("vy_mm_s", self.vy_mm_s, VY_RANGE_MM_S),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!(
                    "invalid setting: {name} = {v}; allowed: {lo} to {hi} mm/s"
                ));
            }
        }
        Ok(())
    }

    /// The reduced preset with these settings (in compare mode, the tethered run's).
    pub fn scenario(&self) -> Scenario {
        self.scenario_with(self.tethered || self.compare)
    }

    /// The reduced preset with these speeds, tethered or not.
    pub fn scenario_with(&self, tethered: bool) -> Scenario {
        let oc = OperatingCondition {
            id: if tethered { 2 } else { 1 },
            tethered,
            vx_m_s: self.vx_mm_s / 1000.0,
            vy_m_s: self.vy_mm_s / 1000.0,
        };
        // The preset's duration (20 s) stays: the runs record their last sample there,
        // as `tetherdem paper`'s, and go on when the visitor keeps them running.
        let mut s = Scenario::for_condition(Scale::Reduced, &oc);
        s.name = "demo".into();
        s
    }
}

fn js_err(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// Floats per grain in the frame buffer: x, y, z (m), radius (m), speed (m/s).
pub const FRAME_STRIDE: usize = 5;

/// The values of one sample of [`Demo::samples_since`], in order.
pub const SAMPLE_FIELDS: [&str; 9] = [
    "t_s",
    "a_x_m",
    "a_y_m",
    "a_z_m",
    "b_x_m",
    "b_y_m",
    "b_z_m",
    "force_a_n",
    "force_b_n",
];

/// Where each quantity starts in [`Demo::detectors`]: both centres (m), both
/// attitudes (w, x, y, z) and both radii (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetectorLayout {
    /// Index of detector a's centre x; b's follows 3 values later.
    pub centre: usize,
    /// Index of a's attitude w; b's follows 4 values later.
    pub attitude: usize,
    /// Index of a's radius; b's is next.
    pub radius: usize,
    /// Values in all.
    pub len: usize,
}

/// The layout of [`Demo::detectors`].
pub const DETECTOR_LAYOUT: DetectorLayout = DetectorLayout {
    centre: 0,
    attitude: 6,
    radius: 14,
    len: 16,
};

/// What the page needs to know of the core: buffer layouts, the controls' limits
/// and defaults, and the scenario's fixed numbers. The page reads it rather than
/// copying it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contract {
    /// Floats per grain in the frame buffer.
    pub frame_stride: usize,
    /// Values per sample, and their names (with units).
    pub sample_fields: Vec<String>,
    /// The layout of the detectors' buffer.
    pub detectors: DetectorLayout,
    /// The Vx and Vy sliders' ranges (mm/s) and step (mm/s).
    pub vx_range_mm_s: [f64; 2],
    /// See `vx_range_mm_s`.
    pub vy_range_mm_s: [f64; 2],
    /// See `vx_range_mm_s`.
    pub slider_step_mm_s: f64,
    /// The default settings.
    pub defaults: DemoParams,
    /// Simulated time between track marks (s).
    pub mark_interval_s: f64,
    /// Rods of the tether (its buffer has rods + 1 nodes).
    pub tether_rods: usize,
    /// Time between samples (s).
    pub output_interval_s: f64,
    /// The study's duration (s).
    pub study_duration_s: f64,
}

/// The page's contract (see [`Contract`]).
pub fn page_contract() -> Contract {
    let s = DemoParams::default().scenario();
    Contract {
        frame_stride: FRAME_STRIDE,
        sample_fields: SAMPLE_FIELDS.iter().map(|f| f.to_string()).collect(),
        detectors: DETECTOR_LAYOUT,
        vx_range_mm_s: VX_RANGE_MM_S,
        vy_range_mm_s: VY_RANGE_MM_S,
        slider_step_mm_s: SLIDER_STEP_MM_S,
        defaults: DemoParams::default(),
        mark_interval_s: MARK_INTERVAL_S,
        tether_rods: s.tether.segments,
        output_interval_s: s.output_interval_s,
        study_duration_s: Scenario::preset(Scale::Reduced).duration_s,
    }
}

/// The page's contract as a JS object.
#[wasm_bindgen]
pub fn contract() -> Result<JsValue, JsValue> {
    serde_wasm_bindgen::to_value(&page_contract()).map_err(js_err)
}

/// One demo: a bed, the current settings, and the run on them; in compare mode the
/// untethered twin of the (tethered) run beside it.
#[wasm_bindgen]
pub struct Demo {
    bed: Vec<GrainRecord>,
    contacts: Vec<ContactRecord>,
    params: DemoParams,
    run: Run,
    twin: Option<Run>,
    frame: Vec<f32>,
}

impl Demo {
    /// The run (and its twin in compare mode) of settings `p` on the bed.
    fn start(&self, p: &DemoParams) -> Result<(Run, Option<Run>), JsValue> {
        start_runs(p, &self.bed, &self.contacts)
    }
}

fn start_runs(
    p: &DemoParams,
    bed: &[GrainRecord],
    contacts: &[ContactRecord],
) -> Result<(Run, Option<Run>), JsValue> {
    let run = Run::with_contacts(&p.scenario(), bed, contacts).map_err(js_err)?;
    let twin = if p.compare {
        Some(Run::with_contacts(&p.scenario_with(false), bed, contacts).map_err(js_err)?)
    } else {
        None
    };
    Ok((run, twin))
}

/// The detectors of `run` as [`DETECTOR_LAYOUT`] says.
fn detector_values(run: &Run) -> Vec<f64> {
    let mut out = Vec::with_capacity(DETECTOR_LAYOUT.len);
    for d in &run.world.detectors {
        out.extend_from_slice(&d.position().to_array());
    }
    for d in &run.world.detectors {
        let q = d.pose.real;
        out.extend_from_slice(&[q.w, q.x, q.y, q.z]);
    }
    for d in &run.world.detectors {
        out.push(d.radius);
    }
    out
}

/// The samples of `run` from `from` on, [`SAMPLE_FIELDS`] each.
fn sample_values(run: &Run, from: usize) -> Vec<f64> {
    let s: &[Sample] = run.samples.get(from..).unwrap_or(&[]);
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

#[wasm_bindgen]
impl Demo {
    /// A demo on the bed CSV text `bed_csv` (header `x,y,z,radius[,vx..wz]`, SI)
    /// with its saved contact histories `contacts_csv` (the text of
    /// `bed.contacts.csv`, or empty for none; they start the bed in its frictional
    /// equilibrium) and settings `params` ({vx_mm_s, vy_mm_s, tethered, compare};
    /// undefined for compare mode at OC 2's speeds).
    #[wasm_bindgen(constructor)]
    pub fn new(bed_csv: &str, contacts_csv: &str, params: JsValue) -> Result<Demo, JsValue> {
        console_error_panic_hook::set_once();
        let (bed, _) = parse_bed(bed_csv).map_err(|e| js_err(format!("bed.csv, {e}")))?;
        let contacts = if contacts_csv.trim().is_empty() {
            Vec::new()
        } else {
            parse_contacts(contacts_csv).map_err(|e| js_err(format!("bed.contacts.csv, {e}")))?
        };
        let params = if params.is_undefined() || params.is_null() {
            DemoParams::default()
        } else {
            serde_wasm_bindgen::from_value(params).map_err(js_err)?
        };
        params.validate().map_err(js_err)?;
        tetherdem::bed::check_grains(&params.scenario(), &bed).map_err(js_err)?;
        let (run, twin) = start_runs(&params, &bed, &contacts)?;
        Ok(Demo {
            bed,
            contacts,
            params,
            run,
            twin,
            frame: Vec::new(),
        })
    }

    /// Replaces the settings and restarts from the same bed. Invalid settings are
    /// refused and the current run goes on.
    pub fn set_params(&mut self, params: JsValue) -> Result<(), JsValue> {
        let p: DemoParams = serde_wasm_bindgen::from_value(params).map_err(js_err)?;
        p.validate().map_err(js_err)?;
        let (run, twin) = self.start(&p)?;
        self.params = p;
        self.run = run;
        self.twin = twin;
        Ok(())
    }

    /// The current settings.
    pub fn params(&self) -> Result<JsValue, JsValue> {
        serde_wasm_bindgen::to_value(&self.params).map_err(js_err)
    }

    /// Restarts the current settings from t = 0 on the same bed.
    pub fn reset(&mut self) -> Result<(), JsValue> {
        (self.run, self.twin) = self.start(&self.params)?;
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
        let fail = |e: tetherdem::StepError, which: &str| {
            let msg = format!("{which}{e}");
            web_sys::console::error_1(&JsValue::from_str(&msg));
            JsValue::from_str(&msg)
        };
        while n < max_steps && self.run.world.time_s < target {
            // In compare mode both runs take each step, so they stay in lockstep.
            self.run.step().map_err(|e| fail(e, ""))?;
            if let Some(t) = &mut self.twin {
                t.step().map_err(|e| fail(e, "the untethered run: "))?;
            }
            n += 1;
        }
        Ok(n)
    }

    /// Steps taken.
    pub fn steps(&self) -> f64 {
        self.run.world.steps as f64
    }

    /// Steps of the study's duration (the preset's 20 s), as `tetherdem paper` takes
    /// them: the run stops there unless it is kept running.
    pub fn study_steps(&self) -> f64 {
        self.run.total_steps as f64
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
    /// quaternions (w, x, y, z) and their radii (m), as [`DETECTOR_LAYOUT`] says.
    pub fn detectors(&self) -> Vec<f64> {
        detector_values(&self.run)
    }

    /// The untethered twin's detectors (compare mode; empty otherwise).
    pub fn twin_detectors(&self) -> Vec<f64> {
        self.twin.as_ref().map_or_else(Vec::new, detector_values)
    }

    /// Whether the demo runs in compare mode.
    pub fn compare(&self) -> bool {
        self.twin.is_some()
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

    /// Samples from index `from` on, [`SAMPLE_FIELDS`] each: t (s), a x y z,
    /// b x y z (m), connection force on a and b (N).
    pub fn samples_since(&self, from: usize) -> Vec<f64> {
        sample_values(&self.run, from)
    }

    /// The untethered twin's samples from index `from` on (compare mode; empty
    /// otherwise). Both runs record their samples at the same times.
    pub fn twin_samples_since(&self, from: usize) -> Vec<f64> {
        self.twin
            .as_ref()
            .map_or_else(Vec::new, |t| sample_values(t, from))
    }

    /// The study's metrics of the two runs so far (compare mode; `null` otherwise,
    /// or before two samples): the same [`Metrics`] as `tetherdem paper`'s, with the
    /// untethered twin as the reference.
    pub fn metrics(&self) -> Result<JsValue, JsValue> {
        match self
            .twin
            .as_ref()
            .and_then(|t| Metrics::compare(&t.samples, &self.run.samples))
        {
            Some(m) => serde_wasm_bindgen::to_value(&m).map_err(js_err),
            None => Ok(JsValue::NULL),
        }
    }

    /// The untethered twin's CSV (compare mode; empty otherwise).
    pub fn twin_csv(&self) -> String {
        self.twin.as_ref().map_or_else(String::new, Run::csv)
    }

    /// The untethered twin's state hash (compare mode; empty otherwise).
    pub fn twin_state_hash(&self) -> String {
        self.twin
            .as_ref()
            .map_or_else(String::new, |t| format!("{:016x}", t.world.state_hash()))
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

/// Steps a bed (its CSV text) `steps` times in a box of side `side` (m) with
/// walls, gravity `gravity` (m/s²) along −Y and step `dt` (s), as `tetherdem bench`
/// does; returns the grain count. The caller times it.
#[wasm_bindgen]
pub fn bench_steps(
    bed_csv: &str,
    side: f64,
    steps: u32,
    gravity: f64,
    dt: f64,
) -> Result<usize, JsValue> {
    let (grains, _) = parse_bed(bed_csv).map_err(js_err)?;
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
