//! Sleeping grains: grains at rest are neither integrated nor evaluated against each
//! other, and wake when the forces on them no longer balance.
//!
//! **Falling asleep.** A grain is *quiet* in a step when
//! - its speed and its surface spin speed |ω| r are below `sleep.speed_m_s`;
//! - its acceleration over the step is below half of `sleep.wake_acceleration_m_s2`;
//! - the torques on it would not start it spinning from rest beyond its static
//!   rolling resistance (by more than the same limit, as a surface acceleration).
//!
//! That is, when it is slow *and* near equilibrium: a trembling grain passes its
//! equilibrium at its fastest and stops where the force on it is largest, so it is
//! never both. Its actual angular acceleration is not asked: resting grains keep a
//! fast, tiny spin jitter from their tangential springs (|ω| r ~ 1e-6 m/s) whose
//! angular accelerations are large. After `sleep.time_s` of quiet steps in a row, and
//! if it has not drifted by more than `speed_m_s` × `time_s` / 4 meanwhile (a grain
//! creeping or rolling steadily is slow and unaccelerated, but not at rest), it
//! sleeps: its velocity and spin are set to zero and it is frozen. Grains loaded with
//! speeds below the threshold count as having been quiet already, so a bed at rest
//! sleeps from the first step on.
//!
//! **What a sleeping grain keeps.** Its position, and the tangential histories of all
//! its contacts (grain–grain in the Verlet list, grain–wall), untouched: contacts
//! between two sleeping grains (or a sleeping grain and a wall) are not evaluated,
//! and their geometry does not change, so when the grain wakes it carries on exactly
//! where it was.
//!
//! **Waking.** Every contact with at least one awake body (an awake grain, a
//! detector, the tether) is evaluated as usual, and its force on a sleeping grain is
//! gathered. Such a *boundary* grain then has its frozen contacts evaluated too, read
//! only, and the net force on it (with gravity) gives the acceleration it would
//! have, and the net torque the spin it would start beyond its static rolling
//! resistance. Above `sleep.wake_acceleration_m_s2` it wakes and is integrated in the
//! same step, with its full force, torque and rolling budget. So a grain wakes when
//! it is pushed, when its support changes (a neighbour or a wall goes away) or when
//! the vibration reaching it is large enough, and not when its awake neighbours only
//! tremble. A change of gravity, or a wall removed,
//! wakes the grains it concerns explicitly.
//!
//! **Cost in accuracy.** A sleeping grain ignores imbalances below the wake
//! threshold: for a contact of stiffness k and grain mass m it misses a displacement
//! of at most a_wake m / k (about 1e-8 m for the presets' grains), and the kinetic
//! energy of the quiet grains it stops (at most ½ m v_sleep²) is dropped.
//!
//! Everything here is deterministic: the awake list is kept sorted by grain index,
//! so with sleeping off (or before any grain sleeps) the contact stages visit pairs
//! in exactly the order they would without this module.

use crate::grains::Grains;
use crate::params::SleepParams;
use crate::rolling_friction::static_rolling;
use glam::DVec3;

/// Per-grain sleep state and the lists the step works from.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Sleep {
    /// Whether sleeping is on (`sleep.enabled`).
    pub enabled: bool,
    /// 1 for a fixed grain (see [`Sleep::fix`]): asleep for good, whatever pushes it.
    pub fixed: Vec<u8>,
    /// Speed below which a grain is slow (m/s).
    pub speed_m_s: f64,
    /// Acceleration above which a sleeping grain wakes (m/s²); quiet grains stay
    /// below half of it.
    pub wake_acceleration_m_s2: f64,
    /// Quiet steps in a row before a grain sleeps.
    pub steps_to_sleep: u32,
    /// 1 while grain i is awake.
    pub awake: Vec<u8>,
    /// Quiet steps in a row of each grain.
    pub quiet: Vec<u32>,
    /// Where each grain was when its quiet steps began (m).
    pub quiet_from: Vec<DVec3>,
    /// A grain that has moved farther than this over its quiet steps (m) is creeping
    /// or rolling steadily, not at rest: `sleep.speed_m_s` × `sleep.time_s` / 4.
    pub drift_m: f64,
    /// Awake grains, ascending.
    pub awake_list: Vec<u32>,
    /// Sleeping grains that felt a force from an awake body this step.
    pub boundary: Vec<u32>,
    /// 1 while grain i is in `boundary`.
    flagged: Vec<u8>,
    /// Grains woken this step (merged into `awake_list` before integration).
    woken: Vec<u32>,
    /// Grains that fell asleep in the last step (their last move is checked against
    /// the neighbour skin at the next step).
    pub just_slept: Vec<u32>,
    /// The gravity the sleeping grains are balanced under (m/s²).
    pub gravity: DVec3,
    merged: Vec<u32>,
}

