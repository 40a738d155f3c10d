//! Neighbour search: a cell grid binned by counting sort, and a Verlet list with a
//! skin that carries each pair's contact history.
//!
//! Everything here is deterministic (cells and neighbour lists are ordered by grain
//! index; no hashing) and scales linearly with the grain count. The list is rebuilt
//! only when some grain has moved more than half the skin since the last build, and
//! then only the rows near grains that moved: a row whose grain and neighbours all
//! kept their positions is kept as it is, which is bit for bit what searching it
//! again would write (rows are sorted, so a row depends only on those positions).
//! Buffers are reused, so a warmed-up list allocates nothing.

use glam::DVec3;

/// A uniform grid of cubic cells over the grains' bounding box, built by counting sort.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct CellGrid {
    origin: DVec3,
    inv_cell: f64,
    cell: f64,
    dims: [usize; 3],
    /// Start of each cell's items in `items` (len = cells + 1).
    cell_start: Vec<u32>,
    /// Grain indices ordered by cell, ascending within a cell.
    items: Vec<u32>,
    cell_of: Vec<u32>,
    next: Vec<u32>,
    /// Centre and radius of each grain of `items`, in the same order (m), so that a
    /// rebuild scans a cell's grains contiguously: filled by [`CellGrid::build_packed`],
    /// scratch, not state.
    #[serde(skip)]
    packed: Vec<[f64; 4]>,
}

impl CellGrid {
    /// Bins `pos` into cells of edge at least `min_cell` (m).
    pub fn build(&mut self, pos: &[DVec3], min_cell: f64) {
        let n = pos.len();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in pos {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if n == 0 {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let mut cell = min_cell.max(1e-9);
        let ext = hi - lo;
        // Keep the cell count proportional to the grain count, whatever the spread.
        let max_cells = 4 * n + 64;
        let dims = loop {
            let d = [
                (ext.x / cell) as usize + 1,
                (ext.y / cell) as usize + 1,
                (ext.z / cell) as usize + 1,
            ];
            if d[0].saturating_mul(d[1]).saturating_mul(d[2]) <= max_cells {
                break d;
            }
            cell *= 1.25;
        };
        self.origin = lo;
        self.cell = cell;
        self.inv_cell = 1.0 / cell;
        self.dims = dims;
        let cells = dims[0] * dims[1] * dims[2];
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        self.cell_of.clear();
        for p in pos {
            let c = self.cell_index(*p);
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.items.clear();
        self.items.resize(n, 0);
        // Counting sort: `next` walks each cell's slots in grain order.
        self.next.clear();
        self.next.extend_from_slice(&self.cell_start);
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            self.items[self.next[c] as usize] = i as u32;
            self.next[c] += 1;
        }
    }

    /// [`CellGrid::build`], and the grains' centres and radii `radius` copied in cell
    /// order for [`CellGrid::for_each_packed_in_box`].
    pub fn build_packed(&mut self, pos: &[DVec3], radius: &[f64], min_cell: f64) {
        self.build(pos, min_cell);
        self.packed.clear();
        self.packed.extend(self.items.iter().map(|&i| {
            let (p, r) = (pos[i as usize], radius[i as usize]);
            [p.x, p.y, p.z, r]
        }));
    }

    /// As [`CellGrid::for_each_in_box`], with each grain's centre and radius as the
    /// last [`CellGrid::build_packed`] copied them.
    #[inline(always)]
    pub fn for_each_packed_in_box(
        &self,
        lo: DVec3,
        hi: DVec3,
        mut f: impl FnMut(usize, DVec3, f64),
    ) {
        if self.items.is_empty() || self.packed.len() != self.items.len() {
            return;
        }
        self.runs_in_box(lo, hi, |s, e| {
            for (&g, q) in self.items[s..e].iter().zip(&self.packed[s..e]) {
                f(g as usize, DVec3::new(q[0], q[1], q[2]), q[3]);
            }
        });
    }

    /// Calls `f(start, end)` with each run of `items` whose cells overlap the box
    /// [lo, hi] (a row of cells along x is one run), in a fixed order.
    #[inline(always)]
    fn runs_in_box(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(usize, usize)) {
        let a = self.coords(lo);
        let b = self.coords(hi);
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let s = self.cell_start[row + a[0]] as usize;
                let e = self.cell_start[row + b[0] + 1] as usize;
                f(s, e);
            }
        }
    }

