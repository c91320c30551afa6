//! Wall boundary condition (`docs/model.md` eq. 12, "wall pressure"): how a wall particle gets
//! its pressure. Each model is a [`WallPressure`]; the fluid stages are generic over it, and the
//! step picks the case's model once ([`crate::config::WallPressureModel`]).

use crate::geometry::surface::{nearest_normal, Segment};
use crate::kernel::Operators;
use crate::neighbors::CellGrid;
use crate::particles::{Kind, Particles};

/// No particle faces this wall particle (none that moves within re).
pub const FACES_NONE: u32 = u32::MAX;

/// A wall-pressure model: a wall particle finds, in the number-density pass, the particle it
/// takes its pressure from, and gets its pressure once the moving particles have theirs (`fluid::wall_pressure`).
pub trait WallPressure: Sync {
    /// The particle wall particle i takes its pressure from, at the tentative positions
    /// ([`FACES_NONE`] for none).
    fn source(&self, p: &Particles, grid: &CellGrid, i: usize) -> u32;

    /// The pressure of wall particle i, Pa, given its source (the moving particles' pressures
    /// are known).
    fn pressure(&self, p: &Particles, grid: &CellGrid, i: usize, source: u32) -> f64;
}

/// The paper's wall condition: a wall particle takes the pressure of its nearest moving
/// neighbour (fluid, or rigid, computed as fluid), ties broken by the smaller id, so that the
/// pressure gradient normal to the wall is zero; P = 0 with none within re. The layers behind
/// the first are dummy particles, which keep P = 0: they count in the number density only.
pub struct Nearest;

impl WallPressure for Nearest {
    #[inline(always)]
    fn source(&self, p: &Particles, grid: &CellGrid, i: usize) -> u32 {
        debug_assert_eq!(p.kind[i], Kind::Wall);
        let (kind, id) = (&p.kind, &p.id);
        let mut best: Option<(f64, u32, usize)> = None;
        grid.for_each_neighbor(i, &p.x, &p.y, |j, _, _, r| {
            if kind[j].moves() {
                let closer = match best {
                    None => true,
                    Some((rb, idb, _)) => r < rb || (r == rb && id[j] < idb),
                };
                if closer {
                    best = Some((r, id[j], j));
                }
            }
        });
        best.map_or(FACES_NONE, |(_, _, j)| j as u32)
    }

    #[inline(always)]
    fn pressure(&self, p: &Particles, _grid: &CellGrid, _i: usize, source: u32) -> f64 {
        match source {
            FACES_NONE => 0.0,
            j => p.p[j as usize],
        }
    }
}

/// The hydrostatic wall condition (`docs/model.md` eq. 12b) of Adami, Hu & Adams 2012
/// ([adami2012], their eq. 27), for walls at rest: every wall particle, in every layer the
/// water's influence radius reaches, takes the weighted mean of its moving neighbours' pressures
/// plus the hydrostatic difference between them and it,
/// `P_w = Σ_j (P_j + ρ0 g·(r_w - r_j)) w_wj / Σ_j w_wj` (clipped at 0; 0 with none within re).
/// A particle next to a wall then has a full neighbourhood in the pressure gradient with a
/// pressure field continued linearly into the wall, so that the gradient of hydrostatic pressure
/// is exact there as in the interior: a block resting on the bed feels its buoyancy, and the
/// water near the bed carries its weight by the pressure.
pub struct Hydrostatic<'a> {
    pub ops: &'a Operators,
    /// ρ0 of the water, kg/m³.
    pub density: f64,
    /// g, m/s².
    pub gravity: [f64; 2],
}

impl WallPressure for Hydrostatic<'_> {
    #[inline(always)]
    fn source(&self, _p: &Particles, _grid: &CellGrid, _i: usize) -> u32 {
        FACES_NONE
    }

    #[inline(always)]
    fn pressure(&self, p: &Particles, grid: &CellGrid, i: usize, _source: u32) -> f64 {
        let (g, rho0, kind, pr) = (self.gravity, self.density, &p.kind, &p.p);
        let (mut sum, mut weights) = (0.0, 0.0);
        grid.sum_over_neighbors(i, &p.x, &p.y, self.ops.re, |j, dx, dy, r| {
            let w = self.ops.w(r) * kind[j].moves() as u8 as f64;
            sum += w * (pr[j] - rho0 * (g[0] * dx + g[1] * dy));
            weights += w;
        });
        if weights > 0.0 {
            (sum / weights).max(0.0)
        } else {
            0.0
        }
    }
}

/// The case's wall condition ([`crate::config::WallPressureModel`]).
pub enum Condition<'a> {
    Nearest(Nearest),
    Hydrostatic(Hydrostatic<'a>),
}

impl WallPressure for Condition<'_> {
    #[inline(always)]
    fn source(&self, p: &Particles, grid: &CellGrid, i: usize) -> u32 {
        match self {
            Condition::Nearest(w) => w.source(p, grid, i),
            Condition::Hydrostatic(w) => w.source(p, grid, i),
        }
    }

    #[inline(always)]
    fn pressure(&self, p: &Particles, grid: &CellGrid, i: usize, source: u32) -> f64 {
        match self {
            Condition::Nearest(w) => w.pressure(p, grid, i, source),
            Condition::Hydrostatic(w) => w.pressure(p, grid, i, source),
        }
    }
}

/// For each wall particle, by id, the normal of the wall surface nearest to it (`[0, 0]` for the
/// other ids); empty without surfaces, where the walls push along each pair. A wall particle of
/// the channel's lid, which lines no surface, takes the bed's or the back wall's.
pub fn wall_normals(p: &Particles, segments: &[Segment]) -> Vec<[f64; 2]> {
    if segments.is_empty() {
        return Vec::new();
    }
    let mut normals = vec![[0.0; 2]; p.next_id as usize];
    for k in (0..p.len()).filter(|&k| p.kind[k] == Kind::Wall) {
        normals[p.id[k] as usize] = nearest_normal(segments, [p.x[k], p.y[k]]).unwrap_or([0.0; 2]);
    }
    normals
}
