//! A controller given as a transfer function in `s`, coefficients highest power first:
//!
//! ```text
//! C(s) = g · (b_0 s^m + … + b_m) / (a_0 s^n + … + a_n),   m ≤ n (proper), a_0 ≠ 0
//! ```
//!
//! Realised in observable canonical form after a frequency scaling `s = ω_0 ŝ` with
//! `ω_0 = max_i |a_i/a_0|^{1/i}` (a bound on the pole magnitudes), which brings every scaled
//! coefficient to at most 1 in magnitude: with the monic `ŝ^n + â_1 ŝ^{n−1} + … + â_n`,
//! `â_i = a_i / (a_0 ω_0^i)`, the strictly proper remainder `ĉ_i = (b̃_i − b̃_0 a_i/a_0)/ω_0^i`
//! (`b̃` the numerator padded to degree n and divided by `a_0`),
//!
//! ```text
//! Â = [ −â_1  1  0 … ]   B̂ = [ ĉ_1 ]   C = [1 0 … 0],   D = g b̃_0
//!     [ −â_2  0  1 … ]       [  ⋮  ]
//!     [ −â_n  0  0 … ]       [ ĉ_n ]
//! A = ω_0 Â,  B = ω_0 g B̂
//! ```
//!
//! since `Ĉ (ŝI − Â)⁻¹ B̂ = Ĉ (sI − ω_0 Â)⁻¹ ω_0 B̂` at `ŝ = s/ω_0`.

use super::ControllerError;
use crate::statespace::StateSpace;
use faer::{c64, Mat};

/// A proper SISO transfer function with a gain.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TransferFunction {
    /// b_0 … b_m, highest power first.
    pub numerator: Vec<f64>,
    /// a_0 … a_n, highest power first.
    pub denominator: Vec<f64>,
    /// g (A/m with `numerator/denominator` dimensionless).
    pub gain: f64,
}

fn finite(what: &'static str, v: &[f64]) -> Result<(), ControllerError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(ControllerError::BadValue {
            what,
            must: "finite",
            value,
        }),
        None => Ok(()),
    }
}

/// `p(s)` by Horner's rule, coefficients highest power first.
pub fn polynomial(coefficients: &[f64], s: c64) -> c64 {
    coefficients
        .iter()
        .fold(c64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

impl TransferFunction {
    /// Checks finiteness, a non-zero leading denominator coefficient and properness (leading
    /// zeros of the numerator are dropped first).
    pub fn new(numerator: &[f64], denominator: &[f64], gain: f64) -> Result<Self, ControllerError> {
        finite("numerator coefficient", numerator)?;
        finite("denominator coefficient", denominator)?;
        finite("gain", &[gain])?;
        if denominator.first().is_none_or(|&a| a == 0.0) {
            return Err(ControllerError::Denominator);
        }
        let first = numerator.iter().position(|&b| b != 0.0);
        let numerator = first.map_or(vec![0.0], |k| numerator[k..].to_vec());
        if numerator.len() > denominator.len() {
            return Err(ControllerError::Improper {
                numerator: numerator.len() - 1,
                denominator: denominator.len() - 1,
            });
        }
        Ok(Self {
            numerator,
            denominator: denominator.to_vec(),
            gain,
        })
    }

    /// `C(s)` at one complex point.
    pub fn transfer(&self, s: c64) -> c64 {
        polynomial(&self.numerator, s) / polynomial(&self.denominator, s) * self.gain
    }

    /// The scaled observable canonical realisation of the module doc.
    pub fn state_space(&self) -> Result<StateSpace, ControllerError> {
        let a0 = self.denominator[0];
        let n = self.denominator.len() - 1;
        let a: Vec<f64> = self.denominator.iter().map(|v| v / a0).collect();
        let mut b = vec![0.0; n + 1 - self.numerator.len()];
        b.extend(self.numerator.iter().map(|v| v / a0));
        let w0 = (1..=n)
            .map(|i| a[i].abs().powf(1.0 / i as f64))
            .fold(0.0, f64::max);
        let w0 = if w0 > 0.0 { w0 } else { 1.0 };
        let ah: Vec<f64> = (0..=n).map(|i| a[i] / w0.powi(i as i32)).collect();
        let ch: Vec<f64> = (0..=n)
            .map(|i| (b[i] - b[0] * a[i]) / w0.powi(i as i32))
            .collect();
        let am = Mat::from_fn(n, n, |i, j| {
            if j == 0 {
                -ah[i + 1] * w0
            } else if j == i + 1 {
                w0
            } else {
                0.0
            }
        });
        let bm = Mat::from_fn(n, 1, |i, _| ch[i + 1] * w0 * self.gain);
        let cm = Mat::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
        let dm = Mat::from_fn(1, 1, |_, _| b[0] * self.gain);
        // |Â| ≤ 1 and ω_0 is finite, so only the input gains can overflow: gain · b̃ (the
        // numerator over a_0) beyond the largest double.
        let overflow = (0..n)
            .map(|i| bm[(i, 0)])
            .chain([dm[(0, 0)]])
            .find(|v| !v.is_finite());
        if let Some(value) = overflow {
            return Err(ControllerError::BadValue {
                what: "the transfer controller's input gain (gain × numerator / denominator[0], \
                       scaled by the pole size)",
                must: "finite (smaller gain or numerator, or a larger denominator[0])",
                value,
            });
        }
        Ok(StateSpace::new(am, bm, cm, dm, None)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `C(s) = g (b_0 s + b_1)/(s + a_1)`: with `g b_0` beyond the largest double the
    /// feed-through `D = g b_0` overflows, and with `g b_1 ω_0` the input column; both are
    /// refused by name (they reached the closed loop as "A[i, j] is not finite" before), while
    /// the same function at a representable gain realises to `C(s)` (to 1e-12 relative at
    /// s = 100i: a first-order realisation, a few operations of round-off).
    #[test]
    fn overflowing_input_gains_are_refused_by_name() {
        for (num, gain) in [(vec![1e300, 1.0], 1e10), (vec![1.0, 1e300], 1e10)] {
            let tf = TransferFunction::new(&num, &[1.0, 1e3], gain).unwrap();
            let err = tf.state_space().unwrap_err();
            let text = err.to_string();
            assert!(
                matches!(err, ControllerError::BadValue { .. }) && text.contains("gain"),
                "{num:?} × {gain}: {text}"
            );
        }
        let tf = TransferFunction::new(&[2.0, 3.0], &[1.0, 1e3], 1e5).unwrap();
        let ss = tf.state_space().unwrap();
        let s = c64::new(0.0, 100.0);
        let want = tf.transfer(s);
        let got = ss.evaluate(s).unwrap()[(0, 0)];
        assert!(
            (got - want).norm() <= 1e-12 * want.norm(),
            "{got} vs {want}"
        );
    }
}
