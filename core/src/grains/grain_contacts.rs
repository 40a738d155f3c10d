//! The grain–grain contact stage: Hertz–Mindlin over the Verlet list, with each
//! pair's history walked in list order, for every pair with at least one awake grain
//! (see [`crate::grains::sleep`]); and the read-only evaluation of a sleeping grain's frozen
//! contacts for its wake check.

use crate::contact::contact_site::ContactStats;
use crate::contact::hertz_mindlin::hertz_energy;
use crate::contact::material::PairConstants;
use crate::grains::contact_context::ContactContext;
use crate::grains::grain_pair::{
    ball, grain_pair_load, grain_pair_load2, Balls2, PairLoad, Touch, Touch2,
};
use crate::grains::neighbour_grid::NeighbourList;
use crate::grains::sleep::Sleep;
use crate::grains::{GrainLoads, GrainSlices, Grains};
use crate::math::lanes::V2;
use crate::math::prefetch::prefetch;
use crate::math::select;
use glam::DVec3;

/// Hertz–Mindlin between grains i and j (the pair's row owner i, its history `xi`),
/// or None when they do not touch: the load and the overlap (m).
#[inline(always)]
pub fn pair_load(
    g: &Grains,
    i: usize,
    j: usize,
    c: &PairConstants,
    xi: &mut DVec3,
    dt: f64,
) -> Option<(PairLoad, f64)> {
    let v = g.slices();
    let d = v.pos[i] - v.pos[j];
    let rsum = v.radius[i] + v.radius[j];
    let d2 = d.length_squared();
    if d2 >= rsum * rsum {
        return None;
    }
    let dist = d2.sqrt();
    let overlap = rsum - dist;
    let l = grain_pair_load(
        c,
        &ball(&v, i),
        &ball(&v, j),
        Touch { d, dist, overlap },
        xi,
        dt,
    );
    Some((l, overlap))
}

/// Grain–grain contacts of one material pair: adds forces, torques and rolling
/// limits to both grains of each touching pair with at least one awake grain, and
/// clears the history of such listed pairs that do not touch. Sleeping grains that
/// feel a force are noted in `sleep` for their wake check.
///
/// Each pair goes through the grain–grain kernel ([`grain_pair_load`]); the grains'
/// state is read through slices apart from the accumulators it writes, so the
/// compiler keeps a row's own values in registers.
pub fn grain_grain_contacts(ctx: &mut ContactContext, list: &mut NeighbourList, c: &PairConstants) {
    let n = ctx.grains.len();
    if list.start.len() != n + 1 {
        return;
    }
    let (v, acc) = ctx.grains.split();
    let mut s = Stage {
        any_asleep: ctx.sleep.state.awake_list.len() < n,
        prefetch: n >= PREFETCH_MIN_GRAINS,
        v,
        acc,
        c,
        dt: ctx.dt,
        stats: &mut *ctx.stats,
        sleep: &mut *ctx.sleep,
    };
    stage(&mut s, list);
}

/// What the grain–grain stage works on.
struct Stage<'a> {
    v: GrainSlices<'a>,
    acc: GrainLoads<'a>,
    c: &'a PairConstants,
    dt: f64,
    stats: &'a mut ContactStats,
    sleep: &'a mut Sleep,
    /// Whether some grain sleeps (then sleeping grains are noted and visited).
    any_asleep: bool,
    /// Whether the row loop prefetches partners (large beds).
    prefetch: bool,
}

