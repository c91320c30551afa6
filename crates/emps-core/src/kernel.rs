//! The MPS weight functions and the lattice constants n0 and λ ([koshizuka1996]).

use crate::config::WeightModel;

/// Weight `w(r)` of the model for `0 < r < re`, 0 beyond (`docs/model.md` eq. 9).
#[inline(always)]
pub fn weight(model: WeightModel, r: f64, re: f64) -> f64 {
    if r > 0.0 && r < re {
        weight_within(model, r, re)
    } else {
        0.0
    }
}

/// The weight inside the influence radius, for `0 < r ≤ re` (exactly 0 at r = re), without a
/// cut-off branch: for [`crate::neighbors::CellGrid::sum_over_neighbors`]. The paper's
/// `re/r - 1` ([koshizuka1996]), or Wendland's C2 function `(1 - q)^4 (1 + 4q)`, q = r/re
/// ([wendland1995]).
#[inline(always)]
pub fn weight_within(model: WeightModel, r: f64, re: f64) -> f64 {
    match model {
        WeightModel::Paper => re / r - 1.0,
        WeightModel::Wendland => {
            let q = r / re;
            let a = (1.0 - q) * (1.0 - q);
            a * a * (1.0 + 4.0 * q)
        }
    }
}

/// Constants of the discrete operators, computed on a full square lattice of spacing l0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Operators {
    /// Influence radius re, m.
    pub re: f64,
    /// Reference particle number density `n0 = Σ_j w(|r_j - r_i|)` over the full lattice.
    pub n0: f64,
    /// Laplacian coefficient `λ = Σ_j |r_ij|² w_ij / Σ_j w_ij`, m².
    pub lambda: f64,
    /// Spatial dimension d.
    pub dim: f64,
    /// The weight function.
    pub weight: WeightModel,
}

impl Operators {
    /// n0 and λ of a particle at the centre of a full 2-D lattice of spacing `l0`, with the
    /// paper's weight.
    pub fn on_lattice(l0: f64, re: f64) -> Self {
        Self::with_weight(l0, re, WeightModel::Paper)
    }

    /// n0 and λ of a particle at the centre of a full 2-D lattice of spacing `l0`.
    pub fn with_weight(l0: f64, re: f64, model: WeightModel) -> Self {
        let reach = (re / l0).ceil() as i64;
        let (mut n0, mut r2w) = (0.0, 0.0);
        for i in -reach..=reach {
            for j in -reach..=reach {
                let r = l0 * ((i * i + j * j) as f64).sqrt();
                let w = weight(model, r, re);
                n0 += w;
                r2w += r * r * w;
            }
        }
        Operators { re, n0, lambda: r2w / n0, dim: 2.0, weight: model }
    }

    /// The weight `w(r)` inside the influence radius (see [`weight_within`]).
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        weight_within(self.weight, r, self.re)
    }

    /// Coefficient of the gradient model, `d / n0`.
    #[inline(always)]
    pub fn gradient_coefficient(&self) -> f64 {
        self.dim / self.n0
    }

    /// Coefficient of the Laplacian model, `2d / (λ n0)`.
    #[inline(always)]
    pub fn laplacian_coefficient(&self) -> f64 {
        2.0 * self.dim / (self.lambda * self.n0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_is_re_over_r_minus_one_inside_and_zero_outside() {
        let paper = WeightModel::Paper;
        assert_eq!(weight(paper, 1.0, 2.0), 1.0);
        assert_eq!(weight(paper, 0.5, 2.0), 3.0);
        assert_eq!(weight(paper, 2.0, 2.0), 0.0);
        assert_eq!(weight(paper, 3.0, 2.0), 0.0);
        assert_eq!(weight(paper, 0.0, 2.0), 0.0);
    }

    #[test]
    fn wendland_weight_is_one_at_the_centre_zero_at_re_and_flat_at_both_ends() {
        // (1 - q)^4 (1 + 4q): 1 at q = 0, 0 at q = 1, zero slope at both (Wendland 1995).
        let w = |r: f64| weight_within(WeightModel::Wendland, r, 2.0);
        assert!((w(1e-12) - 1.0).abs() < 1e-9);
        assert_eq!(w(2.0), 0.0);
        assert_eq!(weight(WeightModel::Wendland, 2.5, 2.0), 0.0);
        assert!((w(1.0) - 0.1875).abs() < 1e-15, "w(q = 1/2) = {}", w(1.0));
        let h = 1e-6;
        assert!(((w(h) - w(1e-12)) / h).abs() < 1e-4);
        assert!(((w(2.0) - w(2.0 - h)) / h).abs() < 1e-4);
    }

    #[test]
    fn n0_and_lambda_on_a_lattice_match_a_hand_count() {
        // re = 2.1 l0 reaches 4 neighbours at l0, 4 at √2 l0, 4 at 2 l0 (√5 l0 = 2.236 l0 is out).
        let (l0, re) = (1.0, 2.1);
        let w1 = re / 1.0 - 1.0;
        let w2 = re / 2f64.sqrt() - 1.0;
        let w3 = re / 2.0 - 1.0;
        let n0 = 4.0 * (w1 + w2 + w3);
        let lambda = 4.0 * (1.0 * w1 + 2.0 * w2 + 4.0 * w3) / n0;
        let ops = Operators::on_lattice(l0, re);
        assert!((ops.n0 - n0).abs() < 1e-12, "n0 = {} (hand count {n0})", ops.n0);
        assert!((ops.lambda - lambda).abs() < 1e-12, "λ = {} (hand count {lambda})", ops.lambda);
    }

    #[test]
    fn lattice_constants_scale_with_spacing() {
        // n0 is dimensionless and depends only on re/l0; λ scales with l0².
        let a = Operators::on_lattice(1.0, 2.1);
        let b = Operators::on_lattice(0.005, 0.0105);
        assert!((a.n0 - b.n0).abs() < 1e-9);
        assert!((a.lambda * 0.005 * 0.005 - b.lambda).abs() < 1e-15);
    }
}