    #[inline(always)]
    fn coords(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) * self.inv_cell;
        [
            (q.x.max(0.0) as usize).min(self.dims[0] - 1),
            (q.y.max(0.0) as usize).min(self.dims[1] - 1),
            (q.z.max(0.0) as usize).min(self.dims[2] - 1),
        ]
    }

    #[inline(always)]
    fn cell_index(&self, p: DVec3) -> usize {
        let [x, y, z] = self.coords(p);
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// Calls `f` with every grain binned in a cell that overlaps the box [lo, hi], in
    /// a fixed order.
    pub fn for_each_in_box(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(usize)) {
        if self.items.is_empty() {
            return;
        }
        let ext = self.origin
            + DVec3::new(
                self.dims[0] as f64,
                self.dims[1] as f64,
                self.dims[2] as f64,
            ) * self.cell;
        if hi.x < self.origin.x
            || hi.y < self.origin.y
            || hi.z < self.origin.z
            || lo.x > ext.x
            || lo.y > ext.y
            || lo.z > ext.z
        {
            return;
        }
        self.runs_in_box(lo, hi, |s, e| {
            for &g in &self.items[s..e] {
                f(g as usize);
            }
        });
    }

    /// Edge of one cell (m).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }
}

/// Verlet neighbour list in compressed-row form: for grain i, the grains j > i within
/// ri + rj + skin, ascending, each with its pair's tangential history ξ (m).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList {
    /// Skin distance (m) added to the contact distance.
    pub skin: f64,
    /// Row starts (len = grains + 1).
    pub start: Vec<u32>,
    /// Partner indices j.
    pub partner: Vec<u32>,
    /// Tangential displacement history ξ of each pair (m); zero when not in contact.
    pub history: Vec<DVec3>,
    /// The cell grid of the last build.
    pub grid: CellGrid,
    /// Start of each grain's entries in `rev` (len = grains + 1).
    pub rev_start: Vec<u32>,
    /// For grain j, the pairs (i, k) with i < j in whose row j is listed: row i and
    /// slot k of `partner`/`history`, ascending by i. Lets a grain find the pairs it
    /// is the partner of (the sleeping-grain stages need them).
    pub rev: Vec<(u32, u32)>,
    ref_pos: Vec<DVec3>,
    /// Work buffers of a rebuild: not state, so not saved with it.
    #[serde(skip)]
    scratch: ListScratch,
    /// Number of builds so far.
    pub builds: u64,
    valid: bool,
    /// The search reach of the last build (m): rows are kept only for the same reach.
    #[serde(skip)]
    last_reach: f64,
    /// Whether a grain moved more than half the skin in the last step, as the
    /// integrator found while it moved them; `None` when unknown (then the next
    /// update checks every moving grain itself). Not state. Code that moves grains
    /// between steps (not through the step) calls [`NeighbourList::force_rebuild`].
    #[serde(skip)]
    moved: Option<bool>,
}

/// The lists a rebuild writes before they replace the live ones.
#[derive(Clone, Debug, Default)]
struct ListScratch {
    start: Vec<u32>,
    partner: Vec<u32>,
    history: Vec<DVec3>,
    /// Grains whose position changed since the last build.
    moved: Vec<u32>,
    /// Rows that must be searched again (the others are kept).
    dirty: Vec<bool>,
}

/// A rebuild searches every row again when more than this share of the grains moved:
/// marking the rows near each moved grain would then cost more than it saves.
const REUSE_MAX_MOVED_SHARE: f64 = 0.25;

impl NeighbourList {
    /// A list with skin `skin` (m), built on the first [`NeighbourList::update`].
    pub fn new(skin: f64) -> Self {
        NeighbourList {
            skin,
            ..Default::default()
        }
    }

