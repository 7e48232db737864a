//! The generalized notch filter as the DSP runs it ([`crate::control::notch`]): one complex state
//! per axis, scheduled with the measured speed Ω,
//!
//! ```text
//! î[k]   = 2 Re(T(Ω) q[k])                         (subtracted from the current command)
//! q[k+1] = φ(Ω, σ) q[k] + γ(Ω, σ) ε w(Ω) r[k]      (r: the coil current, force-free; the
//!                                                   measured displacement, displacement-free)
//! ```
//!
//! with `φ = e^{(−σ + jΩ) t_s}`, `γ = (φ − 1)/(−σ + jΩ)`, `σ = ε (1 − w)`. The phase parameter
//! `T(Ω)` is tabulated every [`PHASE_STEP_HZ`] from the loop the DSP closes (the design's plant
//! at the speed, sampled with the chain, and this controller's own difference equations, each
//! interpolated in speed as the DSP interpolates its gain tables), `T = −κ H⁻¹`
//! ([`crate::closedloop::rejection`]), and interpolated linearly between table points. `step`
//! does not allocate.

use super::controller::grid_interval;
use super::design::ControlDesign;
use super::{ControllerKind, DigitalController, SimError};
use crate::closedloop::rejection::{
    rejection_point_with, sampled_part, LoopBlocks, RejectionPoint,
};
use crate::closedloop::sampled_loop::DigitalLaw;
use crate::closedloop::DesignError;
use crate::control::notch::{activity, default_gain, phase_parameter, zoh_factors, PhaseParameter};
use crate::input::{RejectionMode, UnbalanceRejection};
use crate::statespace::StateSpace;
use faer::Mat;
use serde::Serialize;
use std::f64::consts::PI;

/// Spacing of the phase parameter's table, Hz.
pub const PHASE_STEP_HZ: f64 = 1.0;
/// Spacing of the speeds at which the loop with the filter is analysed in full (poles,
/// sensitivity), Hz.
pub const ANALYSIS_STEP_HZ: f64 = 2.0;

/// The DSP's notch filter and its state.
#[derive(Clone, Debug, Serialize)]
pub struct DspNotch {
    pub mode: RejectionMode,
    pub spec: UnbalanceRejection,
    /// ε, 1/s.
    pub gain_per_s: f64,
    pub sample_time_s: f64,
    pub n_axes: usize,
    /// Table speeds (Hz, increasing) and the phase parameter at each, row-major.
    pub speeds_hz: Vec<f64>,
    pub t_re: Vec<Vec<f64>>,
    pub t_im: Vec<Vec<f64>>,
    /// The loop with the filter every [`ANALYSIS_STEP_HZ`] where it is active.
    pub analysis: Vec<RejectionPoint>,
    #[serde(skip)]
    q_re: Vec<f64>,
    #[serde(skip)]
    q_im: Vec<f64>,
    #[serde(skip)]
    hat: Vec<f64>,
}

fn unflat(v: &[f64], rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| v[i * cols + j])
}

fn mix(lo: &[f64], hi: &[f64], w: f64, rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| {
        let k = i * cols + j;
        (1.0 - w) * lo[k] + w * hi[k]
    })
}

