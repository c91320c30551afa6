//! Cell-linked-list neighbour search. The particles are sorted by cell, so that the particles of
//! a cell, and of three cells side by side in a row, are contiguous in memory.
//!
//! The cells are 1.1 re wide. Each sort also lists, per particle, the particles then closer than
//! `re + skin` (in cell order, skin = 0.05 re), which every pass of the step reuses. A pair
//! closer than `re` is found as long as neither particle has moved more than `skin / 2` since the
//! last sort; the caller re-sorts when that may fail (see [`CellGrid::covers`]).

use rayon::prelude::*;

use crate::particles::{Kind, Particles, Scratch};

/// Skin as a fraction of re: room for the tentative displacement within a step.
const SKIN_FRACTION: f64 = 0.1;

/// Reach of the candidate lists as a fraction of re beyond it: narrower than the cells (fewer
/// candidates that are not neighbours, 2.205 l0 for re = 2.1 l0, inside the lattice's √5 l0
/// ring), wide enough for the displacement of a step at a velocity Courant number up to 0.05.
const LIST_SKIN: f64 = 0.05;

/// A uniform grid over a bounding box; particles outside it are clamped into the border cells,
/// which keeps the search correct (clamping never separates two nearby particles by more than
/// one cell) and only slower for them.
#[derive(Clone, Debug)]
pub struct CellGrid {
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    re2: f64,
    /// Particles of cell c are `cell_start[c] .. cell_start[c + 1]` (after a sort).
    cell_start: Vec<u32>,
    /// The cell of each particle at the last sort, in the sorted order.
    cell_of: Vec<u32>,
    order: Vec<u32>,
    /// Reused by each sort: the cell of each particle before it, the next free slot of each
    /// cell, and the permutation's buffers.
    cells: Vec<u32>,
    next: Vec<u32>,
    scratch: Scratch,
    /// Candidates of particle i are `lists[i / LIST_CHUNK][range[i][0] .. range[i][1]]`: one
    /// list per chunk of particles, each built (and kept, for reuse) by one task.
    range: Vec<[u32; 2]>,
    lists: Vec<Vec<u32>>,
}

/// Particles per task when the candidate lists are built.
const LIST_CHUNK: usize = 1024;

impl CellGrid {
    /// A grid over `[lo, hi]` for influence radius `re`.
    pub fn new(lo: [f64; 2], hi: [f64; 2], re: f64) -> Self {
        let cell = re * (1.0 + SKIN_FRACTION);
        let nx = (((hi[0] - lo[0]) / cell).ceil() as usize).max(1);
        let ny = (((hi[1] - lo[1]) / cell).ceil() as usize).max(1);
        CellGrid {
            origin: lo,
            cell,
            nx,
            ny,
            re2: re * re,
            cell_start: vec![0; nx * ny + 1],
            cell_of: Vec::new(),
            order: Vec::new(),
            cells: Vec::new(),
            next: Vec::new(),
            scratch: Scratch::default(),
            range: Vec::new(),
            lists: Vec::new(),
        }
    }

    /// How far a particle may move after a sort with the search still complete, m.
    pub fn max_displacement(&self) -> f64 {
        0.5 * LIST_SKIN * self.re2.sqrt()
    }

    /// Whether a largest displacement since the last sort still leaves the search complete.
    pub fn covers(&self, displacement: f64) -> bool {
        displacement <= self.max_displacement()
    }

    #[inline(always)]
    fn cell_index(&self, x: f64, y: f64) -> u32 {
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        let cx = clamp((x - self.origin[0]) / self.cell, self.nx);
        let cy = clamp((y - self.origin[1]) / self.cell, self.ny);
        (cy * self.nx + cx) as u32
    }

