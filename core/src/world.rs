//! The world: grains, walls, detectors and tether, and [`World::step`], which reads as
//! the list of its stages.

use crate::contacts::{frozen_grain_load, grain_grain_contacts, ContactStats};
use crate::detector_contacts::{
    detector_detector_contact, detector_wall_contacts, grain_detector_contacts, DetectorHistory,
};
use crate::grains::{ContactRecord, GrainRecord, Grains};
use crate::hash::StateHasher;
use crate::integrate::{integrate_grains, Quiet};
use crate::material::{Material, PairConstants, PairProps, Partner};
use crate::neighbour_grid::NeighbourList;
use crate::params::{InvalidField, Scenario, WallKind, WallMaterial, WallName};
use crate::rigid_body::RigidBody;
use crate::rolling_friction::static_rolling;
use crate::sleep::Sleep;
use crate::tether::{Anchor, Tether};
use crate::time_step::{self, PairCheck, StepChoice};
use crate::walls::{frozen_wall_load, grain_wall_contacts, groove_planes, Walls};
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
    #[error("unstable at t = {time_s:.6} s (step {step}): overlap {percent:.2}% of a radius (limit {limit:.1}%) at grain {grain} near ({x:.4}, {y:.4}, {z:.4}) m; reduce the time step or the speeds")]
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

/// Contact constants of every pair type, derived once from the scenario.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Constants {
    /// Grain–grain.
    pub grain_grain: PairConstants,
    /// Grain–wall.
    pub grain_wall: PairConstants,
    /// Grain–detector (P–D).
    pub grain_detector: PairConstants,
    /// Grain–tether (P–T): the rod is the transition layer of infinite radius.
    pub grain_tether: PairConstants,
    /// Detector–wall (the wall carries the grains' modulus).
    pub detector_wall: PairConstants,
    /// Detector–detector.
    pub detector_detector: PairConstants,
}

impl Constants {
    /// From the scenario's materials and pair table.
    pub fn new(s: &Scenario) -> Self {
        let gm = s.grains.material;
        let dm = s.detectors.material;
        let tm = s.tether.material;
        let wall = match s.groove.wall_material {
            WallMaterial::Named(WallKind::Grains) => Partner::Body(gm),
            WallMaterial::Named(WallKind::Rigid) => Partner::Rigid,
            WallMaterial::Material(m) => Partner::Body(m),
        };
        let conv = &s.conventions;
        let pair = |a: &Material, b: Partner, p: &PairProps| {
            PairConstants::new(a, b, p).with_conventions(conv)
        };
        Constants {
            grain_grain: pair(&gm, Partner::Body(gm), &s.pairs.grain_grain),
            grain_wall: pair(&gm, wall, &s.pairs.grain_wall),
            grain_detector: pair(&gm, Partner::Body(dm), &s.pairs.grain_detector),
            grain_tether: pair(&gm, Partner::Body(tm), &s.pairs.grain_tether),
            detector_wall: pair(&dm, wall, &s.pairs.detector_wall),
            detector_detector: pair(&dm, Partner::Body(dm), &s.pairs.detector_detector),
        }
    }
}

/// Everything that is simulated.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct World {
    /// The scenario the world was built from. Not part of the serialized state
    /// (its untagged and optional fields need a self-describing format): a saved
    /// state carries the scenario beside it and puts it back (see
    /// [`World::with_scenario`]).
    #[serde(skip)]
    pub scenario: Scenario,
    /// Simulated time (s).
    pub time_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// The step's checks.
    pub step_choice: StepChoice,
    /// Gravity (m/s²); bed preparation changes it.
    pub gravity: DVec3,
    /// Artificial viscous damping on grains (1/s); 0 except in bed preparation.
    pub damping_per_s: f64,
    /// The grains.
    pub grains: Grains,
    /// Floor and side walls.
    pub walls: Walls,
    /// Verlet list and grain–grain histories.
    pub neighbours: NeighbourList,
    /// Contact constants.
    pub constants: Constants,
    /// Contact statistics of the last step.
    pub stats: ContactStats,
    /// The detectors a and b (empty when disabled).
    pub detectors: Vec<RigidBody>,
    /// Their contact histories.
    pub detector_history: Vec<DetectorHistory>,
    /// History of the detector–detector contact (m).
    pub detector_pair_xi: DVec3,
    /// The tether, when present.
    pub tether: Option<Tether>,
    /// Which grains sleep (see [`crate::sleep`]).
    pub sleep: Sleep,
}

