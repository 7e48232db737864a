//! The digital controller: the difference equations the DSP runs at the sample rate, made from
//! the continuous design by zero-order hold (or Tustin for the filter + PID block).
//!
//! ```text
//! e[k]      = −(y[k] + K(Ω[k]) [x_c[k]; x̂[k]])                  (K = 0: PID alone)
//! i[k]      = C_c x_c[k] + D_c e[k]                             (current command, held by the ZOH)
//! x_c[k+1]  = Φ_c x_c[k] + Γ_c e[k]                             (filter + PID)
//! x̂[k+1]    = Φ_o(Ω[k]) x̂[k] + Γ_o(Ω[k]) [i[k]; y[k]]           (Kalman filter, LQG only)
//! ```
//!
//! with `(Φ_c, Γ_c) = ZOH(A_c, B_c)` and `(Φ_o, Γ_o) = (Φ − L_d C_p, [Γ, L_d])`, `(Φ, Γ) =
//! ZOH(A_p, B_i)`, at each grid speed: the one-step predictor Kalman filter designed on the
//! sampled plant part ([`crate::closedloop::lqg::DiscreteKalman`], gain `L_d` from the DARE). With LQ (state feedback) `x̂` is the plant state itself (measured, the paper's ideal
//! LQ). The gain tables are interpolated linearly in the measured speed between grid points and
//! held constant outside the grid, as a DSP holds a gain table. The same matrices are what
//! [`crate::export`] writes out. With unbalance rejection ([`DigitalController::with_notch`]) the
//! generalized notch filter of [`super::notch`] subtracts its synchronous estimate from the
//! current command, `i[k] ← i[k] − î[k]`; the Kalman filter keeps being fed the command before
//! that subtraction (the notch filter sits outside the controller). `step` does not allocate.

use super::chain::SignalChain;
use super::design::ControlDesign;
use super::SimError;
use crate::closedloop::lqg::predictor_observer;
use crate::statespace::StateSpace;
use faer::MatRef;
use serde::Serialize;

/// Which controller runs: the library's one controller kind.
pub use crate::control::ControllerKind;

/// The rule turning the filter + PID block `C(s)` into the DSP's difference equation: the
/// rotor file's `[controller.chain] discretisation` (one type for the file, the analyses, the
/// simulation and the export).
pub use crate::input::Discretisation;

/// The schedule's grid interval and weight, as the design reads its tables.
pub use crate::closedloop::schedule::grid_interval;

