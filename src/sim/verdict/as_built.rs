//! The stability verdict of a run: the loop as built around the whole flexible rotor, the loop
//! the design judges (`closedloop`'s `whole_rotor.rs`), while the trajectory is the design
//! model's (the EROM under the nonlinear AMBs).
//!
//! PID alone and PID + LQG are judged on the converged whole rotor with the chain, sampled as
//! the DSP runs them: at a speed `Ω` the loop's poles `z` ([`Designer::poles_with`] on the
//! [`Designer::converged_rotor`], the controller the DSP's law, [`Designer::pid_as_run`], or
//! the PID + LQG difference equations of the run's gain table, [`Designer::lqg_from_table`]);
//! the loop is stable there when no pole grows beyond its round-off bound
//! ([`crate::closedloop::whole_rotor::grows`]), its spectral radius `max |z|`. When the
//! design's own verdicts cover the run's speeds on the same sampled loop (its `whole_rotor`
//! table on its speed grid) they are taken as they are, at the speeds of that grid (at another
//! speed, the nearest one's, as the design's API 617 table reads them). PID + LQ feeds back the
//! design model's full state, which the rotor does not have: it stays on the design model's
//! sampled loop ([`super::super::stability`]), and so does every controller of a simulation
//! made without the FE model ([`AsBuilt::design_model`]).

use super::super::stability::{least_stable_pole, spectral_radius, transition};
use super::super::{ControllerKind, SimError, Simulation};
use crate::closedloop::modal_plant::ModalRotor;
use crate::closedloop::whole_rotor::{grows, LoopPole, WholeRotor};
use crate::closedloop::{Designer, GainTable};
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::statespace::StateSpace;
use serde::Serialize;

/// The loop a verdict is judged on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JudgedOn {
    /// The loop as built around the whole flexible rotor (the design's verdict).
    WholeRotor,
    /// The design model's sampled loop (PID + LQ, or a simulation without the FE model).
    DesignModel,
}

impl JudgedOn {
    /// The loop in words.
    pub fn words(self) -> &'static str {
        match self {
            JudgedOn::WholeRotor => "the loop as built on the whole flexible rotor",
            JudgedOn::DesignModel => "the design model's sampled loop",
        }
    }
}

/// The loop's verdict at one speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpeedVerdict {
    pub speed_hz: f64,
    /// `max |z|` of the sampled loop.
    pub spectral_radius: f64,
    pub stable: bool,
    /// The least stable pole's frequency (Hz) and equivalent damping ratio, when computed
    /// (none for a verdict read from the design's table).
    pub pole: Option<(f64, f64)>,
    pub judged_on: JudgedOn,
}

/// The whole rotor a simulation's loop is closed around, with the DSP's laws.
pub struct Computed<'a> {
    designer: Designer<'a>,
    rotor: ModalRotor,
    table: GainTable,
    pid: StateSpace,
}

enum Judge<'a> {
    DesignModel,
    Design(&'a WholeRotor),
    Rotor(Box<Computed<'a>>),
}

/// Where a run's stability verdicts come from (module doc).
pub struct AsBuilt<'a>(Judge<'a>);

impl<'a> AsBuilt<'a> {
    /// Every controller on the design model's sampled loop (no FE model at hand).
    pub fn design_model() -> Self {
        AsBuilt(Judge::DesignModel)
    }

    /// The design's whole-rotor verdicts `w`, when they cover `[lo, hi]` (Hz) on the sampled
    /// loop of `sim` (the same sample time).
    pub fn of_design(w: &'a WholeRotor, sim: &Simulation, [lo, hi]: [f64; 2]) -> Option<Self> {
        let t = sim.design.chain.sample_time_s();
        let first = w.speeds_hz.iter().copied().reduce(f64::min)?;
        let last = w.speeds_hz.iter().copied().reduce(f64::max)?;
        let same = match (t, w.sample_time_s) {
            (Some(a), Some(b)) => (a - b).abs() <= 1e-12 * a,
            _ => false,
        };
        (same && first <= lo && last >= hi).then_some(AsBuilt(Judge::Design(w)))
    }

    /// The converged whole rotor of `model` (up to `top_hz` and the design's top speed) with
    /// the laws of `sim` as the DSP runs them.
    pub fn computed(
        spec: &'a RotorSpec,
        model: &FeModel,
        sim: &Simulation,
        top_hz: f64,
    ) -> Result<Self, SimError> {
        let d = &sim.design;
        let options = &spec.controller.design;
        let mut designer = Designer::with_gains(spec, &d.erom, options, d.gains.clone(), d.tuned)?;
        designer.chain = d.chain.clone();
        let table = d.gain_table();
        let top = super::super::design::DESIGN_TOP_HZ.max(top_hz);
        let (rotor, _, _) = designer.converged_rotor(model, top, &table)?;
        let pid = designer.pid_as_run()?;
        Ok(AsBuilt(Judge::Rotor(Box::new(Computed {
            designer,
            rotor,
            table,
            pid,
        }))))
    }

