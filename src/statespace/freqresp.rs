//! Frequency response `G(jω) = C (jωI − A)⁻¹ B + D` (continuous) or `G(e^{jωT})` (discrete),
//! through one Hessenberg reduction and an O(n²) solve per frequency, or on long grids through
//! the modal form (`modal_form`, O(n p m) per frequency), parallel over frequencies.

use faer::{c64, Mat};
use rayon::prelude::*;
use std::sync::OnceLock;

use super::error::StateSpaceError;
use super::hessenberg::HessenbergForm;
use super::modal_form::ModalForm;
use super::model::StateSpace;

/// Frequency response of a system with `p` outputs and `m` inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    /// Frequencies in rad/s, as given.
    pub omega: Vec<f64>,
    /// `data[k]` is the p×m matrix `G` at `omega[k]`. At singular points every entry is NaN.
    pub data: Vec<Mat<c64>>,
    /// Indices `k` where `omega[k]` is (to working precision) a pole on the imaginary axis
    /// (continuous) or the unit circle (discrete): `sI − A` is singular there, so `G` is
    /// undefined and `data[k]` is NaN. Sorted ascending.
    pub singular: Vec<usize>,
    /// Input names of the system.
    pub inputs: Vec<String>,
    /// Output names of the system.
    pub outputs: Vec<String>,
}

impl FrequencyResponse {
    /// `G_{out,inp}` at every frequency.
    ///
    /// # Panics
    /// If `out ≥ p` or `inp ≥ m`.
    pub fn siso(&self, out: usize, inp: usize) -> Vec<c64> {
        assert!(
            out < self.outputs.len() && inp < self.inputs.len(),
            "FrequencyResponse::siso: index ({out}, {inp}) out of range"
        );
        self.data.iter().map(|g| g[(out, inp)]).collect()
    }

    /// `20 log₁₀ |G_{out,inp}|` in dB (NaN at singular points).
    ///
    /// # Panics
    /// If `out ≥ p` or `inp ≥ m`.
    pub fn magnitude_db(&self, out: usize, inp: usize) -> Vec<f64> {
        self.siso(out, inp)
            .iter()
            .map(|g| 20.0 * g.norm().log10())
            .collect()
    }

    /// Phase of `G_{out,inp}` in degrees, unwrapped along the frequency vector: each jump of more
    /// than 180° between consecutive finite points is removed by adding a multiple of 360°. The
    /// first finite point lies in (−180°, 180°]. NaN at singular points (unwrapping continues
    /// across them).
    ///
    /// # Panics
    /// If `out ≥ p` or `inp ≥ m`.
    pub fn phase_deg(&self, out: usize, inp: usize) -> Vec<f64> {
        unwrapped_phase_deg(&self.siso(out, inp))
    }
}

/// The phase of each value in degrees, unwrapped along the sequence: each jump of more than
/// 180° between consecutive finite points is removed by adding a multiple of 360° (a jump of
/// exactly 180°, the phase of a real value changing sign, is kept). The first finite point
/// lies in (−180°, 180°]. NaN at singular points (unwrapping continues across them).
pub fn unwrapped_phase_deg(values: &[c64]) -> Vec<f64> {
    let mut previous: Option<f64> = None;
    values
        .iter()
        .map(|g| {
            let raw = g.arg().to_degrees();
            if !raw.is_finite() {
                return f64::NAN;
            }
            let mut unwrapped = raw;
            if let Some(prev) = previous {
                while unwrapped - prev > 180.0 {
                    unwrapped -= 360.0;
                }
                while unwrapped - prev < -180.0 {
                    unwrapped += 360.0;
                }
            }
            previous = Some(unwrapped);
            unwrapped
        })
        .collect()
}

impl StateSpace {
    /// Transfer matrix `G(s) = C (sI − A)⁻¹ B + D` at one complex point `s` (for a discrete system
    /// `s` is the `z` of `G(z)`). Error [`StateSpaceError::Singular`] if `s` is a pole to working
    /// precision. One balanced LU solve (`direct`); for many points use
    /// [`StateSpace::freqresp`], which reduces `A` only once.
    pub fn evaluate(&self, s: c64) -> Result<Mat<c64>, StateSpaceError> {
        if !s.is_finite() {
            return Err(StateSpaceError::InvalidFrequency(s.norm()));
        }
        super::direct::evaluate_once(self, s)
            .ok_or(StateSpaceError::Singular("sI − A (s is a pole)"))
    }

    /// Frequency response at `omegas` (rad/s): `G(jω)` for continuous systems, `G(e^{jωT})` for
    /// discrete ones.
    ///
    /// Method: `A = Q H Qᵀ` (Householder Hessenberg reduction, once), then per frequency the
    /// shifted Hessenberg system `(sI − H) X = Qᵀ B` is solved by Gaussian elimination with
    /// partial pivoting along the subdiagonal in O(n²) per right-hand side, and
    /// `G = C Q X + D`; on a grid long enough to pay for an eigen-solve, through the modal form
    /// where it is accurate ([`PreparedResponse`]). Frequencies are processed in chunks in parallel (rayon), one workspace per
    /// chunk; a single frequency by one balanced LU solve instead (`direct`). To evaluate one
    /// system at many separate calls, reduce it once with [`PreparedResponse`] (the same
    /// numbers).
    ///
    /// A frequency on a pole gives a flagged point ([`FrequencyResponse::singular`], NaN data)
    /// rather than an error, so that a sweep over an undamped or integrating system still returns
    /// every other point. Error [`StateSpaceError::InvalidFrequency`] for NaN/infinite `ω`.
    pub fn freqresp(&self, omegas: &[f64]) -> Result<FrequencyResponse, StateSpaceError> {
        if let Some(&bad) = omegas.iter().find(|w| !w.is_finite()) {
            return Err(StateSpaceError::InvalidFrequency(bad));
        }
        PreparedResponse::new(self).freqresp(omegas)
    }
}

