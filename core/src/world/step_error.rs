//! Why a step was refused: the state is no longer physical.

use glam::DVec3;
use thiserror::Error;

/// Why a step was refused: the state is no longer physical.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum StepError {
    /// A position or velocity became NaN or infinite.
    #[error("unstable at t = {time_s:.6} s (step {step}): {what} is not finite near ({x:.4}, {y:.4}, {z:.4}) m")]
    NonFinite {
        /// Simulated time of the failed step (s).
        time_s: f64,
        /// Index of the failed step.
        step: u64,
        /// What went bad ("grain 12", "detector a" …).
        what: String,
        /// Last finite position (m).
        x: f64,
        /// Last finite position (m).
        y: f64,
        /// Last finite position (m).
        z: f64,
    },
    /// Two bodies overlap by more than the allowed fraction of a radius.
    #[error("unstable at t = {time_s:.6} s (step {step}): overlap {percent:.2}% of a radius (limit {limit:.1}%) at grain {grain} near ({x:.4}, {y:.4}, {z:.4}) m; reduce the time step or the speeds (a grain that a body presses into a wall or another body needs a higher time_step.max_overlap_ratio instead: the limit only stops runs and changes no state)")]
    Overlap {
        /// Simulated time (s).
        time_s: f64,
        /// Step index.
        step: u64,
        /// Overlap in percent of the smaller radius.
        percent: f64,
        /// The allowed percentage.
        limit: f64,
        /// Grain index.
        grain: usize,
        /// Grain position (m).
        x: f64,
        /// Grain position (m).
        y: f64,
        /// Grain position (m).
        z: f64,
    },
}

impl StepError {
    /// `what` ("grain 12", "detector a" …) became non-finite in step `step`, which
    /// would have ended at `time_s` (s); `p` is its last finite position (m).
    pub fn non_finite(time_s: f64, step: u64, what: String, p: DVec3) -> StepError {
        StepError::NonFinite {
            time_s,
            step,
            what,
            x: p.x,
            y: p.y,
            z: p.z,
        }
    }
}
