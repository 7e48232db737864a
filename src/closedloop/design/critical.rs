//! The critical speeds the design works at: the crossings with 1× of PID alone's loop as built
//! on the whole rotor (`whole_campbell.rs`), the elastic ones the LQ and Kalman filter targets,
//! with the design model and PID alone's responses there; the design's entry points that find
//! them; the rotor-only crossings for a rotor on `[[bearing]]` supports.

use super::whole_campbell::MachineCritical;
use super::{Augmented, Design, DesignError, DesignOptions, Designer};
use crate::erom::Erom;
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::modal::{Campbell, ModalOptions};

/// The design of a rotor file on its own (no study), with explicit options: the synthesis and
/// its analyses ([`super::design_of_synthesis`]) on the rotor-only Campbell diagram computed
/// here ([`Designer::critical_speed_campbell`]; a study computes it once in its memo and hands
/// it to [`super::synthesis_on`]), asked for after the tuning (so that a rotor that cannot be
/// tuned is refused for that before its Campbell diagram is computed). The critical speeds of
/// the machine are the closed-loop crossings of the whole rotor per controller
/// ([`DesignAnalyses::critical`](super::DesignAnalyses::critical)).
pub(super) fn design_alone(
    spec: &RotorSpec,
    model: &FeModel,
    erom: &Erom,
    speeds_hz: &[f64],
    options: &DesignOptions,
) -> Result<Design, DesignError> {
    let targets = || {
        let campbell = Designer::critical_speed_campbell(model, options, speeds_hz)?;
        Ok(Designer::elastic_critical_speeds(&campbell))
    };
    let stage = super::staged::synthesis_with(spec, model, erom, speeds_hz, options, targets)?;
    super::design_of_synthesis(spec, model, erom, &stage, speeds_hz)
}

/// The rotor-only crossings to list: `crossings` for a rotor on `[[bearing]]` supports, none
/// for a free-free one (its crossings are no speeds of the machine).
pub(super) fn rotor_only(spec: &RotorSpec, crossings: &[f64]) -> Vec<f64> {
    if spec.bearings.is_empty() {
        Vec::new()
    } else {
        crossings.to_vec()
    }
}

/// Refuses an operating range beyond the analysed speeds (the verdicts would not cover it).
pub(super) fn check_operating_range(
    spec: &RotorSpec,
    speeds_hz: &[f64],
) -> Result<(), DesignError> {
    let top_hz = speeds_hz.iter().copied().fold(0.0, f64::max);
    match &spec.operating {
        Some(r) if r.max_speed_hz > top_hz => Err(DesignError::OperatingBeyondAnalysis {
            at: spec.locations.prefix("operating.max_speed_hz"),
            max_speed_hz: r.max_speed_hz,
            top_hz,
            rpm_as_hz: r.max_speed_hz / 60.0,
        }),
        _ => Ok(()),
    }
}

/// The critical speeds and what the weight search and the analysis need at each.
pub struct CriticalSpeeds {
    pub speeds_hz: Vec<f64>,
    pub(super) augmented: Vec<Augmented>,
    /// Elastic mode frequencies of the free-free EROM at each critical speed within the
    /// response grid (`[controller.design] response_grid_hz`): the peaks the LQ and PID + LQG
    /// targets are judged on, Hz.
    pub(super) modes_hz: Vec<Vec<f64>>,
    /// PID responses at each critical speed.
    pub(super) pid: Vec<Vec<f64>>,
    pub(super) hz: Vec<f64>,
    /// PID alone's crossings on the whole rotor the speeds were chosen from (empty when the
    /// speeds were given, [`Designer::critical_speeds_at`]).
    pub machine: Vec<MachineCritical>,
    /// The whole rotor of those crossings and the speeds they were searched on.
    pub(super) rotor: Option<crate::closedloop::modal_plant::ModalRotor>,
    pub(super) grid_hz: Vec<f64>,
}

/// The closed-loop crossings are searched on at least this many speed intervals
/// ([`Designer::crossing_grid`]).
pub const CROSSING_INTERVALS: usize = 20;

impl Designer<'_> {
    /// The critical speeds the synthesis works at: the LQ targets `targets` (Hz) with what the
    /// weight search and the filter's recovery need there, PID alone's crossings with 1× on the
    /// whole rotor `model` up to `top_hz` ([`Designer::crossing_grid`]) and that whole rotor,
    /// on which the recovery judges each candidate filter (`recovery_whole.rs`).
    pub fn synthesis_critical_speeds(
        &self,
        model: &FeModel,
        targets: Vec<f64>,
        top_hz: f64,
    ) -> Result<CriticalSpeeds, DesignError> {
        let mut crit = self.critical_speeds_at(targets)?;
        crit.grid_hz = self.crossing_grid(top_hz);
        let (machine, rotor) = self.pid_criticals(model, &crit.grid_hz)?;
        crit.machine = machine;
        crit.rotor = Some(rotor);
        Ok(crit)
    }
}

