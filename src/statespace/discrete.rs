//! Discretisation of continuous-time systems: zero-order hold and Tustin (bilinear).

use faer::prelude::*;
use faer::Mat;

use super::error::StateSpaceError;
use super::model::{check_sample_time, solve_nonsingular, StateSpace};
use crate::linalg::expm::hold_integrals;

impl StateSpace {
    fn require_continuous(&self) -> Result<(), StateSpaceError> {
        match self.dt() {
            None => Ok(()),
            Some(t) => Err(StateSpaceError::NotContinuous(t)),
        }
    }

    fn discretised(
        &self,
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        t: f64,
    ) -> Result<StateSpace, StateSpaceError> {
        let names = [
            self.states().to_vec(),
            self.inputs().to_vec(),
            self.outputs().to_vec(),
        ];
        StateSpace::from_parts([a, b, c, d], names, Some(t))
    }

    /// Zero-order-hold discretisation with sample time `t` (exact for piecewise-constant inputs):
    ///
    /// ```text
    /// exp([[A, B], [0, 0]] T) = [[Φ, Γ], [0, I]],   Φ = e^{AT},  Γ = ∫₀ᵀ e^{Aτ} dτ B
    /// x[k+1] = Φ x[k] + Γ u[k],   y[k] = C x[k] + D u[k]
    /// ```
    ///
    /// The augmented exponential avoids inverting `A` (which may be singular). Errors:
    /// [`StateSpaceError::NotContinuous`], [`StateSpaceError::InvalidSampleTime`],
    /// [`StateSpaceError::Expm`] if the exponential overflows.
    pub fn c2d_zoh(&self, t: f64) -> Result<StateSpace, StateSpaceError> {
        self.require_continuous()?;
        check_sample_time(Some(t))?;
        let (phi, gamma) = hold_integrals(self.a(), self.b(), t)?;
        self.discretised(phi, gamma, self.c().to_owned(), self.d().to_owned(), t)
    }

    /// Tustin (bilinear) discretisation with sample time `t`, optionally prewarped so that the
    /// discrete response equals the continuous one exactly at `prewarp` rad/s.
    ///
    /// With `τ = t`, or `τ = 2 tan(ω_p t / 2) / ω_p` when prewarping (python-control's
    /// `sample_system(..., 'bilinear', prewarp_frequency)`, scipy's `cont2discrete` 'bilinear'):
    ///
    /// ```text
    /// M = I − A τ/2
    /// A_d = M⁻¹ (I + A τ/2),  B_d = M⁻¹ B τ,  C_d = C M⁻¹,  D_d = D + C M⁻¹ B τ/2
    /// ```
    ///
    /// which realises `G_d(z) = G(s)` at `s = (2/τ)(z − 1)/(z + 1)`.
    ///
    /// Errors: [`StateSpaceError::NotContinuous`], [`StateSpaceError::InvalidSampleTime`],
    /// [`StateSpaceError::InvalidFrequency`] if `prewarp` is not in `(0, π/t)` (below Nyquist),
    /// [`StateSpaceError::Singular`] if `2/τ` is an eigenvalue of `A`.
    pub fn c2d_tustin(&self, t: f64, prewarp: Option<f64>) -> Result<StateSpace, StateSpaceError> {
        self.require_continuous()?;
        check_sample_time(Some(t))?;
        let tau = match prewarp {
            None => t,
            Some(w) if w.is_finite() && w > 0.0 && w * t < std::f64::consts::PI => {
                2.0 * (w * t / 2.0).tan() / w
            }
            Some(w) => return Err(StateSpaceError::InvalidFrequency(w)),
        };
        let n = self.nstates();
        let id = Mat::<f64>::identity(n, n);
        let half = self.a() * Scale(tau / 2.0);
        let m = &id - &half;
        let rhs = Mat::from_fn(n, n + self.ninputs(), |i, j| {
            if j < n {
                id[(i, j)] + half[(i, j)]
            } else {
                self.b()[(i, j - n)] * tau
            }
        });
        let singular = StateSpaceError::Singular("I − A τ/2 (eigenvalue of A at 2/τ)");
        let x = solve_nonsingular(m.as_ref(), rhs.as_ref()).ok_or(singular.clone())?;
        let bd = x.as_ref().subcols(n, self.ninputs()).to_owned();
        let cd = solve_nonsingular(m.transpose(), self.c().transpose())
            .ok_or(singular)?
            .transpose()
            .to_owned();
        let dd = self.d() + (self.c() * &bd) * Scale(0.5);
        self.discretised(x.as_ref().subcols(0, n).to_owned(), bd, cd, dd, t)
    }
}
