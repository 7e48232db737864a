//! The sampled-data loop of PID, PID + LQ and PID + LQG as a DSP runs it, linearised: the
//! continuous part (plant with amplifier and sensor lags) discretised exactly for held currents
//! with the delay (zero-order hold, [`crate::control::zoh_with_delays`]) and closed with the
//! controller's difference equations. The loop is stable when every eigenvalue of the
//! one-sample transition matrix is inside the unit circle (`ρ < 1`). The design's
//! loop-transfer recovery judges its Kalman filter on it ([`super::lqg::choose_recovery`]) and
//! the simulation's stability check ([`crate::sim::stability`]) is the same function.
//!
//! With the sampled continuous part `x_s[k+1] = Φ x_s + Γ i[k]`, `y[k] = C x_s[k]` and the
//! controller
//!
//! ```text
//! e[k]     = −(y[k] + K_c x_c[k] + K_p x̂[k])   (x̂ = x_p for LQ, the filter state for LQG)
//! i[k]     = C_c x_c[k] + D_c e[k]
//! x_c[k+1] = Φ_c x_c + Γ_c e[k]                 (filter + law, ZOH or Tustin of A_c, B_c, C_c)
//! x̂[k+1]   = Φ_o x̂ + Γ_o [i[k]; y[k]]           (LQG: the discrete filter's predictor,
//!                                              `closedloop::lqg::predictor_observer`)
//! ```
//!
//! the state is `z = (x_s, x_c, x̂)` and `z[k+1] = M z[k]` ([`transition`]).

use crate::linalg::balance::balanced_eigenvalues;
use crate::linalg::error::LinalgError;
use faer::Mat;

/// The continuous part sampled: `x_s[k+1] = Φ x_s[k] + Γ i[k]`, `y[k] = C x_s[k]`;
/// `plant_states` the indices of the plant's own states in `x_s` (what LQ feeds back).
#[derive(Clone, Debug)]
pub struct SampledPlant {
    pub phi: Mat<f64>,
    pub gamma: Mat<f64>,
    pub c: Mat<f64>,
    pub plant_states: Vec<usize>,
}

/// The difference equations of the module doc at one speed (gains already interpolated).
#[derive(Clone, Debug)]
pub struct DigitalLaw {
    pub phi_c: Mat<f64>,
    pub gamma_c: Mat<f64>,
    pub c_c: Mat<f64>,
    pub d_c: Mat<f64>,
    /// `K = [K_c, K_p]` (axes × (controller + plant states)); None: PID alone.
    pub k: Option<Mat<f64>>,
    /// `(Φ_o, Γ_o)` of the Kalman filter (LQG); None with `k`: LQ on the measured plant state.
    pub observer: Option<(Mat<f64>, Mat<f64>)>,
}

/// The one-sample transition matrix `M` of the module doc; states `(x_s, x_c, x̂)`.
pub fn transition(sp: &SampledPlant, law: &DigitalLaw) -> Mat<f64> {
    let (na, nc) = (law.c_c.nrows(), law.phi_c.nrows());
    let np = sp.plant_states.len();
    let ns = sp.phi.nrows();
    let no = law.observer.as_ref().map_or(0, |(p, _)| p.nrows());
    let n = ns + nc + no;
    // e = E z: the measurement, then the LQ terms.
    let mut e = Mat::<f64>::zeros(na, n);
    for k in 0..na {
        for i in 0..ns {
            e[(k, i)] = -sp.c[(k, i)];
        }
    }
    if let Some(gain) = &law.k {
        for k in 0..na {
            for m in 0..nc {
                e[(k, ns + m)] -= gain[(k, m)];
            }
            let n_est = if no > 0 { no } else { np };
            for m in 0..n_est {
                let col = if no > 0 {
                    ns + nc + m
                } else {
                    sp.plant_states[m]
                };
                e[(k, col)] -= gain[(k, nc + m)];
            }
        }
    }
    // i = I z = C_c x_c + D_c e.
    let mut cur = &law.d_c * &e;
    for k in 0..na {
        for m in 0..nc {
            cur[(k, ns + m)] += law.c_c[(k, m)];
        }
    }
    let mut m = Mat::<f64>::zeros(n, n);
    let gi = &sp.gamma * &cur;
    let ge = &law.gamma_c * &e;
    for i in 0..ns {
        for k in 0..ns {
            m[(i, k)] = sp.phi[(i, k)];
        }
        for k in 0..n {
            m[(i, k)] += gi[(i, k)];
        }
    }
    for i in 0..nc {
        for k in 0..nc {
            m[(ns + i, ns + k)] = law.phi_c[(i, k)];
        }
        for k in 0..n {
            m[(ns + i, k)] += ge[(i, k)];
        }
    }
    if let Some((phi_o, gamma_o)) = &law.observer {
        // [i; y] = [I z; C_s z].
        let mut iy = Mat::<f64>::zeros(2 * na, n);
        for k in 0..na {
            for c in 0..n {
                iy[(k, c)] = cur[(k, c)];
            }
            for c in 0..ns {
                iy[(na + k, c)] = sp.c[(k, c)];
            }
        }
        let go = gamma_o * &iy;
        for i in 0..no {
            for k in 0..no {
                m[(ns + nc + i, ns + nc + k)] = phi_o[(i, k)];
            }
            for k in 0..n {
                m[(ns + nc + i, k)] += go[(i, k)];
            }
        }
    }
    m
}

/// The spectral radius `max |z|` of a transition matrix.
pub fn spectral_radius(m: &Mat<f64>) -> Result<f64, LinalgError> {
    let ev = balanced_eigenvalues(m.as_ref())?;
    Ok(ev.iter().map(|z| z.norm()).fold(0.0, f64::max))
}
