//! The second-order low-pass of the radial controller, `[controller.low_pass]` ([`LowPass`]),
//! in series after the law of every AMB and after its notch filters
//! ([`crate::control::band_stop`]): above its corner the law's gain falls as `1/f²`, so a bending
//! mode there sees little of it, at the price of phase lag below the corner:
//!
//! ```text
//! L(s) = ω² / (s² + 2 ζ ω s + ω²),   ω = 2π f,   L(0) = 1,  |L(jω)| = 1/(2ζ),  ∠L(jω) = −90°
//! ```
//!
//! `f` = `frequency_hz`, `ζ` = `damping_ratio`. Realised with states scaled by `ω`
//! (`ẋ₁ = ω x₂`, `ẋ₂ = −ω x₁ − 2ζω x₂ + u`, `y = ω x₁`: the input enters with unit gain, as a
//! notch's does, so that the law's output couples into the section unscaled).
//!
//! As the DSP runs it: discretised with the rest of the law by the chain's rule. For Tustin the
//! corner is pre-warped, `ω_a = (2/T) tan(ω T/2)`, so that the bilinear map puts the digital
//! corner at `f` exactly (`|L_d(e^{jωT})| = 1/(2ζ)`, the phase −90° there), as the notch
//! filters' centres are ([`NotchFilter::realised_centre_rad_s`]); ZOH discretises the unwarped
//! section.

use super::ControllerError;
pub use crate::input::LowPass;
use crate::input::{Discretisation, NotchFilter};
use crate::statespace::StateSpace;
use faer::{c64, Mat};

impl LowPass {
    /// The corner of the continuous section the loop realises, rad/s: `ω`, or pre-warped for a
    /// Tustin DSP sampled at `t` (module doc). Error when `f` is not below the Nyquist frequency.
    pub fn realised_corner_rad_s(
        &self,
        sampling: Option<(f64, crate::input::Discretisation)>,
    ) -> Result<f64, ControllerError> {
        // The same pre-warping as a notch's centre: a notch at the corner frequency.
        let at_corner = NotchFilter {
            frequency_hz: self.frequency_hz,
            width_hz: self.frequency_hz,
            depth_db: 0.0,
            amb: None,
        };
        at_corner
            .realised_centre_rad_s(sampling)
            .map_err(|_| ControllerError::BadValue {
                what: "low-pass corner frequency (Hz) against the DSP's Nyquist frequency",
                must: "below the Nyquist frequency 1/(2T)",
                value: self.frequency_hz,
            })
    }

    /// `L(s)` of the section with corner `w` rad/s (module doc: the closed form).
    pub fn transfer_at(&self, w: f64, s: c64) -> c64 {
        let w2 = c64::new(w * w, 0.0);
        w2 / (s * s + s * (2.0 * self.damping_ratio * w) + w2)
    }

    /// The section with corner `w` rad/s as a SISO state space, input `in_name`, output
    /// `out_name`, states `state_prefix_0`, `_1`: the states, input and names of the notch
    /// section of the same poles ([`NotchFilter::section`]), read out as `y = ω x₁`.
    pub fn section(
        &self,
        w: f64,
        names: (&str, &str, &str),
    ) -> Result<StateSpace, ControllerError> {
        let same_poles = NotchFilter {
            frequency_hz: self.frequency_hz,
            width_hz: 2.0 * self.damping_ratio * self.frequency_hz,
            depth_db: 0.0,
            amb: None,
        };
        let notch = same_poles.section(w, names)?;
        let c = Mat::from_fn(1, 2, |_, j| if j == 0 { w } else { 0.0 });
        Ok(StateSpace::new(
            notch.a().to_owned(),
            notch.b().to_owned(),
            c,
            Mat::zeros(1, 1),
            None,
        )?
        .with_state_names(notch.states())?
        .with_input_names(notch.inputs())?
        .with_output_names(notch.outputs())?)
    }
}

/// `law` (a SISO `e → i` of axis `axis`) followed by `low_pass` (None: `law` unchanged), its
/// corner as the chain `chain` realises it ([`LowPass::realised_corner_rad_s`]). The input and
/// output names stay the law's.
pub fn low_passed(
    law: StateSpace,
    low_pass: Option<&LowPass>,
    axis: &str,
    sampling: Option<(f64, Discretisation)>,
) -> Result<StateSpace, ControllerError> {
    let Some(lp) = low_pass else {
        return Ok(law);
    };
    let w = lp.realised_corner_rad_s(sampling)?;
    let output = law.outputs()[0].clone();
    let section = lp.section(w, (&output, &output, &format!("lowpass_{axis}")))?;
    Ok(law.series(&section)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::Discretisation;
    use std::f64::consts::PI;

    /// The realisation equals the closed form `ω²/(s² + 2ζωs + ω²)` to round-off (1e-12
    /// relative) at and around the corner, and has `L(0) = 1`, `|L(jω)| = 1/(2ζ)`.
    #[test]
    fn the_section_is_the_closed_form() {
        let lp = LowPass {
            frequency_hz: 450.0,
            damping_ratio: 0.6,
        };
        let w = 2.0 * PI * lp.frequency_hz;
        let ss = lp.section(w, ("e", "i", "lp")).unwrap();
        for f in [0.0, 100.0, 450.0, 2000.0] {
            let s = c64::new(0.0, 2.0 * PI * f);
            let got = ss.evaluate(s).unwrap()[(0, 0)];
            let want = lp.transfer_at(w, s);
            assert!((got - want).norm() < 1e-12 * want.norm(), "{f} Hz: {got:?}");
        }
        let at = lp.transfer_at(w, c64::new(0.0, w));
        assert!((at.norm() - 1.0 / 1.2).abs() < 1e-12 && (at.arg() + 0.5 * PI).abs() < 1e-12);
    }

    /// Pre-warped for Tustin at `T`, the digital section has at `e^{jωT}` exactly the analog
    /// corner's response `1/(2ζ) ∠−90°` (to 1e-9: the bilinear map's round-off), and a corner at
    /// or above the Nyquist frequency is an error.
    #[test]
    fn the_tustin_corner_is_at_the_frequency() {
        let lp = LowPass {
            frequency_hz: 3000.0,
            damping_ratio: std::f64::consts::FRAC_1_SQRT_2,
        };
        let t = 1.0 / 10_000.0;
        let w = lp
            .realised_corner_rad_s(Some((t, Discretisation::Tustin)))
            .unwrap();
        let ss = lp.section(w, ("e", "i", "lp")).unwrap();
        let d = crate::control::discrete_controller(&ss, t, Discretisation::Tustin).unwrap();
        let wt = 2.0 * PI * lp.frequency_hz * t;
        let got = d.evaluate(c64::new(wt.cos(), wt.sin())).unwrap()[(0, 0)];
        let want = c64::new(0.0, -1.0 / (2.0 * lp.damping_ratio));
        assert!((got - want).norm() < 1e-9, "{got:?}");
        let too_high = LowPass {
            frequency_hz: 5000.0,
            ..lp
        };
        assert!(too_high
            .realised_corner_rad_s(Some((t, Discretisation::Tustin)))
            .is_err());
    }
}
