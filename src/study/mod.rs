//! A study of one rotor file: rotor file → FE model → modes, Campbell diagram → EROM → control
//! design → run-up, each computed once per set of inputs, on demand, and kept (a design over
//! other speeds is another entry). Front ends (the CLI's `report` and its subcommands, the HTML
//! report, the Python module) ask the study for results and only format them; every result
//! derives `Serialize`. A study is `Sync`: threads (and Python) share one and its results.

mod amb;
pub mod controller_export;
mod document;
mod equivalent;
mod fig4;
mod memo;
mod paper;
mod plant;
pub mod rejection;
mod rest_modes;
mod results;
mod runup;
pub mod simulate;
pub mod stability;
pub mod steady;
mod summary;
pub mod thrust;

pub use amb::{design_grid_covering, AmbCampbellStudy, ControllerBode};
pub use controller_export::{ControllerExport, ExportEntry, ExportedController};
pub use document::{
    AxisFigures, ControllerVerdicts, DesignDocument, EstimatorChoice, Judgement, OnRotor,
};
pub use equivalent::{EquivalentFit, EquivalentResponse, EquivalentSets};
pub use fig4::RestResponseReading;
pub use paper::{
    is_paper_rotor, paper_comparison, PaperRow, PAPER_B5_Z, PAPER_FIG4_PEAKS, PAPER_STATIONS,
};
pub use plant::{LinearModelError, PlantModel, ReceptanceResponse};
pub use rest_modes::{RestModes, REST_MODES_MAX_HZ};
pub use results::{
    real_shape, BranchCurve, CampbellCurves, CriticalMark, ModeShapes, ShapeLine, StationKind,
    StationMark,
};
pub use runup::{
    envelope, law_name, RunupFailure, RunupOptions, RunupRun, RunupSeparation, RunupStudy,
    RunupVerdict,
};
pub use simulate::{ControllerRun, SimulationRequest, SimulationStudy};
pub use summary::{DesignSummary, Verdicts};

