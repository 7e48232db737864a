//! The exact step of the signal chain's first-order lags ([`super::chain`]) over one RK4 step
//! of length `h` of the rotor, so that the lags set no bound on the step.
//!
//! - Amplifier, `di/dt = ω_a (i_c − i)` with the command `i_c` held over the step: exactly
//!   `i(s) = i_c + (i_0 − i_c) e^{−ω_a s}`; the state takes `i(h)`. The rotor's RK4 stages
//!   (at `s = 0, h/2, h/2, h`) are given the transient with the factors that make RK4's
//!   increments of velocity and position exact for a force linear in the current
//!   ([`stage_decays`]).
//! - Sensor, `dy_m/dt = λ (y − y_m)` (`λ = ω_s`), driven by the rotor's signal `y(s)`:
//!   `y_m(h) = e^{−λh} y_m(0) + λh ∫₀¹ e^{−λh(1−θ)} y(θh) dθ`, with `y` the quadratic through
//!   the signal at the RK4 stages (`y(0)`, the mean of the two midpoint stages, `y(h)`) and the
//!   kernel integrated exactly: the weights of Cox and Matthews' ETDRK4 (J. Comput. Phys. 176,
//!   2002, eq. 26), for any `λh` (stable and exact for a constant signal).
//!
//! The lags feed nothing back within the step (the sensor lag only what the next sample reads,
//! the amplifier only the coil current, a function of time alone), so this is the exact
//! solution of each lag given the rotor's stages; its error is the quadrature's, of order
//! `(ωh)³` of the rotor's own motion `ω` (against `(λh)⁵` of RK4 with the lag as a state,
//! which asked for `λh ≤ 0.4`).

/// Weights `(w_0, w_½, w_1)` of `∫₀¹ e^{z(1−θ)} p(θ) dθ = w_0 p(0) + w_½ p(½) + w_1 p(1)` for
/// every quadratic `p` (Cox and Matthews' `f_1, 4 f_2, f_3` of `z = −λh`; a power series for
/// `|z| < 1`, where the closed form loses digits to cancellation).
pub fn quadratic_weights(z: f64) -> [f64; 3] {
    if z.abs() < 1.0 {
        // e^{zu} = Σ zᵏuᵏ/k!, u = 1 − θ; the Lagrange basis in u: node θ = 0 is u = 1
        // (2u² − u), θ = ½ (4u − 4u²), θ = 1 is u = 0 (2u² − 3u + 1).
        let (mut w, mut term) = ([0.0; 3], 1.0);
        for k in 0..40 {
            let kf = k as f64;
            let (m1, m2, m3) = (1.0 / (kf + 1.0), 1.0 / (kf + 2.0), 1.0 / (kf + 3.0));
            w[0] += term * (2.0 * m3 - m2);
            w[1] += term * (4.0 * m2 - 4.0 * m3);
            w[2] += term * (2.0 * m3 - 3.0 * m2 + m1);
            term *= z / (kf + 1.0);
            if term.abs() < 1e-18 {
                break;
            }
        }
        return w;
    }
    let (e, z3) = (z.exp(), z * z * z);
    [
        (-4.0 - z + e * (4.0 - 3.0 * z + z * z)) / z3,
        4.0 * (2.0 + z + e * (z - 2.0)) / z3,
        (-4.0 - 3.0 * z - z * z + e * (4.0 - z)) / z3,
    ]
}

/// The factors `g` of the amplifier's transient `(i_0 − i_c) g` given to RK4's stages over a
/// step with `z = ω_a h`: 1 at the start, `g_½` at both midpoint stages, `g_1` at the end, then
/// `e^{−z}` (the exact current at the step's end, which the state takes). For `ẍ = F(t)` RK4's
/// increments are `Δv = h (F_0 + 2F_½ + 2F_½' + F_1)/6` and `Δx = h v_0 + h² (F_0 + F_½ +
/// F_½')/6`; `g_½`, `g_1` make both exact for a force linear in the current: `(1 + 2g_½)/6 =
/// ∫₀¹ (1 − θ) e^{−zθ} dθ` and `(1 + 4g_½ + g_1)/6 = ∫₀¹ e^{−zθ} dθ`. They agree with the
/// instantaneous `e^{−z/2}`, `e^{−z}` to `O(z³)`; at `z` of order one the instantaneous values
/// would err by Simpson's rule on the exponential (0.5 % of the transient at `z = π/2`).
pub fn stage_decays(z: f64) -> [f64; 3] {
    // A = ∫₀¹ e^{−zθ} dθ, B = ∫₀¹ (1 − θ) e^{−zθ} dθ; series below 1 (cancellation).
    let (a, b) = if z < 1.0 {
        let (mut a, mut b, mut term) = (0.0, 0.0, 1.0);
        for k in 0..40 {
            let kf = k as f64;
            a += term / (kf + 1.0);
            b += term / ((kf + 1.0) * (kf + 2.0));
            term *= -z / (kf + 1.0);
            if term.abs() < 1e-18 {
                break;
            }
        }
        (a, b)
    } else {
        let e = (-z).exp();
        ((1.0 - e) / z, (z - 1.0 + e) / (z * z))
    };
    let half = (6.0 * b - 1.0) / 2.0;
    [half, 6.0 * a - 1.0 - 4.0 * half, (-z).exp()]
}