    /// Sorts the particles by cell (a stable counting sort, so the order is deterministic).
    pub fn sort(&mut self, p: &mut Particles) {
        let n = p.len();
        let mut cells = std::mem::take(&mut self.cells);
        cells.resize(n, 0);
        let grid = &*self;
        cells.par_iter_mut().enumerate().with_min_len(4096).for_each(|(i, c)| *c = grid.cell_index(p.x[i], p.y[i]));
        self.cell_start.iter_mut().for_each(|c| *c = 0);
        for &c in &cells {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..self.nx * self.ny {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.next.clear();
        self.next.extend_from_slice(&self.cell_start);
        self.order.resize(n, 0);
        for (i, &c) in cells.iter().enumerate() {
            self.order[self.next[c as usize] as usize] = i as u32;
            self.next[c as usize] += 1;
        }
        p.permute(&self.order, &mut self.scratch);
        self.cell_of.resize(n, 0);
        let order = &self.order;
        self.cell_of.par_iter_mut().zip(order.par_iter()).with_min_len(4096).for_each(|(c, &k)| *c = cells[k as usize]);
        self.cells = cells;
        self.build_lists(&p.x, &p.y, &p.kind);
    }

    /// For each particle but the dummies (which read no neighbours), the particles of the 3 × 3
    /// cells around it closer than a cell width, in cell order. Branch-free: every candidate is
    /// written, and the list advances past it only if it is near.
    fn build_lists(&mut self, x: &[f64], y: &[f64], kind: &[Kind]) {
        let n = x.len();
        let reach2 = self.re2 * (1.0 + LIST_SKIN) * (1.0 + LIST_SKIN);
        let (mut lists, mut range) = (std::mem::take(&mut self.lists), std::mem::take(&mut self.range));
        lists.resize_with(n.div_ceil(LIST_CHUNK), Vec::new);
        range.resize(n, [0, 0]);
        let grid = &*self;
        lists.par_iter_mut().zip(range.par_chunks_mut(LIST_CHUNK)).enumerate().for_each(|(chunk, (list, range))| {
            list.clear();
            for (i, r) in (chunk * LIST_CHUNK..).zip(range.iter_mut()) {
                let before = list.len();
                if kind[i] != Kind::Dummy {
                    let (xi, yi) = (x[i], y[i]);
                    grid.for_each_row(i, |first, last| {
                        let mut k = list.len();
                        list.resize(k + (last - first), 0);
                        for j in first..last {
                            let (dx, dy) = (x[j] - xi, y[j] - yi);
                            list[k] = j as u32;
                            k += ((j != i) & (dx * dx + dy * dy < reach2)) as usize;
                        }
                        list.truncate(k);
                    });
                }
                *r = [before as u32, list.len() as u32];
            }
        });
        (self.lists, self.range) = (lists, range);
    }

    /// Calls `f(first, last)` for each of the three rows of cells around particle i's cell:
    /// the particles `first..last` of the row's three cells side by side (contiguous).
    #[inline(always)]
    fn for_each_row<F: FnMut(usize, usize)>(&self, i: usize, mut f: F) {
        let c = self.cell_of[i] as usize;
        let (cx, cy) = (c % self.nx, c / self.nx);
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(self.nx - 1));
        for row in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            f(self.cell_start[row * self.nx + x0] as usize, self.cell_start[row * self.nx + x1 + 1] as usize);
        }
    }

    /// Calls `f(j, dx, dy, r²)` for every candidate j of particle i (the list of the last sort),
    /// with `(dx, dy) = r_j - r_i`: the one loop under the three helpers below, which every
    /// kernel of the solver goes through.
    #[inline(always)]
    fn for_each_candidate<F: FnMut(usize, f64, f64, f64)>(&self, i: usize, x: &[f64], y: &[f64], mut f: F) {
        let (xi, yi) = (x[i], y[i]);
        let [a, b] = self.range[i];
        for &j in &self.lists[i / LIST_CHUNK][a as usize..b as usize] {
            let j = j as usize;
            let (dx, dy) = (x[j] - xi, y[j] - yi);
            f(j, dx, dy, dx * dx + dy * dy);
        }
    }

    /// Calls `f(j, dx, dy, r)` for every particle j ≠ i with `0 < r < re`, where
    /// `(dx, dy) = r_j - r_i` and `r = |r_j - r_i|`, in a fixed order.
    #[inline(always)]
    pub fn for_each_neighbor<F: FnMut(usize, f64, f64, f64)>(&self, i: usize, x: &[f64], y: &[f64], mut f: F) {
        self.for_each_candidate(i, x, y, |j, dx, dy, r2| {
            if r2 < self.re2 && r2 > 0.0 {
                f(j, dx, dy, r2.sqrt());
            }
        });
    }