impl World {
    /// Puts tether `t` into the world (replacing any), with its substeps chosen as
    /// [`World::new`] chooses them for this world's grains and step.
    pub fn set_tether(&mut self, mut t: Tether) {
        t.substeps =
            Self::tether_substeps(&self.scenario, &self.grains, &self.constants, &t, self.dt);
        self.tether = Some(t);
    }

    /// A world restored from a serialized state, with the scenario it was built
    /// from put back (the state leaves it out; see [`World::scenario`]). The caller
    /// vouches that `scenario` is that one: a checkpoint keeps its hash to check.
    pub fn with_scenario(mut self, scenario: Scenario) -> World {
        self.scenario = scenario;
        self
    }

    /// Builds a world from a validated scenario and its grains.
    pub fn new(scenario: &Scenario, grains: &[GrainRecord]) -> Result<World, InvalidField> {
        scenario.validate()?;
        let gm = scenario.grains.material;
        let grains = Grains::from_records(grains, &gm);
        let (planes, ids): (Vec<_>, Vec<_>) = if scenario.groove.walls {
            let g = &scenario.groove;
            groove_planes(g.length_x_m, g.width_z_m)
                .into_iter()
                .zip(WallName::ALL)
                .filter(|(_, name)| !g.removed_walls.contains(name))
                .map(|(plane, name)| (plane, name as u8))
                .unzip()
        } else {
            (Vec::new(), Vec::new())
        };
        let walls = Walls::new(planes, ids, grains.len());
        let constants = Constants::new(scenario);
        let step_choice = Self::choose_step(scenario, &grains, &constants)?;
        let r_min = if grains.is_empty() {
            0.5 * scenario.grains.diameter_m
        } else {
            grains.min_radius()
        };
        let (detectors, tether) =
            Self::build_detectors(scenario, &grains, &constants, step_choice.dt);
        let mut sleep = Sleep::new(
            &scenario.sleep,
            grains.len(),
            step_choice.dt,
            scenario.gravity(),
        );
        sleep.count_slow_as_quiet(&grains.pos, &grains.vel, &grains.omega, &grains.radius);
        let mut w = World {
            scenario: scenario.clone(),
            time_s: 0.0,
            steps: 0,
            dt: step_choice.dt,
            step_choice,
            gravity: scenario.gravity(),
            damping_per_s: 0.0,
            grains,
            walls,
            neighbours: NeighbourList::new(0.2 * r_min),
            constants,
            stats: ContactStats::default(),
            detector_history: vec![DetectorHistory::default(); detectors.len()],
            detectors,
            detector_pair_xi: DVec3::ZERO,
            tether,
            sleep,
        };
        w.update_neighbours();
        Ok(w)
    }

    /// Detectors just above the bed, `start_from_rear_wall_m` from x = 0, symmetric in
    /// Z about the groove's centre line with the tether straight between them.
    fn build_detectors(
        s: &Scenario,
        g: &Grains,
        c: &Constants,
        dt: f64,
    ) -> (Vec<RigidBody>, Option<Tether>) {
        let d = &s.detectors;
        if !d.enabled {
            return (Vec::new(), None);
        }
        let half = 0.5 * s.detector_centre_distance();
        let zc = 0.5 * s.groove.width_z_m;
        let inertia = glam::DMat3::from_cols_array_2d(&d.inertia_kg_m2);
        let x = d.start_from_rear_wall_m;
        // The lowest centre height at which the sphere clears every grain below it,
        // plus the gap.
        let clear_height = |z: f64| {
            (0..g.len())
                .filter_map(|i| {
                    let reach = d.radius_m + g.radius[i];
                    let dh2 = (g.pos[i].x - x).powi(2) + (g.pos[i].z - z).powi(2);
                    (dh2 < reach * reach).then(|| g.pos[i].y + (reach * reach - dh2).sqrt())
                })
                .fold(d.radius_m, f64::max)
        };
        let bodies: Vec<RigidBody> = [zc - half, zc + half]
            .iter()
            .enumerate()
            .map(|(k, &z)| {
                let mut b = RigidBody::new(
                    d.mass_kg,
                    inertia,
                    d.radius_m,
                    DVec3::new(x, clear_height(z) + d.start_gap_m, z),
                    DVec3::from_array(d.velocity(k)),
                );
                // The pose starts unrotated, so body and world frames agree.
                b.set_body_angular_velocity(DVec3::from_array(d.angular_velocity(k)));
                b.control_force = DVec3::from_array(d.control_force(k));
                b
            })
            .collect();
        let t = &s.tether;
        let tether = t.enabled.then(|| {
            let (pa, pb) = (
                DVec3::new(0.0, 0.0, d.radius_m),
                DVec3::new(0.0, 0.0, -d.radius_m),
            );
            let (va, vb) = (
                bodies[0].point_velocity(bodies[0].position() + pa),
                bodies[1].point_velocity(bodies[1].position() + pb),
            );
            let mut te = Tether::straight(
                bodies[0].position() + pa,
                bodies[1].position() + pb,
                t.segments,
                t.diameter_m,
                t.material.youngs_modulus_pa,
                t.material.density_kg_m3,
                t.damping_s,
                va,
                [Anchor::Body(0, pa), Anchor::Body(1, pb)],
            );
            // Each node starts with the velocity interpolated along the tether
            // between its two attachment points (the same everywhere when the
            // detectors share their initial state).
            let last = (te.vel.len() - 1).max(1) as f64;
            for (k, v) in te.vel.iter_mut().enumerate() {
                *v = va + (vb - va) * (k as f64 / last);
            }
            te.substeps = Self::tether_substeps(s, g, c, &te, dt);
            te
        });
        (bodies, tether)
    }

