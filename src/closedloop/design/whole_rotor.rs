//! The stability verdicts on the whole flexible rotor: the controllers designed on the EROM
//! (its few retained modes) closed, as the DSP runs them, around the FE rotor reduced to enough
//! of its modes that the loop's poles below a stated frequency no longer move
//! ([`crate::closedloop::modal_plant::ModalRotor`]).
//!
//! *The loop.* Per axis the plant's current input and sensor output, the chain around them
//! (amplifier and sensor lags; the delay by its Padé approximant in a continuous loop, exactly
//! with the zero-order hold in a sampled one, [`crate::control::sampled_plant`]) and the
//! controller `i = −K y_m`: PID alone (the `[controller] kind` law, discretised by the chain's
//! rule when sampled) and PID + LQG (the DSP's difference equations with the scheduled gains,
//! [`Designer::lqg_loop_controller_on`]: its Kalman filter is a controller from the sensors,
//! realisable whatever the rotor). With `G = (A_g, B_g, C_g)` (no feed-through; one, the
//! residual flexibility of a truncated rotor behind an ideal chain, closes as [`close`] says) and
//! `K = (A_k, B_k, C_k, D_k)` the loop is
//!
//! ```text
//! [x; ξ]' = [A_g − B_g D_k C_g, −B_g C_k; B_k C_g, A_k] [x; ξ]
//! ```
//!
//! (`'` the derivative, or the next sample), stable when every eigenvalue has `Re s < 0`, or
//! `|z| < 1`; a sampled pole is reported as `s = ln z / T` (frequency and damping ratio below
//! the Nyquist frequency). PID + LQ feeds back the design model's full state, which the rotor
//! does not have: its verdict stays the design model's, labelled ideal.
//!
//! *Converged in modes.* The required cut-off is the largest of the Nyquist frequency of the
//! rate the loop runs at (the file's, or another one asked for), the amplifier and sensor
//! bandwidths, [`SPEED_MULTIPLE`] × the highest analysed speed and
//! twice the highest mode of the design model. The model keeps every plane mode below twice
//! that cut-off, then grows by [`MODE_STEP`] modes until adding them moves no closed-loop pole
//! below the cut-off by more than [`CONVERGENCE_TOLERANCE`] of its modulus (at rest and at the
//! top speed, PID and PID + LQG).
//!
//! *Which mode.* A pole the rotor's modal states take part in (their share of its participation
//! at least the convergence tolerance, `loop_poles.rs`) is named by the plane mode carrying most
//! of its energy in the plant states, `E_r = ω_r² (|η_xr|² + |η_yr|²) + |η̇_xr|² + |η̇_yr|²`; the
//! others are the controller's or the chain's. A pole of a mode beyond the design model's is
//! *spillover*, tabulated per speed.

pub(super) use super::loop_poles::{close, poles};
use super::loop_poles::{eigenvalue_poles, judged_poles, Solve};
use super::{DesignError, Designer, GainTable, LoopController};
use crate::closedloop::modal_plant::ModalRotor;
use crate::control::SignalChain;
use crate::fe::FeModel;
use crate::modal::Whirl;
use crate::plant::{rotor_plant, PlantKind};
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use serde::Serialize;
use std::f64::consts::PI;

/// The required cut-off is at least this multiple of the highest analysed speed.
pub const SPEED_MULTIPLE: f64 = 3.0;
/// The largest move of a closed-loop pole below the cut-off, relative to its modulus, when
/// [`MODE_STEP`] more modes are kept, for the model to count as converged (1e-3: the accuracy
/// the verdicts are stated to; a pole's damping ratio moves by at most about that much).
pub const CONVERGENCE_TOLERANCE: f64 = 1e-3;
/// Plane modes added per enlargement step.
pub const MODE_STEP: usize = 2;
/// The largest model tried, plane modes.
pub const MAX_PLANE_MODES: usize = 60;

