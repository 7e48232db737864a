//! The API 617 unbalance response of the design, per controller: PID alone and PID + LQG on
//! the loop as built,
//! exact in the delay and the sampling (`exact.rs`; PID + LQG the DSP's controller with its LQ
//! gain and filter gain interpolated linearly between the speeds of the closed-loop Campbell
//! grid, as a DSP's gain table is), and PID + LQ labelled ideal on the design model with its
//! gains interpolated likewise): the test
//! unbalance `U = 6350 W/N` g·mm (`W` the EROM's rotor mass, `N` 60 × the maximum continuous
//! speed, or the top of the speed grid without `[operating]`) split equally between the AMB
//! stations (the plant's force inputs), once in phase (parallel and first bending modes) and
//! once in anti-phase (conical modes), rotating forward: `F_x = (U/n) Ω²`, `F_y = −j F_x`. The
//! amplitude `|Y|` of every axis sensor over a speed grid gives the peaks, their amplification
//! factor and separation margin ([`crate::standards::api617`]); peaks of several curves within
//! 2 % of each other are one peak (the largest kept).

use super::{DesignError, Designer, ScheduledGains};
use crate::closedloop::design::LoopController;
use crate::closedloop::lq::lqg_closed;
use crate::standards::{
    amplification_factors, separation, unbalance_g_mm, ResponsePeak, SeparationCheck,
};
use faer::c64;
use serde::Serialize;
use std::f64::consts::PI;

/// Speeds of the API 617 unbalance response, and of the local grid around each peak.
const UNBALANCE_SPEEDS: usize = 401;
const LOCAL_SPEEDS: usize = 121;
/// Peaks whose amplitudes agree to this (relative) are a tie, and the first one seen is kept:
/// the x and y sensors of an isotropic rotor see the same peak, which round-off must not pick.
const TIE: f64 = 1e-9;

/// The API 617 result of one peak, with where it was seen.
#[derive(Clone, Debug, Serialize)]
pub struct UnbalancePeak {
    #[serde(flatten)]
    pub check: SeparationCheck,
    /// `in_phase` or `anti_phase`.
    pub placement: String,
    /// The axis sensor signal of the largest amplitude.
    pub output: String,
    /// m
    pub amplitude_m: f64,
    /// The loop as built is unstable at this speed: the peak is no response the machine can
    /// have, its AF no resonance of a stable loop (set by the design's verdicts).
    pub loop_unstable: bool,
}