    /// Substeps per world step so that a grain–rod contact at the largest speed spans
    /// `min_steps_per_contact` substeps (the rod node's mass against the grain's).
    fn tether_substeps(s: &Scenario, g: &Grains, c: &Constants, t: &Tether, dt: f64) -> usize {
        let (r, m) = Self::smallest_grain(s, g);
        let m_eff = 1.0 / (1.0 / m + 1.0 / t.rod_mass());
        let tc = c
            .grain_tether
            .hertz_contact_duration(r, m_eff, Self::max_speed(s, g));
        let h = tc / s.time_step.min_steps_per_contact;
        ((dt / h).ceil() as usize).clamp(1, 1000)
    }

    fn smallest_grain(s: &Scenario, g: &Grains) -> (f64, f64) {
        if g.is_empty() {
            let r = 0.5 * s.grains.diameter_m * (1.0 - s.grains.diameter_spread);
            (r, s.grains.material.sphere_mass(r))
        } else {
            let i = (0..g.len())
                .min_by(|&a, &b| g.radius[a].total_cmp(&g.radius[b]))
                .unwrap_or(0);
            (g.radius[i], s.grains.material.sphere_mass(g.radius[i]))
        }
    }

    /// The largest impact speed the step must resolve (m/s).
    fn max_speed(s: &Scenario, g: &Grains) -> f64 {
        let grain_speed = g.vel.iter().map(|v| v.length()).fold(0.0, f64::max);
        let det_speed = if s.detectors.enabled {
            // The fastest material point of either detector: centre speed plus
            // |ω| r.
            let d = &s.detectors;
            (0..2)
                .map(|k| {
                    DVec3::from_array(d.velocity(k)).length()
                        + DVec3::from_array(d.angular_velocity(k)).length() * d.radius_m
                })
                .fold(0.0, f64::max)
        } else {
            0.0
        };
        s.time_step
            .max_speed_m_s
            .unwrap_or(grain_speed.max(det_speed).max(0.05))
    }

    fn choose_step(s: &Scenario, g: &Grains, c: &Constants) -> Result<StepChoice, InvalidField> {
        let (r, m) = Self::smallest_grain(s, g);
        let speed = Self::max_speed(s, g);
        let mut checks = vec![PairCheck {
            name: "grain–grain",
            constants: c.grain_grain,
            r_eff: 0.5 * r,
            m_eff: 0.5 * m,
        }];
        if s.groove.walls {
            checks.push(PairCheck {
                name: "grain–wall",
                constants: c.grain_wall,
                r_eff: r,
                m_eff: m,
            });
        }
        if s.detectors.enabled {
            // Detector–detector (aluminium on aluminium) needs no check: it is
            // sub-cycled (`detector_detector_contact`).
            let (rd, md) = (s.detectors.radius_m, s.detectors.mass_kg);
            checks.push(PairCheck {
                name: "grain–detector",
                constants: c.grain_detector,
                r_eff: r * rd / (r + rd),
                m_eff: m * md / (m + md),
            });
            if s.groove.walls {
                checks.push(PairCheck {
                    name: "detector–wall",
                    constants: c.detector_wall,
                    r_eff: rd,
                    m_eff: md,
                });
            }
        }
        time_step::choose(
            s.time_step.dt_s,
            s.time_step.rayleigh_fraction,
            s.grains.material.rayleigh_step(r),
            speed,
            s.time_step.min_steps_per_contact,
            &checks,
        )
    }

