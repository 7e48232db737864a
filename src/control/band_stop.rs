//! The structural notch (band-stop) filter of the radial controller, `[[controller.notch_filter]]`
//! ([`NotchFilter`]), in series after the law of every AMB it names: a second-order section
//! whose zeros sit just off the imaginary axis at the notch frequency, so that a bending mode the
//! law would drive unstable sees almost no controller gain (Schweitzer & Maslen, *Magnetic
//! Bearings*, the chapter on control of flexible rotors; Franklin, Powell & Workman, *Digital
//! Control of Dynamic Systems*, §6.3.1 on pre-warping):
//!
//! ```text
//! N(s) = (s² + 2 g ζ ω s + ω²) / (s² + 2 ζ ω s + ω²),   ω = 2π f,  ζ = B / (2 f),  g = 10^(−d/20)
//! |N(jω)| = g,  N(0) = N(j∞) = 1
//! ```
//!
//! `f` = `frequency_hz`, `B` = `width_hz` (for `g = 0` exactly the band between the −3 dB points:
//! `|ω² − w²| = 2ζω w` there, so `w₂ − w₁ = 2ζω`), `d` = `depth_db`. Realised with states
//! scaled by `ω` (`ẋ₁ = ω x₂`, `ẋ₂ = −ω x₁ − 2ζω x₂ + u`, `y = u + 2ζω (g − 1) x₂`).
//!
//! As the DSP runs it: discretised with the rest of the law by the chain's rule. For Tustin the
//! section's centre is pre-warped, `ω_a = (2/T) tan(ω T/2)`, so that the bilinear map (which
//! sends `jω_a` to `e^{jωT}`) puts the digital notch at `f` exactly: `N_d(e^{jωT}) = g`. The
//! continuous model of the sampled loop (the design model's eigen-analysis) carries the same
//! pre-warped section, as it carries the rest of the law without its Tustin warping. ZOH (when
//! the file says so) discretises the unwarped section, whose digital notch then lies near `f`,
//! not at it.
//!
//! Written here: a second-order section has no crate of its own worth a dependency.

use super::ControllerError;
use crate::input::Discretisation;
pub use crate::input::NotchFilter;
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

impl NotchFilter {
    /// `ζ = B/(2f)` of the section's poles.
    pub fn pole_damping(&self) -> f64 {
        self.width_hz / (2.0 * self.frequency_hz)
    }

    /// `g = 10^(−d/20)`, the gain at the centre.
    pub fn centre_gain(&self) -> f64 {
        10f64.powf(-self.depth_db / 20.0)
    }

    /// The centre of the continuous section the loop realises, rad/s: `ω`, or pre-warped for a
    /// Tustin DSP sampled at `t` (module doc). Error when `f` is not below the Nyquist frequency.
    pub fn realised_centre_rad_s(
        &self,
        sampling: Option<(f64, Discretisation)>,
    ) -> Result<f64, ControllerError> {
        let w = 2.0 * PI * self.frequency_hz;
        match sampling {
            Some((t, rule)) => {
                if w * t >= PI {
                    return Err(ControllerError::BadValue {
                        what: "notch filter frequency (Hz) against the DSP's Nyquist frequency",
                        must: "below the Nyquist frequency 1/(2T)",
                        value: self.frequency_hz,
                    });
                }
                Ok(match rule {
                    Discretisation::Tustin => 2.0 / t * (0.5 * w * t).tan(),
                    Discretisation::Zoh => w,
                })
            }
            None => Ok(w),
        }
    }

    /// `N(s)` of the section centred at `w` rad/s (module doc: the closed form).
    pub fn transfer_at(&self, w: f64, s: c64) -> c64 {
        let (z, g) = (self.pole_damping(), self.centre_gain());
        let w2 = c64::new(w * w, 0.0);
        (s * s + s * (2.0 * g * z * w) + w2) / (s * s + s * (2.0 * z * w) + w2)
    }

    /// The section centred at `w` rad/s as a SISO state space, input `in_name`, output
    /// `out_name`, states `state_prefix_0`, `_1`.
    pub fn section(
        &self,
        w: f64,
        (in_name, out_name, state_prefix): (&str, &str, &str),
    ) -> Result<StateSpace, ControllerError> {
        let (z, g) = (self.pole_damping(), self.centre_gain());
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => w,
            (1, 0) => -w,
            (1, 1) => -2.0 * z * w,
            _ => 0.0,
        });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(
            1,
            2,
            |_, j| if j == 1 { 2.0 * z * w * (g - 1.0) } else { 0.0 },
        );
        let d = Mat::from_fn(1, 1, |_, _| 1.0);
        Ok(StateSpace::new(a, b, c, d, None)?
            .with_state_names(&[format!("{state_prefix}_0"), format!("{state_prefix}_1")])?
            .with_input_names(&[in_name])?
            .with_output_names(&[out_name])?)
    }
}

/// `law` (a SISO `e → i` of axis `axis` of AMB `amb`) followed by every notch of `notches` that
/// runs on `amb`, each section centred as the DSP's `sampling` (`(T, rule)`,
/// [`crate::control::SignalChain::sampling`]; None: analog) realises it
/// ([`NotchFilter::realised_centre_rad_s`]). The input and output names stay the law's.
pub fn notched(
    law: StateSpace,
    notches: &[NotchFilter],
    (amb, axis): (&str, &str),
    sampling: Option<(f64, Discretisation)>,
) -> Result<StateSpace, ControllerError> {
    let mut out = law;
    for (k, n) in notches
        .iter()
        .enumerate()
        .filter(|(_, n)| n.applies_to(amb))
    {
        let w = n.realised_centre_rad_s(sampling)?;
        let output = out.outputs()[0].clone();
        let section = n.section(w, (&output, &output, &format!("notch{k}_{axis}")))?;
        out = out.series(&section)?;
    }
    Ok(out)
}