    /// Forces a rebuild at the next update (after grains are added or removed; the
    /// history is dropped).
    pub fn invalidate(&mut self) {
        self.valid = false;
        self.moved = None;
        self.start.clear();
        self.partner.clear();
        self.history.clear();
        self.rev_start.clear();
        self.rev.clear();
    }

    /// Rebuilds at the next update, keeping the history of existing rows.
    pub fn force_rebuild(&mut self) {
        self.ref_pos.clear();
        self.moved = None;
    }

    /// The positions at the last build and the squared displacement beyond which a
    /// grain has moved too far (m, m²), for the integrator to check each grain it
    /// moves; `None` while the list is not built for `n` grains.
    pub fn reference(&self, n: usize) -> Option<(&[DVec3], f64)> {
        (self.valid && self.ref_pos.len() == n)
            .then(|| (&self.ref_pos[..], 0.25 * self.skin * self.skin))
    }

    /// Notes what the integrator found (see [`NeighbourList::reference`]).
    pub fn note_moved(&mut self, far: Option<bool>) {
        self.moved = far;
    }

    /// Takes what the integrator found in the last step, if anything.
    pub fn take_moved(&mut self) -> Option<bool> {
        self.moved.take()
    }

    /// Rebuilds the list if needed; returns true when it did.
    pub fn update(&mut self, pos: &[DVec3], radius: &[f64], max_radius: f64) -> bool {
        if !self.moved_too_far(pos, 0..pos.len() as u32) {
            return false;
        }
        self.rebuild(pos, radius, max_radius);
        true
    }

    fn rebuild(&mut self, pos: &[DVec3], radius: &[f64], max_radius: f64) {
        let n = pos.len();
        let reach = 2.0 * max_radius + self.skin;
        self.grid.build_packed(pos, radius, reach);
        let reuse = self.mark_dirty_rows(pos, reach);
        self.scratch.start.clear();
        self.scratch.partner.clear();
        self.scratch.history.clear();
        // Rows of grains that were already listed keep their pairs' history (grains
        // are only ever appended between invalidations).
        let old_rows = if self.valid {
            self.start.len().saturating_sub(1)
        } else {
            0
        };
        for i in 0..n {
            self.scratch.start.push(self.scratch.partner.len() as u32);
            if reuse && !self.scratch.dirty[i] {
                // Its grain and every grain within reach kept their positions: the
                // row (pairs and their history) is what a search would give again.
                let (os, oe) = (self.start[i] as usize, self.start[i + 1] as usize);
                self.scratch
                    .partner
                    .extend_from_slice(&self.partner[os..oe]);
                self.scratch
                    .history
                    .extend_from_slice(&self.history[os..oe]);
                continue;
            }
            let p = pos[i];
            let ri = radius[i] + self.skin;
            let row = self.scratch.partner.len();
            let lo = p - DVec3::splat(reach);
            let hi = p + DVec3::splat(reach);
            let partner = &mut self.scratch.partner;
            self.grid.for_each_packed_in_box(lo, hi, |j, pj, rj| {
                if j > i {
                    let cut = ri + rj;
                    if (pj - p).length_squared() < cut * cut {
                        partner.push(j as u32);
                    }
                }
            });
            self.scratch.partner[row..].sort_unstable();
            // Carry the history of pairs that were already listed (both rows sorted).
            if i < old_rows {
                let (os, oe) = (self.start[i] as usize, self.start[i + 1] as usize);
                let mut k = os;
                for &j in &self.scratch.partner[row..] {
                    while k < oe && self.partner[k] < j {
                        k += 1;
                    }
                    let h = if k < oe && self.partner[k] == j {
                        self.history[k]
                    } else {
                        DVec3::ZERO
                    };
                    self.scratch.history.push(h);
                }
            } else {
                self.scratch
                    .history
                    .resize(self.scratch.partner.len(), DVec3::ZERO);
            }
        }
        self.scratch.start.push(self.scratch.partner.len() as u32);
        std::mem::swap(&mut self.start, &mut self.scratch.start);
        std::mem::swap(&mut self.partner, &mut self.scratch.partner);
        std::mem::swap(&mut self.history, &mut self.scratch.history);
        self.build_reverse(n);
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(pos);
        self.valid = true;
        self.moved = None;
        self.builds += 1;
    }

