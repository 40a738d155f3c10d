//! Browser bindings of tetherdem: a thin wasm-bindgen wrapper that owns a core
//! [`Run`] of a live preset (calibrated or reduced, [`PAGE_PRESETS`]) and hands its
//! state to JavaScript, with the page's
//! contract (buffer layouts, limits, defaults) and the study's metrics of two runs.
//!
//! The page's compare mode runs two [`Demo`]s, the tethered run and its untethered
//! twin, in two workers that it keeps in lockstep (same step counts), so that the
//! two runs use both cores; [`compare_metrics`] compares their samples as
//! `tetherdem paper` does. The study replay reads a recording of native runs
//! (`tetherdem paper --record`) through [`StudyReplay`], in the same layouts.
//!
//! No physics lives here. Parameters cross as plain objects (serde-wasm-bindgen),
//! the grains as one `f32` buffer rebuilt every frame that JavaScript views through
//! a pointer and a length (rebuild the view each frame: memory growth invalidates
//! it), everything else as small copied arrays. Every fallible export returns
//! `Result<_, JsValue>` with a readable message.

use serde::{Deserialize, Serialize};
use tetherdem::bed::bed_csv::{parse_bed, parse_contacts};
use tetherdem::params::TetherGeometry;
use tetherdem::study::comparison::PairComparison;
use tetherdem::study::marks::{marks, Mark, TAUT_FORCE_N};
use tetherdem::study::metrics::METRIC_INFO;
use tetherdem::study::replay::{Player, Replay};
use tetherdem::study::run::{csv_header, sample_field, Run, Sample, SampleField};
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

/// The settings of one run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoParams {
    /// Forward speed Vx of both detectors (mm/s), 0 to 400.
    pub vx_mm_s: f64,
    /// Vertical speed Vy (mm/s), −300 to 0 (negative is down).
    pub vy_mm_s: f64,
    /// Whether the tether joins the detectors.
    pub tethered: bool,
    /// Whether resting grains sleep (the preset's `[sleep] enabled`; default on).
    #[serde(default = "sleep_by_default")]
    pub sleep: bool,
    /// The live preset: `"calibrated"` (the default) or `"reduced"`; each has its own
    /// bed (see [`PAGE_PRESETS`]).
    #[serde(default = "preset_by_default")]
    pub preset: Scale,
    /// Where the tether attaches and how it starts (default: the study's, at the
    /// equators, straight; see [`TetherGeometry`]).
    #[serde(default)]
    pub tether_geometry: TetherGeometry,
}

fn sleep_by_default() -> bool {
    true
}

fn preset_by_default() -> Scale {
    Scale::Calibrated
}

/// One live preset the page offers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PresetInfo {
    /// Its name, as in `DemoParams::preset`, the `preset=` page address and the page.
    pub name: String,
    /// Its pre-settled bed (seed 1) under the page, and the bed's contact histories.
    pub bed_file: String,
    /// See `bed_file`.
    pub contacts_file: String,
    /// Its grain diameter (m).
    pub grain_diameter_m: f64,
    /// How its landing compares with the full bed's, in one line.
    pub fidelity: String,
    /// What it changes from the study's model, in one line.
    pub changes: String,
}

/// The live presets, the default first: (preset, bed file, fidelity, changes).
pub const PAGE_PRESETS: [(Scale, &str, &str, &str); 2] = [
    (
        Scale::Calibrated,
        "bed-calibrated.csv",
        "the closest to the study's full bed of 20 mm grains that the page can run live, \
         but its detectors still rebound higher (first-impact restitution 0.6 against the \
         full bed's 0.2, highest hop about 0.2 m against 0.04 m)",
        "a smaller groove and a shallower bed of coarser grains, to run live, and \
         grain–detector friction 0.4 instead of 1.2, to land closer to the full bed",
    ),
    (
        Scale::Reduced,
        "bed.csv",
        "the demo's first bed: its detectors rebound much higher than on the study's full \
         bed of 20 mm grains (first-impact restitution 1.2 against 0.2, highest hop about \
         0.3 m against 0.04 m)",
        "a smaller groove and a shallower bed of coarser grains, to run live",
    ),
];

