//! The state of the simulated rotor beyond the multibody model's and what is read from it: per
//! AMB axis the amplifier's coil current and the sensor's filtered reading (the signal chain's
//! states, [`super::super::chain`]), the energy integrals (module doc of [`super`]) and the spin
//! of each backup bearing's race.
//!
//! ```text
//! x = [ multibody state | coil currents (A) | sensor readings (m) |
//!       per backup: friction heat, normal work (J) | work of AMB, unbalance, gravity (J) |
//!       per backup: race spin (rad/s) ]
//! ```

use super::NonlinearRotor;

impl NonlinearRotor {
    /// States: the multibody model's, then per axis the amplifier's coil current (A) and the
    /// sensor's filtered reading (m) (unused, constant, for an ideal element), then the energy
    /// integrals (J, module doc): per backup bearing its friction heat and normal work, and the
    /// work of the AMB, unbalance and gravity forces, then per backup bearing the spin of its
    /// race (rad/s; 0 for a ring that does not turn).
    pub fn n_states(&self) -> usize {
        self.model.n_states() + 2 * self.actuators.len() + 3 * self.backups.len() + 1
    }

    /// Index of backup `b`'s race spin in the state.
    #[inline(always)]
    pub(super) fn race_index(&self, b: usize) -> usize {
        self.energy_offset() + 2 * self.backups.len() + 1 + b
    }

    /// Spin of backup `b`'s race in state `x`, rad/s.
    #[inline(always)]
    pub fn race_speed(&self, x: &[f64], b: usize) -> f64 {
        x[self.race_index(b)]
    }

    /// Index of the first energy integral in the state.
    pub fn energy_offset(&self) -> usize {
        self.model.n_states() + 2 * self.actuators.len()
    }

    /// Friction heat of backup bearing `b` so far (J) in state `x`.
    #[inline(always)]
    pub fn friction_energy(&self, x: &[f64], b: usize) -> f64 {
        x[self.energy_offset() + 2 * b]
    }

    /// Work of the normal contact force of backup `b` on the bearing so far (J).
    pub fn normal_work(&self, x: &[f64], b: usize) -> f64 {
        x[self.energy_offset() + 2 * b + 1]
    }

    /// Work of the AMB, unbalance and gravity forces on the rotor so far (J).
    pub fn external_work(&self, x: &[f64]) -> f64 {
        x[self.energy_offset() + 2 * self.backups.len()]
    }

    /// What each axis reads (m): its sensor signal through the sensor lag, at the last
    /// [`Self::observe`] of `x`.
    #[inline(always)]
    pub fn readings(&self, x: &[f64], out: &mut [f64]) {
        let base = self.model.n_states() + self.actuators.len();
        for (k, o) in out.iter_mut().enumerate() {
            *o = match self.sensor_rad_s[k] {
                Some(_) => x[base + k],
                None => self.y[self.axis_sensor[k]],
            };
        }
    }

    /// The coil currents (A) for a state and the held command: the amplifier states, or the
    /// command itself for an ideal amplifier.
    #[inline(always)]
    pub fn coil_currents(&self, x: &[f64], command: &[f64], out: &mut [f64]) {
        let base = self.model.n_states();
        for (k, o) in out.iter_mut().enumerate() {
            *o = match self.amplifier_rad_s[k] {
                Some(_) => x[base + k],
                None => command[k],
            };
        }
    }

    /// The state at which the chain is at rest for the rotor state `x` (coil currents zero,
    /// sensor states equal to the signals).
    pub fn settle_chain(&mut self, x: &mut [f64]) {
        self.observe(x);
        let (n, na) = (self.model.n_states(), self.actuators.len());
        for k in 0..na {
            x[n + k] = 0.0;
            x[n + na + k] = self.y[self.axis_sensor[k]];
        }
    }

    /// Sets the amplifier states of `x` to the coil currents `current` (A, one per axis): the
    /// chain at rest with a constant command.
    pub fn hold_coil_currents(&self, x: &mut [f64], current: &[f64]) {
        let n = self.model.n_states();
        for (k, &c) in current.iter().enumerate().take(self.actuators.len()) {
            if self.amplifier_rad_s[k].is_some() {
                x[n + k] = c;
            }
        }
    }
}