/// The lags of every axis over one RK4 step (buffers made once; nothing allocated per step).
#[derive(Clone, Debug, Default)]
pub struct LagStep {
    /// Per axis: `ω_a` and `λ` (rad/s; None: ideal element).
    amplifier: Vec<Option<f64>>,
    sensor: Vec<Option<f64>>,
    /// The step the weights below are for, s.
    h: f64,
    /// Per axis: the amplifier's decay factors of the midpoint and end stages and `e^{−ω_a h}`
    /// ([`stage_decays`]); and `e^{−λh}` with `λh · (w_0, w_½, w_1)`.
    amp_decay: Vec<[f64; 3]>,
    sensor_weights: Vec<[f64; 4]>,
    /// Per axis the coil current at the step's start, A.
    from: Vec<f64>,
    /// The RK4 stage being evaluated (0-3) and the sensor signal at each stage, per axis.
    pub(super) stage: usize,
    signal: [Vec<f64>; 4],
}

impl LagStep {
    pub fn new(amplifier: Vec<Option<f64>>, sensor: Vec<Option<f64>>) -> Self {
        let na = amplifier.len();
        Self {
            amplifier,
            sensor,
            h: f64::NAN,
            amp_decay: vec![[1.0; 3]; na],
            sensor_weights: vec![[1.0, 0.0, 0.0, 0.0]; na],
            from: vec![0.0; na],
            stage: 0,
            signal: std::array::from_fn(|_| vec![0.0; na]),
        }
    }

    /// Starts a step of length `h` from the coil currents `from` (A per axis).
    #[inline(always)]
    pub fn start(&mut self, h: f64, from: &[f64]) {
        if h != self.h {
            self.h = h;
            for (k, d) in self.amp_decay.iter_mut().enumerate() {
                *d = self.amplifier[k].map_or([1.0; 3], |w| stage_decays(w * h));
            }
            for (k, s) in self.sensor_weights.iter_mut().enumerate() {
                *s = self.sensor[k].map_or([1.0, 0.0, 0.0, 0.0], |l| {
                    let w = quadratic_weights(-l * h);
                    [(-l * h).exp(), l * h * w[0], l * h * w[1], l * h * w[2]]
                });
            }
        }
        self.from.copy_from_slice(from);
        self.stage = 0;
    }

    /// The coil current of axis `k` with the command `command` held, at the present stage.
    #[inline(always)]
    pub fn current(&self, k: usize, command: f64) -> f64 {
        let d = match self.stage {
            0 => return self.from[k],
            1 | 2 => self.amp_decay[k][0],
            _ => self.amp_decay[k][1],
        };
        command + (self.from[k] - command) * d
    }

    /// Records axis `k`'s sensor signal at the present stage.
    #[inline(always)]
    pub fn sense(&mut self, k: usize, signal: f64) {
        self.signal[self.stage.min(3)][k] = signal;
    }

    /// The coil current of axis `k` at the step's end.
    #[inline(always)]
    pub fn current_at_end(&self, k: usize, command: f64) -> f64 {
        command + (self.from[k] - command) * self.amp_decay[k][2]
    }

    /// The sensor state of axis `k` at the step's end from `y_m` at its start.
    #[inline(always)]
    pub fn sensor_at_end(&self, k: usize, y_m: f64) -> f64 {
        let [e, w0, wm, w1] = self.sensor_weights[k];
        let s = &self.signal;
        e * y_m + w0 * s[0][k] + wm * 0.5 * (s[1][k] + s[2][k]) + w1 * s[3][k]
    }

    /// Whether axis `k` has an amplifier lag, a sensor lag.
    #[inline(always)]
    pub fn has_amplifier(&self, k: usize) -> bool {
        self.amplifier[k].is_some()
    }

    #[inline(always)]
    pub fn has_sensor(&self, k: usize) -> bool {
        self.sensor[k].is_some()
    }
}