/// The page's presets (see [`PAGE_PRESETS`]).
pub fn page_presets() -> Vec<PresetInfo> {
    PAGE_PRESETS
        .iter()
        .map(|&(scale, bed, fidelity, changes)| PresetInfo {
            name: scale.name().into(),
            bed_file: bed.into(),
            contacts_file: bed.replace(".csv", ".contacts.csv"),
            grain_diameter_m: Scenario::preset(scale).grains.diameter_m,
            fidelity: fidelity.into(),
            changes: changes.into(),
        })
        .collect()
}

impl Default for DemoParams {
    /// OC 2: Vx = 300 mm/s, Vy = −100 mm/s, tethered, sleeping on, the calibrated preset.
    fn default() -> Self {
        DemoParams {
            vx_mm_s: 300.0,
            vy_mm_s: -100.0,
            tethered: true,
            sleep: true,
            preset: preset_by_default(),
            tether_geometry: TetherGeometry::default(),
        }
    }
}

/// The page's default settings: one run's, and whether it compares the tethered
/// run with its untethered twin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PageDefaults {
    /// Forward speed Vx (mm/s).
    pub vx_mm_s: f64,
    /// Vertical speed Vy (mm/s).
    pub vy_mm_s: f64,
    /// Whether the single run is tethered.
    pub tethered: bool,
    /// Compare mode: the tethered run and the untethered twin side by side.
    pub compare: bool,
    /// The live preset's name.
    pub preset: String,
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
        if !PAGE_PRESETS.iter().any(|p| p.0 == self.preset) {
            return Err(format!(
                "invalid setting: preset = \"{}\"; allowed: {}",
                self.preset.name(),
                PAGE_PRESETS
                    .map(|p| format!("\"{}\"", p.0.name()))
                    .join(" or ")
            ));
        }
        Ok(())
    }

    /// The preset with these settings.
    pub fn scenario(&self) -> Scenario {
        let oc = OperatingCondition {
            id: if self.tethered { 2 } else { 1 },
            tethered: self.tethered,
            vx_m_s: self.vx_mm_s / 1000.0,
            vy_m_s: self.vy_mm_s / 1000.0,
        };
        // The preset's duration (20 s) stays: the runs record their last sample there,
        // as `tetherdem paper`'s, and go on when the visitor keeps them running.
        let mut s = Scenario::for_condition(self.preset, &oc);
        self.tether_geometry.apply(&mut s.tether);
        s.name = "demo".into();
        s.sleep.enabled = self.sleep;
        s
    }
}

fn js_err(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// Floats per grain in the frame buffer: x, y, z (m), radius (m), speed (m/s).
pub const FRAME_STRIDE: usize = 5;

/// The fields of one sample of [`Demo::samples_since`], in order, by their names in
/// the core's declaration ([`tetherdem::study::run::SAMPLE_FIELDS`]): the page reads them by
/// name from the contract.
pub const PAGE_FIELDS: [&str; 12] = [
    "t_s",
    "a_x_m",
    "a_y_m",
    "a_z_m",
    "b_x_m",
    "b_y_m",
    "b_z_m",
    "force_a_n",
    "force_b_n",
    "peak_force_n",
    "soil_tether_force_n",
    "tether_contacts",
];

/// The core's declaration of each of [`PAGE_FIELDS`].
fn page_fields() -> [&'static SampleField; 12] {
    // Every name is the core's (a test holds them together).
    PAGE_FIELDS.map(|n| sample_field(n).unwrap_or(&tetherdem::study::run::SAMPLE_FIELDS[0]))
}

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
    /// The unit of each of `sample_fields`.
    pub sample_units: Vec<String>,
    /// The layout of the detectors' buffer.
    pub detectors: DetectorLayout,
    /// The Vx and Vy sliders' ranges (mm/s) and step (mm/s).
    pub vx_range_mm_s: [f64; 2],
    /// See `vx_range_mm_s`.
    pub vy_range_mm_s: [f64; 2],
    /// See `vx_range_mm_s`.
    pub slider_step_mm_s: f64,
    /// The default settings.
    pub defaults: PageDefaults,
    /// Simulated time between track marks (s).
    pub mark_interval_s: f64,
    /// Rods of the tether (its buffer has rods + 1 nodes).
    pub tether_rods: usize,
    /// Time between samples (s).
    pub output_interval_s: f64,
    /// The study's duration (s).
    pub study_duration_s: f64,
    /// The default preset's grain diameter (m): a ratio over an untethered
    /// displacement shorter than this is not meaningful.
    pub grain_diameter_m: f64,
    /// The live presets, the default first.
    pub presets: Vec<PresetInfo>,
    /// The metrics of a comparison: key, label, unit, whether a ratio, meaning.
    pub metric_info: Vec<MetricHelp>,
    /// A connection force above this marks the tether jerking taut (N).
    pub taut_force_n: f64,
    /// The tether geometries the page offers, the study's first: (name, label).
    pub tether_geometries: Vec<(String, String)>,
}

