//! Helpers shared by the subcommands: loading scenarios, progress bars, CPU time.

use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;
use tetherdem::bed::PreparedBed;
use tetherdem::Scenario;

/// A user-facing error: one readable message.
pub type CliResult<T> = Result<T, String>;

/// Reads a scenario TOML, or the default (reduced) preset when `path` is None.
pub fn load_scenario(path: Option<&Path>) -> CliResult<Scenario> {
    match path {
        None => Ok(Scenario::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            tetherdem::io::scenario_from_toml(&text).map_err(|e| format!("{}: {e}", p.display()))
        }
    }
}

/// Warns on stderr when a prepared bed did not come to rest within
/// `bed.max_settle_time_s`; returns whether it settled.
pub fn check_settled(bed: &PreparedBed, s: &Scenario, label: &str) -> bool {
    if !bed.settled {
        eprintln!(
            "warning: {label}: the bed did not settle within bed.max_settle_time_s = {} s (mean grain speed {:.2e} m/s, bed.rest_speed_m_s = {:.2e} m/s); using it as it is",
            s.bed.max_settle_time_s, bed.mean_speed_m_s, s.bed.rest_speed_m_s
        );
    }
    bed.settled
}

/// A progress bar over simulated time `total_s`, with the ETA.
pub fn time_bar(total_s: f64, label: &str) -> ProgressBar {
    let pb = ProgressBar::new((total_s * 1000.0).ceil() as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix:>14} [{bar:30}] {msg} elapsed {elapsed_precise} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_prefix(label.to_string());
    pb
}

/// Sets a time bar to simulated time `t_s`.
pub fn set_time(pb: &ProgressBar, t_s: f64) {
    pb.set_position((t_s * 1000.0) as u64);
    pb.set_message(format!("t = {t_s:.2} s"));
}

/// CPU time of this process (s).
pub fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Peak resident memory of this process (bytes), from /proc/self/status.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
