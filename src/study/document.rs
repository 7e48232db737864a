//! The document of a control design: what `ambrotor design --json` prints (and the report's
//! `design.json`), one serde type. It holds the design's [`DesignSummary`] (its keys at the top
//! level) and the acceptance stage's keys: per controller and axis the ISO 14839-3 figures of
//! PID + LQG (`sensitivity_peaks`, ...) and of PID alone (the same keys ending in `_pid`), the
//! API 617 rows, the closed-loop critical speeds of the machine, the static load, the Kalman
//! filter's recovery, the loop as built, one verdict per controller (`verdicts`) and the
//! equivalent bearings.

use super::{DesignSummary, EquivalentSets};
use crate::closedloop::api617_crossings::Api617Crossings;
use crate::closedloop::gravity::StaticLoad;
use crate::closedloop::loop_check::LoopCheck;
use crate::closedloop::lqg::{Estimator, LqgFigures, RecoveryTried};
use crate::closedloop::whole_rotor::{ControllerOnRotor, LoopPole, WholeRotor};
use crate::closedloop::{
    AxisVerdict, ControllerVerdict, Design, LqAsBuilt, LqgRigidChange, MachineCriticals, Remedy,
    UnbalancePeak,
};
use crate::control::LoopAsBuilt;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use std::collections::BTreeMap;

/// `ambrotor design --json` (module doc).
#[derive(Clone, Debug, Serialize)]
pub struct DesignDocument {
    #[serde(flatten)]
    pub summary: DesignSummary,
    /// PID + LQG's figures per axis (`sensitivity_peaks`, `sensitivity_peak_hz`, `iso_zone`,
    /// `gain_margin_db`, `phase_margin_deg`, `sensitivity_worst_speed_hz`).
    #[serde(flatten)]
    pub lqg_axes: AxisFigures,
    /// PID alone's, the same keys ending in `_pid`.
    #[serde(flatten)]
    pub pid_axes: AxisFigures,
    pub sampled_data_loop: bool,
    pub api617_unbalance_g_mm: Option<f64>,
    pub api617: Vec<UnbalancePeak>,
    pub api617_lqg: Vec<UnbalancePeak>,
    pub api617_lq: Vec<UnbalancePeak>,
    pub closed_loop_critical_speeds_hz: MachineCriticals,
    /// API 617 per controller at each of its closed-loop crossings.
    pub api617_at_critical_speeds: Api617Crossings,
    pub static_load: Vec<StaticLoad>,
    /// The operating point in words: an AMB whose static current is at or beyond its bias
    /// ([`crate::closedloop::gravity::words`]; the key is absent when none is).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub operating_point: Vec<String>,
    pub lqg_rigid_band_change_db: Vec<LqgRigidChange>,
    pub lqg_estimator: EstimatorChoice,
    pub loop_as_built: LoopAsBuilt,
    pub verdicts: ControllerVerdicts,
    /// PID alone's and PID + LQG's ISO 14839-3 zones stand on a loop stable as built.
    pub iso_zone_pid_loop_stable_as_built: bool,
    pub iso_zone_loop_stable_as_built: bool,
    pub equivalent_bearings: EquivalentSets,
}

/// One controller's acceptance figures per axis, keyed by axis name, every key ending in
/// `suffix` (an axis whose loop is nowhere finite is left out).
#[derive(Clone, Debug)]
pub struct AxisFigures {
    pub suffix: &'static str,
    pub axes: Vec<AxisVerdict>,
}

impl AxisFigures {
    fn new(v: &ControllerVerdict, suffix: &'static str) -> Self {
        Self {
            suffix,
            axes: v.axes.iter().flatten().cloned().collect(),
        }
    }

    fn by_axis<T>(&self, f: impl Fn(&AxisVerdict) -> T) -> BTreeMap<&str, T> {
        self.axes.iter().map(|a| (a.axis.as_str(), f(a))).collect()
    }
}

