//! The API 617 Level I stability analysis of a rotor file ([`crate::standards::api617_level1`]):
//! the anticipated cross-coupling `Q_A` of its `[[impeller]]` entries at the maximum continuous
//! speed (`[operating] max_speed_hz`), the log decrement of the first forward mode of the AMB
//! loop as built ([`crate::closedloop::cross_coupling::StabilityLoop`]), under the controller of
//! the study's design ([`Study::design`]: its PID gains, LQ weight and Kalman filter, the ones
//! `ambrotor design` reports and the DSP runs, not a synthesis of its own), against an added
//! cross-coupling `Q`, shared among the impellers in proportion to their `q_A`, `Q_0` by
//! bisection, the screening, and the verdict in words.
//!
//! The first forward mode is the lowest closed-loop mode whirling forward whose share in the
//! rotor's states is at least [`ROTOR_SHARE`] (a controller, filter or delay mode is not a rotor
//! mode). Beyond the standard, the verdict also asks the whole loop to be stable at `Q_A`: a
//! first forward mode with margin is no promise when another mode of the loop has none.
//!
//! The CSR of criterion (c) is the maximum continuous speed over the lowest natural frequency at
//! rest of the FE rotor with its AMB stations held by [`RIGID_SUPPORT_N_PER_M`] (the rotor on
//! rigid supports), with the average gas density `(ρ_s,first + ρ_d,last)/2` of the impellers'
//! `suction_density_kg_m3` in file order.

use super::{Study, StudyError};
use crate::closedloop::cross_coupling::{CrossCoupling, LoopMode, LoopModes, StabilityLoop};
use crate::closedloop::{DesignError, LoopController, VibrationDesign};
use crate::erom::LinearErom;
use crate::fe::FeModel;
use crate::input::{Bearing, RotorSpec};
use crate::modal::{ModalOptions, Modes};
use crate::standards::api617_level1::{
    anticipated_cross_coupling, find_q0, screen, CsrPoint, Q0Search, Screening,
};
use serde::Serialize;

/// The smallest share in the rotor's states of a mode called a rotor mode (a half: the mode
/// lives more in the rotor than in the controller).
pub const ROTOR_SHARE: f64 = 0.5;
/// The stiffness that stands for a rigid support in the CSR, N/m.
pub const RIGID_SUPPORT_N_PER_M: f64 = 1e11;

/// How the analysis is made.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityOptions {
    /// None: the controller the design recommends.
    pub controller: Option<LoopController>,
    /// Points of the δ(Q) curve, from 0 to the larger of 2 Q_A and 1.5 Q_0.
    pub curve_points: usize,
    /// The speed grid of the design whose controller is analysed ([`Study::design`], Hz): the
    /// Level I analyses the controller that design reports. Default: the grid of `ambrotor
    /// design` ([`design_speeds_hz`]).
    pub speeds_hz: Vec<f64>,
}

impl Default for StabilityOptions {
    fn default() -> Self {
        Self {
            controller: None,
            curve_points: 41,
            speeds_hz: design_speeds_hz(),
        }
    }
}

/// The speed grid `ambrotor design` analyses by default (`--speeds 0:400:41`): 41 speeds from
/// 0 to [`crate::sim::design::DESIGN_TOP_HZ`], Hz.
pub fn design_speeds_hz() -> Vec<f64> {
    let top = crate::sim::design::DESIGN_TOP_HZ;
    (0..41).map(|i| top * i as f64 / 40.0).collect()
}

/// The multiple of the maximum continuous speed the default design grid reaches at least: API
/// 617 asks the lateral analysis to cover the operating range up to the trip speed (commonly
/// 105-110 % of the maximum continuous speed) with a separation margin beyond it; 1.2 covers both.
pub const OPERATING_MARGIN: f64 = 1.2;