/// A system reduced to Hessenberg form once, for frequency responses at any number of later
/// calls ([`StateSpace::freqresp`] reduces at every call): the reduction is O(n³), each
/// frequency O(n²), so a loop evaluated at a grid and then at single frequencies (margins,
/// peak refinement) pays the reduction once.
///
/// On a grid long enough to pay for an eigen-solve (`len (1 + m) ≥ MODAL_GRID n`) the
/// frequencies are evaluated through the system's modal form instead (`modal_form`: O(n p m) a
/// frequency), made once on the first such grid, where it is well conditioned, and used for
/// every later call; the points near a pole, and every point of a system without an accurate
/// modal form, by the Hessenberg solve.
/// The two agree to round-off (`modal_form`'s tests).
///
/// The reduction itself is made on the first call with more than one frequency: a system only
/// ever evaluated at single frequencies gets one LU solve each (`direct`: at one point that is
/// cheaper than the reduction), the same numbers to round-off.
#[derive(Debug, Clone)]
pub struct PreparedResponse {
    sys: StateSpace,
    form: OnceLock<HessenbergForm>,
    modal: OnceLock<Option<ModalForm>>,
    dt: Option<f64>,
    inputs: Vec<String>,
    outputs: Vec<String>,
}

/// A grid of `len` frequencies of an n-state, m-input system goes through the modal form when
/// `len (1 + m) ≥ MODAL_GRID n`: the eigen-solve costs about as much as `MODAL_GRID n / (1 + m)`
/// Hessenberg solves.
const MODAL_GRID: usize = 10;

impl PreparedResponse {
    pub fn new(sys: &StateSpace) -> Self {
        Self {
            sys: sys.clone(),
            form: OnceLock::new(),
            modal: OnceLock::new(),
            dt: sys.dt(),
            inputs: sys.inputs().to_vec(),
            outputs: sys.outputs().to_vec(),
        }
    }

    /// [`StateSpace::freqresp`] of the prepared system (the same numbers, the modal form's on a
    /// long grid to round-off; one frequency before the first grid by one LU solve, to
    /// round-off).
    pub fn freqresp(&self, omegas: &[f64]) -> Result<FrequencyResponse, StateSpaceError> {
        if let Some(&bad) = omegas.iter().find(|w| !w.is_finite()) {
            return Err(StateSpaceError::InvalidFrequency(bad));
        }
        let dt = self.dt;
        let shift = |w: f64| match dt {
            None => c64::new(0.0, w),
            Some(t) => c64::from_polar(1.0, w * t),
        };
        if let ([w], None) = (omegas, self.form.get()) {
            let g = super::direct::evaluate_once(&self.sys, shift(*w));
            return Ok(self.response_of(omegas, vec![g]));
        }
        let form = self.form();
        let chunk = omegas
            .len()
            .div_ceil(4 * rayon::current_num_threads())
            .max(16);
        let modal = self.modal_for(omegas.len());
        let results: Vec<Option<Mat<c64>>> = omegas
            .par_chunks(chunk)
            .flat_map_iter(|ws| {
                let mut work = form.workspace();
                let mut modal_work = modal.map(ModalForm::workspace);
                ws.iter()
                    .map(|&w| {
                        let s = shift(w);
                        if let (Some(f), Some(mw)) = (modal, modal_work.as_mut()) {
                            if let Ok(g) = f.evaluate(s, mw) {
                                return g;
                            }
                        }
                        form.evaluate(s, &mut work)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        Ok(self.response_of(omegas, results))
    }

    /// The Hessenberg form, reduced on first use.
    fn form(&self) -> &HessenbergForm {
        self.form.get_or_init(|| HessenbergForm::new(&self.sys))
    }

    /// The response at `omegas` from the value at each (`None`: singular, NaN data).
    fn response_of(&self, omegas: &[f64], results: Vec<Option<Mat<c64>>>) -> FrequencyResponse {
        let (p, m) = (self.outputs.len(), self.inputs.len());
        let singular = results
            .iter()
            .enumerate()
            .filter_map(|(k, g)| g.is_none().then_some(k))
            .collect();
        let data = results
            .into_iter()
            .map(|g| g.unwrap_or_else(|| Mat::from_fn(p, m, |_, _| c64::new(f64::NAN, f64::NAN))))
            .collect();
        FrequencyResponse {
            omega: omegas.to_vec(),
            data,
            singular,
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
        }
    }

    /// The modal form for a grid of `len` frequencies (struct doc), made on the first long grid
    /// and used from then on for every call, short ones too (so a refinement at single
    /// frequencies gives the grid's numbers).
    fn modal_for(&self, len: usize) -> Option<&ModalForm> {
        if len * (1 + self.inputs.len()) < MODAL_GRID * self.sys.nstates() {
            return self.modal.get().and_then(Option::as_ref);
        }
        self.modal.get_or_init(|| self.form().modal()).as_ref()
    }
}
