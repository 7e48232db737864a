//! The loop as built with the generalized notch filter of [`crate::control::notch`] at one speed
//! (at a fixed speed the filter is LTI): its poles, whether it converges, the convergence rate
//! it reaches, and the sensitivity with it.
//!
//! The loop without the filter is read in block form ([`LoopBlocks`]): with `z` the loop's state
//! (continuous: `ż`; sampled: one sample `z[k+1]`), `î` the filter's output (subtracted from the
//! current the controller commands, before the DAC) and `d` a disturbance added to the measured
//! displacement (ISO 14839's excitation point),
//!
//! ```text
//! z'  = A z + B_d d − G î
//! i   = C_i z + D_i d − î          (the current the coils are commanded)
//! y_c = C_y z + d                  (the displacement the DSP reads)
//! r   = i   (force-free)  or  r = y_c (displacement-free)        (the filter's input)
//! ```
//!
//! so `H(p) = C_i (pI − A)⁻¹ (−G) − I` (force-free) or `C_y (pI − A)⁻¹ (−G)` (displacement-free)
//! is the transfer from the filter's output to its input, and with the filter
//! `x_f' = A_f x_f + B_f r`, `î = C_f x_f` the closed loop is
//!
//! ```text
//! [z; x_f]' = [[A, −G C_f], [B_f C_r, A_f − B_f D_r C_f]] [z; x_f] + [B_d; B_f D_rd] d
//! ```
//!
//! (`C_r`, `D_rd` the rows of `r` in `z` and `d`; `D_r = 1` force-free, 0 displacement-free).
//! The sampled blocks come from the DSP's own transition ([`super::sampled_loop::transition`])
//! with probe states: `q[k+1] = i[k]` reads the commanded current and `w` (fed to the
//! measurement, `w[k+1] = 0`) is the sensor disturbance; the Kalman filter of PID + LQG keeps
//! being fed the current the controller commands (the filter sits outside the controller).

use super::augmented::Augmented;
use super::sampled_loop::{transition, DigitalLaw, SampledPlant};
use super::DesignError;
use crate::control::notch::{
    converges_for_small_gain, notch_matrices, phase_parameter, predicted_shifts, PhaseParameter,
};
use crate::control::{sampled_plant, SignalChain};
use crate::input::RejectionMode;
use crate::linalg::balance::balanced_eigenvalues;
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use std::f64::consts::PI;

/// The loop without the filter in the block form of the module doc.
#[derive(Clone, Debug)]
pub struct LoopBlocks {
    pub a: Mat<f64>,
    pub g: Mat<f64>,
    pub b_d: Mat<f64>,
    pub c_y: Mat<f64>,
    pub c_i: Mat<f64>,
    pub d_i: Mat<f64>,
    /// The sample time of a sampled loop (None: continuous).
    pub ts: Option<f64>,
}

/// The continuous part `part` (amplifier currents in, sensor signals out) sampled by
/// [`sampled_plant`] with the elements of `chain`'s axes at `ts`, the plant's states located
/// after the amplifier lags: the one sampled plant of the design's and the simulation's checks.
pub fn sampled_part(
    part: &StateSpace,
    chain: &SignalChain,
    ts: f64,
) -> Result<SampledPlant, DesignError> {
    let d = sampled_plant(part, chain, ts)?;
    // `sampled_plant`'s states: the amplifier lags, then the plant's, then the sensors'.
    let n_amp = chain
        .axes_of(part.ninputs())?
        .iter()
        .filter(|c| c.amplifier_bandwidth_hz.is_some())
        .count();
    Ok(SampledPlant {
        phi: d.a().to_owned(),
        gamma: d.b().to_owned(),
        c: d.c().to_owned(),
        plant_states: (n_amp..n_amp + part.nstates()).collect(),
    })
}