/// The loop `ctl` closes around the design's plant at `speed_hz`, in block form.
pub fn dsp_blocks(
    design: &ControlDesign,
    ctl: &DigitalController,
    speed_hz: f64,
) -> Result<LoopBlocks, SimError> {
    let (na, nc, np) = (ctl.n_axes, ctl.n_controller, ctl.n_plant);
    let sched = &design.schedule;
    let grid: Vec<f64> = sched.iter().map(|p| p.speed_hz).collect();
    let (j, w) = grid_interval(&grid, speed_hz);
    let up = (j + 1).min(sched.len() - 1);
    let (lo, hi) = (&sched[j], &sched[up]);
    let a_p = Mat::from_fn(np, np, |r, c| {
        (1.0 - w) * lo.a_p[(r, c)] + w * hi.a_p[(r, c)]
    });
    let part = StateSpace::new(
        a_p,
        lo.b_i.clone(),
        lo.c_p.clone(),
        Mat::zeros(na, na),
        None,
    )?;
    let ts = 1.0 / ctl.sample_rate_hz;
    let sp = sampled_part(&part, &ctl.chain, ts)?;
    let (kj, kw) = ctl.interpolation(speed_hz);
    let kup = (kj + 1).min(ctl.k.len().saturating_sub(1));
    let law = DigitalLaw {
        phi_c: unflat(&ctl.phi_c, nc, nc),
        gamma_c: unflat(&ctl.gamma_c, nc, na),
        c_c: unflat(&ctl.c_c, na, nc),
        d_c: unflat(&ctl.d_c, na, na),
        k: (ctl.kind != ControllerKind::Pid).then(|| mix(&ctl.k[kj], &ctl.k[kup], kw, na, nc + np)),
        observer: (ctl.kind == ControllerKind::Lqg).then(|| {
            (
                mix(&ctl.phi_o[kj], &ctl.phi_o[kup], kw, np, np),
                mix(&ctl.gamma_o[kj], &ctl.gamma_o[kup], kw, np, 2 * na),
            )
        }),
    };
    Ok(LoopBlocks::sampled(&sp, &law, ts))
}

impl DspNotch {
    /// The filter of `spec` for the controller `ctl` made from `design`, its phase table from
    /// `on_above_hz` to `end_hz`.
    pub fn new(
        design: &ControlDesign,
        ctl: &DigitalController,
        spec: &UnbalanceRejection,
        end_hz: f64,
    ) -> Result<Self, SimError> {
        let ts = 1.0 / ctl.sample_rate_hz;
        let eps = default_gain(spec);
        let start = spec.on_above_hz.max(PHASE_STEP_HZ);
        if end_hz.is_nan() || end_hz <= start {
            return Err(SimError::RejectionBeyondRun {
                on_above_hz: spec.on_above_hz,
                end_hz,
            });
        }
        let n = ((end_hz - start) / PHASE_STEP_HZ).ceil() as usize;
        let every = (ANALYSIS_STEP_HZ / PHASE_STEP_HZ).round().max(1.0) as usize;
        let (mut speeds, mut phases, mut analysis) = (Vec::new(), Vec::new(), Vec::new());
        let bad = |s: f64, e: DesignError| SimError::NotchFilter {
            speed_hz: s,
            source: Box::new(e),
        };
        for i in 0..=n {
            let s = (start + i as f64 * PHASE_STEP_HZ).min(end_hz);
            let blocks = dsp_blocks(design, ctl, s)?;
            let h = blocks
                .to_filter(spec.mode, 2.0 * PI * s)
                .map_err(|e| bad(s, e))?;
            let t = phase_parameter(&h, 2.0 * PI * s, Some(ts)).map_err(|e| bad(s, e.into()))?;
            let w = activity(spec, s);
            if i % every == 0 && w > 0.0 {
                analysis.push(
                    rejection_point_with(&blocks, spec.mode, s, eps, w, t.clone())
                        .map_err(|e| bad(s, e))?,
                );
            }
            speeds.push(s);
            phases.push(t);
        }
        let mut out = Self::from_table(spec, eps, ts, speeds, &phases)?;
        out.analysis = analysis;
        Ok(out)
    }