/// A closed-loop pole, as `s` (1/s; a sampled one as `ln z / T`), named by its plane mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LoopPole {
    pub speed_hz: f64,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// `Re s`, 1/s (positive: growing).
    pub growth_per_s: f64,
    /// `|z|` of a sampled pole.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// The eigen-solver's round-off bound on `|z|` (sampled) or `Re s` (continuous, 1/s)
    /// ([`super::round_off`]): within it of the stability boundary the pole is marginal.
    pub round_off: f64,
    /// The plane mode carrying most of its energy (1 = lowest, rigid modes first); None when
    /// the pole lives in the controller or the chain.
    pub mode: Option<usize>,
    /// The whirl of an oscillating pole of the rotor, from its eigenvector's x- and y-plane
    /// modal coordinates ([`whirl_of`]); None for a real pole or a controller pole.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub whirl: Option<Whirl>,
}

/// The whirl of eigenvector `k` (of a pole with `Im > 0` when `upper`): with the x- and
/// y-plane modal coordinates `v_x`, `v_y` of every plane mode, `x = cos ωt`, `y = sin ωt`
/// (turning from x to y, the spin's sense) has `v_y = −j v_x`, so `Σ Im(v̄_x v_y) < 0` is
/// forward whirl (the convention of the design model's crossings); the conjugate pole's
/// eigenvector is the conjugate, its sum the negative.
pub fn whirl_of(v: &Mat<c64>, k: usize, idx: &[[usize; 4]], upper: bool) -> Option<Whirl> {
    let turn: f64 = idx
        .iter()
        .map(|st| (v[(st[0], k)].conj() * v[(st[1], k)]).im)
        .sum();
    let size: f64 = idx
        .iter()
        .map(|st| v[(st[0], k)].norm_sqr() + v[(st[1], k)].norm_sqr())
        .sum();
    let turn = if upper { turn } else { -turn };
    (size > 0.0 && turn.abs() > 1e-9 * size).then_some(if turn < 0.0 {
        Whirl::Forward
    } else {
        Whirl::Backward
    })
}

/// One controller's verdict on the whole rotor and on the design model, over the speeds.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerOnRotor {
    pub controller: LoopController,
    pub stable: bool,
    pub unstable_speeds_hz: Vec<f64>,
    /// Per speed: the largest `Re s` (continuous loop, 1/s) or `|z|` (sampled loop).
    pub worst: Vec<f64>,
    /// The least damped pole over all speeds (of the plant's modes).
    pub least_damped: Option<LoopPole>,
    /// The same loop on the design model (the EROM plant).
    pub design_model_stable: bool,
    pub design_model_unstable_speeds_hz: Vec<f64>,
    pub design_model_worst: Vec<f64>,
}

/// A mode the design model leaves out: its least damped closed-loop pole per speed.
#[derive(Clone, Debug, Serialize)]
pub struct SpilloverMode {
    pub controller: LoopController,
    /// Plane mode number (1 = lowest, rigid modes first) and its frequency at rest, Hz.
    pub mode: usize,
    pub free_free_hz: f64,
    pub poles: Vec<LoopPole>,
    pub stable: bool,
    /// Stable, but some pole is marginal ([`marginal`]): undamped and not acted on by the loop.
    pub marginal: bool,
    /// Above the cut-off: the model is not converged there (its poles are indicative).
    pub above_cutoff: bool,
    /// Above the Nyquist frequency of a sampled loop: its poles are seen aliased.
    pub aliased: bool,
}