fn pick(m: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

impl LoopBlocks {
    /// The DSP's sampled loop `sp` closed by `law` (module doc: the probe states).
    pub fn sampled(sp: &SampledPlant, law: &DigitalLaw, ts: f64) -> Self {
        let (ns, na) = (sp.phi.nrows(), sp.gamma.ncols());
        let np = ns + 2 * na;
        let probe = SampledPlant {
            phi: Mat::from_fn(np, np, |i, j| {
                if i < ns && j < ns {
                    sp.phi[(i, j)]
                } else {
                    0.0
                }
            }),
            gamma: Mat::from_fn(np, na, |i, j| match i {
                i if i < ns => sp.gamma[(i, j)],
                i if i - ns == j && i < ns + na => 1.0,
                _ => 0.0,
            }),
            c: Mat::from_fn(na, np, |i, j| match j {
                j if j < ns => sp.c[(i, j)],
                j if j >= ns + na && j - ns - na == i => 1.0,
                _ => 0.0,
            }),
            plant_states: sp.plant_states.clone(),
        };
        let m = transition(&probe, law);
        let n = m.nrows();
        let keep: Vec<usize> = (0..ns).chain(np..n).collect();
        let q: Vec<usize> = (ns..ns + na).collect();
        let w: Vec<usize> = (ns + na..np).collect();
        let g = Mat::from_fn(
            keep.len(),
            na,
            |i, j| {
                if i < ns {
                    sp.gamma[(i, j)]
                } else {
                    0.0
                }
            },
        );
        let c_y = Mat::from_fn(
            na,
            keep.len(),
            |i, j| if j < ns { sp.c[(i, j)] } else { 0.0 },
        );
        Self {
            a: pick(&m, &keep, &keep),
            g,
            b_d: pick(&m, &keep, &w),
            c_y,
            c_i: pick(&m, &q, &keep),
            d_i: pick(&m, &q, &w),
            ts: Some(ts),
        }
    }

    /// The continuous loop of `aug` closed by `U = −(C + K) X` (PID: `k` None; PID + LQ).
    pub fn continuous(aug: &Augmented, k: Option<&Mat<f64>>) -> Self {
        let mut ck = aug.c.clone();
        if let Some(k) = k {
            ck += k;
        }
        let n = aug.n_states();
        let na = aug.c.nrows();
        let mut g = Mat::<f64>::zeros(n, na);
        for (row, &s) in aug.plant_states.iter().enumerate() {
            for j in 0..na {
                g[(s, j)] = aug.b_i[(row, j)];
            }
        }
        Self {
            a: aug.closed(k),
            g,
            b_d: -&aug.b_u,
            c_y: aug.c.clone(),
            c_i: &aug.c_i - &aug.d_i * &ck,
            d_i: -&aug.d_i,
            ts: None,
        }
    }

    fn axes(&self) -> usize {
        self.c_y.nrows()
    }

    /// The rows of the filter input `r` in `z` and `d` (module doc).
    fn input_rows(&self, mode: RejectionMode) -> (&Mat<f64>, Mat<f64>) {
        match mode {
            RejectionMode::ForceFree => (&self.c_i, self.d_i.clone()),
            RejectionMode::DisplacementFree => (&self.c_y, Mat::identity(self.axes(), self.axes())),
        }
    }

    /// `p₀`: `jΩ` or `e^{jΩ t_s}`.
    fn point(&self, omega_rad_s: f64) -> c64 {
        match self.ts {
            None => c64::new(0.0, omega_rad_s),
            Some(t) => c64::new(0.0, omega_rad_s * t).exp(),
        }
    }

    /// `H(p₀)`, the transfer from the filter's output to its input (module doc).
    pub fn to_filter(
        &self,
        mode: RejectionMode,
        omega_rad_s: f64,
    ) -> Result<Mat<c64>, DesignError> {
        let na = self.axes();
        let (c_r, _) = self.input_rows(mode);
        let sys = StateSpace::new(
            self.a.clone(),
            -&self.g,
            c_r.clone(),
            match mode {
                RejectionMode::ForceFree => -Mat::<f64>::identity(na, na),
                RejectionMode::DisplacementFree => Mat::zeros(na, na),
            },
            self.ts,
        )?;
        Ok(sys.evaluate(self.point(omega_rad_s))?)
    }

    /// The closed loop with the filter `(A_f, B_f, C_f)` (module doc): state matrix, disturbance
    /// columns, measured-displacement rows.
    pub fn with_filter(
        &self,
        mode: RejectionMode,
        a_f: &Mat<f64>,
        b_f: &Mat<f64>,
        c_f: &Mat<f64>,
    ) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let (n, nf, na) = (self.a.nrows(), a_f.nrows(), self.axes());
        let (c_r, d_rd) = self.input_rows(mode);
        let top_right = -(&self.g * c_f);
        let bottom_left = b_f * c_r;
        let mut bottom_right = a_f.clone();
        if mode == RejectionMode::ForceFree {
            bottom_right -= b_f * c_f;
        }
        let a = Mat::from_fn(n + nf, n + nf, |i, j| match (i < n, j < n) {
            (true, true) => self.a[(i, j)],
            (true, false) => top_right[(i, j - n)],
            (false, true) => bottom_left[(i - n, j)],
            (false, false) => bottom_right[(i - n, j - n)],
        });
        let bf_d = b_f * &d_rd;
        let b = Mat::from_fn(n + nf, na, |i, j| {
            if i < n {
                self.b_d[(i, j)]
            } else {
                bf_d[(i - n, j)]
            }
        });
        let c = Mat::from_fn(
            na,
            n + nf,
            |i, j| if j < n { self.c_y[(i, j)] } else { 0.0 },
        );
        (a, b, c)
    }
}

/// The loop with the filter at one speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RejectionPoint {
    pub speed_hz: f64,
    /// The filter's activity `w` there (0: faded out).
    pub activity: f64,
    /// ε, 1/s.
    pub gain_per_s: f64,
    /// The phase parameter chosen from the loop as built (`T = −κ H⁻¹`).
    pub phase: PhaseParameter,
    /// The paper's closed-form condition for small gain holds with this `T`.
    pub converges_for_small_gain: bool,
    /// The slowest decay of the filter's own poles (those nearest `jΩ`), 1/s: ε when the gain
    /// is small, less when it is not.
    pub convergence_rate_per_s: f64,
    /// Largest `Re λ` (continuous) or `ln|z| / t_s` (sampled) of the whole loop, 1/s.
    pub max_growth_per_s: f64,
    pub stable: bool,
    pub stable_without: bool,
    /// Largest `|S_kk|` over the frequency grid, with and without the filter.
    pub sensitivity_peak: f64,
    pub sensitivity_peak_without: f64,
}