impl Serialize for AxisFigures {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = |name: &str| format!("{name}{}", self.suffix);
        let mut m = s.serialize_map(Some(6))?;
        m.serialize_entry(
            &k("sensitivity_peaks"),
            &self.by_axis(|a| a.stability.sensitivity_peak),
        )?;
        m.serialize_entry(
            &k("sensitivity_peak_hz"),
            &self.by_axis(|a| a.stability.sensitivity_peak_hz),
        )?;
        m.serialize_entry(
            &k("iso_zone"),
            &self.by_axis(|a| a.stability.zone.letter().to_string()),
        )?;
        m.serialize_entry(
            &k("gain_margin_db"),
            &self.by_axis(|a| a.stability.gain_margin_db),
        )?;
        m.serialize_entry(
            &k("phase_margin_deg"),
            &self.by_axis(|a| a.stability.phase_margin_deg),
        )?;
        m.serialize_entry(
            &k("sensitivity_worst_speed_hz"),
            &self.by_axis(|a| a.speed_hz),
        )?;
        m.end()
    }
}

/// The Kalman filter's recovery as the document states it: its search's loop check is the
/// design model's (`design_model_stable`), the verdict on the loop as built is
/// `verdicts.lqg`.
#[derive(Clone, Debug, Serialize)]
pub struct EstimatorChoice {
    pub estimator: Estimator,
    pub search: Vec<RecoveryTried>,
    pub figures: Vec<LqgFigures>,
    /// The search's stability check, on the design model ([`search_check`]).
    #[serde(serialize_with = "search_check")]
    pub loop_check: LoopCheck,
    pub met: bool,
    pub unmet: Option<String>,
}

/// What the recovery search's loop check was judged on.
const SEARCH_JUDGED_ON: &str = "the design model (the EROM): the Kalman filter search's check; \
    the verdict on the loop as built is verdicts.lqg";

/// The search's [`LoopCheck`] with its `stable` written `design_model_stable` and
/// `judged_on` beside it.
fn search_check<S: Serializer>(c: &LoopCheck, s: S) -> Result<S::Ok, S::Error> {
    let mut v = serde_json::to_value(c).map_err(serde::ser::Error::custom)?;
    if let Some(m) = v.as_object_mut() {
        if let Some(stable) = m.remove("stable") {
            m.insert("design_model_stable".into(), stable);
        }
        m.insert("judged_on".into(), SEARCH_JUDGED_ON.into());
    }
    v.serialize(s)
}

/// One verdict per controller: PID alone and PID + LQG on the whole rotor as built (the design
/// model without an FE model), PID + LQ (ideal: the design model's full state measured) on its
/// sampled loop as built, or on the analog design model when the loop is analog.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerVerdicts {
    pub pid: Judgement,
    pub lqg: Judgement,
    pub lq: Judgement,
}

/// One controller's stability verdict and what it was judged on.
#[derive(Clone, Debug, Serialize)]
pub struct Judgement {
    pub stable: bool,
    pub unstable_speeds_hz: Vec<f64>,
    pub judged_on: String,
    #[serde(flatten)]
    pub on_rotor: Option<OnRotor>,
}

/// A verdict on the loop as built: its least damped pole, the remedy of an unstable loop, the
/// verdict in words, the design model's (the EROM in the same loop; PID + LQ's loop is the
/// design model's, so the verdict itself) and the analog design model's (continuous loop).
#[derive(Clone, Debug, Serialize)]
pub struct OnRotor {
    pub least_damped: Option<LoopPole>,
    pub remedy: Option<Remedy>,
    pub verdict: String,
    pub design_model_stable: bool,
    pub analog_design_model_stable: bool,
}

impl Judgement {
    fn on_rotor(c: &ControllerOnRotor, w: &WholeRotor, analog: &[f64]) -> Self {
        Self {
            stable: c.stable,
            unstable_speeds_hz: c.unstable_speeds_hz.clone(),
            judged_on: format!(
                "the whole rotor ({} plane modes), the {} loop as built",
                w.plane_modes, w.loop_model
            ),
            on_rotor: Some(OnRotor {
                least_damped: c.least_damped,
                remedy: w
                    .remedies
                    .iter()
                    .find(|r| r.controller == c.controller)
                    .cloned(),
                verdict: w.verdict_line(c),
                design_model_stable: c.design_model_stable,
                analog_design_model_stable: analog.is_empty(),
            }),
        }
    }

