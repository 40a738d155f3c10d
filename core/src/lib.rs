//! tetherdem: two small spacecraft joined by a steel tether landing on the granular
//! soil of an asteroid — DEM soil (Hertz–Mindlin with rolling friction), rigid
//! detectors, a chain-rod tether, and the study's operating conditions and metrics.
//!
//! The solver is deterministic and single-threaded and has no clock. Its step uses
//! only addition, subtraction, multiplication, division and square roots (anything
//! transcendental goes through `libm`), so native and wasm runs of one scenario are
//! bit-identical.

pub mod active_zone;
pub mod bed;
pub mod bed_csv;
pub mod comparison;
pub mod contact_constants;
pub mod contact_site;
pub mod conventions;
pub mod deposition;
pub mod detector_contacts;
pub mod diagnostics;
pub mod drape;
pub mod dual_quat;
pub mod events;
pub mod findings;
pub mod golden;
pub mod grain_contacts;
pub mod grain_pair;
pub mod grains;
pub mod hash;
pub mod hertz_mindlin;
pub mod integrate;
pub mod lanes;
pub mod marks;
pub mod material;
pub mod metrics;
pub mod neighbour_grid;
pub mod params;
pub mod prefetch;
pub mod reference;
pub mod replay;
pub mod rigid_body;
pub mod rolling_friction;
pub mod run;
pub mod scene;
pub mod sleep;
pub mod step_error;
pub mod tether;
pub mod tether_shape;
pub mod time_step;
pub mod walls;
pub mod world;

pub use glam;
pub use glam::DVec3;
pub use grains::{ContactRecord, GrainRecord};
pub use params::{
    InvalidField, OperatingCondition, Scale, Scenario, SleepParams, COMPARISONS,
    OPERATING_CONDITIONS,
};
pub use step_error::StepError;
pub use world::World;
