//! Math: the layer under everything — dual quaternions for poses, the two-lane f64
//! register of the contact kernels, the deterministic hash of golden states, cache
//! prefetch hints and branch-free min and max. It uses no other layer of the crate.

pub mod dual_quat;
pub mod hash;
pub mod lane;
pub mod lanes;
pub mod lcg;
pub mod prefetch;
pub mod select;