    /// Marks in `scratch.dirty` the rows a rebuild must search again: those of the
    /// grains whose position changed since the last build, of every grain whose row
    /// listed such a grain, and of every grain within `reach` (m) of its new
    /// position (it may gain that partner). Returns false, marking nothing, when the
    /// rows cannot be kept (no valid list for these grains, or too many grains
    /// moved): then every row is searched.
    fn mark_dirty_rows(&mut self, pos: &[DVec3], reach: f64) -> bool {
        let n = pos.len();
        if !self.valid
            || self.ref_pos.len() != n
            || self.start.len() != n + 1
            || self.rev_start.len() != n + 1
            || reach != self.last_reach
        {
            self.last_reach = reach;
            return false;
        }
        let ListScratch { moved, dirty, .. } = &mut self.scratch;
        moved.clear();
        moved.extend((0..n as u32).filter(|&i| pos[i as usize] != self.ref_pos[i as usize]));
        if moved.len() as f64 > REUSE_MAX_MOVED_SHARE * n as f64 {
            return false;
        }
        dirty.clear();
        dirty.resize(n, false);
        let r = DVec3::splat(reach);
        for &j in moved.iter() {
            let j = j as usize;
            dirty[j] = true;
            // Row i lists only partners j > i: the rows that listed j (the reverse
            // index of the last build), and those near its new position.
            for &(i, _) in &self.rev[self.rev_start[j] as usize..self.rev_start[j + 1] as usize] {
                dirty[i as usize] = true;
            }
            let q = pos[j];
            self.grid.for_each_packed_in_box(q - r, q + r, |i, _, _| {
                if i < j {
                    dirty[i] = true;
                }
            });
        }
        true
    }

    /// The reverse index: counting sort of the slots by partner.
    fn build_reverse(&mut self, n: usize) {
        self.rev_start.clear();
        self.rev_start.resize(n + 1, 0);
        for &j in &self.partner {
            self.rev_start[j as usize + 1] += 1;
        }
        for j in 0..n {
            self.rev_start[j + 1] += self.rev_start[j];
        }
        self.rev.clear();
        self.rev.resize(self.partner.len(), (0, 0));
        let mut next = std::mem::take(&mut self.scratch.start);
        next.clear();
        next.extend_from_slice(&self.rev_start);
        for i in 0..n {
            for k in self.start[i] as usize..self.start[i + 1] as usize {
                let j = self.partner[k] as usize;
                self.rev[next[j] as usize] = (i as u32, k as u32);
                next[j] += 1;
            }
        }
        self.scratch.start = next;
    }

    /// Whether some grain of `which` has moved more than half the skin since the
    /// last build (the others are known not to have moved).
    pub fn moved_too_far(&self, pos: &[DVec3], which: impl IntoIterator<Item = u32>) -> bool {
        if !self.valid || self.ref_pos.len() != pos.len() {
            return true;
        }
        let lim = 0.25 * self.skin * self.skin;
        which.into_iter().any(|i| {
            let i = i as usize;
            (pos[i] - self.ref_pos[i]).length_squared() > lim
        })
    }

    /// Rebuilds now, keeping the history of listed pairs.
    pub fn rebuild_now(&mut self, pos: &[DVec3], radius: &[f64], max_radius: f64) {
        self.rebuild(pos, radius, max_radius);
    }

    /// Number of listed pairs.
    pub fn pairs(&self) -> usize {
        self.partner.len()
    }
}