    fn lq_as_built(v: &LqAsBuilt, law: &str) -> Self {
        Self {
            stable: v.stable,
            unstable_speeds_hz: v.unstable_speeds_hz.clone(),
            judged_on: format!(
                "the design model (the EROM, full state measured: ideal, not realisable) in the \
                 sampled loop as built at {:.0} Hz (chain, hold, the law by the file's rule): \
                 the loop the simulation runs",
                1.0 / v.sample_time_s
            ),
            on_rotor: Some(OnRotor {
                least_damped: v.least_damped,
                remedy: None,
                verdict: v.verdict_line(law),
                design_model_stable: v.stable,
                analog_design_model_stable: v.analog_design_model_stable,
            }),
        }
    }

    fn on_model(stable: bool, unstable_speeds_hz: &[f64], judged_on: &str) -> Self {
        Self {
            stable,
            unstable_speeds_hz: unstable_speeds_hz.to_vec(),
            judged_on: judged_on.into(),
            on_rotor: None,
        }
    }
}

impl DesignDocument {
    /// The document of `d` (a design of the rotor `rotor`) with its static load, equivalent
    /// bearings and loop as built.
    pub fn new(
        rotor: &str,
        d: &Design,
        static_load: Vec<StaticLoad>,
        (equivalent, lab): (&EquivalentSets, &LoopAsBuilt),
    ) -> Self {
        let summary = DesignSummary::new(rotor, d);
        let u = &summary.unstable_speeds_hz;
        let analog = &summary.analog_design_model_unstable_speeds_hz;
        let model = "the design model (no FE model given)";
        let (pid, lqg) = match &d.analyses.whole_rotor {
            Some(w) => (
                Judgement::on_rotor(&w.pid, w, &analog.pid),
                Judgement::on_rotor(&w.lqg, w, &analog.lqg),
            ),
            None => (
                Judgement::on_model(summary.stable_pid, &u.pid, model),
                Judgement::on_model(summary.stable_lqg, &u.lqg, model),
            ),
        };
        let lq = match &d.analyses.lq_as_built {
            Some(v) => Judgement::lq_as_built(v, d.synthesis.law),
            None => Judgement::on_model(
                summary.stable_lq,
                &u.lq,
                "the design model (the EROM, full state measured: ideal, not realisable)",
            ),
        };
        let a = &d.analyses.acceptance;
        let r = &d.synthesis.recovery;
        Self {
            lqg_axes: AxisFigures::new(&a.lqg, ""),
            pid_axes: AxisFigures::new(&a.pid, "_pid"),
            sampled_data_loop: a.sampled,
            api617_unbalance_g_mm: a.unbalance_g_mm,
            api617: a.api617.clone(),
            api617_lqg: a.api617_lqg.clone(),
            api617_lq: a.api617_lq.clone(),
            closed_loop_critical_speeds_hz: d.analyses.critical.clone(),
            api617_at_critical_speeds: d.analyses.api617_crossings.clone(),
            operating_point: crate::closedloop::gravity::words(&static_load),
            static_load,
            lqg_rigid_band_change_db: d.analyses.lqg_rigid_change_db.clone(),
            lqg_estimator: EstimatorChoice {
                estimator: r.estimator,
                search: r.search.clone(),
                figures: r.figures.clone(),
                loop_check: r.loop_check.clone(),
                met: r.met,
                unmet: r.unmet.clone(),
            },
            loop_as_built: lab.clone(),
            iso_zone_pid_loop_stable_as_built: pid.stable,
            iso_zone_loop_stable_as_built: lqg.stable,
            verdicts: ControllerVerdicts { pid, lqg, lq },
            equivalent_bearings: equivalent.clone(),
            summary,
        }
    }
}