/// The speed grid `ambrotor design` analyses `spec` at by default, Hz: from 0 to
/// `top = max(DESIGN_TOP_HZ, OPERATING_MARGIN × [operating] max_speed_hz)` rounded up to a
/// multiple of 10 Hz, every 10 Hz (`top / 10 + 1` speeds). Without `[operating]`, or with a
/// maximum speed under `DESIGN_TOP_HZ / OPERATING_MARGIN`, the grid of [`design_speeds_hz`].
pub fn design_speeds_for(spec: &RotorSpec) -> Vec<f64> {
    let base = design_speeds_hz();
    let Some(max) = spec.operating.as_ref().map(|o| o.max_speed_hz) else {
        return base;
    };
    let top = OPERATING_MARGIN * max;
    if top <= crate::sim::design::DESIGN_TOP_HZ {
        return base;
    }
    let steps = (top / 10.0).ceil() as usize;
    (0..=steps).map(|i| 10.0 * i as f64).collect()
}

/// `above the operating range (max N Hz)` when every speed of `unstable_hz` (not empty) lies
/// above `spec`'s `[operating] max_speed_hz`; None without `[operating]` or when one lies in it.
pub fn above_operating_range(spec: &RotorSpec, unstable_hz: &[f64]) -> Option<String> {
    let max = spec.operating.as_ref()?.max_speed_hz;
    (!unstable_hz.is_empty() && unstable_hz.iter().all(|&s| s > max))
        .then(|| format!("above the operating range (max {max} Hz)"))
}

/// One impeller's anticipated cross-coupling.
#[derive(Clone, Debug, Serialize)]
pub struct ImpellerLoad {
    pub name: String,
    pub z: f64,
    pub qa_n_per_m: f64,
}

/// One point of the δ(Q) curve.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct CurvePoint {
    pub q_n_per_m: f64,
    pub log_decrement: f64,
    pub frequency_hz: f64,
    /// The whole loop stable at this Q.
    pub loop_stable: bool,
}

/// The Level I analysis (module doc).
#[derive(Clone, Debug, Serialize)]
pub struct StabilityStudy {
    pub speed_hz: f64,
    pub controller: LoopController,
    /// The rotor file's radial law (`PID`, `transfer function`, `state-space`), which the
    /// controller's label names.
    pub law: &'static str,
    /// Why this controller (asked, or recommended by the design).
    pub controller_choice: String,
    /// `"sampled"` (the DSP's loop) or `"continuous"` (the design model, chain by Padé).
    pub loop_model: &'static str,
    pub impellers: Vec<ImpellerLoad>,
    pub qa_n_per_m: f64,
    /// None when δ stayed positive up to the search limit (then `q0_bracket_n_per_m[0]` is a
    /// lower bound).
    pub q0_n_per_m: Option<f64>,
    pub q0_bracket_n_per_m: [f64; 2],
    /// The first forward mode at Q = 0 and at Q_A.
    pub mode_at_zero: LoopMode,
    pub mode_at_qa: LoopMode,
    /// δ of the first forward mode at Q_A.
    pub log_decrement: f64,
    pub loop_stable_at_zero: bool,
    pub loop_stable_at_qa: bool,
    /// The least damped oscillating mode of the whole loop at Q_A (any mode, rotor or not).
    pub least_damped_at_qa: Option<LoopMode>,
    pub csr: Option<CsrPoint>,
    pub rigid_support_critical_hz: f64,
    pub screening: Screening,
    pub level1_pass: bool,
    pub level2_required: bool,
    /// The verdict and each reason, in words.
    pub verdict: Vec<String>,
    pub curve: Vec<CurvePoint>,
    pub search: Q0Search,
}

/// The cross-couplings of total `q` shared as the impellers' `q_A`.
fn shares(loads: &[ImpellerLoad], qa: f64, q: f64) -> Vec<CrossCoupling> {
    loads
        .iter()
        .map(|l| CrossCoupling {
            z: l.z,
            q_n_per_m: q * l.qa_n_per_m / qa,
        })
        .collect()
}

fn first_forward(m: &LoopModes, q: f64) -> Result<LoopMode, DesignError> {
    m.first_forward(ROTOR_SHARE)
        .copied()
        .ok_or(DesignError::NoForwardRotorMode {
            q_n_per_m: q,
            share: ROTOR_SHARE,
        })
}

