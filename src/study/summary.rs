//! The serialisable summary of a control design: what `ambrotor design --json` prints.

use crate::closedloop::{Axis, Design, PeakReduction, SpeedPoint, WholeRotor};
use serde::Serialize;
use std::collections::BTreeMap;

/// A value per controller: PID alone, PID+LQ, PID+LQG.
#[derive(Clone, Debug, Serialize)]
pub struct Verdicts<T> {
    pub pid: T,
    pub lq: T,
    pub lqg: T,
}

impl<T> Verdicts<T> {
    /// The value of controller `kind`.
    pub fn of(&self, kind: crate::control::ControllerKind) -> &T {
        use crate::control::ControllerKind::*;
        match kind {
            Pid => &self.pid,
            Lq => &self.lq,
            Lqg => &self.lqg,
        }
    }
}

/// A rigid-band change at a critical speed.
#[derive(Clone, Debug, Serialize)]
pub struct RigidChange {
    pub critical_speed_hz: f64,
    pub change_db: f64,
}

/// One weight of the LQ weight search.
#[derive(Clone, Debug, Serialize)]
pub struct WeightTried {
    pub weight: f64,
    /// dB (None: not measurable, see `lq_weight_unmet`).
    pub worst_reduction_db: Option<f64>,
}

/// The summary of a [`Design`].
#[derive(Clone, Debug, Serialize)]
pub struct DesignSummary {
    pub rotor: String,
    pub gains_a_per_m: Vec<f64>,
    pub gains_tuned: bool,
    /// The rigid-mode targets of the tuning, Hz (None: the gains were given).
    pub rigid_targets_hz: Option<[f64; 2]>,
    pub axes: Vec<Axis>,
    /// The speeds the LQ and the Kalman filter are designed for (the 1× crossings of the FE
    /// rotor's own Campbell diagram: free-free for a rotor without `[[bearing]]` supports, as in
    /// the paper), not the machine's critical speeds (the closed-loop crossings); JSON key
    /// `lq_target_speeds_hz`.
    #[serde(rename = "lq_target_speeds_hz")]
    pub critical_speeds_hz: Vec<f64>,
    pub rigid_modes_hz: Vec<f64>,
    /// Every controller stable as built at every speed: `stable_pid && stable_lq && stable_lqg`.
    pub stable: bool,
    /// PID alone and PID + LQG stable at every speed on the whole rotor, the loop as the DSP
    /// runs it (`whole_rotor`; the design model's verdict without the FE model).
    pub stable_pid: bool,
    /// PID + LQ (ideal: the design model's full state measured) stable at every speed on its
    /// sampled loop as built (the analog design model's verdict when the loop is analog).
    pub stable_lq: bool,
    pub stable_lqg: bool,
    /// The speeds where each is unstable (the same loops as `stable_*`).
    pub unstable_speeds_hz: Verdicts<Vec<f64>>,
    /// The same controllers on the design model (the EROM) in the loop the verdict is on
    /// (sampled when the loop is sampled): PID + LQ's is its verdict, which is on the design
    /// model already.
    pub design_model_unstable_speeds_hz: Verdicts<Vec<f64>>,
    /// The same on the analog design model (continuous loop: the closed-loop Campbell
    /// `campbell`), for comparison.
    pub analog_design_model_unstable_speeds_hz: Verdicts<Vec<f64>>,
    /// The least damping ratio of each verdict's loop: the least damped pole of the whole
    /// rotor for PID and PID + LQG, of the sampled design model for PID + LQ (the analog
    /// design model's `campbell` without them).
    pub min_damping_ratio: Verdicts<f64>,
    /// What `campbell` is computed on.
    pub campbell_loop: &'static str,
    /// Largest |S| per axis, PID+LQ: the full-state LQ loop broken at the path input (the
    /// design's acceptance figures of PID + LQG on the loop as built are
    /// [`super::DesignDocument`]'s `sensitivity_peaks`).
    #[serde(rename = "sensitivity_peaks_lq_input_side")]
    pub sensitivity_peaks: BTreeMap<String, f64>,
    #[serde(rename = "sensitivity_peaks_pid_input_side")]
    pub sensitivity_peaks_pid: Vec<f64>,
    #[serde(rename = "sensitivity_zones_lq_input_side")]
    pub sensitivity_zones: Vec<String>,
    pub peak_reduction_db: Vec<PeakReduction>,
    pub rigid_band_hz: [f64; 2],
    pub rigid_mode_change_db: Vec<RigidChange>,
    pub lq_weight: f64,
    pub lq_target_reduction_db: f64,
    pub lq_weight_met: bool,
    pub lq_weight_unmet: Option<String>,
    pub lq_weight_search: Vec<WeightTried>,
    /// K, one row per axis.
    pub lq_gain: Vec<Vec<f64>>,
    pub riccati_residual: f64,
    pub kalman_riccati_residual: f64,
    pub campbell: Verdicts<Vec<SpeedPoint>>,
    pub notes: Vec<String>,
    /// PID and PID + LQG on the whole flexible rotor (the loop as the DSP runs it).
    pub whole_rotor: Option<WholeRotor>,
}

fn unstable(points: &[SpeedPoint]) -> Vec<f64> {
    points
        .iter()
        .filter(|p| !p.stable)
        .map(|p| p.speed_hz)
        .collect()
}

fn min_damping(points: &[SpeedPoint]) -> f64 {
    points
        .iter()
        .flat_map(|p| p.modes.iter().map(|m| m.damping_ratio))
        .fold(f64::INFINITY, f64::min)
}

