//! The inflow of an open channel (`docs/model.md` eq. 16), after the open-boundary treatment
//! of weakly compressible MPS (Shakibaeinia & Jin 2010, [shakibaeinia2010]): a zone of inflow
//! particles, at least re long, moving at the inlet velocity U_in = q_in / h_in; a new column of
//! particles is created at its upstream end each time the zone's columns have advanced by l0 (so
//! the lattice spacing, and the number density, are kept), and a particle that leaves the zone
//! downstream becomes fluid.

use crate::geometry::channel::Channel;
use crate::particles::{Kind, Particles};

impl Channel {
    /// One column of inflow particles at bed coordinate s, moving at the inlet velocity.
    fn add_column(&self, p: &mut Particles, s: f64) {
        let u = [self.inlet_speed * self.cos, -self.inlet_speed * self.sin];
        for j in 0..self.rows {
            let r = self.to_world(s, (j as f64 + 0.5) * self.l0);
            p.push(r[0], r[1], Kind::Inflow);
            let k = p.len() - 1;
            p.vx[k] = u[0];
            p.vy[k] = u[1];
        }
    }

    /// The inflow zone, full.
    pub fn add_inflow_zone(&self, p: &mut Particles) {
        for c in 0..self.zone_columns {
            self.add_column(p, Self::first_column(self.zone_columns, self.l0) + c as f64 * self.l0);
        }
    }

    /// Holds the zone's particles where they are (`moving` false) or sets them moving at the
    /// inlet velocity: the zone is held while the water settles before t = 0 (eq. 11d), so that
    /// it starts from where it was laid out.
    pub fn set_zone_moving(&self, p: &mut Particles, moving: bool) {
        let u = if moving { [self.inlet_speed * self.cos, -self.inlet_speed * self.sin] } else { [0.0; 2] };
        for i in 0..p.len() {
            if p.kind[i] == Kind::Inflow {
                (p.vx[i], p.vy[i]) = (u[0], u[1]);
            }
        }
    }

    /// After a step of length dt: inflow particles past the inlet section (s ≥ 0) become fluid,
    /// and a new column is created wherever the zone's upstream column has advanced by l0.
    pub fn inflow(&mut self, p: &mut Particles, dt: f64) {
        for i in 0..p.len() {
            if p.kind[i] == Kind::Inflow && self.along(p.x[i], p.y[i]) >= 0.0 {
                p.kind[i] = Kind::Fluid;
            }
        }
        self.front += self.inlet_speed * dt;
        let first = Self::first_column(self.zone_columns, self.l0);
        while self.front >= first + self.l0 {
            self.front -= self.l0;
            self.add_column(p, self.front);
            self.created += self.rows as u64;
        }
    }
}
