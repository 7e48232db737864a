//! The rotor's own stations at rest and against the air gap: its rigid placement, the hung
//! state a state-feedback law is linearised at, and each AMB station's radial displacement
//! against its air gap (where the simulation judges that the rotor left the gap).

use super::rotor::NonlinearRotor;
use super::SimError;

impl NonlinearRotor {
    /// The radial state ([`Self::radial_state`]) of the rotor at rest at `omega_rad_s` hung at
    /// the static currents `current` ([`Self::hang`]): what a state-feedback law is linearised
    /// at. Written into `out`.
    pub fn hung_radial_state(
        &mut self,
        omega_rad_s: f64,
        current: &[f64],
        out: &mut [f64],
    ) -> Result<(), SimError> {
        let mut hung = self.initial_state(omega_rad_s, 0.0, 0.0)?;
        self.hang(&mut hung, current);
        self.radial_state(&hung, out);
        Ok(())
    }

    /// Moves the rotor of state `x` by the rigid translation `dy` (m, along y) and sets its tilt
    /// in the y–z plane to `dpsi` (rad, `dy/dz`).
    pub fn place_rigid(&self, x: &mut [f64], dy: f64, dpsi: f64) {
        let o = self.model.q_offset();
        x[o + 1] += dy;
        // ψ = dy/dz = −2 e_x for a small tilt about x.
        x[o + 4] = -0.5 * dpsi;
        x[o + 3] = (1.0 - x[o + 4] * x[o + 4]).sqrt();
    }

    /// The radial displacement `√(x² + y²)` of AMB `a`'s station at the last [`Self::observe`], m.
    #[inline(always)]
    pub fn amb_radius(&self, a: usize) -> f64 {
        self.amb_position(2 * a).hypot(self.amb_position(2 * a + 1))
    }

    /// The first AMB (file order) whose station is at or beyond its air gap at the last
    /// [`Self::observe`] (or not finite), with that displacement: the rotor is at its pole
    /// faces there. An AMB without a magnetic circuit has no gap to leave.
    #[inline(always)]
    pub fn outside_air_gap(&self) -> Option<(usize, f64)> {
        (0..self.actuators.len() / 2).find_map(|a| {
            let gap = self.actuators[2 * a].circuit.map_or(f64::INFINITY, |c| c.2);
            let r = self.amb_radius(a);
            (!(r.is_finite() && r < gap)).then_some((a, r))
        })
    }
}