/// The rows of the awake grains, and the pairs whose row owner sleeps.
fn stage(s: &mut Stage, list: &mut NeighbourList) {
    let (v, c, dt) = (s.v, s.c, s.dt);
    let NeighbourList {
        start,
        partner,
        history,
        rev_start,
        rev,
        ..
    } = list;
    // Relative rolling friction (not the default) has no two-lane kernel: each
    // touching pair is then evaluated alone as soon as it is found.
    let mut q = Queue {
        paired: !c.relative_rolling,
        ..Queue::default()
    };
    for a in 0..s.sleep.state.awake_list.len() {
        let i = s.sleep.state.awake_list[a] as usize;
        let (b, e) = (start[i] as usize, start[i + 1] as usize);
        // Row i: the pairs (i, j > i), whatever j's state.
        row_paired(s, &mut q, i, partner, b, e, history);
        q.close(s, i);
        // Pairs (h < i, i) whose row owner h sleeps (an awake h visits them itself).
        if s.any_asleep {
            let (pi, ri) = (v.pos[i], v.radius[i]);
            for &(h, k) in &rev[rev_start[i] as usize..rev_start[i + 1] as usize] {
                let (h, k) = (h as usize, k as usize);
                if s.sleep.is_awake(h) {
                    continue;
                }
                let d = v.pos[h] - pi;
                let rsum = v.radius[h] + ri;
                let d2 = d.length_squared();
                if d2 >= rsum * rsum {
                    history[k] = DVec3::ZERO;
                    continue;
                }
                let dist = d2.sqrt();
                let overlap = rsum - dist;
                let (bh, bi) = (ball(&v, h), ball(&v, i));
                let load =
                    grain_pair_load(c, &bh, &bi, Touch { d, dist, overlap }, &mut history[k], dt);
                q.hold(
                    s,
                    Held {
                        h,
                        i,
                        load,
                        overlap,
                    },
                );
            }
        }
    }
    q.flush(s, history);
}

/// Row i (slots `b..e` of the list `partner`) into the queue: its touching pairs go
/// two at a time through the two-lane kernel (with the next row's when the row has
/// an odd number), the others have their history cleared.
#[inline(always)]
fn row_paired(
    s: &mut Stage,
    q: &mut Queue,
    i: usize,
    partner: &[u32],
    b: usize,
    e: usize,
    history: &mut [DVec3],
) {
    let v = s.v;
    let (pi, ri) = (v.pos[i], v.radius[i]);
    for k in b..e {
        // The partners are scattered through the grains' arrays, and at full scale
        // those are larger than the cache: ask for a later slot's partner now.
        if s.prefetch {
            if let Some(&jn) = partner.get(k + PREFETCH_AHEAD) {
                let jn = jn as usize;
                prefetch(v.pos, jn);
                prefetch(v.vel, jn);
                prefetch(v.omega, jn);
                prefetch(s.acc.force, jn);
                prefetch(s.acc.torque, jn);
            }
        }
        let j = partner[k] as usize;
        let d = pi - v.pos[j];
        let rsum = ri + v.radius[j];
        let d2 = d.length_squared();
        if d2 >= rsum * rsum {
            history[k] = DVec3::ZERO;
            continue;
        }
        let dist = d2.sqrt();
        let t = Touch {
            d,
            dist,
            overlap: rsum - dist,
        };
        q.push(s, Waiting { i, j, k, t }, history);
    }
}

/// How many list slots ahead of the one in hand the row loop asks for a partner's
/// state and accumulators.
const PREFETCH_AHEAD: usize = 16;

/// From this many grains on the row loop prefetches: the arrays it reads of a
/// partner (about 150 bytes per grain) then outgrow a 1 MB cache. In smaller beds
/// the hints only cost instructions (measured: 0.96× on the 7,000-grain bench bed,
/// 1.07× on the 162,249-grain full bed).
const PREFETCH_MIN_GRAINS: usize = 16_384;

/// A touching pair (i, j) of row i, at slot k of the list, waiting for a second one
/// to share the two-lane kernel.
#[derive(Clone, Copy)]
struct Waiting {
    i: usize,
    j: usize,
    k: usize,
    t: Touch,
}

/// The load of a pair (h, i) whose row owner h sleeps, evaluated after row i (for
/// i's wake of h), to be added once the loads before it are in.
#[derive(Clone, Copy)]
struct Held {
    h: usize,
    i: usize,
    load: PairLoad,
    overlap: f64,
}

/// A row closed while a pair waited: its grain, and the end of its held loads in
/// [`Queue::held`].
#[derive(Clone, Copy)]
struct Closed {
    row: u32,
    held_end: u32,
}