    /// The filter of `spec` with gain `gain_per_s` at sample time `ts` and a given phase table
    /// (`speeds_hz` increasing, one phase parameter each, all of the same axes).
    pub fn from_table(
        spec: &UnbalanceRejection,
        gain_per_s: f64,
        ts: f64,
        speeds_hz: Vec<f64>,
        phases: &[PhaseParameter],
    ) -> Result<Self, SimError> {
        let na = phases.first().map_or(0, PhaseParameter::axes);
        if na == 0
            || phases.len() != speeds_hz.len()
            || phases.iter().any(|p| p.axes() != na)
            || speeds_hz.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(SimError::NotchTable);
        }
        for (what, value, unit) in [
            ("the notch filter's gain", gain_per_s, "1/s"),
            ("the notch filter's sample time", ts, "s"),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::BadValue {
                    what,
                    must: "positive",
                    value,
                    unit,
                });
            }
        }
        Ok(Self {
            mode: spec.mode,
            spec: spec.clone(),
            gain_per_s,
            sample_time_s: ts,
            n_axes: na,
            speeds_hz,
            t_re: phases.iter().map(|t| t.re.concat()).collect(),
            t_im: phases.iter().map(|t| t.im.concat()).collect(),
            analysis: Vec::new(),
            q_re: vec![0.0; na],
            q_im: vec![0.0; na],
            hat: vec![0.0; na],
        })
    }

    /// The phase parameter at `speed_hz` as the DSP interpolates it.
    pub fn phase_at(&self, speed_hz: f64) -> PhaseParameter {
        let n = self.n_axes;
        let (j, w) = grid_interval(&self.speeds_hz, speed_hz);
        let up = (j + 1).min(self.speeds_hz.len() - 1);
        let m = |t: &[Vec<f64>]| -> Vec<Vec<f64>> {
            (0..n)
                .map(|r| {
                    (0..n)
                        .map(|c| (1.0 - w) * t[j][r * n + c] + w * t[up][r * n + c])
                        .collect()
                })
                .collect()
        };
        PhaseParameter {
            re: m(&self.t_re),
            im: m(&self.t_im),
        }
    }

    /// Sets the filter's state to zero.
    pub fn reset(&mut self) {
        self.q_re.iter_mut().for_each(|v| *v = 0.0);
        self.q_im.iter_mut().for_each(|v| *v = 0.0);
        self.hat.iter_mut().for_each(|v| *v = 0.0);
    }

    /// The estimate `î[k]` per axis at the measured speed (module doc).
    pub fn estimate(&mut self, speed_hz: f64) -> &[f64] {
        let n = self.n_axes;
        let (j, w) = grid_interval(&self.speeds_hz, speed_hz);
        let up = (j + 1).min(self.speeds_hz.len() - 1);
        for r in 0..n {
            let mut s = 0.0;
            for c in 0..n {
                let k = r * n + c;
                let tr = (1.0 - w) * self.t_re[j][k] + w * self.t_re[up][k];
                let ti = (1.0 - w) * self.t_im[j][k] + w * self.t_im[up][k];
                s += tr * self.q_re[c] - ti * self.q_im[c];
            }
            self.hat[r] = 2.0 * s;
        }
        &self.hat
    }

    /// One sample of the filter's state with input `r` (one per axis).
    pub fn update(&mut self, r: &[f64], speed_hz: f64) {
        let w = activity(&self.spec, speed_hz);
        let eps = self.gain_per_s;
        let (phi, gamma) = zoh_factors(2.0 * PI * speed_hz, eps * (1.0 - w), self.sample_time_s);
        let g = gamma * (eps * w);
        for (k, &rk) in r.iter().enumerate().take(self.n_axes) {
            let (u, v) = (self.q_re[k], self.q_im[k]);
            self.q_re[k] = phi.re * u - phi.im * v + g.re * rk;
            self.q_im[k] = phi.im * u + phi.re * v + g.im * rk;
        }
    }
}

/// `ctl` with the rotor file's `[controller.unbalance_rejection]`, its phase table up to the
/// highest speed the file names (the run-up's end, `[operating] max_speed_hz`); `ctl` as it
/// is when the file has no unbalance rejection.
pub fn with_file_rejection(
    sim: &super::Simulation,
    spec: &crate::input::RotorSpec,
    ctl: DigitalController,
) -> Result<DigitalController, SimError> {
    let Some(rej) = spec.controller.radial.unbalance_rejection.as_ref() else {
        return Ok(ctl);
    };
    let top = spec
        .operating
        .as_ref()
        .map_or(sim.runup.end_hz, |o| o.max_speed_hz.max(sim.runup.end_hz));
    let notch = DspNotch::new(&sim.design, &ctl, rej, top)?;
    Ok(ctl.with_notch(notch))
}
