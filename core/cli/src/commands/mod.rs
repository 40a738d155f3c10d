//! The subcommands, one per module: each holds its arguments and its entry point;
//! the study's machinery they share lives beside them, in modules named after what
//! it does (shards, bed cache, study, merge, plots).

pub mod bed;
pub mod bench;
pub mod compare;
pub mod paper;
pub mod run;
pub mod sweep;
pub mod verify;