use crate::closedloop::{
    design_of_synthesis, synthesis_on, Design, DesignError, Designer, Synthesis, SynthesisStage,
    ThrustAxis,
};
use crate::control::LoopAsBuilt;
use crate::erom::{Erom, EromError, LinearErom};
use crate::fe::FeModel;
use crate::input::{RotorFileError, RotorSpec};
use crate::modal::{Campbell, ModalError, ModalOptions, Modes, Whirl};
use crate::sim::design::DESIGN_TOP_HZ;
use crate::sim::{Controllers, SimError};
use memo::Memo;
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// Why a study step failed.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Input(#[from] RotorFileError),
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error(transparent)]
    Erom(#[from] EromError),
    #[error(transparent)]
    Design(#[from] DesignError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    LinearModel(#[from] LinearModelError),
    #[error(transparent)]
    StaticLoad(#[from] crate::closedloop::gravity::StaticLoadError),
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// A run with the unbalance rejection asked of a rotor file that has none.
    #[error("{rotor} has no [controller.unbalance_rejection]")]
    NoUnbalanceRejection { rotor: String },
}

/// The key of a modal computation: speeds (Hz, as bits), count, basis.
type ModalKey = (Vec<u64>, usize, Option<usize>);

fn modal_key(speeds_hz: &[f64], opts: &ModalOptions) -> ModalKey {
    (speeds_key(speeds_hz), opts.count, opts.basis)
}

/// A speed grid as a key: the bits of each speed (Hz).
fn speeds_key(speeds_hz: &[f64]) -> Vec<u64> {
    speeds_hz.iter().map(|v| v.to_bits()).collect()
}

/// How many times each stage of a study was computed (each distinct set of inputs once).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Computations {
    pub fe_model: usize,
    pub modes: usize,
    /// Open-loop Campbell diagrams, those of the critical speeds included.
    pub campbell: usize,
    pub erom: usize,
    /// Controller syntheses ([`Study::synthesis`]).
    pub synthesis: usize,
    /// Designs: a synthesis's analyses ([`Study::design`]).
    pub design: usize,
}

/// One rotor and the results computed on it so far.
pub struct Study {
    pub spec: RotorSpec,
    /// The loop every analysis of the study is made on ([`Study::loop_as_built`]).
    loop_as_built: LoopAsBuilt,
    model: OnceLock<FeModel>,
    modes: Memo<ModalKey, Arc<Modes>>,
    campbell: Memo<ModalKey, Arc<Campbell>>,
    erom: Memo<(), Erom>,
    /// The identified EROM's check against the FE frequencies, once it passed.
    erom_checked: Memo<(), ()>,
    /// The controller syntheses, keyed by the speed grid of their design (Hz, as bits).
    syntheses: Memo<Vec<u64>, SynthesisStage>,
    /// The designs, keyed by their speed grid (Hz, as bits).
    designs: Memo<Vec<u64>, (Vec<f64>, Design)>,
    /// The equivalent bearings of each design, keyed as the designs.
    equivalent: Memo<Vec<u64>, EquivalentSets>,
}

impl Study {
    /// Reads and validates a rotor file, its loop the loop as built ([`Study::as_built`]): the
    /// DSP at the file's `[controller.chain] sample_rate_hz`, else at
    /// [`crate::control::DEFAULT_SAMPLE_RATE_HZ`], the same loop for every analysis, the
    /// simulation and the export (and for the CLI and the Python module).
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        Study::load_as_built(path, false)
    }

    /// As [`Study::load`]; with `analog`, the analog loop (no sampling), asked for explicitly.
    pub fn load_as_built(path: &Path, analog: bool) -> Result<Study, StudyError> {
        Ok(Study::as_built(crate::control::load_rotor(path)?, analog))
    }

    /// The study of `spec` on the loop as built ([`LoopAsBuilt::apply`]): the default rate
    /// wherever the file gives none; with `analog`, no sampling anywhere.
    pub fn as_built(mut spec: RotorSpec, analog: bool) -> Study {
        let lab = LoopAsBuilt::apply(&mut spec, analog);
        Study::with_loop(spec, lab)
    }

    /// The study of `spec` with its chains as they stand: a chain without a sample rate is
    /// analysed as the analog loop (front ends use [`Study::as_built`]).
    pub fn new(spec: RotorSpec) -> Study {
        let analog = spec.controller.radial.chain.sample_rate_hz.is_none();
        let lab = LoopAsBuilt::apply(&mut spec.clone(), analog);
        Study::with_loop(spec, lab)
    }

    fn with_loop(spec: RotorSpec, loop_as_built: LoopAsBuilt) -> Study {
        Study {
            spec,
            loop_as_built,
            model: OnceLock::new(),
            modes: Memo::new(),
            campbell: Memo::new(),
            erom: Memo::new(),
            erom_checked: Memo::new(),
            syntheses: Memo::new(),
            designs: Memo::new(),
            equivalent: Memo::new(),
        }
    }

    /// The loop every analysis of this study is made on: its rate and where it comes from,
    /// its rule, delay, amplifier and sensor ([`LoopAsBuilt::line`]: the first line of every
    /// output).
    pub fn loop_as_built(&self) -> &LoopAsBuilt {
        &self.loop_as_built
    }

    /// How many times each stage was computed so far.
    pub fn computations(&self) -> Computations {
        Computations {
            fe_model: usize::from(self.model.get().is_some()),
            modes: self.modes.computed(),
            campbell: self.campbell.computed(),
            erom: self.erom.computed(),
            synthesis: self.syntheses.computed(),
            design: self.designs.computed(),
        }
    }

    /// The FE model (meshed once).
    pub fn model(&self) -> &FeModel {
        self.model.get_or_init(|| FeModel::new(&self.spec))
    }

    /// The warnings a user should see for this rotor: values outside the range of real
    /// machines ([`crate::input::plausibility_warnings`]) and a mesh too coarse for the
    /// frequencies asked of it ([`FeModel::accuracy_warnings`]).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = crate::input::plausibility_warnings(&self.spec);
        w.extend(self.model().accuracy_warnings());
        w
    }

    /// The modes at `speed_hz` (computed once per speed and options). At rest the two modes
    /// of a degenerate pair (equal frequency) have no whirl of their own: they are labelled
    /// backward then forward, as they split at the smallest spin, whatever the basis size.
    pub fn modes(&self, speed_hz: f64, opts: &ModalOptions) -> Result<Arc<Modes>, StudyError> {
        let m = self
            .modes
            .get_or_try_insert(modal_key(&[speed_hz], opts), || {
                let mut m = Modes::compute(self.model(), speed_hz, opts)?;
                if speed_hz == 0.0 {
                    label_pairs_at_rest(&mut m);
                }
                Ok::<_, StudyError>(Arc::new(m))
            })?;
        Ok(m.clone())
    }

    /// The Campbell diagram over `speeds_hz` (computed once per speeds and options;
    /// another grid or count is another entry); `progress` is called once per speed. The
    /// method of every open-loop Campbell diagram of a design and a run-up,
    /// [`Campbell::compute`] (the reduced rotor), so that the critical speeds of the Campbell
    /// section, the design and the run-up are one set.
    pub fn campbell(
        &self,
        speeds_hz: &[f64],
        opts: &ModalOptions,
        progress: Option<&(dyn Fn() + Sync)>,
    ) -> Result<Arc<Campbell>, StudyError> {
        let c = self
            .campbell
            .get_or_try_insert(modal_key(speeds_hz, opts), || {
                let c = Campbell::compute(self.model(), speeds_hz, opts, progress)?;
                Ok::<_, StudyError>(Arc::new(c))
            })?;
        Ok(c.clone())
    }

    /// The mode shapes of [`Study::modes`] as real lines with the rotor's stations.
    pub fn mode_shapes(
        &self,
        speed_hz: f64,
        opts: &ModalOptions,
    ) -> Result<ModeShapes, StudyError> {
        Ok(ModeShapes::new(self.model(), &*self.modes(speed_hz, opts)?))
    }

    /// The AMBs' static loads under the rotor's weight (a horizontal rotor; none for a vertical
    /// one): [`crate::closedloop::gravity::static_loads`].
    pub fn static_loads(&self) -> Result<Vec<crate::closedloop::gravity::StaticLoad>, StudyError> {
        let mass = self.model().mass_properties();
        Ok(crate::closedloop::gravity::static_loads(&self.spec, &mass)?)
    }

    /// The thrust axis with its PD controller, if the file has a `[thrust]` table.
    pub fn thrust(&self) -> Option<ThrustAxis> {
        let t = self.spec.thrust.as_ref()?;
        Some(ThrustAxis::new(t, self.model().mass_properties().mass_kg))
    }

    /// The thrust axis on the study's loop: the DSP of `[controller.chain]` (its rate as the
    /// study set it, its rule and the elements of its common table), or the analog PD when the
    /// loop is not sampled; a vertical rotor's weight on it ([`thrust::ThrustSetup`]).
    pub fn thrust_setup(&self) -> Option<thrust::ThrustSetup> {
        let t = self.spec.thrust.as_ref()?;
        let axis = self.thrust()?;
        let c = &self.spec.controller.radial.chain;
        let dsp = c.sample_rate_hz.map(|f| thrust::ThrustDsp {
            chain: crate::control::AxisChain::of_table(c),
            sample_rate_hz: f,
            discretisation: c.discretisation,
        });
        let vertical = self.spec.orientation == crate::input::Orientation::Vertical;
        let static_point = vertical.then(|| {
            crate::closedloop::thrust::weight::ThrustStaticPoint::new(
                &axis,
                t.air_gap,
                t.bias_current,
            )
        });
        Some(thrust::ThrustSetup {
            axis,
            dsp,
            static_point,
        })
    }

    /// The thrust axis's natural frequency, verdict, frequency and step responses under a
    /// force step of `step_n` N ([`thrust::ThrustResponse`]) on [`Study::thrust_setup`]; None
    /// without a `[thrust]` table.
    pub fn thrust_response(
        &self,
        step_n: f64,
    ) -> Option<Result<thrust::ThrustResponse, StudyError>> {
        let setup = self.thrust_setup()?;
        Some(thrust::ThrustResponse::new(&self.spec.name, &setup, step_n).map_err(Into::into))
    }

    /// The EROM identified from the FE model (once), refused if it does not reproduce the FE
    /// ([`Erom::check_frequencies`] with `[erom] max_frequency_error`): what a design builds on.
    pub fn erom(&self) -> Result<&Erom, StudyError> {
        let erom = self.identified_erom()?;
        let limit = self.spec.erom.max_frequency_error;
        self.erom_checked
            .get_or_try_insert((), || erom.check_frequencies(limit))?;
        Ok(erom)
    }

    /// The EROM identified from the FE model ([`Erom::identify`], once), checked or not: what
    /// `ambrotor erom` shows before it refuses one that does not reproduce the FE.
    pub fn identified_erom(&self) -> Result<&Erom, StudyError> {
        self.erom
            .get_or_try_insert((), || Erom::identify(&self.spec, self.model()))
            .map_err(Into::into)
    }

    /// The summary of [`Study::identified_erom`]: Table 1, residuals, FE and EROM frequencies.
    pub fn erom_summary(&self) -> Result<crate::erom::EromSummary, StudyError> {
        Ok(self.identified_erom()?.summary()?)
    }

    /// The open-loop Campbell diagram whose elastic 1× crossings are the critical speeds of a
    /// design over `speeds_hz` ([`Designer::critical_speed_grid`], the default modal options):
    /// one entry of [`Study::campbell`], shared by every user of those critical speeds.
    pub fn critical_speed_campbell(&self, speeds_hz: &[f64]) -> Result<Arc<Campbell>, StudyError> {
        let grid = Designer::critical_speed_grid(&self.spec.controller.design, speeds_hz);
        self.campbell(&grid, &ModalOptions::default(), None)
    }

    /// The open-loop Campbell diagram the controllers designed for a simulation take their
    /// critical speeds from ([`crate::sim::ControlDesign::rotor_campbell`]'s: the design's over
    /// [`DESIGN_TOP_HZ`]), the entry of [`Study::critical_speed_campbell`] a design over the
    /// default speeds shares.
    pub fn rotor_campbell(&self) -> Result<Arc<Campbell>, StudyError> {
        self.critical_speed_campbell(&[0.0, DESIGN_TOP_HZ])
    }

    /// The controller synthesis of the design over `speeds_hz` with the rotor file's options
    /// ([`synthesis_on`]: PID tuning, LQ weight, Kalman filter), computed once per speed grid;
    /// its LQ targets from [`Study::critical_speed_campbell`].
    pub fn synthesis_stage(&self, speeds_hz: &[f64]) -> Result<&SynthesisStage, StudyError> {
        self.syntheses.get_or_try_insert(speeds_key(speeds_hz), || {
            let campbell = self.critical_speed_campbell(speeds_hz)?;
            Ok::<_, StudyError>(synthesis_on(
                &self.spec,
                self.model(),
                self.erom()?,
                &campbell,
                speeds_hz,
                &self.spec.controller.design,
            )?)
        })
    }

    /// The controllers of the design over `speeds_hz` ([`Study::synthesis_stage`]).
    pub fn synthesis(&self, speeds_hz: &[f64]) -> Result<&Synthesis, StudyError> {
        Ok(&self.synthesis_stage(speeds_hz)?.synthesis)
    }

    /// The synthesis of the design over `speeds_hz` if it was computed (and succeeded).
    pub fn computed_synthesis(&self, speeds_hz: &[f64]) -> Option<&Synthesis> {
        let stage = self.syntheses.get(&speeds_key(speeds_hz));
        stage.map(|s| &s.synthesis)
    }

    /// The control design over `speeds_hz`: the analyses of [`Study::synthesis_stage`]
    /// ([`design_of_synthesis`]), computed once per speed grid (another grid is another
    /// design).
    pub fn design(&self, speeds_hz: &[f64]) -> Result<&Design, StudyError> {
        let entry = self.designs.get_or_try_insert(speeds_key(speeds_hz), || {
            let stage = self.synthesis_stage(speeds_hz)?;
            let (spec, model) = (&self.spec, self.model());
            let d = design_of_synthesis(spec, model, self.erom()?, stage, speeds_hz)?;
            Ok::<_, StudyError>((speeds_hz.to_vec(), d))
        })?;
        Ok(&entry.1)
    }

    /// The rotor on the equivalent bearings of the design over `speeds_hz` (both fits, with
    /// their responses), computed once per design.
    pub fn equivalent_bearings(&self, speeds_hz: &[f64]) -> Result<&EquivalentSets, StudyError> {
        self.equivalent
            .get_or_try_insert(speeds_key(speeds_hz), || {
                let d = self.design(speeds_hz)?;
                let lin = LinearErom::new(self.erom()?);
                Ok::<_, StudyError>(EquivalentSets::of_design(&self.spec, d, &lin))
            })
    }

    /// The numbers the rest response's caption states ([`RestResponseReading`]) for the design
    /// over `speeds_hz`; None when it has no two rigid modes or no fitted bearings.
    pub fn rest_response_reading(
        &self,
        speeds_hz: &[f64],
    ) -> Result<Option<RestResponseReading>, StudyError> {
        let eq = self.equivalent_bearings(speeds_hz)?;
        let d = self.design(speeds_hz)?;
        Ok(RestResponseReading::new(d, self.erom()?, eq)?)
    }

    /// The design over `speeds_hz` if it was computed (and succeeded), without computing it.
    pub fn computed_design(&self, speeds_hz: &[f64]) -> Option<&Design> {
        self.designs.get(&speeds_key(speeds_hz)).map(|(_, d)| d)
    }

    /// The speed grid of the first design computed, if any (Hz).
    pub fn design_speeds_hz(&self) -> Option<&[f64]> {
        self.designs.first().map(|(_, (s, _))| s.as_slice())
    }

    /// The design's summary (the document `ambrotor design --json` prints).
    pub fn design_summary(&self, speeds_hz: &[f64]) -> Result<DesignSummary, StudyError> {
        Ok(DesignSummary::new(&self.spec.name, self.design(speeds_hz)?))
    }

    /// The document `ambrotor design --json` prints for the design over `speeds_hz`: the
    /// summary with the acceptance figures, static loads, equivalent bearings and the loop as
    /// built ([`DesignDocument`]).
    pub fn design_document(&self, speeds_hz: &[f64]) -> Result<DesignDocument, StudyError> {
        let d = self.design(speeds_hz)?;
        let loads = self.static_loads()?;
        let eq = self.equivalent_bearings(speeds_hz)?;
        let lab = &self.loop_as_built;
        Ok(DesignDocument::new(&self.spec.name, d, loads, (eq, lab)))
    }

    /// The run-up of the time simulation (see [`RunupStudy`]), its controllers designed for
    /// the run on [`Study::rotor_campbell`]; `progress(done, total)` per controller sample.
    pub fn runup(
        &self,
        opts: &RunupOptions,
        progress: impl FnMut(usize, usize),
    ) -> Result<RunupStudy, StudyError> {
        let campbell = self.rotor_campbell()?;
        let c = Controllers::Designed(&campbell);
        Ok(RunupStudy::run_of(
            &self.spec,
            self.model(),
            c,
            opts,
            progress,
        )?)
    }

    /// The run-up of the time simulation under the controllers of the design over `speeds_hz`
    /// ([`Study::design`], computed if it was not; [`RunupStudy::run_of`]): the run designs
    /// nothing of its own.
    pub fn runup_of_design(
        &self,
        speeds_hz: &[f64],
        opts: &RunupOptions,
        progress: impl FnMut(usize, usize),
    ) -> Result<RunupStudy, StudyError> {
        let c = Controllers::OfDesign(self.erom()?, self.design(speeds_hz)?);
        Ok(RunupStudy::run_of(
            &self.spec,
            self.model(),
            c,
            opts,
            progress,
        )?)
    }

    /// The run-up with and without the rotor file's unbalance rejection under the controller
    /// `kind` designed for the run on [`Study::rotor_campbell`]
    /// ([`rejection::RejectionStudy::run_of`]).
    pub fn rejection(
        &self,
        kind: crate::sim::ControllerKind,
        rate_factor: f64,
        progress: impl FnMut(usize, usize),
    ) -> Result<rejection::RejectionStudy, StudyError> {
        let campbell = self.rotor_campbell()?;
        self.rejection_under(
            Controllers::Designed(&campbell),
            kind,
            rate_factor,
            progress,
        )
    }

    /// The run-up with and without the rotor file's unbalance rejection under the controller
    /// `kind` of the design over `speeds_hz` ([`rejection::RejectionStudy::run_of`]).
    pub fn rejection_of_design(
        &self,
        speeds_hz: &[f64],
        kind: crate::sim::ControllerKind,
        rate_factor: f64,
        progress: impl FnMut(usize, usize),
    ) -> Result<rejection::RejectionStudy, StudyError> {
        let d = Controllers::OfDesign(self.erom()?, self.design(speeds_hz)?);
        self.rejection_under(d, kind, rate_factor, progress)
    }

    fn rejection_under(
        &self,
        controllers: Controllers<'_>,
        kind: crate::sim::ControllerKind,
        rate_factor: f64,
        progress: impl FnMut(usize, usize),
    ) -> Result<rejection::RejectionStudy, StudyError> {
        let (spec, model) = (&self.spec, self.model());
        Ok(rejection::RejectionStudy::run_of(
            spec,
            model,
            controllers,
            kind,
            rate_factor,
            progress,
        )?)
    }
}

/// Labels each degenerate pair at rest backward, forward (in that order).
fn label_pairs_at_rest(m: &mut Modes) {
    let mut i = 0;
    while i + 1 < m.modes.len() {
        let (a, b) = (m.modes[i].frequency_hz, m.modes[i + 1].frequency_hz);
        if (a - b).abs() <= 1e-6 * a.abs().max(1e-9) {
            m.modes[i].whirl = Whirl::Backward;
            m.modes[i + 1].whirl = Whirl::Forward;
            i += 2;
        } else {
            i += 1;
        }
    }
}