/// The verdicts of the whole rotor (module doc).
#[derive(Clone, Debug, Serialize)]
pub struct WholeRotor {
    /// `"sampled"` (the DSP's loop, ZOH) or `"continuous"`.
    pub loop_model: &'static str,
    /// The rotor file's radial law (`PID`, `transfer function`, `state-space`): what the
    /// controllers' labels name ([`crate::control::radial_law_name`]).
    pub law: &'static str,
    pub sample_time_s: Option<f64>,
    /// Plane modes of the converged model (rigid included), the rigid ones, the highest kept.
    pub plane_modes: usize,
    pub rigid_modes: usize,
    pub highest_mode_hz: f64,
    /// The plane modes of the model at rest, Hz (0 for the rigid ones), lowest first.
    pub mode_frequencies_hz: Vec<f64>,
    /// The cut-off the model must reach and below which its poles are converged, Hz.
    pub cutoff_hz: f64,
    pub converged: bool,
    /// The largest relative pole move of the last enlargement.
    pub convergence_change: f64,
    /// Elastic modes per plane of the design model (the EROM).
    pub design_model_elastic_modes: usize,
    /// The modal damping ratio of every elastic mode (`[erom] damping_ratio`).
    pub structural_damping_ratio: f64,
    pub speeds_hz: Vec<f64>,
    pub pid: ControllerOnRotor,
    pub lqg: ControllerOnRotor,
    pub spillover: Vec<SpilloverMode>,
    /// For each controller unstable as built: what would make it stable (`remedy.rs`).
    pub remedies: Vec<super::remedy::Remedy>,
}

/// Per plane mode, the indices of its states (x, y, ẋ, ẏ) in a loop part.
type ModeStates = Vec<[usize; 4]>;

/// Where each plane mode's states sit in `g` (position and velocity, x and y planes); a
/// connection may have prefixed the names (`s1.eta_x1`).
fn mode_states(g: &StateSpace, m: usize) -> Option<Vec<[usize; 4]>> {
    let find = |name: &str| {
        let dotted = format!(".{name}");
        g.states()
            .iter()
            .position(|s| s == name || s.ends_with(&dotted))
    };
    (0..m)
        .map(|r| {
            let (x, y) = (
                ModalRotor::state_name("x", r),
                ModalRotor::state_name("y", r),
            );
            Some([
                find(&x)?,
                find(&y)?,
                find(&format!("d{x}"))?,
                find(&format!("d{y}"))?,
            ])
        })
        .collect()
}