/// One metric's description (see [`tetherdem::study::metrics::MetricInfo`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricHelp {
    /// Its field in the metrics.
    pub key: String,
    /// Its label.
    pub label: String,
    /// Its label where space is short.
    pub short: String,
    /// Its unit ("" for a plain ratio).
    pub unit: String,
    /// Whether it is a ratio over an untethered displacement.
    pub ratio: bool,
    /// What it measures, in one line.
    pub meaning: String,
}

/// The page's contract (see [`Contract`]).
pub fn page_contract() -> Contract {
    let d = DemoParams::default();
    let s = d.scenario();
    Contract {
        frame_stride: FRAME_STRIDE,
        sample_fields: page_fields().iter().map(|f| f.name.to_string()).collect(),
        sample_units: page_fields().iter().map(|f| f.unit.to_string()).collect(),
        detectors: DETECTOR_LAYOUT,
        vx_range_mm_s: VX_RANGE_MM_S,
        vy_range_mm_s: VY_RANGE_MM_S,
        slider_step_mm_s: SLIDER_STEP_MM_S,
        defaults: PageDefaults {
            vx_mm_s: d.vx_mm_s,
            vy_mm_s: d.vy_mm_s,
            tethered: d.tethered,
            compare: true,
            preset: d.preset.name().into(),
        },
        presets: page_presets(),
        tether_geometries: TetherGeometry::ALL
            .iter()
            .map(|g| (g.name().to_string(), g.label().to_string()))
            .collect(),
        mark_interval_s: MARK_INTERVAL_S,
        tether_rods: s.tether.segments,
        output_interval_s: s.output_interval_s,
        study_duration_s: s.duration_s,
        grain_diameter_m: s.grains.diameter_m,
        metric_info: METRIC_INFO
            .iter()
            .map(|m| MetricHelp {
                key: m.key.into(),
                label: m.label.into(),
                short: m.short.into(),
                unit: m.unit.into(),
                ratio: m.ratio,
                meaning: m.meaning.into(),
            })
            .collect(),
        taut_force_n: TAUT_FORCE_N,
    }
}

/// The page's contract as a JS object.
#[wasm_bindgen]
pub fn contract() -> Result<JsValue, JsValue> {
    serde_wasm_bindgen::to_value(&page_contract()).map_err(js_err)
}

/// One demo: a bed, the current settings, and the run on them.
#[wasm_bindgen]
pub struct Demo {
    bed: Vec<GrainRecord>,
    contacts: Vec<ContactRecord>,
    params: DemoParams,
    run: Run,
    frame: Vec<f32>,
}

impl Demo {
    /// The run of settings `p` on the bed.
    fn start(&self, p: &DemoParams) -> Result<Run, JsValue> {
        start_run(p, &self.bed, &self.contacts)
    }
}

