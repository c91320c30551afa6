//! Initial particle layouts on a square lattice of spacing l0 anchored at the tank's inner
//! corner: particle centres at `corner + (i + ½, j + ½) l0`, so that each particle stands for an
//! l0 × l0 square and a water block of width a holds a / l0 columns.

use crate::config::{BlockConfig, WallPressureModel};
use crate::particles::Kind;

/// Number of wall + dummy layers that gives a fluid particle next to a wall a full
/// neighbourhood: the first fluid layer sits ½ l0 from the wall surface and sees re beyond it.
pub fn wall_layers(l0: f64, re: f64) -> i64 {
    (re / l0 - 1e-9).ceil() as i64
}

/// The kind of a wall particle in layer `layer` (0 the first, next to the water) under the wall
/// condition `model`: the first layer is wall; behind it dummies, which count in the number
/// density only, or, with the hydrostatic condition, wall again, with a pressure of its own.
pub fn wall_kind(layer: i64, model: WallPressureModel) -> Kind {
    match (layer, model) {
        (0, _) | (_, WallPressureModel::Hydrostatic) => Kind::Wall,
        (_, WallPressureModel::Nearest) => Kind::Dummy,
    }
}

/// How far outside a block's rectangle the water is left out at the start, m: just under half a
/// spacing, so that a block on the water's lattice (its sides on the lattice lines) loses only
/// the sites it covers, and one off it by up to half a spacing has no water particle closer to
/// its particles than a spacing.
pub fn water_clearance(l0: f64) -> f64 {
    (0.5 - 1e-6) * l0
}

/// Whether a point lies inside a (possibly rotated) block grown by `margin` on every side.
pub fn in_block(b: &BlockConfig, x: f64, y: f64, margin: f64) -> bool {
    let (s, c) = b.angle.sin_cos();
    let (dx, dy) = (x - b.centroid[0], y - b.centroid[1]);
    let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
    u.abs() < 0.5 * b.length + margin && v.abs() < 0.5 * b.height + margin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_layers_for_re_of_2_1_l0() {
        assert_eq!(wall_layers(1.0, 2.1), 3);
        assert_eq!(wall_layers(1.0, 3.0), 3);
        assert_eq!(wall_layers(0.005, 0.0105), 3);
    }
}