    /// The design's verdicts when they cover `[lo, hi]` ([`AsBuilt::of_design`]), else the
    /// whole rotor computed for `sim` ([`AsBuilt::computed`]).
    pub fn choose(
        spec: &'a RotorSpec,
        model: &FeModel,
        sim: &Simulation,
        design: Option<&'a WholeRotor>,
        [lo, hi]: [f64; 2],
    ) -> Result<Self, SimError> {
        match design.and_then(|w| Self::of_design(w, sim, [lo, hi])) {
            Some(j) => Ok(j),
            None => Self::computed(spec, model, sim, hi),
        }
    }

    /// The verdict of `kind`'s loop at `speed_hz` (on the design's grid: the nearest speed's).
    pub fn at(
        &self,
        sim: &Simulation,
        kind: ControllerKind,
        speed_hz: f64,
    ) -> Result<SpeedVerdict, SimError> {
        self.judged(sim, kind, speed_hz, false)
    }

    /// [`AsBuilt::at`] with the least stable pole (none from the design's table, which keeps
    /// only each speed's spectral radius).
    pub fn with_pole(
        &self,
        sim: &Simulation,
        kind: ControllerKind,
        speed_hz: f64,
    ) -> Result<SpeedVerdict, SimError> {
        self.judged(sim, kind, speed_hz, true)
    }

    fn judged(
        &self,
        sim: &Simulation,
        kind: ControllerKind,
        speed_hz: f64,
        pole: bool,
    ) -> Result<SpeedVerdict, SimError> {
        match (&self.0, kind) {
            (_, ControllerKind::Lq) | (Judge::DesignModel, _) => {
                design_model(sim, kind, speed_hz, pole)
            }
            (Judge::Design(w), _) => {
                let k = (0..w.speeds_hz.len())
                    .min_by(|&a, &b| {
                        let d = |i: usize| (w.speeds_hz[i] - speed_hz).abs();
                        d(a).total_cmp(&d(b))
                    })
                    .ok_or(SimError::Station(speed_hz))?;
                Ok(from_table(w, kind, k))
            }
            (Judge::Rotor(c), _) => c.at(kind, speed_hz),
        }
    }

    /// The verdicts of `kind` over the speeds of `grid` (ascending): on the design's grid, its
    /// speeds between the first and the last of `grid`; otherwise at each speed of `grid`.
    pub fn over(
        &self,
        sim: &Simulation,
        kind: ControllerKind,
        grid: &[f64],
    ) -> Result<Vec<SpeedVerdict>, SimError> {
        let lo = grid.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = grid.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match (&self.0, kind) {
            (Judge::Design(w), ControllerKind::Pid | ControllerKind::Lqg) => {
                Ok((0..w.speeds_hz.len())
                    .filter(|&k| (lo..=hi).contains(&w.speeds_hz[k]))
                    .map(|k| from_table(w, kind, k))
                    .collect())
            }
            _ => grid.iter().map(|&s| self.at(sim, kind, s)).collect(),
        }
    }
}

impl Computed<'_> {
    fn at(&self, kind: ControllerKind, speed_hz: f64) -> Result<SpeedVerdict, SimError> {
        let lqg;
        let ctrl = match kind {
            ControllerKind::Lqg => {
                lqg = self.designer.lqg_from_table(speed_hz, &self.table)?;
                &lqg
            }
            _ => &self.pid,
        };
        let poles = self
            .designer
            .poles_with(Some(&self.rotor), speed_hz, ctrl)?;
        let radius = |p: &LoopPole| p.radius.unwrap_or(p.growth_per_s);
        let worst = poles.iter().max_by(|a, b| radius(a).total_cmp(&radius(b)));
        Ok(SpeedVerdict {
            speed_hz,
            spectral_radius: worst.map_or(f64::NAN, radius),
            stable: !poles.is_empty() && !poles.iter().any(grows),
            pole: worst.map(|p| (p.frequency_hz, p.damping_ratio)),
            judged_on: JudgedOn::WholeRotor,
        })
    }
}

/// The design's verdict of `kind` at its `k`-th speed.
fn from_table(w: &WholeRotor, kind: ControllerKind, k: usize) -> SpeedVerdict {
    let c = if kind == ControllerKind::Lqg {
        &w.lqg
    } else {
        &w.pid
    };
    let speed_hz = w.speeds_hz[k];
    SpeedVerdict {
        speed_hz,
        spectral_radius: c.worst.get(k).copied().unwrap_or(f64::NAN),
        stable: !c.unstable_speeds_hz.contains(&speed_hz),
        pole: None,
        judged_on: JudgedOn::WholeRotor,
    }
}

/// The verdict of `kind` at `speed_hz` on the design model's sampled loop (`ρ < 1`), with its
/// least stable pole when `pole` ([`least_stable_pole`]).
fn design_model(
    sim: &Simulation,
    kind: ControllerKind,
    speed_hz: f64,
    pole: bool,
) -> Result<SpeedVerdict, SimError> {
    let ctrl = sim.controller(kind)?;
    let (rho, pole) = if pole {
        let (rho, f, zeta) = least_stable_pole(&sim.design, &ctrl, speed_hz)?;
        (rho, Some((f, zeta)))
    } else {
        (
            spectral_radius(&transition(&sim.design, &ctrl, speed_hz)?)?,
            None,
        )
    };
    Ok(SpeedVerdict {
        speed_hz,
        spectral_radius: rho,
        stable: rho < 1.0,
        pole,
        judged_on: JudgedOn::DesignModel,
    })
}
