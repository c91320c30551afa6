//! The outflow of an open channel (`docs/model.md` section 3): a free overfall at the end of the
//! bed, with a sink below it.

use crate::geometry::channel::Channel;
use crate::particles::{Kind, Particles};

impl Channel {
    /// Removes the fluid particles that have fallen into the sink ([`Channel::has_fallen`]), and any that left the
    /// channel's domain (a splash thrown out of it, as DualSPHysics excludes particles that
    /// leave its domain); returns how many.
    pub fn outflow(&mut self, p: &mut Particles, re: f64) -> usize {
        let (lo, hi) = self.domain(re);
        let out = |x: f64, y: f64| self.has_fallen(x, y) || x < lo[0] || x > hi[0] || y > hi[1];
        let removed = p.remove_where(|p, i| p.kind[i] == Kind::Fluid && out(p.x[i], p.y[i]));
        self.removed += removed as u64;
        removed
    }
}