/// The worst value of a loop: largest `Re s`, or largest `|z|`.
fn worst(p: &[LoopPole]) -> f64 {
    p.iter()
        .map(|p| p.radius.unwrap_or(p.growth_per_s))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// How far a pole is beyond the stability boundary: `|z| − 1` (sampled) or `Re s` (1/s).
fn excess(p: &LoopPole) -> f64 {
    p.radius.map_or(p.growth_per_s, |r| r - 1.0)
}

/// True for a growing pole: beyond the stability boundary by more than its round-off bound.
pub fn grows(p: &LoopPole) -> bool {
    p.growth_per_s.is_nan() || excess(p) > p.round_off
}

/// True for a marginal pole: on the stability boundary to within its round-off bound (a mode
/// undamped in the rotor file that the loop does not act on).
pub fn marginal(p: &LoopPole) -> bool {
    !grows(p) && excess(p) >= -p.round_off
}

impl Designer<'_> {
    /// The continuous or sampled part of the loop (`chain` and plant) around `plant` (an AMB
    /// plant with the file's signal names).
    fn loop_plant(
        &self,
        plant: &StateSpace,
        chain: &SignalChain,
    ) -> Result<StateSpace, DesignError> {
        let axis =
            super::exact::axis_plant(plant, &self.axes, false)?.with_state_names(plant.states())?;
        Ok(crate::control::loop_plant(&axis, chain)?)
    }

    /// PID alone and PID + LQG at `speed_hz` as the DSP runs them (`i = −K y_m`).
    fn loop_controllers(
        &self,
        speed_hz: f64,
        dsp: &GainTable,
    ) -> Result<[StateSpace; 2], DesignError> {
        Ok([self.pid_as_run()?, self.lqg_from_table(speed_hz, dsp)?])
    }

    /// The loop part `G` at `speed_hz` on `rotor` (None: the design model) and where its plane
    /// modes' states sit.
    pub(super) fn loop_part(
        &self,
        rotor: Option<&ModalRotor>,
        speed_hz: f64,
        chain: &SignalChain,
    ) -> Result<(StateSpace, Option<ModeStates>), DesignError> {
        let omega = 2.0 * PI * speed_hz;
        let plant = match rotor {
            Some(r) => r.plant(self.spec, omega)?,
            None => rotor_plant(&self.lin, self.spec, omega, PlantKind::Amb)?,
        };
        let g = self.loop_plant(&plant, chain)?;
        let idx = rotor.and_then(|r| mode_states(&g, r.len()));
        Ok((g, idx))
    }

    /// The poles of the loop of `controller` (`i = −K y_m`) at `speed_hz` on `rotor` (None: the
    /// design model), sampled as the file says.
    pub fn poles_with(
        &self,
        rotor: Option<&ModalRotor>,
        speed_hz: f64,
        controller: &StateSpace,
    ) -> Result<Vec<LoopPole>, DesignError> {
        let (g, idx) = self.loop_part(rotor, speed_hz, &self.chain)?;
        let modes = rotor
            .zip(idx.as_ref())
            .map(|(r, i)| (i.as_slice(), r.omega.as_slice()));
        poles(
            &close(&g, controller)?,
            self.chain.sample_time_s(),
            speed_hz,
            modes,
        )
    }

    /// The plant part `G` of the loop at `speed_hz` on `rotor` (None: the design model) as the
    /// file builds it (chain, and the hold when sampled), with the sample time: closed with a
    /// controller `i = −K y_m` it is the loop whose poles [`Designer::poles_with`] gives.
    pub fn loop_plant_as_built(
        &self,
        rotor: Option<&ModalRotor>,
        speed_hz: f64,
    ) -> Result<(StateSpace, Option<f64>), DesignError> {
        let (g, _) = self.loop_part(rotor, speed_hz, &self.chain)?;
        Ok((g, self.chain.sample_time_s()))
    }

    /// PID alone as the DSP runs it (the law discretised by the chain's rule when sampled).
    pub fn pid_as_run(&self) -> Result<StateSpace, DesignError> {
        self.pid_with_notches(&[])
    }

    /// The poles of PID alone and PID + LQG at `speed_hz` on `rotor` (None: the design model),
    /// each loop solved by `solve` (`loop_poles.rs`).
    fn loop_poles(
        &self,
        rotor: Option<&ModalRotor>,
        speed_hz: f64,
        (dsp, chain): (&GainTable, &SignalChain),
        solve: Solve,
    ) -> Result<[Vec<LoopPole>; 2], DesignError> {
        let (g, idx) = self.loop_part(rotor, speed_hz, chain)?;
        let modes = rotor
            .zip(idx.as_ref())
            .map(|(r, i)| (i.as_slice(), r.omega.as_slice()));
        let t = chain.sample_time_s();
        let [pid, lqg] = self.loop_controllers(speed_hz, dsp)?;
        Ok([
            solve(&close(&g, &pid)?, t, speed_hz, modes)?,
            solve(&close(&g, &lqg)?, t, speed_hz, modes)?,
        ])
    }

    /// The cut-off the whole-rotor model of the loop on `chain` must reach (module doc), Hz:
    /// the Nyquist frequency and the bandwidths are those of `chain`, the loop the verdict is
    /// about, which is the designer's own [`Designer::chain`] or the same loop run at another
    /// rate (a simulation's or an export's `--sample-rate`).
    pub fn whole_rotor_cutoff_hz(&self, top_speed_hz: f64, chain: &SignalChain) -> f64 {
        let mut f = SPEED_MULTIPLE * top_speed_hz;
        let top_design = self.elastic.iter().map(|e| e.1).fold(0.0, f64::max) / (2.0 * PI);
        f = f.max(2.0 * top_design);
        for c in &chain.axes {
            for v in [c.amplifier_bandwidth_hz, c.sensor_bandwidth_hz] {
                f = f.max(v.unwrap_or(0.0));
            }
        }
        f.max(0.5 * chain.sample_rate_hz.unwrap_or(0.0))
    }

    /// The largest relative move of the poles below `cutoff_hz` from `small` to `large`, at
    /// rest and at `top_hz`, PID and PID + LQG.
    fn pole_change(
        &self,
        small: &ModalRotor,
        large: &ModalRotor,
        top_hz: f64,
        cutoff_hz: f64,
        dsp: &GainTable,
        chain: &SignalChain,
    ) -> Result<f64, DesignError> {
        let s = |p: &LoopPole| c64::new(p.growth_per_s, 2.0 * PI * p.frequency_hz);
        let mut change = 0.0f64;
        for speed in [0.0, top_hz] {
            let a = self.loop_poles(Some(small), speed, (dsp, chain), eigenvalue_poles)?;
            let b = self.loop_poles(Some(large), speed, (dsp, chain), eigenvalue_poles)?;
            for (pa, pb) in a.iter().zip(&b) {
                for p in pa.iter().filter(|p| s(p).norm() < 2.0 * PI * cutoff_hz) {
                    let near = pb
                        .iter()
                        .map(|q| (s(q) - s(p)).norm())
                        .fold(f64::INFINITY, f64::min);
                    change = change.max(near / s(p).norm().max(2.0 * PI));
                }
            }
        }
        Ok(change)
    }

    /// The converged whole-rotor model (module doc) and its last relative change.
    pub fn converged_rotor(
        &self,
        model: &FeModel,
        top_hz: f64,
        dsp: &GainTable,
    ) -> Result<(ModalRotor, f64, f64), DesignError> {
        let cutoff = self.whole_rotor_cutoff_hz(top_hz, &self.chain);
        let zeta = self.spec.erom.damping_ratio;
        let limit = MAX_PLANE_MODES.min(2 * model.n_nodes());
        let mut count = (2 + self.elastic.len() + MODE_STEP).min(limit);
        let mut rotor = ModalRotor::new(model, count, zeta)?;
        while rotor.top_hz() < 2.0 * cutoff && count < limit {
            count = (count + MODE_STEP).min(limit);
            rotor = ModalRotor::new(model, count, zeta)?;
        }
        let all = 2 * model.n_nodes();
        let mut change = if count >= all { 0.0 } else { f64::INFINITY };
        while count < limit {
            let larger = ModalRotor::new(model, (count + MODE_STEP).min(limit), zeta)?;
            change = self.pole_change(&rotor, &larger, top_hz, cutoff, dsp, &self.chain)?;
            rotor = larger;
            count = rotor.len();
            if count >= all {
                change = 0.0;
            }
            if change < CONVERGENCE_TOLERANCE {
                break;
            }
        }
        Ok((rotor, change, cutoff))
    }
}