    /// Advances the world by one time step. On error the world is left as it was
    /// found by the failing check; outputs recorded before stay valid.
    pub fn step(&mut self) -> Result<(), StepError> {
        let mut stats = ContactStats::default();
        self.wake_on_gravity_change();
        self.update_neighbours();
        self.grain_contacts(&mut stats);
        self.detector_contacts(&mut stats);
        self.kick_detectors();
        self.tether_stage(&mut stats);
        self.wake_check();
        self.check_overlaps(&stats)?;
        self.integrate()?;
        self.drift_detectors()?;
        self.fall_asleep();
        self.stats = stats;
        self.steps += 1;
        self.time_s = self.steps as f64 * self.dt;
        Ok(())
    }

    /// Stage 0, sleeping: a change of gravity wakes every sleeping grain (they were
    /// balanced under the old one).
    fn wake_on_gravity_change(&mut self) {
        if self.gravity != self.sleep.gravity {
            self.sleep.gravity = self.gravity;
            if self.sleep.enabled {
                self.sleep.wake_all();
            }
        }
    }

    /// Stage 1, neighbour grid: rebuilds the Verlet list when a grain moved more than
    /// half the skin (only awake grains move, and those that just fell asleep moved
    /// in the last step).
    fn update_neighbours(&mut self) {
        let pos = &self.grains.pos;
        let moved = self.sleep.awake_list.iter().chain(&self.sleep.just_slept);
        if self.neighbours.moved_too_far(pos, moved.copied()) {
            let r_max = self.grains.max_radius();
            self.neighbours
                .rebuild_now(&self.grains.pos, &self.grains.radius, r_max);
            self.walls.update_candidates(
                &self.grains.pos,
                &self.grains.radius,
                self.neighbours.skin,
            );
        }
    }

    /// Stage 2, contacts: grain–grain and grain–wall Hertz–Mindlin.
    fn grain_contacts(&mut self, stats: &mut ContactStats) {
        let dt = self.dt;
        grain_grain_contacts(
            &mut self.grains,
            &mut self.neighbours,
            &self.constants.grain_grain,
            dt,
            stats,
            &mut self.sleep,
        );
        grain_wall_contacts(
            &mut self.grains,
            &mut self.walls,
            &self.constants.grain_wall,
            dt,
            stats,
            &self.sleep,
        );
    }

    /// Stage 3, detector contacts: grain–detector, detector–wall, detector–detector.
    fn detector_contacts(&mut self, stats: &mut ContactStats) {
        let dt = self.dt;
        let slack = self.neighbours.skin;
        for (d, h) in self
            .detectors
            .iter_mut()
            .zip(self.detector_history.iter_mut())
        {
            grain_detector_contacts(
                &mut self.grains,
                &self.neighbours.grid,
                slack,
                d,
                h,
                &self.constants.grain_detector,
                dt,
                stats,
                &mut self.sleep,
            );
            detector_wall_contacts(d, &self.walls.planes, h, &self.constants.detector_wall, dt);
        }
        if let [a, b] = &mut self.detectors[..] {
            detector_detector_contact(
                a,
                b,
                &mut self.detector_pair_xi,
                &self.constants.detector_detector,
                dt,
            );
        }
    }

    /// Stage 4, rigid bodies: the detectors' dual momentum from their dual force.
    fn kick_detectors(&mut self) {
        for d in &mut self.detectors {
            d.kick(self.gravity, self.dt);
        }
    }

    /// Stage 5, tether: implicit rods in substeps, grain–rod contacts, joint impulses.
    fn tether_stage(&mut self, stats: &mut ContactStats) {
        if let Some(t) = &mut self.tether {
            let slack = self.neighbours.skin;
            t.step(
                self.dt,
                self.gravity,
                &mut self.grains,
                &self.neighbours.grid,
                slack,
                &mut self.detectors,
                &self.constants.grain_tether,
                stats,
                &mut self.sleep,
            );
        }
    }

