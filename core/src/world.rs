//! The world: grains, walls, detectors and tether, and [`World::step`], which reads as
//! the list of its stages.

use crate::contacts::{grain_grain_contacts, ContactStats};
use crate::grains::{GrainRecord, Grains};
use crate::hash::StateHasher;
use crate::integrate::integrate_grains;
use crate::material::{PairConstants, Partner};
use crate::neighbour_grid::NeighbourList;
use crate::params::{InvalidField, Scenario};
use crate::time_step::{self, PairCheck, StepChoice};
use crate::walls::{grain_wall_contacts, groove_planes, Walls};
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constants {
    /// Grain–grain.
    pub grain_grain: PairConstants,
    /// Grain–wall.
    pub grain_wall: PairConstants,
}

impl Constants {
    /// From the scenario's materials and pair table.
    pub fn new(s: &Scenario) -> Self {
        let gm = s.grains.material;
        Constants {
            grain_grain: PairConstants::new(&gm, Partner::Body(gm), &s.pairs.grain_grain),
            grain_wall: PairConstants::new(&gm, Partner::Wall, &s.pairs.grain_wall),
        }
    }
}

/// Everything that is simulated.
#[derive(Clone, Debug)]
pub struct World {
    /// The scenario the world was built from.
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
}

impl World {
    /// Builds a world from a validated scenario and its grains.
    pub fn new(scenario: &Scenario, grains: &[GrainRecord]) -> Result<World, InvalidField> {
        scenario.validate()?;
        let gm = scenario.grains.material;
        let grains = Grains::from_records(grains, &gm);
        let planes = if scenario.groove.walls {
            groove_planes(scenario.groove.length_x_m, scenario.groove.width_z_m)
        } else {
            Vec::new()
        };
        let walls = Walls::new(planes, grains.len());
        let constants = Constants::new(scenario);
        let step_choice = Self::choose_step(scenario, &grains, &constants)?;
        let r_min = if grains.is_empty() {
            0.5 * scenario.grains.diameter_m
        } else {
            grains.min_radius()
        };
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
        };
        w.update_neighbours();
        Ok(w)
    }

    fn choose_step(s: &Scenario, g: &Grains, c: &Constants) -> Result<StepChoice, InvalidField> {
        let (r, m) = if g.is_empty() {
            let r = 0.5 * s.grains.diameter_m * (1.0 - s.grains.diameter_spread);
            (
                r,
                s.grains.material.density_kg_m3 * 4.0 / 3.0 * core::f64::consts::PI * r * r * r,
            )
        } else {
            let i = (0..g.len())
                .min_by(|&a, &b| g.radius[a].total_cmp(&g.radius[b]))
                .unwrap_or(0);
            (g.radius[i], g.mass(i))
        };
        let grain_speed = g.vel.iter().map(|v| v.length()).fold(0.0, f64::max);
        let det_speed = if s.detectors.enabled {
            DVec3::from_array(s.detectors.velocity_m_s).length()
        } else {
            0.0
        };
        let speed = s
            .time_step
            .max_speed_m_s
            .unwrap_or(grain_speed.max(det_speed).max(0.05));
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
        self.update_neighbours();
        self.grain_contacts(&mut stats);
        self.check_overlaps(&stats)?;
        self.integrate()?;
        self.stats = stats;
        self.steps += 1;
        self.time_s = self.steps as f64 * self.dt;
        Ok(())
    }

    /// Stage 1, neighbour grid: rebuilds the Verlet list when a grain moved more than
    /// half the skin.
    fn update_neighbours(&mut self) {
        let r_max = self.grains.max_radius();
        if self
            .neighbours
            .update(&self.grains.pos, &self.grains.radius, r_max)
        {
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
        );
        grain_wall_contacts(
            &mut self.grains,
            &mut self.walls,
            &self.constants.grain_wall,
            dt,
            stats,
        );
    }

    /// Stage 3, integrate: symplectic Euler kick and drift of the grains.
    fn integrate(&mut self) -> Result<(), StepError> {
        if let Some(i) =
            integrate_grains(&mut self.grains, self.gravity, self.damping_per_s, self.dt)
        {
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
        Ok(())
    }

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

    /// Keeps only the grains with `keep[i]`; contact histories are dropped.
    pub fn retain_grains(&mut self, keep: &[bool]) {
        self.grains.retain(keep, &self.scenario.grains.material);
        self.neighbours.invalidate();
        self.walls.reset_history(self.grains.len());
    }

    /// Appends grains (pouring); existing contact histories are kept.
    pub fn add_grains(&mut self, records: &[GrainRecord]) {
        for r in records {
            self.grains.push(r, &self.scenario.grains.material);
        }
        self.walls.grow(self.grains.len());
        self.neighbours.force_rebuild();
    }

    /// Kinetic energy of everything that moves (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.grains.kinetic_energy()
    }

    /// FNV-1a hash of the bit patterns of the full dynamic state.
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
    }
}