/// The lowest natural frequency at rest on rigid supports at the AMB stations, Hz.
fn rigid_support_critical_hz(spec: &RotorSpec) -> Result<f64, StudyError> {
    let mut s = spec.clone();
    s.bearings.extend(spec.ambs.iter().map(|a| Bearing {
        name: format!("rigid {}", a.name),
        z: a.z,
        k: [[RIGID_SUPPORT_N_PER_M, 0.0], [0.0, RIGID_SUPPORT_N_PER_M]],
        c: [[0.0; 2]; 2],
    }));
    let m = Modes::compute(&FeModel::new(&s), 0.0, &ModalOptions::default())?;
    Ok(m.modes.first().map_or(f64::NAN, |m| m.frequency_hz))
}

/// The CSR point when every impeller gives its suction density.
fn csr_point(spec: &RotorSpec, speed_hz: f64, critical_hz: f64) -> Option<CsrPoint> {
    let first = spec.impellers.first()?;
    let last = spec.impellers.last()?;
    if spec
        .impellers
        .iter()
        .any(|i| i.suction_density_kg_m3.is_none())
    {
        return None;
    }
    let rho_s = first.suction_density_kg_m3?;
    let rho_d = last.suction_density_kg_m3? * last.density_ratio;
    Some(CsrPoint::new(speed_hz / critical_hz, 0.5 * (rho_s + rho_d)))
}

/// Every impeller's `q_A` at `speed_hz`.
fn impeller_loads(spec: &RotorSpec, speed_hz: f64) -> Vec<ImpellerLoad> {
    spec.impellers
        .iter()
        .map(|i| ImpellerLoad {
            name: i.name.clone(),
            z: i.z,
            qa_n_per_m: anticipated_cross_coupling(i, speed_hz),
        })
        .collect()
}

/// δ(Q) of the first forward mode at `points` values of Q from 0 to the larger of 2 Q_A and
/// 1.5 Q_0 (10 Q_A without a Q_0).
fn curve(
    at: &dyn Fn(f64) -> Result<(LoopMode, bool), DesignError>,
    search: &Q0Search,
    qa: f64,
    points: usize,
) -> Result<Vec<CurvePoint>, DesignError> {
    let top = search
        .q0_n_per_m
        .map_or(10.0 * qa, |q0| (1.5 * q0).max(2.0 * qa));
    let n = points.max(2);
    (0..n)
        .map(|i| {
            let q = top * i as f64 / (n - 1) as f64;
            let (m, stable) = at(q)?;
            Ok(CurvePoint {
                q_n_per_m: q,
                log_decrement: m.log_decrement,
                frequency_hz: m.frequency_hz,
                loop_stable: stable,
            })
        })
        .collect()
}

/// The verdict in words: passed or not, then every reason.
fn verdict(
    s: &Screening,
    pass: bool,
    stable: [bool; 2],
    least: Option<&LoopMode>,
    qa: f64,
) -> Vec<String> {
    let mut v = vec![if pass {
        format!(
            "API 617 Level I passed: δ = {:.3} at QA = {:.4e} N/m, Q0/QA = {}; no Level II analysis required",
            s.log_decrement_at_qa,
            qa,
            fmt_ratio(s.q_ratio)
        )
    } else {
        "API 617 Level I not passed: a Level II analysis is required".to_string()
    }];
    v.extend(s.reasons.iter().cloned());
    if !stable[1] {
        let at = if stable[0] {
            "at QA"
        } else {
            "already without cross-coupling, and at QA"
        };
        let mode = least.map_or(String::new(), |m| {
            format!(
                ": its least damped mode is at {:.2} Hz, {} whirl, log decrement {:.4}, share in the rotor {:.2}",
                m.frequency_hz, m.whirl, m.log_decrement, m.rotor_share
            )
        });
        v.push(format!("the loop as built is unstable {at}{mode}"));
    }
    v
}