impl NeighbourList {
    /// Bytes held by the list, its scratch buffers and the grid.
    pub fn memory_bytes(&self) -> usize {
        let v3 = std::mem::size_of::<DVec3>();
        (self.start.capacity()
            + self.partner.capacity()
            + self.scratch.start.capacity()
            + self.scratch.partner.capacity())
            * 4
            + (self.history.capacity() + self.scratch.history.capacity() + self.ref_pos.capacity())
                * v3
            + self.rev_start.capacity() * 4
            + self.rev.capacity() * 8
            + self.grid.memory_bytes()
    }
}

impl CellGrid {
    /// Bytes held by the grid.
    pub fn memory_bytes(&self) -> usize {
        (self.cell_start.capacity()
            + self.items.capacity()
            + self.cell_of.capacity()
            + self.next.capacity())
            * 4
            + self.packed.capacity() * 32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Verlet list finds exactly the pairs a brute-force search finds.
    #[test]
    fn list_matches_brute_force() {
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        let mut rng = crate::math::lcg::Lcg(12345);
        let mut rnd = || rng.uniform();
        for _ in 0..500 {
            pos.push(DVec3::new(rnd(), rnd() * 0.5, rnd() * 0.3));
            radius.push(0.01 + 0.01 * rnd());
        }
        let mut list = NeighbourList::new(0.004);
        list.update(&pos, &radius, 0.02);
        let mut found = 0;
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let near = (pos[i] - pos[j]).length() < radius[i] + radius[j] + 0.004;
                let row = &list.partner[list.start[i] as usize..list.start[i + 1] as usize];
                assert_eq!(near, row.contains(&(j as u32)), "pair {i},{j}");
                found += near as usize;
            }
        }
        assert_eq!(found, list.pairs());
    }

    /// A rebuild that keeps the rows far from every moved grain writes exactly what
    /// searching every row writes: the same rows, partners, histories and reverse
    /// index, bit for bit, while a tenth of the grains move up to twice the skin.
    #[test]
    fn kept_rows_equal_a_full_search() {
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        let mut rng = crate::math::lcg::Lcg(777);
        let mut rnd = || rng.uniform();
        for _ in 0..3000 {
            pos.push(DVec3::new(rnd(), rnd() * 0.3, rnd() * 0.6));
            radius.push(0.009 + 0.002 * rnd());
        }
        let (skin, r_max) = (0.004, 0.011);
        let mut list = NeighbourList::new(skin);
        list.update(&pos, &radius, r_max);
        let mut rng = crate::math::lcg::Lcg(99);
        let mut rnd = || rng.uniform();
        let mut kept_total = 0;
        for round in 0..4 {
            for (k, h) in list.history.iter_mut().enumerate() {
                *h = DVec3::new(k as f64 * 1e-7, round as f64 * 1e-6, 1e-8);
            }
            let before = list.partner.clone();
            for p in pos.iter_mut().step_by(10) {
                *p += DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * (4.0 * skin);
            }
            let mut full = list.clone();
            full.last_reach = f64::NAN; // never equal: every row searched
            full.rebuild(&pos, &radius, r_max);
            list.rebuild(&pos, &radius, r_max);
            let kept = list.scratch.dirty.iter().filter(|d| !**d).count();
            kept_total += kept;
            assert!(kept > 0, "round {round}: every row searched again");
            assert_ne!(
                before, list.partner,
                "round {round}: no pair changed, the test shows nothing"
            );
            assert_eq!(list.start, full.start, "round {round}: row starts");
            assert_eq!(list.partner, full.partner, "round {round}: partners");
            let bits = |v: &[DVec3]| {
                v.iter()
                    .flat_map(|h| h.to_array().map(f64::to_bits))
                    .collect::<Vec<_>>()
            };
            assert_eq!(
                bits(&list.history),
                bits(&full.history),
                "round {round}: histories"
            );
            assert_eq!(
                list.rev_start, full.rev_start,
                "round {round}: reverse starts"
            );
            assert_eq!(list.rev, full.rev, "round {round}: reverse index");
        }
        println!(
            "kept rows over 4 rebuilds: {kept_total} of {} (the rest searched again)",
            4 * pos.len()
        );
        assert!(kept_total > pos.len(), "few rows kept: {kept_total}");
    }
}
