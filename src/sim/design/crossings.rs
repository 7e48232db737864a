//! The critical speeds of the machine for a simulation that designed its own controllers
//! ([`ControlDesign::with_controllers`]): per controller run, the crossings with 1× of its
//! closed-loop Campbell diagram on the loop the simulation runs (its chain, its DSP rate and
//! rule), on the whole rotor the design finds them on, forward and backward
//! (`closedloop`'s [`Designer::criticals_on`]: a grid, each crossing refined on the loop itself).
//!
//! Only what a run can traverse is searched: the crossing grid of the design over the same top
//! speed ([`Designer::crossing_grid`], so that each crossing's bracket and refinement are the
//! design's and its speed equals the design's to the refinement's tolerance), cut to the
//! intervals that meet the run's speed range `[lo, hi]`; the crossings inside that range are
//! kept. PID alone runs the DSP's law ([`Designer::pid_as_run`]); PID + LQG the gain table of
//! this schedule (its LQ gain and one-step predictor at each schedule speed, read linearly
//! between them as the DSP reads them, [`Designer::lqg_from_table`]). PID + LQ feeds back the
//! design model's full state (ideal, no loop as built): its crossings are the design model's
//! closed-loop Campbell diagram's, which a simulation on its own does not compute.
//!
//! The rotor-only crossings are kept only for a rotor on `[[bearing]]` supports (a free-free
//! rotor's are no speeds of the machine).

use super::{ControlDesign, DESIGN_TOP_HZ};
use crate::closedloop::whole_campbell::MachineCritical;
use crate::closedloop::{DesignError, Designer, GainTable, MachineCriticals};
use crate::fe::FeModel;
use crate::input::RotorSpec;
use crate::sim::{ControllerKind, SpeedProfile};

impl ControlDesign {
    /// Sets [`ControlDesign::critical`] to the crossings of `kinds` a run at `speed` can
    /// traverse ([`ControlDesign::machine_criticals`] over a rising ramp's range; none for a
    /// constant speed or a coast-down).
    pub fn search_crossings(
        &mut self,
        spec: &RotorSpec,
        model: &FeModel,
        kinds: &[ControllerKind],
        speed: &SpeedProfile,
    ) -> Result<(), DesignError> {
        let range = match speed.rate_hz_per_s > 0.0 {
            true => [speed.start_hz, speed.end_hz],
            false => [0.0; 2],
        };
        self.critical = Some(self.machine_criticals(spec, model, kinds, range)?);
        Ok(())
    }

    /// The closed-loop crossings of the controllers `kinds` over the run's speeds `[lo, hi]`
    /// (Hz) on the loop of this design's chain (module doc); PID + LQ's list stays empty.
    pub fn machine_criticals(
        &self,
        spec: &RotorSpec,
        model: &FeModel,
        kinds: &[ControllerKind],
        [lo, hi]: [f64; 2],
    ) -> Result<MachineCriticals, DesignError> {
        let options = &spec.controller.design;
        let mut designer =
            Designer::with_gains(spec, &self.erom, options, self.gains.clone(), self.tuned)?;
        designer.chain = self.chain.clone();
        let top = DESIGN_TOP_HZ.max(hi);
        let grid = run_grid(&designer.crossing_grid(top), lo, hi);
        let mut out = MachineCriticals {
            rotor_only_hz: if spec.bearings.is_empty() {
                Vec::new()
            } else {
                self.critical_speeds_hz.clone()
            },
            ..MachineCriticals::default()
        };
        if grid.len() < 2 || !kinds.iter().any(|k| *k != ControllerKind::Lq) {
            return Ok(out);
        }
        let rotor = designer.crossing_rotor(model, top, &designer.chain)?;
        out.plane_modes = rotor.len();
        let inside = |v: Vec<MachineCritical>| -> Vec<MachineCritical> {
            (v.into_iter())
                .filter(|c| (lo..=hi).contains(&c.speed_hz))
                .collect()
        };
        if kinds.contains(&ControllerKind::Pid) {
            let pid = designer.pid_as_run()?;
            out.pid = inside(designer.criticals_on(&rotor, &grid, &|_| Ok(pid.clone()))?);
        }
        if kinds.contains(&ControllerKind::Lqg) && self.check(ControllerKind::Lqg).is_ok() {
            let table = self.gain_table();
            let lqg = |s: f64| designer.lqg_from_table(s, &table);
            out.lqg = inside(designer.criticals_on(&rotor, &grid, &lqg)?);
        }
        Ok(out)
    }

    /// The DSP's gain table of this schedule: its LQ gain and Kalman gain at each speed.
    pub fn gain_table(&self) -> GainTable {
        GainTable {
            speeds_hz: self.schedule.iter().map(|p| p.speed_hz).collect(),
            k: self.schedule.iter().map(|p| p.k.clone()).collect(),
            l: self.schedule.iter().map(|p| p.l.clone()).collect(),
        }
    }
}

/// The speeds of `grid` (ascending) that bound the intervals meeting `[lo, hi]`: from the last
/// at or below `lo` to the first at or above `hi`.
fn run_grid(grid: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    if hi <= lo {
        return Vec::new();
    }
    let first = grid.iter().rposition(|&s| s <= lo).unwrap_or(0);
    let last = grid.iter().position(|&s| s >= hi).unwrap_or(grid.len() - 1);
    grid[first..=last].to_vec()
}