impl super::rotor::NonlinearRotor {
    /// Starts an RK4 step of length `h` from `x` whose chain lags are stepped exactly
    /// ([`super::lags`]): the four [`Self::derivative_exact_lags`] of the step, then
    /// [`Self::finish_lag_step`].
    #[inline(always)]
    pub fn start_lag_step(&mut self, x: &[f64], h: f64) {
        let n = self.model.n_states();
        let na = self.actuators.len();
        let mut from = std::mem::take(&mut self.coil);
        from.copy_from_slice(&x[n..n + na]);
        self.lags.start(h, &from);
        self.coil = from;
    }

    /// Sets the lag states of `x` (after the RK4 step) to their exact values at the step's end.
    #[inline(always)]
    pub fn finish_lag_step(&mut self, x: &mut [f64], command: &[f64]) {
        let (n, na) = (self.model.n_states(), self.actuators.len());
        for k in 0..na {
            if self.lags.has_amplifier(k) {
                x[n + k] = self.lags.current_at_end(k, command[k]);
            }
            if self.lags.has_sensor(k) {
                x[n + na + k] = self.lags.sensor_at_end(k, x[n + na + k]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Simpson's rule on a fine grid of `∫₀¹ e^{z(1−θ)} p(θ) dθ` (error ~1e-15 at 2000
    /// panels for |z| ≤ 8).
    fn integral(z: f64, p: impl Fn(f64) -> f64) -> f64 {
        let n = 2000;
        let f = |t: f64| (z * (1.0 - t)).exp() * p(t);
        let h = 1.0 / n as f64;
        let mut s = f(0.0) + f(1.0);
        for i in 1..n {
            s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    }

    #[test]
    fn weights_integrate_every_quadratic_exactly_against_the_kernel() {
        for z in [
            -8.0,
            -std::f64::consts::PI,
            -1.0001,
            -0.9999,
            -0.5,
            -1e-3,
            0.0,
        ] {
            let w = quadratic_weights(z);
            for (a, b, c) in [(1.0, 0.0, 0.0), (0.3, -1.2, 0.0), (-0.7, 0.4, 2.5)] {
                let p = |t: f64| a + b * t + c * t * t;
                let got = w[0] * p(0.0) + w[1] * p(0.5) + w[2] * p(1.0);
                let want = integral(z, p);
                assert!(
                    (got - want).abs() < 1e-12 * want.abs().max(1.0),
                    "z = {z}: {got} against {want}"
                );
            }
        }
        // At z = 0 they are Simpson's weights.
        let w = quadratic_weights(0.0);
        assert!((w[0] - 1.0 / 6.0).abs() < 1e-15 && (w[1] - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn the_stage_decays_make_rk4_integrate_the_transient_exactly() {
        // ẍ = e^{−ωt} from rest over one step by RK4 with the stage factors, against the exact
        // v = (1 − e^{−z})/ω, x = (z − 1 + e^{−z})/ω², z = ωh.
        for z in [1e-3, 0.39, 0.999, 1.001, std::f64::consts::FRAC_PI_2, 6.0] {
            let (w, h) = (z / 5e-5, 5e-5);
            let [g, g1, e] = stage_decays(z);
            let f = [1.0, g, g, g1];
            let v = h * (f[0] + 2.0 * f[1] + 2.0 * f[2] + f[3]) / 6.0;
            let x = h * h * (f[0] + f[1] + f[2]) / 6.0;
            // The closed form of x loses digits as 1/z to cancellation (expm1 keeps 2e-16/z).
            let (v_exact, x_exact) = (-(-z).exp_m1() / w, (z + (-z).exp_m1()) / (w * w));
            assert!(
                (v - v_exact).abs() < 1e-13 * v_exact,
                "z = {z}: v {v} {v_exact}"
            );
            let tol = 1e-12 + 1e-15 / z;
            assert!(
                (x - x_exact).abs() < tol * x_exact,
                "z = {z}: x {x} {x_exact}"
            );
            assert!((e - (-z).exp()).abs() < 1e-16);
            // The same to O(z³) as the instantaneous decays.
            assert!((g - (-0.5 * z).exp()).abs() < 0.05 * z * z * z);
        }
    }

    #[test]
    fn a_constant_signal_and_command_are_followed_exactly() {
        let mut l = LagStep::new(vec![Some(3.0e4)], vec![Some(6.0e4)]);
        let h = 5e-5;
        l.start(h, &[0.25]);
        for s in 0..4 {
            l.stage = s;
            l.sense(0, 1.5);
        }
        let (wa, ws) = (3.0e4 * h, 6.0e4 * h);
        let i = l.current_at_end(0, 2.0);
        assert!((i - (2.0 + (0.25 - 2.0) * (-wa).exp())).abs() < 1e-15);
        let y = l.sensor_at_end(0, 0.5);
        assert!((y - (1.5 + (0.5 - 1.5) * (-ws).exp())).abs() < 1e-14);
    }
}