/// Row-major copy of a matrix.
fn flat(m: MatRef<'_, f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

/// The entries of a matrix's rows that are not exactly zero, in column order, over the columns
/// of two vectors side by side `[a; b]` (`a` of `width_a`), with their values at each grid speed
/// of a schedule (one pattern: the union over the speeds). A row's product with `[a; b]` over
/// these entries, accumulated in column order from 0, is bit-identical to the dense one for finite
/// vectors: a skipped term `0 · v` is `±0`, and adding it changes no sum (`s + ±0 = s`, `+0 + −0
/// = +0`). The filter + PID block is one independent block per axis, so most of its entries are
/// zero; a dense table is kept whole (its zeros too: the same sums, read without column
/// indices). A scheduled row's two products (the grid interval's ends) are taken together, from the
/// two values stored side by side, so that the pair of multiply-adds is one vector operation: the
/// same two sums, lane by lane.
#[derive(Clone, Debug, Default)]
struct SparseRows {
    /// Row `i`: entries `start[i] .. start[i + 1]`, those from `split[i]` on in `b`.
    start: Vec<usize>,
    split: Vec<usize>,
    /// Column within its vector.
    col: Vec<usize>,
    /// Per grid speed, the entries' values.
    val: Vec<Vec<f64>>,
    /// Per grid interval `j` (one, `(0, 0)`, for a single point), the values at its two ends
    /// `j` and `min(j + 1, last)` side by side.
    ends: Vec<Vec<[f64; 2]>>,
    /// Every entry kept, zeros too (a dense table: the same sums, read without the column
    /// indices).
    whole: bool,
}

impl SparseRows {
    /// From `entry(g, i, c)`: grid point `g` (of `points`), row `i` (of `rows`), column `c` of
    /// `[a; b]` (`a` of `width_a`, `b` of `width_b`); `whole`: keep the zeros too.
    fn new(
        (points, whole): (usize, bool),
        rows: usize,
        (width_a, width_b): (usize, usize),
        entry: impl Fn(usize, usize, usize) -> f64,
    ) -> Self {
        let mut out = Self {
            val: vec![Vec::new(); points],
            whole,
            ..Self::default()
        };
        for i in 0..rows {
            out.start.push(out.col.len());
            for c in 0..width_a + width_b {
                if c == width_a {
                    out.split.push(out.col.len());
                }
                if whole || (0..points).any(|g| entry(g, i, c) != 0.0) {
                    out.col.push(if c < width_a { c } else { c - width_a });
                    for (g, v) in out.val.iter_mut().enumerate() {
                        v.push(entry(g, i, c));
                    }
                }
            }
            if width_b == 0 {
                out.split.push(out.col.len());
            }
        }
        out.start.push(out.col.len());
        let last = points.saturating_sub(1);
        out.ends = (0..last.max(1).min(points))
            .map(|j| {
                let (lo, hi) = (&out.val[j], &out.val[(j + 1).min(last)]);
                lo.iter().zip(hi).map(|(&a, &b)| [a, b]).collect()
            })
            .collect();
        out
    }

    /// `s` plus row `i` (grid point `g`) times `[a; b]`.
    #[inline(always)]
    fn dot(&self, g: usize, i: usize, a: &[f64], b: &[f64], mut s: f64) -> f64 {
        let (lo, mid, hi) = (self.start[i], self.split[i], self.start[i + 1]);
        let v = &self.val[g];
        for (&c, &p) in self.col[lo..mid].iter().zip(&v[lo..mid]) {
            s += p * a[c];
        }
        for (&c, &p) in self.col[mid..hi].iter().zip(&v[mid..hi]) {
            s += p * b[c];
        }
        s
    }

    /// Row `i` at the two ends of grid interval `j` (`j` and `min(j + 1, last)`) times `[a; b]`,
    /// added to `st`. A table kept whole is read against `a` and `b` in order.
    #[inline(always)]
    fn dot2(&self, j: usize, i: usize, a: &[f64], b: &[f64], st: &mut [f64; 2]) {
        let (lo, mid, hi) = (self.start[i], self.split[i], self.start[i + 1]);
        let v = &self.ends[j];
        let mut acc = *st;
        let mut add = |x: f64, [p, q]: [f64; 2]| acc = [acc[0] + p * x, acc[1] + q * x];
        if self.whole {
            a.iter().zip(&v[lo..mid]).for_each(|(&x, &pq)| add(x, pq));
            b.iter().zip(&v[mid..hi]).for_each(|(&x, &pq)| add(x, pq));
        } else {
            let (ca, cb) = (&self.col[lo..mid], &self.col[mid..hi]);
            ca.iter()
                .zip(&v[lo..mid])
                .for_each(|(&c, &pq)| add(a[c], pq));
            cb.iter()
                .zip(&v[mid..hi])
                .for_each(|(&c, &pq)| add(b[c], pq));
        }
        *st = acc;
    }
}

/// The controller's matrices as the step reads them ([`SparseRows`]): `[Φ_c Γ_c]` and `[C_c
/// D_c]` over `[x_c; e]`, `K` over `[x_c; x̂]`, `Φ_o` over `x̂` and `Γ_o` over `[i; y]`.
#[derive(Clone, Debug, Default)]
struct Stepping {
    filter: SparseRows,
    output: SparseRows,
    gain: SparseRows,
    phi_o: SparseRows,
    gamma_o: SparseRows,
}

/// The discrete controller (matrices row-major) and its state.
#[derive(Clone, Debug, Serialize)]
pub struct DigitalController {
    pub kind: ControllerKind,
    pub discretisation: Discretisation,
    pub sample_rate_hz: f64,
    pub axes: Vec<String>,
    /// Sensor signal (x, y per sensor, in file order) that feeds each axis.
    pub sensor_outputs: Vec<usize>,
    /// Axes, filter + PID states, plant states.
    pub n_axes: usize,
    pub n_controller: usize,
    pub n_plant: usize,
    pub phi_c: Vec<f64>,
    pub gamma_c: Vec<f64>,
    pub c_c: Vec<f64>,
    /// Feed-through `D_c` (n_axes²): zero for the zero-order hold.
    pub d_c: Vec<f64>,
    /// The signal chain the controller was made for (sample rate, amplifier, sensor, delay).
    pub chain: SignalChain,
    /// Grid speeds (Hz) of the tables, increasing.
    pub speeds_hz: Vec<f64>,
    /// Per grid speed: `K` (n_axes × (n_controller + n_plant)), `Φ_o` (n_plant²), `Γ_o`
    /// (n_plant × 2 n_axes).
    pub k: Vec<Vec<f64>>,
    pub phi_o: Vec<Vec<f64>>,
    pub gamma_o: Vec<Vec<f64>>,
    /// The amplifier's current limit per axis, A (infinite: none): the DSP clips its commands
    /// there, and the Kalman filter is fed the clipped current, the one the coils get (so a
    /// saturated lift-off does not drive the estimate away from the rotor).
    #[serde(skip)]
    pub current_limit_a: Vec<f64>,
    #[serde(skip)]
    x_c: Vec<f64>,
    #[serde(skip)]
    x_o: Vec<f64>,
    #[serde(skip)]
    e: Vec<f64>,
    #[serde(skip)]
    next: Vec<f64>,
    /// The current command before the notch filter's subtraction (clipped), A.
    #[serde(skip)]
    command: Vec<f64>,
    /// The notch filter's input per axis.
    #[serde(skip)]
    notch_input: Vec<f64>,
    /// The generalized notch filter (unbalance rejection), if any.
    pub notch: Option<super::notch::DspNotch>,
    #[serde(skip)]
    stepping: Stepping,
}

impl DigitalController {
    /// Discretises `design` at the chain's sample rate.
    pub fn new(
        design: &ControlDesign,
        kind: ControllerKind,
        chain: &SignalChain,
        discretisation: Discretisation,
    ) -> Result<Self, SimError> {
        chain.check()?;
        let fs = chain.dsp_rate_hz()?;
        let t = 1.0 / fs;
        let (na, nc, np) = (design.axes.len(), design.n_controller(), design.n_plant());
        let block = StateSpace::new(
            design.a_c.clone(),
            design.b_c.clone(),
            design.c_c.clone(),
            design.d_c.clone(),
            None,
        )?;
        let d = match discretisation {
            Discretisation::Zoh => block.c2d_zoh(t)?,
            Discretisation::Tustin => block.c2d_tustin(t, None)?,
        };
        let mut out = Self {
            kind,
            discretisation,
            sample_rate_hz: fs,
            axes: design.axes.iter().map(|a| a.name.clone()).collect(),
            sensor_outputs: design.axes.iter().map(|a| a.sensor_output).collect(),
            n_axes: na,
            n_controller: nc,
            n_plant: np,
            phi_c: flat(d.a()),
            gamma_c: flat(d.b()),
            c_c: flat(d.c()),
            d_c: flat(d.d()),
            chain: chain.clone(),
            speeds_hz: Vec::new(),
            k: Vec::new(),
            phi_o: Vec::new(),
            gamma_o: Vec::new(),
            current_limit_a: vec![f64::INFINITY; na],
            x_c: vec![0.0; nc],
            x_o: vec![0.0; np],
            e: vec![0.0; na],
            next: vec![0.0; nc.max(np)],
            command: vec![0.0; na],
            notch_input: vec![0.0; na],
            notch: None,
            stepping: Stepping::default(),
        };
        if kind == ControllerKind::Pid {
            out.compile();
            return Ok(out);
        }
        design.check(kind).map_err(SimError::NotDesigned)?;
        let designed = design.chain.dsp_sampling()?.0;
        if kind == ControllerKind::Lqg && (designed - t).abs() > 1e-12 * t {
            return Err(SimError::KalmanRate {
                designed_hz: 1.0 / designed,
                chain_hz: fs,
            });
        }
        for p in &design.schedule {
            out.speeds_hz.push(p.speed_hz);
            out.k.push(flat(p.k.as_ref()));
            if kind == ControllerKind::Lqg {
                let (phi_o, gamma_o) = predictor_observer(&p.a_p, &p.b_i, &p.c_p, &p.l, t)?;
                out.phi_o.push(flat(phi_o.as_ref()));
                out.gamma_o.push(flat(gamma_o.as_ref()));
            }
        }
        if out.speeds_hz.windows(2).any(|w| w[1] <= w[0]) || out.speeds_hz.is_empty() {
            return Err(SimError::GainSchedule);
        }
        out.compile();
        Ok(out)
    }

    /// The matrices in the form the step reads ([`Stepping`]).
    fn compile(&mut self) {
        let (na, nc, np) = (self.n_axes, self.n_controller, self.n_plant);
        let (phi, gam, c, d) = (&self.phi_c, &self.gamma_c, &self.c_c, &self.d_c);
        let pick = |a: &[f64], wa: usize, b: &[f64], wb: usize, i: usize, j: usize| {
            if j < wa {
                a[i * wa + j]
            } else {
                b[i * wb + j - wa]
            }
        };
        let filter = SparseRows::new((1, false), nc, (nc, na), |_, i, j| {
            pick(phi, nc, gam, na, i, j)
        });
        let output = SparseRows::new((1, false), na, (nc, na), |_, i, j| pick(c, nc, d, na, i, j));
        // The scheduled tables are dense (the LQ gains and the Kalman filter couple every
        // state): kept whole.
        let (k, po, go) = (&self.k, &self.phi_o, &self.gamma_o);
        let gain = SparseRows::new((k.len(), true), na, (nc, np), |g, i, j| {
            k[g][i * (nc + np) + j]
        });
        let phi_o = SparseRows::new((po.len(), true), np, (np, 0), |g, i, j| po[g][i * np + j]);
        let gamma_o = SparseRows::new((go.len(), true), np, (na, na), |g, i, j| {
            go[g][i * 2 * na + j]
        });
        self.stepping = Stepping {
            filter,
            output,
            gain,
            phi_o,
            gamma_o,
        };
    }

    /// The controller clipping its commands at `limits` (A, one per axis; module doc of
    /// [`DigitalController::current_limit_a`]).
    pub fn with_current_limits(mut self, limits: Vec<f64>) -> Self {
        if limits.len() == self.n_axes {
            self.current_limit_a = limits;
        }
        self
    }

    /// The controller with the notch filter `notch` (made for it: [`super::notch::DspNotch::new`]).
    pub fn with_notch(mut self, notch: super::notch::DspNotch) -> Self {
        if notch.n_axes == self.n_axes {
            self.notch = Some(notch);
        }
        self
    }

    /// Sets every state to zero.
    pub fn reset(&mut self) {
        self.x_c.iter_mut().for_each(|v| *v = 0.0);
        self.x_o.iter_mut().for_each(|v| *v = 0.0);
        if let Some(n) = self.notch.as_mut() {
            n.reset();
        }
    }

    /// Whether the controller needs the plant state (LQ state feedback).
    #[inline(always)]
    pub fn needs_plant_state(&self) -> bool {
        self.kind == ControllerKind::Lq
    }

    /// The observer's plant-state estimate (LQG), zeros otherwise.
    pub fn estimate(&self) -> &[f64] {
        &self.x_o
    }

    /// Grid interval and weight of the upper point for a speed (held outside the grid).
    #[inline(always)]
    pub fn interpolation(&self, speed_hz: f64) -> (usize, f64) {
        grid_interval(&self.speeds_hz, speed_hz)
    }

    /// One sample: sensor readings `y` (m, one per axis), measured speed (Hz), the plant state
    /// for LQ (`x_p`, else ignored), the current commands out (A, one per axis).
    #[inline(always)]
    pub fn step(&mut self, y: &[f64], speed_hz: f64, x_p: &[f64], current: &mut [f64]) {
        let (na, nc, np) = (self.n_axes, self.n_controller, self.n_plant);
        let (j, w) = self.interpolation(speed_hz);
        let st = &self.stepping;
        for (k, &y_k) in y.iter().enumerate().take(na) {
            let mut e = y_k;
            if self.kind != ControllerKind::Pid {
                let xp = if self.kind == ControllerKind::Lq {
                    &x_p[..np]
                } else {
                    &self.x_o
                };
                // The blended gain row times the state as the blend of the two rows' products.
                let mut eh = [0.0; 2];
                st.gain.dot2(j, k, &self.x_c, xp, &mut eh);
                e += (1.0 - w) * eh[0] + w * eh[1];
            }
            self.e[k] = -e;
        }
        let hat = self.notch.as_mut().map(|n| n.estimate(speed_hz));
        for (k, c) in current.iter_mut().enumerate().take(na) {
            let v = st.output.dot(0, k, &self.x_c, &self.e, 0.0);
            let lim = self.current_limit_a[k];
            self.command[k] = v.clamp(-lim, lim);
            *c = match hat {
                Some(h) => (v - h[k]).clamp(-lim, lim),
                None => self.command[k],
            };
        }
        if let Some(n) = self.notch.as_mut() {
            let r = match n.mode {
                crate::input::RejectionMode::ForceFree => &current[..na],
                crate::input::RejectionMode::DisplacementFree => &y[..na],
            };
            self.notch_input.copy_from_slice(r);
            n.update(&self.notch_input, speed_hz);
        }
        if self.kind == ControllerKind::Lqg {
            // Each row of the blended Φ, Γ times the state as the blend of the two rows' products.
            for i in 0..np {
                let mut lh = [0.0; 2];
                st.phi_o.dot2(j, i, &self.x_o, &[], &mut lh);
                st.gamma_o.dot2(j, i, &self.command, &y[..na], &mut lh);
                self.next[i] = (1.0 - w) * lh[0] + w * lh[1];
            }
            self.x_o.copy_from_slice(&self.next[..np]);
        }
        for i in 0..nc {
            self.next[i] = st.filter.dot(0, i, &self.x_c, &self.e, 0.0);
        }
        self.x_c.copy_from_slice(&self.next[..nc]);
    }
}
