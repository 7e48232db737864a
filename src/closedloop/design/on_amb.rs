//! The rotor with its AMB loops closed (as ROSS's magnetic bearing element models it): the PID
//! loop of the rotor file (controller kind, signal chain with its Padé delay, gains tuned or
//! given) around the AMB plant, its closed-loop modes at one speed, for `ambrotor modes --amb`
//! and `ambrotor campbell --amb`.

use super::{DesignError, Designer, SpeedPoint};

impl Designer<'_> {
    /// Modes (oscillating eigenvalues of `A − B_U C`, lowest first, with their damping ratio)
    /// and stability of the PID loop at `speed_hz`.
    pub fn closed_loop_point(&self, speed_hz: f64) -> Result<SpeedPoint, DesignError> {
        let a = self.augmented(speed_hz)?;
        self.point(speed_hz, &a.closed(None))
    }
}