impl Designer<'_> {
    /// The speeds of the open-loop Campbell diagram whose 1× crossings are the design's critical
    /// speeds: 0 to the top of `speeds_hz` in steps of about `critical_speed_step_hz`.
    pub fn critical_speed_grid(options: &DesignOptions, speeds_hz: &[f64]) -> Vec<f64> {
        let speed_max = speeds_hz.iter().copied().fold(0.0, f64::max);
        campbell_grid(speed_max, options.critical_speed_step_hz)
    }

    /// The open-loop Campbell diagram on [`Designer::critical_speed_grid`] of `speeds_hz` (the
    /// default modal options) whose elastic 1× crossings are the LQ targets of a design over
    /// `speeds_hz`: what a design or a simulation on its own computes (a study keeps one per grid
    /// in its memo, `Study::critical_speed_campbell`, and hands it to every caller).
    pub fn critical_speed_campbell(
        model: &FeModel,
        options: &DesignOptions,
        speeds_hz: &[f64],
    ) -> Result<Campbell, DesignError> {
        let grid = Self::critical_speed_grid(options, speeds_hz);
        Ok(Campbell::compute(
            model,
            &grid,
            &ModalOptions::default(),
            None,
        )?)
    }

    /// The LQ targets of an open-loop Campbell diagram on [`Designer::critical_speed_grid`]
    /// (its elastic 1× crossings) with the PID responses there.
    pub fn critical_speeds_of(&self, campbell: &Campbell) -> Result<CriticalSpeeds, DesignError> {
        self.critical_speeds_at(Self::elastic_critical_speeds(campbell))
    }

    /// The speeds the closed-loop crossings are searched on: 0 to `top_hz` in steps of
    /// `critical_speed_step_hz`, at least `top_hz` / [`CROSSING_INTERVALS`] (each crossing is
    /// then refined between its grid speeds).
    pub fn crossing_grid(&self, top_hz: f64) -> Vec<f64> {
        let step = self
            .options
            .critical_speed_step_hz
            .max(top_hz / CROSSING_INTERVALS as f64);
        campbell_grid(top_hz, step)
    }

    /// The 1× crossings of the elastic branches of an open-loop Campbell diagram, Hz.
    pub fn elastic_critical_speeds(campbell: &Campbell) -> Vec<f64> {
        campbell
            .critical_speeds
            .iter()
            .filter(|c| !c.rigid)
            .map(|c| c.speed_hz)
            .collect()
    }

    /// What the weight search and the analysis need at the critical speeds `speeds` (Hz): the
    /// design model, the free-free EROM's elastic modes and PID alone's response at each.
    pub fn critical_speeds_at(&self, speeds: Vec<f64>) -> Result<CriticalSpeeds, DesignError> {
        let hz = self.response_grid();
        let augmented: Vec<Augmented> = speeds
            .iter()
            .map(|&s| self.augmented(s))
            .collect::<Result<_, _>>()?;
        // A mode above the response grid is in the design model (the LQ gain and the filter
        // know it) but no target: its peak is not on the grid (the band's part on the grid
        // holds only the response's skirt at the grid's top).
        let top_hz = hz.last().copied().unwrap_or(0.0);
        let modes_hz = speeds
            .iter()
            .map(|&s| {
                let modes = self.elastic_modes(s)?;
                Ok(modes
                    .into_iter()
                    .filter(|&f| self.band(f).1 <= top_hz)
                    .collect())
            })
            .collect::<Result<_, DesignError>>()?;
        let pid = self.pid_responses(&speeds, &augmented, &hz)?;
        Ok(CriticalSpeeds {
            speeds_hz: speeds,
            augmented,
            modes_hz,
            pid,
            hz,
            machine: Vec::new(),
            rotor: None,
            grid_hz: Vec::new(),
        })
    }
}

/// Speeds for the open-loop Campbell that gives the critical speeds: 0 to max in steps of about
/// `step_hz` (a linear grid).
fn campbell_grid(max_hz: f64, step_hz: f64) -> Vec<f64> {
    let n = ((max_hz / step_hz).ceil() as usize).max(2);
    (0..=n).map(|i| max_hz * i as f64 / n as f64).collect()
}