/// The loads waiting to be added in the rows' order: at most one touching pair not
/// yet evaluated, the rows closed after it (their sums go to their grains once the
/// pair's load is in), each followed by the loads of its pairs with sleeping row
/// owners, and the running sums of the row being added. So a pair waits across rows
/// for a second one whether or not some grain sleeps, and every accumulator gets its
/// terms in the same order as if each were added at once.
#[derive(Default)]
struct Queue {
    /// Whether pairs share the two-lane kernel (else each goes alone at once).
    paired: bool,
    waiting: Option<Waiting>,
    closed: Vec<Closed>,
    held: Vec<Held>,
    fi: DVec3,
    ti: DVec3,
    roll_i: f64,
}

impl Queue {
    /// The touching pair `p`: waits for a partner, or goes with the waiting one
    /// through the two-lane kernel; either way loads are added in the rows' order.
    #[inline(always)]
    fn push(&mut self, s: &mut Stage, p: Waiting, history: &mut [DVec3]) {
        let Some(w) = self.waiting.take() else {
            self.waiting = Some(p);
            if !self.paired {
                self.flush(s, history);
            }
            return;
        };
        let v = s.v;
        let a = Balls2::pair(&ball(&v, w.i), &ball(&v, p.i));
        let b = Balls2::pair(&ball(&v, w.j), &ball(&v, p.j));
        let l = grain_pair_load2(
            s.c,
            &a,
            &b,
            Touch2::pair(&w.t, &p.t),
            V2::pair(history[w.k], history[p.k]),
            s.dt,
        );
        history[w.k] = l.xi.lane(0);
        history[p.k] = l.xi.lane(1);
        let lane = |q: usize| PairLoad {
            force: l.force.lane(q),
            torque_i: l.torque_a.lane(q),
            torque_j: l.torque_b.lane(q),
            roll: [l.roll_a.get(q), l.roll_b.get(q)],
        };
        self.add_pair(s, w.i, w.j, &lane(0), w.t.overlap);
        self.add_closed(s);
        self.add_pair(s, p.i, p.j, &lane(1), p.t.overlap);
    }

    /// Row i is done: its sums go to grain i, now or after the waiting pair's.
    #[inline(always)]
    fn close(&mut self, s: &mut Stage, i: usize) {
        if self.waiting.is_some() {
            self.closed.push(Closed {
                row: i as u32,
                held_end: self.held.len() as u32,
            });
        } else {
            self.add_row(s, i);
        }
    }

    /// The load of a pair with a sleeping row owner, after the row just closed: added
    /// now, or after that row's sums.
    #[inline(always)]
    fn hold(&mut self, s: &mut Stage, p: Held) {
        match self.closed.last_mut() {
            Some(last) => {
                self.held.push(p);
                last.held_end = self.held.len() as u32;
            }
            None => add_held(s, &p),
        }
    }

    /// Evaluates a waiting pair alone and adds everything.
    #[inline(always)]
    fn flush(&mut self, s: &mut Stage, history: &mut [DVec3]) {
        if let Some(w) = self.waiting.take() {
            let v = s.v;
            let l = grain_pair_load(
                s.c,
                &ball(&v, w.i),
                &ball(&v, w.j),
                w.t,
                &mut history[w.k],
                s.dt,
            );
            self.add_pair(s, w.i, w.j, &l, w.t.overlap);
            self.add_closed(s);
        }
    }

    #[inline(always)]
    fn add_row(&mut self, s: &mut Stage, i: usize) {
        s.acc.force[i] += self.fi;
        s.acc.torque[i] += self.ti;
        s.acc.roll[i] += self.roll_i;
        (self.fi, self.ti, self.roll_i) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    }

