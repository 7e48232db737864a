//! The whole control design of paper §5-6 on a rotor file: EROM → AMB plant → PID tuned to the
//! rigid-mode targets → filtered LQ (weight chosen for ≥ 10 dB at the critical speeds unless
//! given) → LQG → closed-loop Campbell, frequency responses at the critical speeds (PID vs
//! PID+LQ, Fig. 10-12), sensitivity (ISO 14839-3).
//!
//! The LQ gain (and the Kalman filter of the LQG) is *speed-scheduled*: designed on the augmented
//! model at each analysed speed (the spin speed is measured on a real machine). With this rotor's
//! strong gyroscopic split a single gain designed at rest does not hold the elastic modes over
//! 0-400 Hz; `lq` in [`Design`] is the gain at `[controller.lq] design_speed_hz`.

use super::analysis::{
    closed_loop_modes, distinct, log_grid, magnitude, peak_in, sensitivity, zone, ClosedLoopMode,
};
use super::augmented::{axes, Augmented, Axis};
use super::lq::{design_lq, elastic_weights, kalman_gain, lq_problem, lqg_closed, LqDesign};
use super::tuning::{pids_for, tune, TuningError};
use crate::control::{LeadLag, SensorFilter};
use crate::erom::{Erom, EromError, LinearErom};
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::linalg::CareError;
use crate::modal::{Campbell, ModalError, ModalOptions};
use crate::plant::{rotor_plant, PlantError, PlantKind};
use crate::statespace::{StateSpace, StateSpaceError};
use faer::Mat;
use std::f64::consts::PI;

/// Why a design failed.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error(transparent)]
    Erom(#[from] EromError),
    #[error(transparent)]
    Plant(#[from] PlantError),
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
    #[error(transparent)]
    Tuning(#[from] TuningError),
    #[error("LQ design: {0}")]
    Care(#[from] CareError),
    #[error(transparent)]
    Modal(#[from] ModalError),
}

/// Closed-loop behaviour at one speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SpeedPoint {
    pub speed_hz: f64,
    pub modes: Vec<ClosedLoopMode>,
    pub max_real: f64,
    pub stable: bool,
}

/// Frequency responses (disturbance force at the first AMB, x → its axis sensor, x) at a speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Response {
    pub speed_hz: f64,
    pub frequency_hz: Vec<f64>,
    /// m/N
    pub pid: Vec<f64>,
    pub lq: Vec<f64>,
    pub lqg: Vec<f64>,
}

/// Reduction of one elastic resonance at one critical speed.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PeakReduction {
    pub critical_speed_hz: f64,
    /// Open-loop (free-free EROM) frequency of the mode at that speed, Hz.
    pub mode_hz: f64,
    pub pid_peak: f64,
    pub lq_peak: f64,
    pub lqg_peak: f64,
    pub reduction_db: f64,
    pub lqg_reduction_db: f64,
}

/// Everything the design found.
#[derive(Clone, Debug)]
pub struct Design {
    pub axes: Vec<Axis>,
    pub filter: SensorFilter,
    pub pids: Vec<LeadLag>,
    pub gains: Vec<f64>,
    pub gains_tuned: bool,
    pub lq: LqDesign,
    pub kalman: Mat<f64>,
    pub kalman_residual: f64,
    pub critical_speeds_hz: Vec<f64>,
    pub rigid_modes_hz: Vec<f64>,
    pub campbell_pid: Vec<SpeedPoint>,
    pub campbell_lq: Vec<SpeedPoint>,
    pub campbell_lqg: Vec<SpeedPoint>,
    pub responses: Vec<Response>,
    pub reductions: Vec<PeakReduction>,
    /// Change of the rigid-mode response with LQ, per critical speed: peak over the band of the
    /// rigid modes (0.7 × lowest to 1.3 × highest closed-loop rigid mode at rest), PID+LQ over
    /// PID, dB (negative: LQ lowers it).
    pub rigid_change_db: Vec<(f64, f64)>,
    /// Largest |S| per axis over rest and the critical speeds, PID and PID+LQ.
    pub sensitivity_pid: Vec<f64>,
    pub sensitivity_lq: Vec<f64>,
    /// |S| per axis at rest over `sensitivity_hz` (PID+LQ), for the plot.
    pub sensitivity_hz: Vec<f64>,
    pub sensitivity_curves: Vec<Vec<f64>>,
    pub weight_search: Vec<(f64, f64)>,
    pub weight_met: bool,
    /// The LQ problem `(A, B, Q, R)` at the design speed (for cross-checks, e.g. with scipy).
    pub lq_problem: [Mat<f64>; 4],
}

struct Context<'a> {
    spec: &'a RotorSpec,
    lin: LinearErom,
    axes: Vec<Axis>,
    filter: SensorFilter,
    pids: Vec<LeadLag>,
    elastic: Vec<(f64, f64)>,
}

