//! PID + LQ as built: the design model's full state fed back (ideal: the rotor has no sensor
//! of it) through the DSP's sampled loop, the one the simulation runs: the plant part held by
//! ZOH with the chain's lags and delay, the law discretised by the chain's rule and the discrete
//! LQ gain the DSP runs at each speed ([`Designer::sampled_case`], the loop whose spectral
//! radius the Kalman filter's search compares PID + LQG against). With `M` its one-sample
//! transition matrix ([`crate::closedloop::sampled_loop::transition`]) each eigenvalue `z` is
//! reported as the pole `s = ln z / T`: frequency `|arg z| / (2πT)`, equivalent damping
//!
//! ```text
//! ζ = −ln|z| / √(ln²|z| + arg² z)
//! ```
//!
//! and the loop is stable at a speed when no pole grows beyond its round-off bound
//! ([`super::whole_rotor::grows`]: `|z| − 1` above the eigen-solver's bound). An analog loop
//! (no `sample_rate_hz`) has no such verdict: PID + LQ's is then the continuous design model's.

use super::loop_poles::poles;
use super::whole_rotor::{grows, LoopPole};
use super::whole_verdict::speed_runs;
use super::{DesignError, Designer, LoopController, SpeedPoint};
use serde::Serialize;

/// PID + LQ's verdict on its sampled loop as built (module doc), with the continuous design
/// model's beside it.
#[derive(Clone, Debug, Serialize)]
pub struct LqAsBuilt {
    /// Always `"sampled"`: the DSP's loop at `sample_time_s`.
    pub loop_model: &'static str,
    pub sample_time_s: f64,
    pub speeds_hz: Vec<f64>,
    pub stable: bool,
    pub unstable_speeds_hz: Vec<f64>,
    /// Per speed, the largest `|z|`.
    pub largest_radius: Vec<f64>,
    /// The least damped pole over all speeds (a growing real pole has damping ratio −1).
    pub least_damped: Option<LoopPole>,
    /// The analog (continuous) design model's verdict: the closed-loop Campbell of PID + LQ.
    pub analog_design_model_stable: bool,
    pub analog_design_model_unstable_speeds_hz: Vec<f64>,
}

impl Designer<'_> {
    /// The poles of PID + LQ's sampled loop as built at `speed_hz` for LQ weight `w`
    /// (module doc; error for an analog loop).
    pub fn lq_poles_as_built(&self, speed_hz: f64, w: f64) -> Result<Vec<LoopPole>, DesignError> {
        let (t, _) = self.chain.dsp_sampling()?;
        let case = self.sampled_case(speed_hz, w, &self.chain)?;
        let m = self.sampled_transition(&case, None, &self.chain)?;
        poles(&m, Some(t), speed_hz, None)
    }

    /// PID + LQ's verdict as built over `speeds_hz` (None for an analog loop), beside the
    /// design model's Campbell points `design_model` of the same speeds.
    pub fn lq_as_built(
        &self,
        speeds_hz: &[f64],
        w: f64,
        design_model: &[SpeedPoint],
    ) -> Result<Option<LqAsBuilt>, DesignError> {
        use rayon::prelude::*;
        let Some(t) = self.chain.sample_time_s() else {
            return Ok(None);
        };
        let per_speed: Vec<Vec<LoopPole>> = speeds_hz
            .par_iter()
            .map(|&s| self.lq_poles_as_built(s, w))
            .collect::<Result<_, _>>()?;
        let unstable: Vec<f64> = speeds_hz
            .iter()
            .zip(&per_speed)
            .filter(|(_, p)| p.is_empty() || p.iter().any(grows))
            .map(|(s, _)| *s)
            .collect();
        let largest_radius = per_speed
            .iter()
            .map(|p| p.iter().filter_map(|q| q.radius).fold(0.0, f64::max))
            .collect();
        let least_damped = per_speed
            .iter()
            .flatten()
            .filter(|p| p.damping_ratio.is_finite())
            .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
            .copied();
        let design_unstable: Vec<f64> = design_model
            .iter()
            .filter(|p| !p.stable)
            .map(|p| p.speed_hz)
            .collect();
        Ok(Some(LqAsBuilt {
            loop_model: "sampled",
            sample_time_s: t,
            speeds_hz: speeds_hz.to_vec(),
            stable: unstable.is_empty() && !speeds_hz.is_empty(),
            unstable_speeds_hz: unstable,
            largest_radius,
            least_damped,
            analog_design_model_stable: design_unstable.is_empty() && !design_model.is_empty(),
            analog_design_model_unstable_speeds_hz: design_unstable,
        }))
    }
}

impl LqAsBuilt {
    /// The verdict in words, the controller named after the rotor file's law `law`.
    pub fn verdict_line(&self, law: &str) -> String {
        let name = LoopController::Lq.label_with(law);
        let on = format!(
            "on its sampled loop as built at {:.0} Hz (the design model's full state measured: \
             ideal)",
            1.0 / self.sample_time_s
        );
        let pole = self
            .least_damped
            .map(|p| {
                format!(
                    "; least damped pole {:.1} Hz, |z| {:.5}, damping ratio {:.4} at {} Hz",
                    p.frequency_hz,
                    p.radius.unwrap_or(f64::NAN),
                    p.damping_ratio,
                    p.speed_hz
                )
            })
            .unwrap_or_default();
        let analog = match (self.analog_design_model_stable, self.stable) {
            (true, false) => " The analog design model calls it stable.",
            (false, true) => " The analog design model calls it unstable.",
            _ => "",
        };
        let (lo, hi) = (
            self.speeds_hz.first().copied().unwrap_or(0.0),
            self.speeds_hz.last().copied().unwrap_or(0.0),
        );
        if self.stable {
            format!("{name}: stable over {lo}-{hi} Hz {on}{pole}.{analog}")
        } else {
            let runs = speed_runs(&self.speeds_hz, &self.unstable_speeds_hz);
            format!("{name}: UNSTABLE at {runs} Hz {on}{pole}.{analog}")
        }
    }
}
