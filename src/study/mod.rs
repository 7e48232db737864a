//! A study of one rotor file: rotor file → FE model → modes, Campbell diagram → EROM → control
//! design → run-up, each computed once, on demand, and kept. Front ends (the CLI's `report`
//! and its subcommands, the HTML report, a Python layer) ask the study for results and only
//! format them; every result derives `Serialize`.

mod paper;
pub mod rejection;
mod results;
mod runup;
pub mod stability;
mod summary;

pub use paper::{
    is_paper_rotor, paper_comparison, PaperRow, PAPER_B5_Z, PAPER_FIG4_PEAKS, PAPER_STATIONS,
};
pub use results::{
    real_shape, BranchCurve, CampbellCurves, CriticalMark, ModeShapes, ShapeLine, StationKind,
    StationMark,
};
pub use runup::{RunupOptions, RunupRun, RunupStudy};
pub use summary::{DesignSummary, Verdicts};

use crate::closedloop::{design_with, Design, DesignError, ThrustAxis};
use crate::erom::{Erom, EromError};
use crate::fe::FeModel;
use crate::input::{RotorFileError, RotorSpec};
use crate::modal::{Campbell, ModalError, ModalOptions, Modes, Whirl};
use crate::sim::SimError;
use std::cell::{OnceCell, RefCell};
use std::path::Path;
use std::rc::Rc;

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
}

/// A cache of results keyed by the parameters they were computed with.
type Cache<K, V> = RefCell<Vec<(K, Rc<V>)>>;

fn cached<K: PartialEq + Clone, V, E>(
    cache: &Cache<K, V>,
    key: &K,
    compute: impl FnOnce() -> Result<V, E>,
) -> Result<Rc<V>, E> {
    if let Some((_, v)) = cache.borrow().iter().find(|(k, _)| k == key) {
        return Ok(v.clone());
    }
    let v = Rc::new(compute()?);
    cache.borrow_mut().push((key.clone(), v.clone()));
    Ok(v)
}

/// The key of a modal computation: speeds (Hz, as bits), count, basis.
type ModalKey = (Vec<u64>, usize, Option<usize>);

fn modal_key(speeds_hz: &[f64], opts: &ModalOptions) -> ModalKey {
    (
        speeds_hz.iter().map(|v| v.to_bits()).collect(),
        opts.count,
        opts.basis,
    )
}

/// One rotor and the results computed on it so far.
pub struct Study {
    pub spec: RotorSpec,
    model: OnceCell<FeModel>,
    modes: Cache<ModalKey, Modes>,
    campbell: Cache<ModalKey, Campbell>,
    erom: OnceCell<Erom>,
    /// The last design and the speed grid it was made on (Hz).
    design: OnceCell<(Vec<f64>, Design)>,
}

impl Study {
    /// Reads and validates a rotor file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        Ok(Study::new(crate::input::load(path)?))
    }

    pub fn new(spec: RotorSpec) -> Study {
        Study {
            spec,
            model: OnceCell::new(),
            modes: RefCell::new(Vec::new()),
            campbell: RefCell::new(Vec::new()),
            erom: OnceCell::new(),
            design: OnceCell::new(),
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
    pub fn modes(&self, speed_hz: f64, opts: &ModalOptions) -> Result<Rc<Modes>, StudyError> {
        cached(&self.modes, &modal_key(&[speed_hz], opts), || {
            let mut m = Modes::compute(self.model(), speed_hz, opts)?;
            if speed_hz == 0.0 {
                label_pairs_at_rest(&mut m);
            }
            Ok(m)
        })
    }

    /// The Campbell diagram over `speeds_hz` (computed once per speeds and options);
    /// `progress` is called once per speed.
    pub fn campbell(
        &self,
        speeds_hz: &[f64],
        opts: &ModalOptions,
        progress: Option<&(dyn Fn() + Sync)>,
    ) -> Result<Rc<Campbell>, StudyError> {
        cached(&self.campbell, &modal_key(speeds_hz, opts), || {
            Ok(Campbell::compute(self.model(), speeds_hz, opts, progress)?)
        })
    }

    /// The mode shapes of [`Study::modes`] as real lines with the rotor's stations.
    pub fn mode_shapes(
        &self,
        speed_hz: f64,
        opts: &ModalOptions,
    ) -> Result<ModeShapes, StudyError> {
        Ok(ModeShapes::new(self.model(), &*self.modes(speed_hz, opts)?))
    }

    /// The thrust axis with its PD controller, if the file has a `[thrust]` table.
    pub fn thrust(&self) -> Option<ThrustAxis> {
        let t = self.spec.thrust.as_ref()?;
        Some(ThrustAxis::new(t, self.model().mass_properties().mass_kg))
    }

    /// The EROM identified from the FE model (once), refused if it does not reproduce the FE
    /// ([`Erom::identify_checked`]).
    pub fn erom(&self) -> Result<&Erom, StudyError> {
        if let Some(e) = self.erom.get() {
            return Ok(e);
        }
        let e = Erom::identify_checked(&self.spec, self.model())?;
        Ok(self.erom.get_or_init(|| e))
    }

    /// The control design over `speeds_hz` with the rotor file's options (once per study: a
    /// second call with other speeds recomputes nothing and returns the first design, whose
    /// speeds [`Study::design_speeds_hz`] reports).
    pub fn design(&self, speeds_hz: &[f64]) -> Result<&Design, StudyError> {
        if let Some((_, d)) = self.design.get() {
            return Ok(d);
        }
        let d = design_with(
            &self.spec,
            self.model(),
            self.erom()?,
            speeds_hz,
            &self.spec.controller.design,
        )?;
        Ok(&self.design.get_or_init(|| (speeds_hz.to_vec(), d)).1)
    }

    /// The speed grid of the design computed, if any (Hz).
    pub fn design_speeds_hz(&self) -> Option<&[f64]> {
        self.design.get().map(|(s, _)| s.as_slice())
    }

    /// The design's summary (the document `ambrotor design --json` prints).
    pub fn design_summary(&self, speeds_hz: &[f64]) -> Result<DesignSummary, StudyError> {
        Ok(DesignSummary::new(&self.spec.name, self.design(speeds_hz)?))
    }

    /// The run-up of the time simulation (see [`RunupStudy`]); `progress(done, total)` per
    /// controller sample.
    pub fn runup(
        &self,
        opts: &RunupOptions,
        progress: impl FnMut(usize, usize),
    ) -> Result<RunupStudy, StudyError> {
        Ok(RunupStudy::run(&self.spec, self.model(), opts, progress)?)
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