/// The verdict of one controller from its poles per speed on the rotor and on the design model.
fn verdict(
    controller: LoopController,
    rotor: &[Vec<LoopPole>],
    design: &[Vec<LoopPole>],
) -> ControllerOnRotor {
    let w: Vec<f64> = rotor.iter().map(|p| worst(p)).collect();
    let wd: Vec<f64> = design.iter().map(|p| worst(p)).collect();
    let bad = |p: &[Vec<LoopPole>]| -> Vec<f64> {
        p.iter()
            .filter(|ps| ps.is_empty() || ps.iter().any(grows))
            .map(|ps| ps.first().map_or(f64::NAN, |q| q.speed_hz))
            .collect()
    };
    let least_damped = rotor
        .iter()
        .flatten()
        .filter(|p| p.mode.is_some() && p.frequency_hz > 0.0)
        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
        .copied();
    let unstable = bad(rotor);
    let design_unstable = bad(design);
    ControllerOnRotor {
        controller,
        stable: unstable.is_empty() && !w.is_empty(),
        unstable_speeds_hz: unstable,
        worst: w,
        least_damped,
        design_model_stable: design_unstable.is_empty() && !wd.is_empty(),
        design_model_unstable_speeds_hz: design_unstable,
        design_model_worst: wd,
    }
}