/// Refuses a bed whose grains are not the preset's size (the wrong preset's bed file):
/// every radius within the preset's spread of half its diameter.
fn check_preset_bed(p: &DemoParams, bed: &[GrainRecord]) -> Result<(), JsValue> {
    let s = p.scenario();
    let r = 0.5 * s.grains.diameter_m;
    let (lo, hi) = (
        r * (1.0 - s.grains.diameter_spread) * (1.0 - 1e-9),
        r * (1.0 + s.grains.diameter_spread) * (1.0 + 1e-9),
    );
    match bed.iter().position(|g| !(lo..=hi).contains(&g.radius)) {
        None => Ok(()),
        Some(i) => Err(js_err(format!(
            "bed.csv, line {}: a grain of radius {} m; the {} preset's grains have radius {lo:.6}–{hi:.6} m (is this the {} preset's bed?)",
            i + 2,
            bed[i].radius,
            p.preset.name(),
            p.preset.name()
        ))),
    }
}

/// The run of settings `p` on `bed` with its contact histories `contacts`.
fn start_run(
    p: &DemoParams,
    bed: &[GrainRecord],
    contacts: &[ContactRecord],
) -> Result<Run, JsValue> {
    Run::with_contacts(&p.scenario(), bed, contacts).map_err(js_err)
}

/// The detectors of `run` as [`DETECTOR_LAYOUT`] says.
fn detector_values(run: &Run) -> Vec<f64> {
    tetherdem::study::replay::detector_values(&run.world)
}

/// The samples of `run` from `from` on, [`PAGE_FIELDS`] each.
fn sample_values(run: &Run, from: usize) -> Vec<f64> {
    page_values(run.samples.get(from..).unwrap_or(&[]))
}

/// Samples as [`PAGE_FIELDS`] each.
fn page_values(s: &[Sample]) -> Vec<f64> {
    let fields = page_fields();
    s.iter().flat_map(|s| fields.map(|f| (f.get)(s))).collect()
}

#[wasm_bindgen]
impl Demo {
    /// A demo on the bed CSV text `bed_csv` (header `x,y,z,radius[,vx..wz]`, SI)
    /// with its saved contact histories `contacts_csv` (the text of
    /// `bed.contacts.csv`, or empty for none; they start the bed in its frictional
    /// equilibrium) and settings `params` ({vx_mm_s, vy_mm_s, tethered[, sleep]};
    /// undefined for OC 2: tethered at 300 and −100 mm/s).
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
        check_preset_bed(&params, &bed)?;
        tetherdem::bed::check_grains(&params.scenario(), &bed).map_err(js_err)?;
        let run = start_run(&params, &bed, &contacts)?;
        Ok(Demo {
            bed,
            contacts,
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
        if p.preset != self.params.preset {
            return Err(js_err(format!(
                "invalid setting: preset = \"{}\"; this demo's bed is the {} preset's (start a new demo on that preset's bed)",
                p.preset.name(),
                self.params.preset.name()
            )));
        }
        self.run = self.start(&p)?;
        self.params = p;
        Ok(())
    }

    /// The current settings.
    pub fn params(&self) -> Result<JsValue, JsValue> {
        serde_wasm_bindgen::to_value(&self.params).map_err(js_err)
    }

    /// Restarts the current settings from t = 0 on the same bed.
    pub fn reset(&mut self) -> Result<(), JsValue> {
        self.run = self.start(&self.params)?;
        Ok(())
    }

    /// Share of the grains awake (0–1).
    pub fn awake_fraction(&self) -> f64 {
        self.run.world.awake_fraction()
    }

    /// Takes `steps` steps; returns them. A run that blows up stops with its message
    /// and keeps its samples ([`Demo::steps`] says how far it got).
    pub fn advance(&mut self, steps: u32) -> Result<u32, JsValue> {
        for _ in 0..steps {
            if let Err(e) = self.run.step() {
                let msg = e.to_string();
                web_sys::console::error_1(&JsValue::from_str(&msg));
                return Err(JsValue::from_str(&msg));
            }
        }
        Ok(steps)
    }

    /// Steps taken.
    pub fn steps(&self) -> f64 {
        self.run.world.steps() as f64
    }

    /// Steps of the study's duration (the preset's 20 s), as `tetherdem paper` takes
    /// them: the run stops there unless it is kept running.
    pub fn study_steps(&self) -> f64 {
        self.run.total_steps as f64
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.run.world.time_s()
    }

    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.run.world.dt()
    }