/// The maximum continuous speed the Level I is made at, Hz; an error naming what the rotor file
/// lacks when it has no `[operating] max_speed_hz` or no `[[impeller]]`.
fn level1_speed_hz(spec: &RotorSpec) -> Result<f64, StudyError> {
    let speed_hz = spec
        .operating
        .map(|o| o.max_speed_hz)
        .ok_or_else(|| needs("[operating] max_speed_hz (the maximum continuous speed)"))?;
    if spec.impellers.is_empty() {
        return Err(needs(
            "at least one [[impeller]] (its anticipated cross-coupling)",
        ));
    }
    Ok(speed_hz)
}

/// The controller analysed and why: the one asked for, else the design's recommendation.
fn choice(
    asked: Option<LoopController>,
    vib: Option<&VibrationDesign>,
) -> (LoopController, String) {
    match (asked, vib) {
        (Some(c), _) => (c, "asked for".to_string()),
        (None, Some(v)) => (v.recommended, "recommended by the design".to_string()),
        (None, None) => (LoopController::Pid, "asked for".to_string()),
    }
}

fn needs(needs: &'static str) -> StudyError {
    StudyError::Design(DesignError::Needs {
        analysis: "the Level I analysis",
        needs,
    })
}

impl Study {
    /// The API 617 Level I analysis of the rotor file (module doc).
    pub fn stability(&self, opts: &StabilityOptions) -> Result<StabilityStudy, StudyError> {
        let spec = &self.spec;
        let speed_hz = level1_speed_hz(spec)?;
        let loads = impeller_loads(spec, speed_hz);
        let qa: f64 = loads.iter().map(|l| l.qa_n_per_m).sum();
        let erom = self.erom()?;
        let (d, vib) = self.controllers_of(opts.controller, &opts.speeds_hz)?;
        let (controller, controller_choice) = choice(opts.controller, vib.as_ref());
        let lp = StabilityLoop::new(
            &d,
            spec,
            LinearErom::new(erom),
            speed_hz,
            controller,
            vib.as_ref(),
        )?;
        let at = |q: f64| -> Result<(LoopMode, bool), DesignError> {
            let m = lp.modes(&shares(&loads, qa, q))?;
            Ok((first_forward(&m, q)?, m.stable))
        };
        let search = find_q0(qa, |q| at(q).map(|(m, _)| m.log_decrement))?;
        let (mode_at_zero, loop_stable_at_zero) = at(0.0)?;
        let (mode_at_qa, loop_stable_at_qa) = at(qa)?;
        let curve = curve(&at, &search, qa, opts.curve_points)?;
        let critical = rigid_support_critical_hz(spec)?;
        let csr = csr_point(spec, speed_hz, critical);
        let ratio = search.q0_n_per_m.map_or(f64::INFINITY, |q0| q0 / qa);
        let screening = screen(ratio, mode_at_qa.log_decrement, csr.as_ref());
        let level1_pass = screening.pass && loop_stable_at_qa;
        let least_damped_at_qa = lp
            .modes(&shares(&loads, qa, qa))?
            .modes
            .iter()
            .min_by(|a, b| a.log_decrement.total_cmp(&b.log_decrement))
            .copied();
        let verdict = verdict(
            &screening,
            level1_pass,
            [loop_stable_at_zero, loop_stable_at_qa],
            least_damped_at_qa.as_ref(),
            qa,
        );
        Ok(StabilityStudy {
            speed_hz,
            controller,
            law: crate::control::radial_law_name(spec),
            controller_choice,
            loop_model: if lp.sampled() {
                "sampled"
            } else {
                "continuous"
            },
            impellers: loads,
            qa_n_per_m: qa,
            q0_n_per_m: search.q0_n_per_m,
            q0_bracket_n_per_m: search.bracket_n_per_m,
            mode_at_zero,
            mode_at_qa,
            log_decrement: mode_at_qa.log_decrement,
            loop_stable_at_zero,
            loop_stable_at_qa,
            least_damped_at_qa,
            csr,
            rigid_support_critical_hz: critical,
            screening,
            level1_pass,
            level2_required: !level1_pass,
            verdict,
            curve,
            search,
        })
    }
}

fn fmt_ratio(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.3}")
    } else {
        format!("above {}", crate::standards::api617_level1::Q0_SEARCH_LIMIT)
    }
}