impl Context<'_> {
    fn augmented(&self, speed_hz: f64) -> Result<Augmented, DesignError> {
        let plant = rotor_plant(&self.lin, self.spec, 2.0 * PI * speed_hz, PlantKind::Amb)?;
        Ok(Augmented::new(&plant, &self.axes, &self.filter, &self.pids))
    }

    fn point(&self, speed_hz: f64, a: &Mat<f64>) -> Result<SpeedPoint, DesignError> {
        let (modes, max_re) = closed_loop_modes(a)?;
        Ok(SpeedPoint {
            speed_hz,
            modes,
            max_real: max_re,
            stable: max_re < 0.0,
        })
    }

    /// Elastic mode frequencies of the free-free EROM at a speed (Hz).
    fn elastic_modes(&self, speed_hz: f64) -> Result<Vec<f64>, DesignError> {
        let f1 = self.elastic.first().map_or(0.0, |e| e.1) / (2.0 * PI);
        Ok(self
            .lin
            .frequencies(2.0 * PI * speed_hz)?
            .iter()
            .map(|p| p.0)
            .filter(|&f| f > 0.5 * f1)
            .collect())
    }
}

fn respond(aug: &Augmented, a_cl: Mat<f64>, hz: &[f64]) -> Result<Vec<f64>, DesignError> {
    let n = a_cl.nrows();
    let b = Mat::from_fn(n, 1, |i, _| {
        if i < aug.n_states() {
            aug.b_d[(i, 0)]
        } else {
            0.0
        }
    });
    let c = Mat::from_fn(1, n, |_, j| {
        if j < aug.n_states() {
            aug.c[(0, j)]
        } else {
            0.0
        }
    });
    let sys = StateSpace::new(a_cl, b, c, Mat::zeros(1, 1), None)?;
    Ok(magnitude(&sys, 0, 0, hz)?)
}

fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
}