    /// Number of grains.
    pub fn grain_count(&self) -> usize {
        self.run.world.grains().len()
    }

    /// The preset's mean grain diameter (m).
    pub fn grain_diameter_m(&self) -> f64 {
        self.run.world.scenario().grains.diameter_m
    }

    /// The preset's name (`"calibrated"` or `"reduced"`).
    pub fn preset(&self) -> String {
        self.params.preset.name().into()
    }

    /// Groove length along X, width along Z and bed depth (m).
    pub fn groove(&self) -> Vec<f64> {
        let s = &self.run.world.scenario();
        vec![s.groove.length_x_m, s.groove.width_z_m, s.bed.depth_m]
    }

    /// Rebuilds the grain frame buffer ([`FRAME_STRIDE`] floats per grain); returns
    /// its length in floats. Read it at [`Demo::frame_ptr`].
    pub fn update_frame(&mut self) -> usize {
        let g = &self.run.world.grains();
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

    /// Tether node positions, x, y, z per node (m); empty when untethered.
    pub fn tether(&self) -> Vec<f64> {
        self.run.world.tether().map_or_else(Vec::new, |t| {
            t.pos.iter().flat_map(|p| p.to_array()).collect()
        })
    }

    /// Grains touching each rod of the tether at the end of the last step (0 for a
    /// rod off the soil); empty when untethered.
    pub fn tether_touching(&self) -> Vec<u16> {
        self.run
            .world
            .tether()
            .map_or_else(Vec::new, |t| t.rod_touching.clone())
    }

    /// Number of samples recorded (one per 0.05 s).
    pub fn sample_count(&self) -> usize {
        self.run.samples.len()
    }

    /// Samples from index `from` on, [`PAGE_FIELDS`] each: t (s), a x y z,
    /// b x y z (m), connection force on a and b (N), the largest connection
    /// force at either end since the previous sample (N), the soil's force on the
    /// tether (N) and its grain–rod contacts.
    pub fn samples_since(&self, from: usize) -> Vec<f64> {
        sample_values(&self.run, from)
    }

    /// The run's marked moments so far, in time order (see [`tetherdem::study::marks`]):
    /// `[{kind, detector, t_s, pos_m, wall, value}]`, `kind` one of "touchdown",
    /// "hop_top", "wall", "taut", "peak_force", "tether_soil".
    pub fn marks(&self) -> Result<JsValue, JsValue> {
        serde_wasm_bindgen::to_value(&marks(&self.run.events, &self.run.samples)).map_err(js_err)
    }

    /// The run so far as CSV, the columns of `tetherdem paper`'s oc files.
    pub fn csv(&self) -> String {
        self.run.csv()
    }

    /// The CSV header (units in the column names).
    pub fn csv_header() -> String {
        csv_header()
    }

    /// FNV-1a hash of the full state, as 16 hex digits.
    pub fn state_hash(&self) -> String {
        format!("{:016x}", self.run.world.state_hash())
    }
}

/// The samples of a [`Demo::samples_since`] buffer, back as core samples (the
/// fields that the metrics read).
fn samples_from(values: &[f64]) -> Result<Vec<Sample>, JsValue> {
    let fields = page_fields();
    let n = fields.len();
    if values.len() % n != 0 {
        return Err(js_err(format!(
            "a samples buffer holds {n} values per sample; got {}",
            values.len()
        )));
    }
    Ok(values
        .chunks_exact(n)
        .map(|v| {
            let mut s = Sample::default();
            for (f, &x) in fields.iter().zip(v) {
                (f.set)(&mut s, x);
            }
            s
        })
        .collect())
}

/// The study's comparison of a tethered run against its untethered twin, from their
/// [`Demo::samples_since`]`(0)` buffers (sampled at the same times; the shorter one
/// bounds the comparison), whose first side-wall contact (either run's, see
/// [`Demo::marks`]) was at `first_wall_s` (s; undefined for none): the same
/// [`PairComparison`] as `tetherdem paper`'s (the metrics over the whole run and up
/// to the wall, with the findings that say which ratios are meaningful), or `null`
/// before two samples each.
#[wasm_bindgen]
pub fn compare_metrics(
    untethered: &[f64],
    tethered: &[f64],
    first_wall_s: Option<f64>,
    grain_diameter_m: Option<f64>,
) -> Result<JsValue, JsValue> {
    let grain =
        grain_diameter_m.unwrap_or_else(|| DemoParams::default().scenario().grains.diameter_m);
    let (u, t) = (samples_from(untethered)?, samples_from(tethered)?);
    match PairComparison::of(&u, &t, first_wall_s, grain) {
        Some(c) => serde_wasm_bindgen::to_value(&c).map_err(js_err),
        None => Ok(JsValue::NULL),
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
    Ok(w.grains().len())
}

/// The golden determinism hash (see `tetherdem::study::golden`), as 16 hex digits.
#[wasm_bindgen]
pub fn golden_hash() -> String {
    format!("{:016x}", tetherdem::study::golden::reduced_oc2_hash())
}

/// How much later than a frame a sample may be stamped and still belong to it (s):
/// the CSV gives times to 1 µs.
const SAMPLE_TIME_TOLERANCE_S: f64 = 1e-6;

/// A recording of a comparison's runs (`tetherdem paper --record`) for the page's
/// study replay: the core's [`Player`] over the file's bytes, handing out each frame
/// in the layouts of [`Demo`] (grains [`FRAME_STRIDE`] floats each, detectors as
/// [`DETECTOR_LAYOUT`], samples as [`PAGE_FIELDS`]).
#[wasm_bindgen]
pub struct StudyReplay {
    player: Player,
    samples: Vec<Vec<Sample>>,
    frame: Vec<f32>,
}

#[wasm_bindgen]
impl StudyReplay {
    /// The replay in `bytes` (a `replay_c{K}.bin`); refused, saying why, when it is
    /// not one or of another version.
    #[wasm_bindgen(constructor)]
    pub fn new(bytes: &[u8]) -> Result<StudyReplay, JsValue> {
        let replay = Replay::from_bytes(bytes).map_err(js_err)?;
        let samples = replay
            .runs
            .iter()
            .map(|r| Sample::parse_csv(&r.samples_csv))
            .collect::<Result<_, _>>()
            .map_err(js_err)?;
        Ok(StudyReplay {
            player: Player::new(replay),
            samples,
            frame: Vec::new(),
        })
    }

    /// What it is: the comparison, seed, grains and build that recorded it.
    pub fn label(&self) -> String {
        self.player.replay.label.clone()
    }

    /// Grains in the recorded runs.
    pub fn grain_total(&self) -> u32 {
        self.player.replay.grain_total
    }

    /// Grains drawn (those near the surface and every one that moves).
    pub fn drawn_count(&self) -> usize {
        self.player.replay.drawn.len()
    }

    /// Groove length x, width z and bed depth (m).
    pub fn groove(&self) -> Vec<f64> {
        self.player.replay.groove_m.to_vec()
    }

    /// The grains' nominal diameter (m).
    pub fn grain_diameter_m(&self) -> f64 {
        self.player.replay.grain_diameter_m
    }

    /// The run whose detectors are (or are not) tethered, or None.
    pub fn run_index(&self, tethered: bool) -> Option<usize> {
        self.player
            .replay
            .runs
            .iter()
            .position(|r| r.tethered == tethered)
    }

    /// The operating condition of run `run`.
    pub fn oc(&self, run: usize) -> u8 {
        self.player.replay.runs.get(run).map_or(0, |r| r.oc)
    }

    /// Vx and Vy of run `run`'s operating condition (mm/s); empty for an unknown one.
    pub fn speeds_mm_s(&self, run: usize) -> Vec<f64> {
        OperatingCondition::get(self.oc(run))
            .map_or_else(|_| Vec::new(), |o| vec![o.vx_m_s * 1e3, o.vy_m_s * 1e3])
    }

    /// Frames of run `run`.
    pub fn frame_count(&self, run: usize) -> usize {
        self.player
            .replay
            .runs
            .get(run)
            .map_or(0, |r| r.frames.len())
    }

    /// Simulated time of frame `k` of run `run` (s).
    pub fn frame_time(&self, run: usize, k: usize) -> f64 {
        self.player
            .replay
            .runs
            .get(run)
            .and_then(|r| r.frames.get(k))
            .map_or(0.0, |f| f.t_s)
    }

    /// Rebuilds the grain buffer for frame `k` of run `run`; returns its length in
    /// floats. Read it at [`StudyReplay::frame_ptr`].
    pub fn update_frame(&mut self, run: usize, k: usize) -> usize {
        self.frame = if run < self.player.replay.runs.len() {
            self.player.grain_frame(run, k)
        } else {
            Vec::new()
        };
        self.frame.len()
    }

    /// Pointer to the grain buffer in wasm memory.
    pub fn frame_ptr(&self) -> *const f32 {
        self.frame.as_ptr()
    }

    /// The detectors at frame `k` of run `run`, as [`DETECTOR_LAYOUT`] says.
    pub fn detectors(&self, run: usize, k: usize) -> Vec<f64> {
        self.frame_of(run, k)
            .map_or_else(Vec::new, |f| f.detectors.clone())
    }

    /// The tether's nodes at frame `k` of run `run`, x, y, z per node (m).
    pub fn tether(&self, run: usize, k: usize) -> Vec<f64> {
        self.frame_of(run, k)
            .map_or_else(Vec::new, |f| f.tether.iter().map(|&x| x as f64).collect())
    }

    /// Grains touching each rod of the tether in frame `k` of run `run` (0 for a
    /// rod off the soil); empty when untethered, or in a recording of version 1.
    pub fn tether_touching(&self, run: usize, k: usize) -> Vec<u16> {
        self.frame_of(run, k)
            .map_or_else(Vec::new, |f| f.touching.clone())
    }

    /// Samples of run `run` at times up to `t_s` (s), from index `from` on, as
    /// [`PAGE_FIELDS`] each.
    pub fn samples_until(&self, run: usize, from: usize, t_s: f64) -> Vec<f64> {
        let end = self.sample_count_until(run, t_s);
        let s = self.samples.get(run).map_or(&[][..], |s| s.as_slice());
        page_values(s.get(from..end).unwrap_or(&[]))
    }

    /// Samples of run `run` at times up to `t_s` (s).
    pub fn sample_count_until(&self, run: usize, t_s: f64) -> usize {
        // The samples' times come from the CSV, to 1 µs (a frame's is exact).
        let s = self.samples.get(run).map_or(&[][..], |s| s.as_slice());
        s.partition_point(|x| x.t_s <= t_s + SAMPLE_TIME_TOLERANCE_S)
    }

    /// The marks of run `run` up to `t_s` (s), as [`Demo::marks`] gives them.
    pub fn marks_until(&self, run: usize, t_s: f64) -> Result<JsValue, JsValue> {
        let m: Vec<Mark> = self
            .player
            .replay
            .runs
            .get(run)
            .map(|r| {
                r.marks
                    .iter()
                    .filter(|m| m.t_s <= t_s + 1e-9)
                    .copied()
                    .collect()
            })
            .unwrap_or_default();
        serde_wasm_bindgen::to_value(&m).map_err(js_err)
    }

    /// Run `run`'s samples as CSV, the columns of `tetherdem paper`'s oc files.
    pub fn csv(&self, run: usize) -> String {
        self.player
            .replay
            .runs
            .get(run)
            .map_or_else(String::new, |r| r.samples_csv.clone())
    }
}

impl StudyReplay {
    /// The grain buffer as [`StudyReplay::update_frame`] left it.
    pub fn frame(&self) -> &[f32] {
        &self.frame
    }

    fn frame_of(&self, run: usize, k: usize) -> Option<&tetherdem::study::replay::Frame> {
        self.player.replay.runs.get(run)?.frames.get(k)
    }
}
