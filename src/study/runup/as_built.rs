//! Where the stability verdicts of a study's simulation come from ([`AsBuilt`]): the design
//! the study already holds (its memo), when its whole-rotor verdicts cover a ramp's speeds on
//! the same sampled loop, else the whole rotor computed for the simulation's loop.

use crate::sim::verdict::AsBuilt;
use crate::sim::{RunOptions, Simulation};
use crate::study::{Study, StudyError};

impl Study {
    /// The verdicts of the runs of `sim` with `opt` (module doc): a constant-speed run is
    /// judged at its speed on the whole rotor itself (with the least stable pole).
    pub fn run_verdicts(
        &self,
        sim: &Simulation,
        opt: &RunOptions,
    ) -> Result<AsBuilt<'_>, StudyError> {
        let (a, b) = (opt.speed.start_hz, opt.speed.end_hz);
        let ramp = opt.speed.rate_hz_per_s != 0.0;
        let range = if ramp { [a.min(b), a.max(b)] } else { [a, a] };
        let whole = (self.design_speeds_hz())
            .filter(|_| ramp)
            .and_then(|s| self.computed_design(s))
            .and_then(|d| d.analyses.whole_rotor.as_ref());
        Ok(AsBuilt::choose(
            &self.spec,
            self.model(),
            sim,
            whole,
            range,
        )?)
    }
}
