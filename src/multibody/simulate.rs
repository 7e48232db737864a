//! Fixed-step time integration of eq. 20 by the classical Runge–Kutta method (RK4).
//!
//! `x_{k+1} = x_k + (h/6)(k₁ + 2k₂ + 2k₃ + k₄)`, global error `O(h⁴)`. The quaternion is
//! integrated as it is (its norm drifts at the integration error; the rotation normalises it).

use super::model::MultibodyModel;
use super::MultibodyError;

/// A sampled trajectory.
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub time: Vec<f64>,
    pub states: Vec<Vec<f64>>,
}

/// One RK4 step of `dx/dt = f(t, x)`.
pub fn rk4_step(
    f: &mut impl FnMut(f64, &[f64]) -> Vec<f64>,
    t: f64,
    x: &[f64],
    h: f64,
) -> Vec<f64> {
    let shifted = |x: &[f64], k: &[f64], c: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + c * b).collect()
    };
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &shifted(x, &k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &shifted(x, &k2, 0.5 * h));
    let k4 = f(t + h, &shifted(x, &k3, h));
    (0..x.len())
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

/// Integrates `dx/dt = f(t, x)` from `x0` at `t = 0` over `steps` steps of `h`, keeping every
/// `every`-th state (and the first and the last).
pub fn rk4(
    mut f: impl FnMut(f64, &[f64]) -> Vec<f64>,
    x0: &[f64],
    h: f64,
    steps: usize,
    every: usize,
) -> Result<Trajectory, MultibodyError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(MultibodyError::TimeStep(h));
    }
    let every = every.max(1);
    let mut x = x0.to_vec();
    let mut out = Trajectory {
        time: vec![0.0],
        states: vec![x.clone()],
    };
    for k in 0..steps {
        let t = k as f64 * h;
        x = rk4_step(&mut f, t, &x, h);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(MultibodyError::NotFinite { t: t + h });
        }
        if (k + 1) % every == 0 || k + 1 == steps {
            out.time.push(t + h);
            out.states.push(x.clone());
        }
    }
    Ok(out)
}

impl MultibodyModel {
    /// Simulates the nonlinear model from `x0` with inputs `input(t, x)` (length
    /// [`Self::n_inputs`]): RK4, step `h`, `steps` steps, every `every`-th state kept.
    pub fn simulate(
        &self,
        x0: &[f64],
        mut input: impl FnMut(f64, &[f64]) -> Vec<f64>,
        h: f64,
        steps: usize,
        every: usize,
    ) -> Result<Trajectory, MultibodyError> {
        if x0.len() != self.n_states() {
            return Err(MultibodyError::Length {
                what: "initial state",
                got: x0.len(),
                expected: self.n_states(),
            });
        }
        if let Some(v) = x0.iter().find(|v| !v.is_finite()) {
            return Err(MultibodyError::NonFinite {
                what: "initial state".into(),
                value: *v,
            });
        }
        let u0 = input(0.0, x0);
        if u0.len() != self.n_inputs() {
            return Err(MultibodyError::Length {
                what: "input",
                got: u0.len(),
                expected: self.n_inputs(),
            });
        }
        let nu = self.n_inputs();
        rk4(
            |t, x| {
                let u = input(t, x);
                if u.len() != nu {
                    return vec![f64::NAN; x.len()];
                }
                self.rhs(x, &u)
            },
            x0,
            h,
            steps,
            every,
        )
    }
}

/// Work space of [`rk4_step_into`]: the four slopes and the shifted state.
#[derive(Clone, Debug)]
pub struct Rk4Work {
    k: [Vec<f64>; 4],
    shifted: Vec<f64>,
}

impl Rk4Work {
    pub fn new(n: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            shifted: vec![0.0; n],
        }
    }
}

/// One RK4 step of `dx/dt = f(t, x)` in place, `f(t, x, dx)` writing the slope into `dx`:
/// the same formula as [`rk4_step`], without allocating.
#[inline(always)]
pub fn rk4_step_into(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    x: &mut [f64],
    h: f64,
    w: &mut Rk4Work,
) {
    let n = x.len();
    let [k1, k2, k3, k4] = &mut w.k;
    let s = &mut w.shifted;
    f(t, x, k1);
    for i in 0..n {
        s[i] = x[i] + 0.5 * h * k1[i];
    }
    f(t + 0.5 * h, s, k2);
    for i in 0..n {
        s[i] = x[i] + 0.5 * h * k2[i];
    }
    f(t + 0.5 * h, s, k3);
    for i in 0..n {
        s[i] = x[i] + h * k3[i];
    }
    f(t + h, s, k4);
    for i in 0..n {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}
