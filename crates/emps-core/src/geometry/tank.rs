//! A tank: walls on the left, right and bottom of its interior rectangle, open top, and its
//! water blocks.

use crate::config::{Rect, WallPressureModel};
use crate::geometry::lattice::{wall_kind, wall_layers};
use crate::geometry::surface::Segment;
use crate::particles::{Kind, Particles};

/// Lattice cells of the tank interior, `(nx, ny)`.
fn interior_cells(tank: &Rect, l0: f64) -> (i64, i64) {
    (((tank.x[1] - tank.x[0]) / l0).round() as i64, ((tank.y[1] - tank.y[0]) / l0).round() as i64)
}

/// The tank: wall particles in the first layer outside its interior (left, right, bottom, and
/// the corners), in the layers behind dummy or wall particles by the wall condition
/// ([`wall_kind`]), up to the tank's top.
pub fn add_tank(p: &mut Particles, tank: &Rect, l0: f64, re: f64, model: WallPressureModel) {
    let layers = wall_layers(l0, re);
    let (nx, ny) = interior_cells(tank, l0);
    for j in -layers..ny {
        for i in -layers..nx + layers {
            let outside_x = if i < 0 { -i - 1 } else { i - nx };
            let outside_y = -j - 1;
            let layer = outside_x.max(outside_y);
            if layer < 0 {
                continue;
            }
            p.push(tank.x[0] + (i as f64 + 0.5) * l0, tank.y[0] + (j as f64 + 0.5) * l0, wall_kind(layer, model));
        }
    }
}

/// Fluid particles at the lattice points of the tank interior that lie in any of `blocks`
/// (a point covered by two blocks gets one particle).
pub fn add_water(p: &mut Particles, tank: &Rect, blocks: &[Rect], l0: f64) {
    let (nx, ny) = interior_cells(tank, l0);
    let inside = |b: &Rect, x: f64, y: f64| x > b.x[0] && x < b.x[1] && y > b.y[0] && y < b.y[1];
    for j in 0..ny {
        for i in 0..nx {
            let x = tank.x[0] + (i as f64 + 0.5) * l0;
            let y = tank.y[0] + (j as f64 + 0.5) * l0;
            if blocks.iter().any(|b| inside(b, x, y)) {
                p.push(x, y, Kind::Fluid);
            }
        }
    }
}

/// A tank's left wall, bottom and right wall (the wall particles' inner faces), as segments
/// with the water on their left.
pub fn surfaces(walls: &Rect) -> Vec<Segment> {
    let (x, y) = (walls.x, walls.y);
    vec![
        Segment { a: [x[0], y[1]], b: [x[0], y[0]] },
        Segment { a: [x[0], y[0]], b: [x[1], y[0]] },
        Segment { a: [x[1], y[0]], b: [x[1], y[1]] },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tank_has_one_wall_layer_and_dummies_behind_it() {
        let tank = Rect { x: [0.0, 10.0], y: [0.0, 5.0] };
        let mut p = Particles::default();
        add_tank(&mut p, &tank, 1.0, 2.1, WallPressureModel::Nearest);
        // Wall layer: bottom row of 10 + 2 corners, and 5 on each side.
        assert_eq!(p.count(Kind::Wall), 12 + 10);
        // Three layers in all: (10 + 6) × 3 at the bottom plus 5 × 3 on each side.
        assert_eq!(p.len(), 16 * 3 + 2 * 15);
        for k in 0..p.len() {
            let inside = p.x[k] > 0.0 && p.x[k] < 10.0 && p.y[k] > 0.0;
            assert!(!inside, "particle {k} inside the tank");
        }
    }
}