    /// Adds the load `l` of pair (i, j) overlapping by `overlap`.
    #[inline(always)]
    fn add_pair(&mut self, s: &mut Stage, i: usize, j: usize, l: &PairLoad, overlap: f64) {
        self.fi += l.force;
        self.ti += l.torque_i;
        self.roll_i += l.roll[0];
        s.acc.force[j] -= l.force;
        s.acc.torque[j] += l.torque_j;
        s.acc.roll[j] += l.roll[1];
        s.stats
            .record(overlap, select::min(s.v.radius[i], s.v.radius[j]), i);
        if s.any_asleep {
            s.sleep.touch(j);
        }
    }

    /// Rows closed while a pair waited, each with its held loads.
    #[inline(always)]
    fn add_closed(&mut self, s: &mut Stage) {
        let mut from = 0;
        for r in 0..self.closed.len() {
            let Closed { row, held_end } = self.closed[r];
            self.add_row(s, row as usize);
            for p in &self.held[from..held_end as usize] {
                add_held(s, p);
            }
            from = held_end as usize;
        }
        self.closed.clear();
        self.held.clear();
    }
}

/// Adds the load of pair (h, i), h asleep, to both grains, and notes h's wake check.
#[inline(always)]
fn add_held(s: &mut Stage, p: &Held) {
    let Held {
        h,
        i,
        load: l,
        overlap,
    } = *p;
    s.acc.force[h] += l.force;
    s.acc.torque[h] += l.torque_i;
    s.acc.roll[h] += l.roll[0];
    s.acc.force[i] -= l.force;
    s.acc.torque[i] += l.torque_j;
    s.acc.roll[i] += l.roll[1];
    s.stats
        .record(overlap, select::min(s.v.radius[i], s.v.radius[h]), i);
    s.sleep.touch(h);
}

/// The load on sleeping grain `i` from its contacts with other sleeping grains,
/// evaluated without changing their histories: (force N, torque N·m, rolling limit
/// N·m).
pub fn frozen_grain_load(
    g: &Grains,
    list: &NeighbourList,
    c: &PairConstants,
    dt: f64,
    sleep: &Sleep,
    i: usize,
) -> (DVec3, DVec3, f64) {
    let (mut f, mut t, mut roll) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    for k in list.start[i] as usize..list.start[i + 1] as usize {
        let j = list.partner[k] as usize;
        if sleep.is_awake(j) {
            continue;
        }
        let mut xi = list.history[k];
        if let Some((l, _)) = pair_load(g, i, j, c, &mut xi, dt) {
            f += l.force;
            t += l.torque_i;
            roll += l.roll[0];
        }
    }
    for r in list.rev_start[i] as usize..list.rev_start[i + 1] as usize {
        let (h, k) = list.rev[r];
        let h = h as usize;
        if sleep.is_awake(h) {
            continue;
        }
        let mut xi = list.history[k as usize];
        if let Some((l, _)) = pair_load(g, h, i, c, &mut xi, dt) {
            f -= l.force;
            t += l.torque_j;
            roll += l.roll[1];
        }
    }
    (f, t, roll)
}