    /// Stage 6, wake check: each sleeping grain that felt a force from an awake body
    /// this step gets its frozen contacts evaluated (read only); it wakes, and is
    /// integrated in this step, when the net force would accelerate it by more than
    /// `sleep.wake_acceleration_m_s2`. The others drop the gathered load.
    fn wake_check(&mut self) {
        let boundary = self.sleep.take_boundary();
        let (dt, a) = (self.dt, self.sleep.wake_acceleration_m_s2);
        let a2 = a * a;
        for &k in &boundary {
            let k = k as usize;
            if self.sleep.fixed[k] != 0 {
                // Fixed grains never wake: drop what they gathered.
                let g = &mut self.grains;
                g.force[k] = DVec3::ZERO;
                g.torque[k] = DVec3::ZERO;
                g.roll[k] = 0.0;
                continue;
            }
            let g = &self.grains;
            let (f1, t1, r1) = frozen_grain_load(
                g,
                &self.neighbours,
                &self.constants.grain_grain,
                dt,
                &self.sleep,
                k,
            );
            let (f2, t2, r2) = frozen_wall_load(g, &self.walls, &self.constants.grain_wall, dt, k);
            let f = g.force[k] + f1 + f2;
            let t = g.torque[k] + t1 + t2;
            let roll = g.roll[k] + r1 + r2;
            let acc = f * g.inv_mass[k] + self.gravity;
            let inv_i = g.inv_inertia[k];
            let spin = static_rolling(dt * inv_i * t, roll * dt * inv_i);
            let spin2 = spin.length_squared() * g.radius[k] * g.radius[k];
            let g = &mut self.grains;
            if acc.length_squared() > a2 || spin2 > a2 * dt * dt {
                g.force[k] = f;
                g.torque[k] = t;
                g.roll[k] = roll;
                self.sleep.wake(k);
            } else {
                g.force[k] = DVec3::ZERO;
                g.torque[k] = DVec3::ZERO;
                g.roll[k] = 0.0;
            }
        }
        self.sleep.return_boundary(boundary);
        self.sleep.merge_woken();
    }

    /// Stage 10, sleeping: grains quiet for `sleep.time_s` fall asleep.
    fn fall_asleep(&mut self) {
        let g = &mut self.grains;
        self.sleep.fall_asleep(&g.pos, &mut g.vel, &mut g.omega);
    }