/// Eigenvalues as `λ` (continuous) or `ln z / t_s` (sampled).
fn s_plane(m: &Mat<f64>, ts: Option<f64>) -> Result<Vec<c64>, DesignError> {
    let ev = balanced_eigenvalues(m.as_ref()).map_err(|source| DesignError::Eigen {
        of: "the loop",
        source,
    })?;
    Ok(ev
        .into_iter()
        .map(|z| match ts {
            Some(t) => c64::new(z.norm().ln() / t, z.arg() / t),
            None => z,
        })
        .collect())
}

/// Largest `|S_kk|` of `(a, b, c)` with `S = c (pI − a)⁻¹ b + I` over `omegas`.
fn sensitivity_peak(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    ts: Option<f64>,
    omegas: &[f64],
) -> Result<f64, DesignError> {
    let na = c.nrows();
    let sys = StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::identity(na, na), ts)?;
    let fr = sys.freqresp(omegas)?;
    Ok(fr
        .data
        .iter()
        .flat_map(|m| (0..na).map(move |k| m[(k, k)].norm()))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max))
}

/// The frequency grid of the sensitivity: 400 points, logarithmic from 1 Hz to the Nyquist
/// frequency (sampled) or 5 kHz, with Ω itself.
fn sensitivity_grid(ts: Option<f64>, omega_rad_s: f64) -> Vec<f64> {
    let top = ts.map_or(5000.0, |t| 0.499 / t);
    let mut w: Vec<f64> = (0..400)
        .map(|i| 2.0 * PI * top.powf(i as f64 / 399.0))
        .collect();
    w.push(omega_rad_s);
    w
}

/// The loop of `blocks` with the filter at `speed_hz` (gain `eps`, activity `w`), `T` chosen
/// from the loop (module doc of [`crate::control::notch`]).
pub fn rejection_point(
    blocks: &LoopBlocks,
    mode: RejectionMode,
    speed_hz: f64,
    eps: f64,
    w: f64,
) -> Result<RejectionPoint, DesignError> {
    let om = 2.0 * PI * speed_hz;
    let h = blocks.to_filter(mode, om)?;
    let t = phase_parameter(&h, om, blocks.ts)?;
    point_with_transfer(blocks, mode, speed_hz, (eps, w), t, &h)
}

/// As [`rejection_point`] with a given phase parameter `t`.
pub fn rejection_point_with(
    blocks: &LoopBlocks,
    mode: RejectionMode,
    speed_hz: f64,
    eps: f64,
    w: f64,
    t: PhaseParameter,
) -> Result<RejectionPoint, DesignError> {
    let h = blocks.to_filter(mode, 2.0 * PI * speed_hz)?;
    point_with_transfer(blocks, mode, speed_hz, (eps, w), t, &h)
}

/// As [`rejection_point_with`], with the loop's transfer `h` to the filter at Ω already known.
fn point_with_transfer(
    blocks: &LoopBlocks,
    mode: RejectionMode,
    speed_hz: f64,
    (eps, w): (f64, f64),
    t: PhaseParameter,
    h: &Mat<c64>,
) -> Result<RejectionPoint, DesignError> {
    let om = 2.0 * PI * speed_hz;
    let small = converges_for_small_gain(&predicted_shifts(&t, h, om, blocks.ts, eps)?);
    let f = notch_matrices(&t, om, eps, w, blocks.ts);
    let (a, b, c) = blocks.with_filter(mode, &f.a, &f.b, &f.c);
    let poles = s_plane(&a, blocks.ts)?;
    let without = s_plane(&blocks.a, blocks.ts)?;
    let growth = |p: &[c64]| p.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    // The filter's own poles: the axes' count of poles nearest jΩ.
    let mut near: Vec<c64> = poles.iter().copied().filter(|l| l.im >= 0.0).collect();
    near.sort_by(|x, y| {
        let d = |l: &c64| (l - c64::new(0.0, om)).norm();
        d(x).total_cmp(&d(y))
    });
    let rate = near
        .iter()
        .take(t.axes())
        .map(|l| -l.re)
        .fold(f64::INFINITY, f64::min);
    let grid = sensitivity_grid(blocks.ts, om);
    Ok(RejectionPoint {
        speed_hz,
        activity: w,
        gain_per_s: eps,
        phase: t,
        converges_for_small_gain: small,
        convergence_rate_per_s: rate,
        max_growth_per_s: growth(&poles),
        stable: growth(&poles) < 0.0,
        stable_without: growth(&without) < 0.0,
        sensitivity_peak: sensitivity_peak(&a, &b, &c, blocks.ts, &grid)?,
        sensitivity_peak_without: sensitivity_peak(
            &blocks.a,
            &blocks.b_d,
            &blocks.c_y,
            blocks.ts,
            &grid,
        )?,
    })
}