/// Elastic energy stored in all grain–grain contacts (J).
pub fn grain_grain_energy(g: &Grains, list: &NeighbourList, c: &PairConstants) -> f64 {
    let mut u = 0.0;
    for i in 0..g.len() {
        for k in list.start[i] as usize..list.start[i + 1] as usize {
            let j = list.partner[k] as usize;
            let rsum = g.radius[i] + g.radius[j];
            let dist = (g.pos[i] - g.pos[j]).length();
            if dist < rsum {
                u += hertz_energy(c, rsum - dist, g.radius[i] * g.radius[j] / rsum);
            }
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::material::{Material, PairProps, Partner};
    use crate::grains::GrainRecord;
    use crate::params::{Conventions, RollingModel};

    /// Two grains of radius 10 mm overlapping by 0.1 mm along x, spinning about z
    /// at 2 and 1 rad/s.
    fn pair() -> Grains {
        let rec = |x: f64, w: f64| GrainRecord {
            pos: DVec3::new(x, 0.0, 0.0),
            radius: 0.01,
            vel: DVec3::ZERO,
            omega: DVec3::new(0.0, 0.0, w),
        };
        Grains::from_records(&[rec(0.0, 2.0), rec(0.0199, 1.0)], &Material::GRAIN)
    }

    fn grain_pair_constants() -> PairConstants {
        PairConstants::new(
            &Material::GRAIN,
            Partner::Body(Material::GRAIN),
            &PairProps::GRAIN_GRAIN,
        )
    }

    /// Rolling friction between two grains. Own spin (EDEM type A, core/docs/model.md): each
    /// grain gets the rolling limit μr |Fn| (r − δ/2). Relative (LIGGGHTS cdt): the torque
    /// μr |Fn| R* against ωi − ωj, equal and opposite, with |Fn| = 4/3 E* √R* δ^{3/2}
    /// (closed-form Hertz) and no rolling limit.
    #[test]
    fn rolling_friction_of_a_grain_pair_under_both_models() {
        let g = pair();
        let base = grain_pair_constants();
        let relative = base.with_conventions(&Conventions {
            rolling_model: RollingModel::Relative,
            ..Conventions::default()
        });
        let (delta, r_eff): (f64, f64) = (1e-4, 0.005);
        let fn_hertz = 4.0 / 3.0 * base.e_star * r_eff.sqrt() * delta * delta.sqrt();
        let dt = 1e-6;
        let (mut xi_own, mut xi_rel) = (DVec3::ZERO, DVec3::ZERO);
        let own = pair_load(&g, 0, 1, &base, &mut xi_own, dt)
            .expect("touching")
            .0;
        let rel = pair_load(&g, 0, 1, &relative, &mut xi_rel, dt)
            .expect("touching")
            .0;
        let lever = 0.01 - 0.5 * delta;
        let want_limit = base.rolling_friction * fn_hertz * lever;
        for b in own.roll {
            assert!(
                (b - want_limit).abs() < 1e-6 * want_limit,
                "own-spin rolling limit {b} against μr Fn (r − δ/2) = {want_limit}"
            );
        }
        assert_eq!(
            rel.roll,
            [0.0, 0.0],
            "the relative model keeps no rolling limit"
        );
        // The tangential forces are the same in both: the difference is the torque.
        let (ti, tj) = (rel.torque_i - own.torque_i, rel.torque_j - own.torque_j);
        let want = DVec3::new(0.0, 0.0, -base.rolling_friction * fn_hertz * r_eff);
        println!("relative rolling torque on i: {ti}, on j: {tj}; closed form {want}");
        assert!((ti - want).length() < 1e-6 * want.length(), "τi = {ti}");
        assert!((tj + want).length() < 1e-6 * want.length(), "τj = {tj}");
    }

    /// The spins' lever in the contact velocity: r − δ/2 (core/docs/model.md) or the radius
    /// (LAMMPS, `conventions.contact_velocity_lever = "full_radius"`). Without
    /// sliding, the tangential force is linear in that velocity, so the torques of
    /// the two conventions stand in the ratio (r − δ/2) / r.
    #[test]
    fn full_radius_lever_scales_the_tangential_force_by_r_over_the_contact_lever() {
        use crate::params::VelocityLever;
        let g = pair();
        let base = grain_pair_constants();
        let lammps = base.with_conventions(&Conventions {
            contact_velocity_lever: VelocityLever::FullRadius,
            ..Conventions::default()
        });
        let (mut x0, mut x1) = (DVec3::ZERO, DVec3::ZERO);
        let own = pair_load(&g, 0, 1, &base, &mut x0, 1e-6)
            .expect("touching")
            .0;
        let full = pair_load(&g, 0, 1, &lammps, &mut x1, 1e-6)
            .expect("touching")
            .0;
        let ratio = own.torque_i.z / full.torque_i.z;
        let want = (0.01 - 0.5e-4) / 0.01;
        println!("torque ratio {ratio:.9} against (r − δ/2)/r = {want:.9}");
        assert!((ratio - want).abs() < 1e-9, "ratio {ratio}, want {want}");
        assert_eq!(
            own.force.x, full.force.x,
            "the normal force does not change"
        );
    }
}