impl Sleep {
    /// The sleep state of `n` grains with speeds `speeds` (m/s) under gravity
    /// `gravity` (m/s²), with step `dt` (s). All grains start awake; those slower than
    /// the threshold count as quiet for `time_s` already.
    pub fn new(p: &SleepParams, n: usize, dt: f64, gravity: DVec3) -> Sleep {
        let steps = libm::ceil(p.time_s / dt).max(1.0) as u32;
        Sleep {
            enabled: p.enabled,
            fixed: vec![0; n],
            speed_m_s: p.speed_m_s,
            wake_acceleration_m_s2: p.wake_acceleration_m_s2,
            steps_to_sleep: steps,
            awake: vec![1; n],
            quiet: vec![0; n],
            quiet_from: vec![DVec3::ZERO; n],
            drift_m: p.speed_m_s * p.time_s / 4.0,
            awake_list: (0..n as u32).collect(),
            boundary: Vec::new(),
            flagged: vec![0; n],
            woken: Vec::new(),
            just_slept: Vec::new(),
            gravity,
            merged: Vec::new(),
        }
    }

    /// Marks every grain slower than the threshold (speed and surface spin speed) as
    /// already quiet for the whole sleep time.
    pub fn count_slow_as_quiet(
        &mut self,
        pos: &[DVec3],
        vel: &[DVec3],
        omega: &[DVec3],
        radius: &[f64],
    ) {
        let v2 = self.speed_m_s * self.speed_m_s;
        for i in 0..vel.len() {
            let spin = omega[i].length_squared() * radius[i] * radius[i];
            if vel[i].length_squared() < v2 && spin < v2 {
                self.quiet[i] = self.steps_to_sleep;
                self.quiet_from[i] = pos[i];
            }
        }
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.awake.len()
    }

    /// True without grains.
    pub fn is_empty(&self) -> bool {
        self.awake.is_empty()
    }

    /// Whether grain `i` is awake.
    #[inline(always)]
    pub fn is_awake(&self, i: usize) -> bool {
        self.awake[i] != 0
    }

    /// Notes that grain `i` felt a force from an awake body this step; a sleeping
    /// grain becomes a boundary grain, to be checked.
    #[inline(always)]
    pub fn touch(&mut self, i: usize) {
        if self.awake[i] == 0 && self.flagged[i] == 0 {
            self.flagged[i] = 1;
            self.boundary.push(i as u32);
        }
    }

    /// Notes every sleeping grain for a wake check in the next step: their balance is
    /// then checked against all their contacts as they are now (it was last checked
    /// when they or a neighbour last felt an awake body).
    pub fn touch_all_sleeping(&mut self) {
        for i in 0..self.awake.len() {
            self.touch(i);
        }
    }

    /// Takes the boundary list for checking (and clears the flags).
    pub fn take_boundary(&mut self) -> Vec<u32> {
        for &i in &self.boundary {
            self.flagged[i as usize] = 0;
        }
        std::mem::take(&mut self.boundary)
    }

    /// Gives back the (emptied) boundary buffer, to reuse its allocation.
    pub fn return_boundary(&mut self, mut b: Vec<u32>) {
        b.clear();
        self.boundary = b;
    }

    /// Wakes grain `i` (it is integrated from this step on).
    pub fn wake(&mut self, i: usize) {
        if self.awake[i] == 0 && self.fixed[i] == 0 {
            self.awake[i] = 1;
            self.quiet[i] = 0;
            self.woken.push(i as u32);
        }
    }

    /// Fixes grain `i` in place for good: it leaves the awake list and never wakes,
    /// so it is neither integrated nor moved, while the grains around it still feel
    /// its contacts (a rough, glued ground), with sleeping on or off.
    pub fn fix(&mut self, i: usize) {
        self.fixed[i] = 1;
        self.awake[i] = 0;
        self.quiet[i] = 0;
        self.awake_list.retain(|&k| k as usize != i);
    }

    /// Wakes every grain (but the fixed ones).
    pub fn wake_all(&mut self) {
        for i in 0..self.awake.len() {
            self.wake(i);
        }
        self.merge_woken();
    }