    /// Calls `f(j, dx, dy, r)` for every particle j ≠ i with `0 < r < distance` (≤ re), in the
    /// order of [`CellGrid::for_each_neighbor`]; the square root is taken only for the candidates
    /// that pass a slightly wider test on r², so that few are computed and none is missed.
    #[inline(always)]
    pub fn for_each_closer_than<F: FnMut(usize, f64, f64, f64)>(&self, i: usize, x: &[f64], y: &[f64], distance: f64, mut f: F) {
        let loose2 = distance * distance * (1.0 + 1e-9);
        self.for_each_candidate(i, x, y, |j, dx, dy, r2| {
            if r2 < loose2 && r2 < self.re2 && r2 > 0.0 {
                let r = r2.sqrt();
                if r < distance {
                    f(j, dx, dy, r);
                }
            }
        });
    }

    /// Calls `f(j, dx, dy, r)` for every candidate j of particle i, without a branch on the
    /// distance: where j is not a neighbour (r ≥ re, or r = 0) it passes r = re, where the weight
    /// [`crate::kernel::weight_within`] is exactly 0. For the sums of the solver, whose terms
    /// carry the weight as a factor, a candidate that is not a neighbour adds an exact ±0, and a
    /// sum that starts at +0 is never −0: the result is bit for bit that of summing over
    /// [`CellGrid::for_each_neighbor`], without its mispredicted branches.
    #[inline(always)]
    pub fn sum_over_neighbors<F: FnMut(usize, f64, f64, f64)>(&self, i: usize, x: &[f64], y: &[f64], re: f64, mut f: F) {
        self.for_each_candidate(i, x, y, |j, dx, dy, r2| {
            let root = r2.sqrt();
            f(j, dx, dy, if r2 < self.re2 && r2 > 0.0 { root } else { re });
        });
    }

    /// Bytes held by the grid.
    pub fn memory_bytes(&self) -> usize {
        4 * (self.cell_start.capacity()
            + self.cell_of.capacity()
            + self.order.capacity()
            + 2 * self.range.capacity()
            + self.lists.iter().map(Vec::capacity).sum::<usize>()
            + self.cells.capacity()
            + self.next.capacity())
            + self.scratch.memory_bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift) so the test needs no crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn pairs_by_grid(grid: &CellGrid, p: &Particles) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..p.len() {
            grid.for_each_neighbor(i, &p.x, &p.y, |j, _, _, _| out.push((p.id[i], p.id[j])));
        }
        out.sort();
        out
    }

    fn pairs_by_brute_force(p: &Particles, re: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..p.len() {
            for j in 0..p.len() {
                let r2 = (p.x[j] - p.x[i]).powi(2) + (p.y[j] - p.y[i]).powi(2);
                if i != j && r2 < re * re && r2 > 0.0 {
                    out.push((p.id[i], p.id[j]));
                }
            }
        }
        out.sort();
        out
    }

    #[test]
    fn grid_finds_the_same_pairs_as_brute_force() {
        let mut rng = Rng(0x9e3779b97f4a7c15);
        let re = 0.05;
        let mut p = Particles::default();
        for _ in 0..2000 {
            // Some particles outside the grid's box, to exercise the clamping.
            p.push(1.4 * rng.next() - 0.2, 1.4 * rng.next() - 0.2, Kind::Fluid);
        }
        let mut grid = CellGrid::new([0.0, 0.0], [1.0, 1.0], re);
        grid.sort(&mut p);
        assert!(pairs_by_grid(&grid, &p).len() > 1000);
        assert_eq!(pairs_by_grid(&grid, &p), pairs_by_brute_force(&p, re));

        // After moves within the allowed displacement, without re-sorting, still the same.
        let d = grid.max_displacement();
        for i in 0..p.len() {
            let a = 2.0 * std::f64::consts::PI * rng.next();
            p.x[i] += d * a.cos();
            p.y[i] += d * a.sin();
        }
        assert!(grid.covers(d));
        assert_eq!(pairs_by_grid(&grid, &p), pairs_by_brute_force(&p, re));
    }

    #[test]
    fn sort_puts_particles_in_cell_order() {
        let mut rng = Rng(42);
        let mut p = Particles::default();
        for _ in 0..500 {
            p.push(rng.next(), rng.next(), Kind::Fluid);
        }
        let mut grid = CellGrid::new([0.0, 0.0], [1.0, 1.0], 0.1);
        grid.sort(&mut p);
        assert!(grid.cell_of.windows(2).all(|w| w[0] <= w[1]));
        let mut ids = p.id.clone();
        ids.sort();
        assert_eq!(ids, (0..500).collect::<Vec<u32>>());
    }
}