/// The spillover table of one controller: per mode beyond the design model's, its least damped
/// oscillating pole at each speed.
fn spillover(
    controller: LoopController,
    rotor: &ModalRotor,
    first_left_out: usize,
    per_speed: &[Vec<LoopPole>],
    limits_hz: (f64, Option<f64>),
) -> Vec<SpilloverMode> {
    let (cutoff, nyquist) = limits_hz;
    (first_left_out..=rotor.len())
        .filter_map(|mode| {
            let poles: Vec<LoopPole> = per_speed
                .iter()
                .filter_map(|ps| {
                    ps.iter()
                        .filter(|p| p.mode == Some(mode) && p.frequency_hz > 0.0)
                        .min_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio))
                        .copied()
                })
                .collect();
            let free_free_hz = rotor.omega[mode - 1] / (2.0 * PI);
            (!poles.is_empty()).then(|| SpilloverMode {
                controller,
                mode,
                free_free_hz,
                above_cutoff: free_free_hz > cutoff,
                aliased: nyquist.is_some_and(|f| free_free_hz > f),
                stable: !poles.iter().any(grows),
                marginal: !poles.iter().any(grows) && poles.iter().any(marginal),
                poles,
            })
        })
        .collect()
}

impl Designer<'_> {
    /// The verdicts of PID alone and PID + LQG on the whole rotor `model` over `speeds_hz`,
    /// with the DSP's gains `dsp` (module doc); `recipe`: what they were designed from (for the
    /// remedies, `remedy.rs`).
    pub fn whole_rotor(
        &self,
        model: &FeModel,
        speeds_hz: &[f64],
        dsp: &GainTable,
        recipe: &super::LqgRecipe,
    ) -> Result<WholeRotor, DesignError> {
        use rayon::prelude::*;
        let top = speeds_hz.iter().copied().fold(0.0, f64::max);
        let (rotor, change, cutoff) = self.converged_rotor(model, top, dsp)?;
        let chain = &self.chain;
        let per_speed: Vec<[[Vec<LoopPole>; 2]; 2]> = speeds_hz
            .par_iter()
            .map(|&s| {
                Ok([
                    self.loop_poles(Some(&rotor), s, (dsp, chain), poles)?,
                    self.loop_poles(None, s, (dsp, chain), judged_poles)?,
                ])
            })
            .collect::<Result<_, DesignError>>()?;
        let pick = |model: usize, c: usize| -> Vec<Vec<LoopPole>> {
            per_speed.iter().map(|p| p[model][c].clone()).collect()
        };
        let sampled = chain.is_sampled();
        let first_left_out = rotor.rigid + self.elastic.len() + 1;
        let mut table = Vec::new();
        for (c, ctrl) in [LoopController::Pid, LoopController::Lqg]
            .into_iter()
            .enumerate()
        {
            let limits = (cutoff, chain.sample_time_s().map(|t| 0.5 / t));
            table.extend(spillover(ctrl, &rotor, first_left_out, &pick(0, c), limits));
        }
        let pid = verdict(LoopController::Pid, &pick(0, 0), &pick(1, 0));
        let lqg = verdict(LoopController::Lqg, &pick(0, 1), &pick(1, 1));
        let mut remedies = Vec::new();
        for (c, v) in [&pid, &lqg].into_iter().enumerate() {
            let (built, on) = (pick(0, c), (dsp, speeds_hz, recipe));
            remedies.extend(self.remedy_for(&rotor, (v, &built), on, chain)?);
        }
        Ok(WholeRotor {
            loop_model: if sampled { "sampled" } else { "continuous" },
            law: crate::control::radial_law_name(self.spec),
            sample_time_s: chain.sample_time_s(),
            plane_modes: rotor.len(),
            rigid_modes: rotor.rigid,
            highest_mode_hz: rotor.top_hz(),
            mode_frequencies_hz: rotor.omega.iter().map(|w| w / (2.0 * PI)).collect(),
            cutoff_hz: cutoff,
            converged: change < CONVERGENCE_TOLERANCE,
            convergence_change: change,
            design_model_elastic_modes: self.elastic.len(),
            structural_damping_ratio: self.spec.erom.damping_ratio,
            speeds_hz: speeds_hz.to_vec(),
            pid,
            lqg,
            spillover: table,
            remedies,
        })
    }
}