    /// The wake rule, for each sleeping grain that felt a force from an awake body
    /// this step: its frozen contacts are evaluated (read only) by `frozen` (its
    /// grain–grain and its wall loads: force N, torque N·m, rolling amount N·m, added
    /// in that order); it wakes, keeping the load, when the net force with `gravity`
    /// (m/s²) would accelerate it by more than `wake_acceleration_m_s2`, or the torque
    /// spin it up past the same at its surface over step `dt` (s). The others, and
    /// fixed grains, drop what they gathered.
    pub fn wake_check(
        &mut self,
        g: &mut Grains,
        gravity: DVec3,
        dt: f64,
        frozen: impl Fn(&Grains, &Sleep, usize) -> [(DVec3, DVec3, f64); 2],
    ) {
        let boundary = self.take_boundary();
        let a2 = self.wake_acceleration_m_s2 * self.wake_acceleration_m_s2;
        for &k in &boundary {
            let k = k as usize;
            if self.fixed[k] != 0 {
                // Fixed grains never wake: drop what they gathered.
                g.force[k] = DVec3::ZERO;
                g.torque[k] = DVec3::ZERO;
                g.roll[k] = 0.0;
                continue;
            }
            let [(f1, t1, r1), (f2, t2, r2)] = frozen(g, self, k);
            let f = g.force[k] + f1 + f2;
            let t = g.torque[k] + t1 + t2;
            let roll = g.roll[k] + r1 + r2;
            let acc = f * g.inv_mass[k] + gravity;
            let inv_i = g.inv_inertia[k];
            let spin = static_rolling(dt * inv_i * t, roll * dt * inv_i);
            let spin2 = spin.length_squared() * g.radius[k] * g.radius[k];
            if acc.length_squared() > a2 || spin2 > a2 * dt * dt {
                g.force[k] = f;
                g.torque[k] = t;
                g.roll[k] = roll;
                self.wake(k);
            } else {
                g.force[k] = DVec3::ZERO;
                g.torque[k] = DVec3::ZERO;
                g.roll[k] = 0.0;
            }
        }
        self.return_boundary(boundary);
        self.merge_woken();
    }

    /// Merges the grains woken this step into the sorted awake list.
    pub fn merge_woken(&mut self) {
        if self.woken.is_empty() {
            return;
        }
        self.woken.sort_unstable();
        self.merged.clear();
        let (a, b) = (&self.awake_list, &self.woken);
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            if j == b.len() || (i < a.len() && a[i] < b[j]) {
                self.merged.push(a[i]);
                i += 1;
            } else {
                self.merged.push(b[j]);
                j += 1;
            }
        }
        std::mem::swap(&mut self.awake_list, &mut self.merged);
        self.woken.clear();
    }

    /// Puts to sleep the awake grains that have been quiet long enough without
    /// drifting: their velocity and spin become zero. A grain that drifted starts its
    /// quiet count again. Returns how many fell asleep.
    pub fn fall_asleep(&mut self, pos: &[DVec3], vel: &mut [DVec3], omega: &mut [DVec3]) -> usize {
        self.just_slept.clear();
        if !self.enabled {
            return 0;
        }
        let need = self.steps_to_sleep;
        let drift2 = self.drift_m * self.drift_m;
        let (awake, quiet, from, slept) = (
            &mut self.awake,
            &mut self.quiet,
            &self.quiet_from,
            &mut self.just_slept,
        );
        self.awake_list.retain(|&i| {
            let k = i as usize;
            if quiet[k] >= need && (pos[k] - from[k]).length_squared() >= drift2 {
                quiet[k] = 0;
                return true;
            }
            if quiet[k] >= need {
                awake[k] = 0;
                vel[k] = DVec3::ZERO;
                omega[k] = DVec3::ZERO;
                slept.push(i);
                false
            } else {
                true
            }
        });
        self.just_slept.len()
    }

    /// Share of grains awake (0–1; 1 without grains).
    pub fn awake_fraction(&self) -> f64 {
        if self.awake.is_empty() {
            1.0
        } else {
            self.awake_list.len() as f64 / self.awake.len() as f64
        }
    }

    /// The limits of a quiet step, for the integrator.
    pub fn quiet_limits(&self, dt: f64) -> Option<QuietLimits> {
        self.enabled.then(|| {
            let a = 0.5 * self.wake_acceleration_m_s2 * dt;
            QuietLimits {
                speed2: self.speed_m_s * self.speed_m_s,
                dv2: a * a,
            }
        })
    }
}

/// What a quiet step is, in the integrator's terms.
#[derive(Clone, Copy, Debug)]
pub struct QuietLimits {
    /// Squared speed limit ((m/s)²), for |v| and |ω| r.
    pub speed2: f64,
    /// Squared limit on the velocity change over one step, |Δv| ((m/s)²): half the
    /// wake acceleration times the step, squared.
    pub dv2: f64,
}