impl Designer<'_> {
    /// `|Y|` of every axis sensor per placement (in phase, anti-phase) at each of `speeds` (Hz)
    /// for the test unbalance `u_kg_m` (module doc): `[placement][axis][speed]`. PID alone and
    /// PID + LQG on the loop as built (`exact`; the LQG's DSP gains from `gains.dsp`), PID + LQ
    /// on the design model. The speeds are computed in parallel.
    fn unbalance_amplitudes(
        &self,
        speeds: &[f64],
        u_kg_m: f64,
        ctrl: LoopController,
        gains: &ScheduledGains,
    ) -> Result<[Vec<Vec<f64>>; 2], DesignError> {
        use rayon::prelude::*;
        let na = self.axes.len();
        let ambs: Vec<String> = self.spec.ambs.iter().map(|a| a.name.clone()).collect();
        let exact = !self.chain_is_ideal() && ctrl != LoopController::Lq;
        let pid = self.pid_controller()?;
        let names = self.augmented(0.0)?.disturbances;
        let per_speed = |s: f64| -> Result<[Vec<f64>; 2], DesignError> {
            let omega = 2.0 * PI * s;
            let (h, inputs) = if exact {
                let c = match ctrl {
                    LoopController::Lqg => self.lqg_from_table(s, &gains.dsp)?,
                    _ => pid.clone(),
                };
                let dl = self.disturbance_loop(s, &c)?;
                let h = dl.response(&[omega])?.remove(0);
                (h, names.clone())
            } else {
                let a = self.augmented(s)?;
                let sys = match (ctrl, gains.design.at(s)) {
                    (LoopController::Lq, Some((k, _))) => a.closed_system(Some(&k))?,
                    (LoopController::Lqg, Some((k, l))) => lqg_closed(&a, &a, &k, &l)?,
                    _ => a.closed_system(None)?,
                };
                (sys.evaluate(c64::new(0.0, omega))?, sys.inputs().to_vec())
            };
            let f = u_kg_m / ambs.len() as f64 * omega * omega;
            Ok([false, true].map(|anti| {
                let mut force = vec![c64::new(0.0, 0.0); inputs.len()];
                for (j, amb) in ambs.iter().enumerate() {
                    let sign = if anti && j % 2 == 1 { -f } else { f };
                    for (d, v) in [("x", c64::new(sign, 0.0)), ("y", c64::new(0.0, -sign))] {
                        let name = format!("f_{amb}_{d}");
                        if let Some(col) = inputs.iter().position(|x| *x == name) {
                            force[col] = v;
                        }
                    }
                }
                (0..na)
                    .map(|k| {
                        let y: c64 = (0..inputs.len()).map(|j| h[(k, j)] * force[j]).sum();
                        y.norm()
                    })
                    .collect()
            }))
        };
        let each: Vec<[Vec<f64>; 2]> = speeds
            .par_iter()
            .map(|&s| per_speed(s))
            .collect::<Result<_, _>>()?;
        Ok([0, 1].map(|pl| {
            (0..na)
                .map(|k| each.iter().map(|e| e[pl][k]).collect())
                .collect()
        }))
    }

    /// API 617 (module doc) for the PID loop up to `top_hz`: peaks on a grid of
    /// `UNBALANCE_SPEEDS`, each then resolved on a local grid of `LOCAL_SPEEDS` over 4 half-power
    /// bandwidths (at least 4 grid steps) either side, within the speed range, where the peak
    /// nearest to the coarse one gives the AF (the coarse peak if none there has one).
    pub(super) fn api617(
        &self,
        top_hz: f64,
        ctrl: LoopController,
        gains: &ScheduledGains,
    ) -> Result<(f64, Vec<UnbalancePeak>), DesignError> {
        let range = self.spec.operating.as_ref();
        let n_max = range.map_or(top_hz, |r| r.max_speed_hz);
        let u_g_mm = unbalance_g_mm(self.mass_kg, n_max);
        let u_kg_m = u_g_mm * 1e-6;
        let step = top_hz / UNBALANCE_SPEEDS as f64;
        let speeds: Vec<f64> = (1..=UNBALANCE_SPEEDS).map(|i| step * i as f64).collect();
        let amp = self.unbalance_amplitudes(&speeds, u_kg_m, ctrl, gains)?;
        // (placement, axis, coarse peak), one per 2 % of speed, the largest kept.
        let mut coarse: Vec<(usize, usize, ResponsePeak)> = Vec::new();
        for (pl, curves) in amp.iter().enumerate() {
            for (k, curve) in curves.iter().enumerate() {
                for p in amplification_factors(&speeds, curve) {
                    match coarse
                        .iter_mut()
                        .find(|q| (q.2.speed_hz / p.speed_hz - 1.0).abs() < 0.02)
                    {
                        Some(q) if q.2.amplitude < p.amplitude * (1.0 - TIE) => *q = (pl, k, p),
                        Some(_) => {}
                        None => coarse.push((pl, k, p)),
                    }
                }
            }
        }
        let mut peaks = Vec::new();
        for (pl, k, p) in coarse {
            let bw = p.half_power_hz.map_or(0.0, |(a, b)| b - a);
            let half = (4.0 * bw).max(4.0 * step);
            let (lo, hi) = (
                (p.speed_hz - half).max(0.5 * step),
                (p.speed_hz + half).min(top_hz),
            );
            let local: Vec<f64> = (0..LOCAL_SPEEDS)
                .map(|i| lo + (hi - lo) * i as f64 / (LOCAL_SPEEDS - 1) as f64)
                .collect();
            let fine = &self.unbalance_amplitudes(&local, u_kg_m, ctrl, gains)?[pl][k];
            let best = amplification_factors(&local, fine)
                .into_iter()
                .filter(|q| q.amplification_factor.is_some())
                .min_by(|a, b| {
                    (a.speed_hz - p.speed_hz)
                        .abs()
                        .total_cmp(&(b.speed_hz - p.speed_hz).abs())
                })
                .unwrap_or(p);
            peaks.push(UnbalancePeak {
                check: separation(&best, range),
                placement: ["in_phase", "anti_phase"][pl].into(),
                output: self.axes[k].sensor_signal.clone(),
                amplitude_m: best.amplitude,
                loop_unstable: false,
            });
        }
        peaks.sort_by(|a, b| a.check.speed_hz.total_cmp(&b.check.speed_hz));
        Ok((u_g_mm, peaks))
    }
}