impl DesignSummary {
    pub fn new(rotor: &str, d: &Design) -> DesignSummary {
        let [unstable_speeds_hz, design_model_unstable_speeds_hz, analog] = unstable_speeds(d);
        let k = &d.synthesis.lq.k;
        let stable = |c: &[f64]| c.is_empty();
        DesignSummary {
            rotor: rotor.to_string(),
            gains_a_per_m: d.synthesis.gains.clone(),
            gains_tuned: d.synthesis.gains_tuned,
            rigid_targets_hz: d
                .synthesis
                .gains_tuned
                .then_some(d.synthesis.rigid_targets_hz),
            axes: d.synthesis.axes.clone(),
            critical_speeds_hz: d.synthesis.critical_speeds_hz.clone(),
            rigid_modes_hz: d.analyses.rigid_modes_hz.clone(),
            stable: [
                &unstable_speeds_hz.pid,
                &unstable_speeds_hz.lq,
                &unstable_speeds_hz.lqg,
            ]
            .iter()
            .all(|u| stable(u)),
            stable_pid: stable(&unstable_speeds_hz.pid),
            stable_lq: stable(&unstable_speeds_hz.lq),
            stable_lqg: stable(&unstable_speeds_hz.lqg),
            unstable_speeds_hz,
            design_model_unstable_speeds_hz,
            analog_design_model_unstable_speeds_hz: analog,
            min_damping_ratio: min_damping_ratios(d),
            campbell_loop: "the analog design model (the EROM, continuous loop)",
            sensitivity_peaks: d
                .synthesis
                .axes
                .iter()
                .zip(&d.analyses.sensitivity_lq)
                .map(|(a, p)| (a.name.clone(), *p))
                .collect(),
            sensitivity_peaks_pid: d.analyses.sensitivity_pid.clone(),
            sensitivity_zones: d.analyses.zones().iter().map(|z| z.to_string()).collect(),
            peak_reduction_db: d.analyses.reductions.clone(),
            rigid_band_hz: d.synthesis.rigid_band_hz,
            rigid_mode_change_db: d
                .analyses
                .rigid_change_db
                .iter()
                .map(|&(s, v)| RigidChange {
                    critical_speed_hz: s,
                    change_db: v,
                })
                .collect(),
            lq_weight: d.synthesis.weight.weight,
            lq_target_reduction_db: d.synthesis.options.target_reduction_db,
            lq_weight_met: d.synthesis.weight.met,
            lq_weight_unmet: d.synthesis.weight.unmet.clone(),
            lq_weight_search: weight_search(d),
            lq_gain: (0..k.nrows())
                .map(|i| (0..k.ncols()).map(|j| k[(i, j)]).collect())
                .collect(),
            riccati_residual: d.synthesis.lq.residual,
            kalman_riccati_residual: d.synthesis.kalman_residual,
            campbell: Verdicts {
                pid: d.analyses.campbell_pid.clone(),
                lq: d.analyses.campbell_lq.clone(),
                lqg: d.analyses.campbell_lqg.clone(),
            },
            notes: d.analyses.notes.clone(),
            whole_rotor: d.analyses.whole_rotor.clone(),
        }
    }
}

/// The unstable speeds per controller: those of the verdict (PID and PID + LQG on the whole
/// rotor when it was analysed, PID + LQ on its sampled loop as built when the loop is sampled,
/// else on the design model), the design model's in the same loop, and the analog design
/// model's.
fn unstable_speeds(d: &Design) -> [Verdicts<Vec<f64>>; 3] {
    let analog = Verdicts {
        pid: unstable(&d.analyses.campbell_pid),
        lq: unstable(&d.analyses.campbell_lq),
        lqg: unstable(&d.analyses.campbell_lqg),
    };
    let whole = d.analyses.whole_rotor.as_ref();
    let lq = d
        .analyses
        .lq_as_built
        .as_ref()
        .map_or(analog.lq.clone(), |v| v.unstable_speeds_hz.clone());
    let pick =
        |f: &dyn Fn(&WholeRotor) -> Vec<f64>, fallback: &[f64]| whole.map_or(fallback.to_vec(), f);
    let verdict = Verdicts {
        pid: pick(&|w| w.pid.unstable_speeds_hz.clone(), &analog.pid),
        lq: lq.clone(),
        lqg: pick(&|w| w.lqg.unstable_speeds_hz.clone(), &analog.lqg),
    };
    let design_model = Verdicts {
        pid: pick(
            &|w| w.pid.design_model_unstable_speeds_hz.clone(),
            &analog.pid,
        ),
        lq,
        lqg: pick(
            &|w| w.lqg.design_model_unstable_speeds_hz.clone(),
            &analog.lqg,
        ),
    };
    [verdict, design_model, analog]
}

/// The least damping ratio of each verdict's loop (the field's doc).
fn min_damping_ratios(d: &Design) -> Verdicts<f64> {
    let a = &d.analyses;
    let whole = a.whole_rotor.as_ref();
    let least = |p: Option<crate::closedloop::whole_rotor::LoopPole>, analog: &[SpeedPoint]| {
        p.map_or(min_damping(analog), |p| p.damping_ratio)
    };
    Verdicts {
        pid: least(whole.and_then(|w| w.pid.least_damped), &a.campbell_pid),
        lq: least(
            a.lq_as_built.as_ref().and_then(|v| v.least_damped),
            &a.campbell_lq,
        ),
        lqg: least(whole.and_then(|w| w.lqg.least_damped), &a.campbell_lqg),
    }
}

/// The LQ weights the search tried, with the worst reduction of each.
fn weight_search(d: &Design) -> Vec<WeightTried> {
    let search = d.synthesis.weight.search.iter();
    search
        .map(|&(w, r)| WeightTried {
            weight: w,
            worst_reduction_db: r,
        })
        .collect()
}