/// Runs the design. `speeds_hz`: the speed grid of the closed-loop Campbell diagram.
pub fn design(spec: &RotorSpec, model: &FeModel, speeds_hz: &[f64]) -> Result<Design, DesignError> {
    let erom = Erom::identify(spec, model)?;
    let lin = LinearErom::new(&erom);
    let plant0 = rotor_plant(&lin, spec, 0.0, PlantKind::Amb)?;
    let axes = axes(&plant0, spec)?;
    let filter = SensorFilter {
        omega: 2.0 * PI * spec.controller.filter.frequency_hz,
        damping: spec.controller.filter.damping,
    };
    let ambs: Vec<String> = spec.ambs.iter().map(|a| a.name.clone()).collect();
    let (gains, tuned) = match &spec.controller.pid.gains {
        Some(g) => (g.clone(), false),
        None => (tune(&plant0, &axes, &filter, spec, erom.target.mass)?, true),
    };
    let pids = pids_for(&spec.controller.pid, &axes, &ambs, &gains);
    let elastic: Vec<(f64, f64)> = erom.modes.iter().map(|m| (m.modal_mass, m.omega)).collect();
    let ctx = Context {
        spec,
        lin,
        axes,
        filter,
        pids,
        elastic,
    };

    let speed_max = speeds_hz.iter().copied().fold(0.0, f64::max);
    let campbell = Campbell::compute(model, &log_free(speed_max), &ModalOptions::default(), None)?;
    let critical_speeds_hz: Vec<f64> = campbell
        .critical_speeds
        .iter()
        .filter(|c| !c.rigid)
        .map(|c| c.speed_hz)
        .collect();

    let aug0 = ctx.augmented(0.0)?;
    let rest = closed_loop_modes(&aug0.closed(None))?.0;
    let floor = 0.25 * spec.controller.pid.rigid_targets_hz[0];
    let rigid_modes_hz: Vec<f64> = distinct(&rest)
        .iter()
        .filter(|m| m.frequency_hz > floor)
        .take(2)
        .map(|m| m.frequency_hz)
        .collect();

    let hz = log_grid(1.0, 1000.0, 2000);
    let r_in = spec.controller.lq.input_weight;
    let lq_at = |a: &Augmented, w: f64| -> Result<LqDesign, DesignError> {
        let weights = elastic_weights(a, &ctx.lin, &ctx.elastic);
        Ok(design_lq(a, &weights, w, r_in)?)
    };
    let crit_aug: Vec<Augmented> = critical_speeds_hz
        .iter()
        .map(|&s| ctx.augmented(s))
        .collect::<Result<_, _>>()?;
    let crit_modes: Vec<Vec<f64>> = critical_speeds_hz
        .iter()
        .map(|&s| ctx.elastic_modes(s))
        .collect::<Result<_, _>>()?;
    let pid_resp: Vec<Vec<f64>> = crit_aug
        .iter()
        .map(|a| respond(a, a.closed(None), &hz))
        .collect::<Result<_, _>>()?;
    // The smallest reduction over critical speeds and elastic modes, for a weight w (the LQ gain
    // scheduled: designed at each critical speed).
    let worst = |w: f64| -> Result<f64, DesignError> {
        let mut worst = f64::INFINITY;
        for (i, a) in crit_aug.iter().enumerate() {
            let k = lq_at(a, w)?.k;
            let lq = respond(a, a.closed(Some(&k)), &hz)?;
            for &f in &crit_modes[i] {
                worst = worst.min(db(
                    peak_in(&hz, &pid_resp[i], 0.85 * f, 1.15 * f),
                    peak_in(&hz, &lq, 0.85 * f, 1.15 * f),
                ));
            }
        }
        Ok(worst)
    };
    let mut weight_search = Vec::new();
    let (weight, weight_met) = match spec.controller.lq.weight {
        Some(w) => {
            let r = worst(w)?;
            weight_search.push((w, r));
            (w, r >= 10.0)
        }
        None => {
            let mut best = (f64::NAN, f64::NEG_INFINITY);
            for e in -8..=12 {
                let w = 10f64.powi(e);
                let Ok(r) = worst(w) else { continue };
                weight_search.push((w, r));
                if r > best.1 {
                    best = (w, r);
                }
                if r >= 10.0 {
                    best = (w, r);
                    break;
                }
            }
            if best.0.is_nan() {
                return Err(CareError::NotStabilising.into());
            }
            (best.0, best.1 >= 10.0)
        }
    };
    let aug_d = ctx.augmented(spec.controller.lq.design_speed_hz)?;
    let lq = lq_at(&aug_d, weight)?;
    let lq_problem = lq_problem(
        &aug_d,
        &elastic_weights(&aug_d, &ctx.lin, &ctx.elastic),
        weight,
        r_in,
    );
    let (kalman, kalman_residual) = kalman_gain(&aug_d, 1.0, 1e-6)?;
    // Scheduled LQ and observer at a speed.
    let scheduled = |a: &Augmented| -> Result<(Mat<f64>, Mat<f64>), DesignError> {
        let k = lq_at(a, weight)?.k;
        let (l, _) = kalman_gain(a, 1.0, 1e-6)?;
        Ok((k, l))
    };

    let mut campbell_pid = Vec::new();
    let mut campbell_lq = Vec::new();
    let mut campbell_lqg = Vec::new();
    for &s in speeds_hz {
        let a = ctx.augmented(s)?;
        let (k, l) = scheduled(&a)?;
        campbell_pid.push(ctx.point(s, &a.closed(None))?);
        campbell_lq.push(ctx.point(s, &a.closed(Some(&k)))?);
        campbell_lqg.push(ctx.point(s, &lqg_closed(&a, &a, &k, &l))?);
    }

    let mut responses = Vec::new();
    for s in [0.0, 30.0] {
        let a = ctx.augmented(s)?;
        let (k, l) = scheduled(&a)?;
        responses.push(Response {
            speed_hz: s,
            frequency_hz: hz.clone(),
            pid: respond(&a, a.closed(None), &hz)?,
            lq: respond(&a, a.closed(Some(&k)), &hz)?,
            lqg: respond(&a, lqg_closed(&a, &a, &k, &l), &hz)?,
        });
    }
    let mut reductions = Vec::new();
    let mut rigid_change_db = Vec::new();
    let rigid_band = (
        0.7 * rigid_modes_hz.first().copied().unwrap_or(0.0),
        1.3 * rigid_modes_hz.last().copied().unwrap_or(0.0),
    );
    let mut crit_k = Vec::new();
    for (i, a) in crit_aug.iter().enumerate() {
        let (k, l) = scheduled(a)?;
        let r = Response {
            speed_hz: critical_speeds_hz[i],
            frequency_hz: hz.clone(),
            pid: pid_resp[i].clone(),
            lq: respond(a, a.closed(Some(&k)), &hz)?,
            lqg: respond(a, lqg_closed(a, a, &k, &l), &hz)?,
        };
        crit_k.push(k);
        let (lo, hi) = rigid_band;
        rigid_change_db.push((
            r.speed_hz,
            db(peak_in(&hz, &r.lq, lo, hi), peak_in(&hz, &r.pid, lo, hi)),
        ));
        for &f in &crit_modes[i] {
            let (lo, hi) = (0.85 * f, 1.15 * f);
            let (p, l, g) = (
                peak_in(&hz, &r.pid, lo, hi),
                peak_in(&hz, &r.lq, lo, hi),
                peak_in(&hz, &r.lqg, lo, hi),
            );
            reductions.push(PeakReduction {
                critical_speed_hz: r.speed_hz,
                mode_hz: f,
                pid_peak: p,
                lq_peak: l,
                lqg_peak: g,
                reduction_db: db(p, l),
                lqg_reduction_db: db(p, g),
            });
        }
        responses.push(r);
    }

    let s_hz = log_grid(1.0, 2000.0, 1500);
    let na = ctx.axes.len();
    let (mut sens_pid, mut sens_lq) = (vec![0.0f64; na], vec![0.0f64; na]);
    let mut curves = Vec::new();
    let k0 = lq_at(&aug0, weight)?.k;
    for (i, (a, k)) in std::iter::once((&aug0, &k0))
        .chain(crit_aug.iter().zip(&crit_k))
        .enumerate()
    {
        let ck = &a.c + k;
        let sp = sensitivity(&a.closed(None), &a.b_u, &a.c, &s_hz)?;
        let sl = sensitivity(&a.closed(Some(k)), &a.b_u, &ck, &s_hz)?;
        for k in 0..na {
            sens_pid[k] = sens_pid[k].max(sp[k].iter().copied().fold(0.0, f64::max));
            sens_lq[k] = sens_lq[k].max(sl[k].iter().copied().fold(0.0, f64::max));
        }
        if i == 0 {
            curves = sl;
        }
    }
    Ok(Design {
        axes: ctx.axes,
        filter: ctx.filter,
        pids: ctx.pids,
        gains,
        gains_tuned: tuned,
        lq,
        kalman,
        kalman_residual,
        critical_speeds_hz,
        rigid_modes_hz,
        campbell_pid,
        campbell_lq,
        campbell_lqg,
        responses,
        reductions,
        rigid_change_db,
        sensitivity_pid: sens_pid,
        sensitivity_lq: sens_lq,
        sensitivity_hz: s_hz,
        sensitivity_curves: curves,
        weight_search,
        weight_met,
        lq_problem,
    })
}

/// Speeds for the open-loop Campbell that gives the critical speeds: 0 to max in 2 Hz steps.
fn log_free(max_hz: f64) -> Vec<f64> {
    let n = ((max_hz / 2.0).ceil() as usize).max(2);
    (0..=n).map(|i| max_hz * i as f64 / n as f64).collect()
}

impl Design {
    /// ISO 14839-3 zones of the PID+LQ sensitivity peaks.
    pub fn zones(&self) -> Vec<char> {
        self.sensitivity_lq.iter().map(|&p| zone(p)).collect()
    }
}