    /// Stage 9, rigid bodies: the detectors' poses.
    fn drift_detectors(&mut self) -> Result<(), StepError> {
        for (k, d) in self.detectors.iter_mut().enumerate() {
            let before = d.position();
            d.drift(self.dt);
            if !d.is_finite() {
                let p = before;
                return Err(StepError::NonFinite {
                    time_s: self.time_s + self.dt,
                    step: self.steps,
                    what: format!("detector {}", if k == 0 { "a" } else { "b" }),
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
        }
        if let Some(t) = &self.tether {
            if let Some(j) = t.pos.iter().position(|p| !p.is_finite()) {
                // Where: the nearest node that is still finite, else between the detectors.
                let near = (0..t.pos.len())
                    .filter(|&k| t.pos[k].is_finite())
                    .min_by_key(|&k| k.abs_diff(j))
                    .map(|k| t.pos[k])
                    .unwrap_or_else(|| {
                        let c = self.detectors.iter().map(|d| d.position());
                        c.fold(DVec3::ZERO, |a, b| a + b) / self.detectors.len().max(1) as f64
                    });
                return Err(StepError::NonFinite {
                    time_s: self.time_s + self.dt,
                    step: self.steps,
                    what: format!("tether node {j}"),
                    x: near.x,
                    y: near.y,
                    z: near.z,
                });
            }
        }
        Ok(())
    }

    /// Stage 8, integrate: symplectic Euler kick and drift of the awake grains.
    fn integrate(&mut self) -> Result<(), StepError> {
        let sl = &mut self.sleep;
        let quiet = sl.quiet_limits(self.dt).map(|limits| Quiet {
            limits,
            steps: &mut sl.quiet,
            from: &mut sl.quiet_from,
        });
        if let Some(i) = integrate_grains(
            &mut self.grains,
            &sl.awake_list,
            self.gravity,
            self.damping_per_s,
            self.dt,
            quiet,
        ) {
            let p = self.grains.pos[i];
            return Err(StepError::NonFinite {
                time_s: self.time_s + self.dt,
                step: self.steps,
                what: format!("grain {i}"),
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
        // The grains that touched the tether end the step where its substeps took
        // them (with the same velocity the world gave them).
        if let Some(t) = &self.tether {
            t.place_touching_grains(&mut self.grains, &self.sleep);
        }
        Ok(())
    }

    /// Stage 7: the largest overlap against the limit.
    fn check_overlaps(&self, stats: &ContactStats) -> Result<(), StepError> {
        let limit = self.scenario.time_step.max_overlap_ratio;
        if stats.max_overlap_ratio > limit {
            let p = self.grains.pos[stats.worst_grain];
            return Err(StepError::Overlap {
                time_s: self.time_s,
                step: self.steps,
                percent: 100.0 * stats.max_overlap_ratio,
                limit: 100.0 * limit,
                grain: stats.worst_grain,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
        Ok(())
    }

    /// Replaces the grain–grain friction (bed preparation deposits with less friction).
    pub fn set_grain_friction(&mut self, friction: f64) {
        self.constants.grain_grain.friction = friction;
    }

    /// Restores the contact constants of the scenario.
    pub fn restore_constants(&mut self) {
        self.constants = Constants::new(&self.scenario);
    }

    /// Keeps only the grains with `keep[i]`; contact histories are dropped and every
    /// grain is awake.
    pub fn retain_grains(&mut self, keep: &[bool]) {
        self.grains.retain(keep, &self.scenario.grains.material);
        self.neighbours.invalidate();
        self.walls.reset_history(self.grains.len());
        self.reset_sleep();
    }

    /// Appends grains (pouring); existing contact histories are kept, and every grain
    /// is awake.
    pub fn add_grains(&mut self, records: &[GrainRecord]) {
        for r in records {
            self.grains.push(r, &self.scenario.grains.material);
        }
        self.walls.grow(self.grains.len());
        self.neighbours.force_rebuild();
        self.reset_sleep();
    }

    fn reset_sleep(&mut self) {
        let mut p = self.scenario.sleep.clone();
        p.enabled = self.sleep.enabled;
        self.sleep = Sleep::new(&p, self.grains.len(), self.dt, self.gravity);
    }

    /// Turns sleeping on or off; turning it off wakes every grain.
    pub fn set_sleeping(&mut self, on: bool) {
        if !on {
            self.sleep.wake_all();
        }
        self.sleep.enabled = on;
    }

    /// Removes wall `w` (an index into `walls.planes`); the grains that touched it
    /// wake, since their support changed.
    pub fn remove_wall(&mut self, w: usize) {
        let touching = self.walls.remove(w, &self.grains.pos, &self.grains.radius);
        for i in touching {
            self.sleep.wake(i as usize);
        }
        self.sleep.merge_woken();
        for h in &mut self.detector_history {
            if w < h.walls.len() {
                h.walls.remove(w);
            }
        }
    }

    /// The tangential histories of every live grain–grain and grain–wall contact.
    pub fn contact_records(&self) -> Vec<ContactRecord> {
        let mut out = Vec::new();
        let l = &self.neighbours;
        for i in 0..self.grains.len().min(l.start.len().saturating_sub(1)) {
            for k in l.start[i] as usize..l.start[i + 1] as usize {
                if l.history[k] != DVec3::ZERO {
                    out.push(ContactRecord {
                        i: i as u32,
                        j: l.partner[k] as i64,
                        xi: l.history[k],
                    });
                }
            }
        }
        let nw = self.walls.planes.len();
        for (n, xi) in self.walls.history.iter().enumerate() {
            if *xi != DVec3::ZERO {
                out.push(ContactRecord {
                    i: (n / nw) as u32,
                    j: -1 - self.walls.ids[n % nw] as i64,
                    xi: *xi,
                });
            }
        }
        out
    }

    /// Fixes the grains `ids` in place for good (the bed CSV's `fixed` column): their
    /// velocities are zeroed and they are never integrated (see [`Sleep::fix`]).
    /// Adding or removing grains afterwards resets the sleep state, and with it this.
    pub fn fix_grains(&mut self, ids: &[u32]) {
        for &i in ids {
            let i = i as usize;
            self.grains.vel[i] = DVec3::ZERO;
            self.grains.omega[i] = DVec3::ZERO;
            // Glued in place: an infinite mass to every contact, as a wall has.
            self.grains.inv_mass[i] = 0.0;
            self.grains.inv_inertia[i] = 0.0;
            self.sleep.fix(i);
        }
    }

    /// Restores saved tangential histories (see [`World::contact_records`]); a record
    /// whose pair is not in contact range is refused with its row.
    pub fn restore_contacts(&mut self, records: &[ContactRecord]) -> Result<(), String> {
        let n = self.grains.len();
        let nw = self.walls.planes.len();
        for (row, c) in records.iter().enumerate() {
            let i = c.i as usize;
            if i >= n {
                return Err(format!(
                    "contact row {}: grain {i} is not in the bed ({n} grains)",
                    row + 1
                ));
            }
            if c.j < 0 {
                let id = -1 - c.j;
                if id >= WallName::ALL.len() as i64 {
                    return Err(format!(
                        "contact row {}: wall {id} does not exist (walls 0–{})",
                        row + 1,
                        WallName::ALL.len() - 1
                    ));
                }
                // A history against a wall this run does not have is dropped: the
                // wall is gone.
                let Some(w) = self.walls.ids.iter().position(|&k| k as i64 == id) else {
                    continue;
                };
                self.walls.history[i * nw + w] = c.xi;
                self.walls.live[i] |= 1 << w;
                continue;
            }
            let l = &mut self.neighbours;
            let (s, e) = (l.start[i] as usize, l.start[i + 1] as usize);
            match l.partner[s..e].binary_search(&(c.j as u32)) {
                Ok(k) => l.history[s + k] = c.xi,
                Err(_) => {
                    return Err(format!(
                        "contact row {}: grains {i} and {} are not neighbours",
                        row + 1,
                        c.j
                    ))
                }
            }
        }
        Ok(())
    }

    /// Share of the grains awake (0–1).
    pub fn awake_fraction(&self) -> f64 {
        self.sleep.awake_fraction()
    }

    /// Kinetic energy of everything that moves (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.grains.kinetic_energy()
            + self
                .detectors
                .iter()
                .map(|d| d.kinetic_energy())
                .sum::<f64>()
            + self.tether.as_ref().map_or(0.0, |t| t.kinetic_energy())
    }

    /// FNV-1a hash of the bit patterns of the full dynamic state: grains, every
    /// contact history, detectors and tether.
    pub fn state_hash(&self) -> u64 {
        let mut h = StateHasher::new();
        h.f64(self.time_s);
        let g = &self.grains;
        for i in 0..g.len() {
            h.vec(g.pos[i]);
            h.vec(g.vel[i]);
            h.vec(g.omega[i]);
        }
        for x in &self.neighbours.history {
            h.vec(*x);
        }
        for x in &self.walls.history {
            h.vec(*x);
        }
        for d in &self.detectors {
            h.vec(d.position());
            h.vec(d.momentum);
            h.vec(d.angular_momentum);
            h.f64(d.pose.real.x);
            h.f64(d.pose.real.y);
            h.f64(d.pose.real.z);
            h.f64(d.pose.real.w);
        }
        for dh in &self.detector_history {
            for (j, xi) in &dh.grains {
                h.f64(*j as f64);
                h.vec(*xi);
            }
            for xi in &dh.walls {
                h.vec(*xi);
            }
        }
        h.vec(self.detector_pair_xi);
        for ((a, q), p) in self
            .sleep
            .awake
            .iter()
            .zip(&self.sleep.quiet)
            .zip(&self.sleep.quiet_from)
        {
            h.f64(*a as f64);
            h.f64(*q as f64);
            h.vec(*p);
        }
        if let Some(t) = &self.tether {
            for (p, v) in t.pos.iter().zip(&t.vel) {
                h.vec(*p);
                h.vec(*v);
            }
            for c in t.contacts() {
                h.f64(c.grain as f64);
                h.f64(c.rod as f64);
                h.vec(c.xi);
            }
        }
        h.finish()
    }
}

impl World {
    /// Bytes held by the grains, the neighbour list and the wall histories.
    pub fn memory_bytes(&self) -> usize {
        let v3 = std::mem::size_of::<DVec3>();
        let g = &self.grains;
        g.pos.capacity() * v3 * 5
            + (g.roll.capacity()
                + g.radius.capacity()
                + g.inv_mass.capacity()
                + g.inv_inertia.capacity())
                * 8
            + self.neighbours.memory_bytes()
            + self.walls.history.capacity() * v3
            + self.walls.live.capacity()
            + self.walls.candidates.capacity() * 4
            + self.sleep.awake.capacity() * 6
            + self.sleep.awake_list.capacity() * 4
    }
}
