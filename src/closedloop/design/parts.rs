//! The two halves of a [`super::Design`]: the controller [`Synthesis`] (what a DSP runs and what
//! was chosen to get it) and its [`DesignAnalyses`] (the verdicts and figures of the loops it
//! makes). The run-up, the export and the sweep need only the first.

use super::{
    Acceptance, Api617Crossings, Axis, AxisLoop, LqgRigidChange, MachineCriticals, PeakReduction,
    Response, SpeedPoint, WeightChoice, WholeRotor,
};
use crate::closedloop::lq::LqDesign;
use crate::closedloop::lqg::RecoveryChoice;
use crate::control::{LeadLag, SensorFilter};
use crate::input::DesignOptions;
use faer::Mat;

/// The controller synthesis of paper §5-6: the PID loops of eq. 27 tuned to the rigid-mode
/// targets, the LQ gain of eq. 30-33 with its weight, and the Kalman filter of eq. 35-36 with
/// its loop-transfer recovery, each with the targets it was chosen for.
#[derive(Clone, Debug)]
pub struct Synthesis {
    pub options: DesignOptions,
    /// The rotor file's radial law (`PID`, `transfer function`, `state-space`): what the
    /// controllers' labels name ([`crate::control::radial_law_name`]).
    pub law: &'static str,
    pub axes: Vec<Axis>,
    pub filter: SensorFilter,
    /// The lead-lags of eq. 27 per axis (empty unless every AMB has `kind = "leadlag"`).
    pub pids: Vec<LeadLag>,
    pub gains: Vec<f64>,
    pub gains_tuned: bool,
    /// The loop of each axis as built: controller of `[controller] kind` and signal chain.
    pub loops: Vec<AxisLoop>,
    /// The rigid-mode targets of the tuning (`[controller.pid] rigid_targets_hz`), Hz.
    pub rigid_targets_hz: [f64; 2],
    pub lq: LqDesign,
    pub weight: WeightChoice,
    /// The LQ problem `(A, B, Q, R)` at the design speed (for cross-checks, e.g. with scipy).
    pub lq_problem: [Mat<f64>; 4],
    pub kalman: Mat<f64>,
    pub kalman_residual: f64,
    /// The Kalman filter's noise model (loop-transfer recovery searched, `closedloop::lqg`).
    pub recovery: RecoveryChoice,
    /// The speeds the LQ and the Kalman filter are designed for: the elastic 1× crossings of
    /// the FE model's Campbell diagram (free-free for a rotor without `[[bearing]]` supports).
    pub critical_speeds_hz: Vec<f64>,
    /// [`DesignOptions::rigid_band`] times the lowest and highest closed-loop rigid modes at rest:
    /// the band of the recovery's rigid-mode target.
    pub rigid_band_hz: [f64; 2],
}

/// What the loops of a [`Synthesis`] do: margins, standards, critical speeds, Campbell
/// diagrams, responses and their reductions, sensitivity, and the whole-rotor verdicts.
#[derive(Clone, Debug)]
pub struct DesignAnalyses {
    /// Margins, ISO 14839-3, API 617 and the closed-loop critical speeds (`acceptance.rs`).
    pub acceptance: Acceptance,
    /// The critical speeds of the machine: per controller its closed-loop crossings with 1×,
    /// forward and backward, with whirl and damping (`whole_campbell.rs`).
    pub critical: MachineCriticals,
    /// The API 617 separation check at each of those crossings, per controller
    /// (`api617_crossings.rs`).
    pub api617_crossings: Api617Crossings,
    /// The closed-loop modes of PID alone at rest whose shape is rigid
    /// ([`super::Designer::rigid_shaped`]), the lowest two distinct, Hz.
    pub rigid_modes_hz: Vec<f64>,
    pub campbell_pid: Vec<SpeedPoint>,
    pub campbell_lq: Vec<SpeedPoint>,
    pub campbell_lqg: Vec<SpeedPoint>,
    pub responses: Vec<Response>,
    pub reductions: Vec<PeakReduction>,
    /// Change of the rigid-mode response with LQ, per critical speed: peak over the band of the
    /// rigid modes (`rigid_band_hz`), PID+LQ over PID, dB (negative: LQ lowers it).
    pub rigid_change_db: Vec<(f64, f64)>,
    /// The same with PID + LQG.
    pub lqg_rigid_change_db: Vec<LqgRigidChange>,
    /// Largest |S| per axis over rest and the speeds the LQ is designed for, PID and PID+LQ.
    pub sensitivity_pid: Vec<f64>,
    pub sensitivity_lq: Vec<f64>,
    /// |S| per axis at rest over `sensitivity_hz` (PID+LQ), for the plot.
    pub sensitivity_hz: Vec<f64>,
    pub sensitivity_curves: Vec<Vec<f64>>,
    /// What the user should know about the result (gains that saturate, inputs left unused).
    pub notes: Vec<String>,
    /// The verdicts of PID and PID + LQG on the whole flexible rotor (`whole_rotor.rs`); None
    /// when the design was analysed without the FE model ([`super::Designer::analyse`]).
    pub whole_rotor: Option<WholeRotor>,
    /// PID + LQ's verdict on its sampled loop as built (`lq_as_built.rs`); None for an analog
    /// loop (its verdict is then the design model's, `campbell_lq`).
    pub lq_as_built: Option<super::LqAsBuilt>,
}

impl DesignAnalyses {
    /// ISO 14839-3 zones of the PID+LQ sensitivity peaks.
    pub fn zones(&self) -> Vec<char> {
        self.sensitivity_lq
            .iter()
            .map(|&p| crate::standards::Zone::of_peak(p).letter())
            .collect()
    }
}
