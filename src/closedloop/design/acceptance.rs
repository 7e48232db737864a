//! The acceptance checks of the loop as built (ISO 14839-3, margins, API 617) and the critical
//! speeds of the machine on its AMBs.
//!
//! *Sensitivity and margins at the controller input* (ISO 14839-3's point: an excitation `v`
//! added to the measured signal, one axis at a time, every loop closed), per axis `k`, at rest
//! and at every critical speed, the worst (largest peak) reported with its speed:
//!
//! - PID alone (the `[controller] kind` law with its chain): `S = (I + L)⁻¹` of
//!   [`LoopTransfer`], exact in the delay and in the sampling; `l_k = 1/S_kk − 1`.
//! - PID + LQG (the vibration controller a DSP can run; with `sample_rate_hz` its own difference
//!   equations, [`Designer::lqg_loop_controller`]): `y_m = C X + v` feeds both the axis
//!   paths (`U = −y_m − K_fh X_fh − K_p x̂`) and the Kalman filter
//!   (`x̂̇ = A_p x̂ + B_i i + L (y_m − C_p x̂)`, `i = C_i X + D_i U`): the whole of it is one
//!   controller `i = −K(s) y_m` ([`Designer::lqg_controller`], on the DSP's model: LQ gain and
//!   filter designed without the chain blocks), closed around the same plant and chains as PID
//!   alone, so exact in the delay and in the sampling too (a sampled loop discretises `K` by the
//!   chain's rule). Without a chain it equals
//!   `S(s) = I + [C 0] (sI − A_cl)⁻¹ B_v`, `B_v = [−B_U; L − B_i D_i]` on the closed loop
//!   `(A_cl, ·)` of `lqg_closed` ([`lqg_sensitivity`], the cross-check in the tests).
//!
//! *API 617 unbalance response*: `api617.rs`.
//!
//! *Closed-loop critical speeds*: the crossings of every closed-loop Campbell curve with 1×
//! (rigid modes included), per controller: between two speeds `s_0 < s_1` of the grid a mode
//! with `f_0 > s_0` that continues into a mode at `s_1` with `f_1 ≤ s_1` crosses at
//! `s = s_0 + (s_1 − s_0) (f_0 − s_0)/((f_0 − s_0) − (f_1 − s_1))` (linear), its damping ratio
//! interpolated likewise, with the slope `(f_1 − f_0)/(s_1 − s_0)`. The modes of neighbouring
//! speeds are paired one-to-one, nearest in the complex plane first (`follow.rs`): each mode
//! ends at most one crossing of a grid interval, and the repeated pole at rest (the x and y
//! copies of a mode) continues into both its forward and its backward branch. Two crossings
//! are merged only when they are the same to 1e-9: a forward and a backward mode crossing 1× a
//! fraction of a hertz apart are two crossings, each with its whirl.

use super::api617::UnbalancePeak;
use super::exact::axis_plant;
use super::follow::{at_rest, one_to_one, s_plane, within_reach};
use super::{CriticalSpeeds, DesignError, Designer, SpeedPoint};
use crate::closedloop::analysis::{log_grid, ClosedLoopMode};
use crate::closedloop::augmented::Augmented;
use crate::closedloop::lq::lqg_closed;
use crate::closedloop::lqg::Estimator;
use crate::control::{LoopTransfer, SignalChain};
use crate::linalg::balance::balanced_eigen;
use crate::modal::Whirl;
use crate::plant::{rotor_plant, PlantKind};
use crate::standards::{axis_stability, AxisStability};
use crate::statespace::StateSpace;
use faer::{c64, Mat};
use serde::Serialize;
use std::f64::consts::PI;

/// The verdict of one axis: the worst of rest and the speeds the LQ is designed for.
#[derive(Clone, Debug, Serialize)]
pub struct AxisVerdict {
    pub axis: String,
    /// Spin speed of the worst case, Hz.
    pub speed_hz: f64,
    pub stability: AxisStability,
}

/// Per-axis verdicts of one controller (None for an axis whose loop is nowhere finite).
#[derive(Clone, Debug, Serialize)]
pub struct ControllerVerdict {
    pub axes: Vec<Option<AxisVerdict>>,
}

/// A crossing of a closed-loop Campbell curve with 1×.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClosedLoopCritical {
    pub speed_hz: f64,
    pub damping_ratio: f64,
    /// `df/dΩ` of the mode there (Hz/Hz): a response peak over speed is `1/(1 − slope)` times
    /// narrower than over frequency, its amplification factor `(1 − slope)/(2ζ)`.
    pub frequency_slope: f64,
    /// The whirl of the crossing mode (from its eigenvector at the crossing speed, see
    /// `Designer::crossing_whirl`): only forward modes are excited by unbalance. `None` where
    /// it was not classified.
    pub whirl: Option<Whirl>,
}

/// The PID loop at one speed, as [`LoopTransfer::new`] takes it (for export and cross-checks):
/// the axis plant (currents in, axis sensors out), the block-diagonal controller `e → i`
/// (`i = −K e`) and the loop's chain.
#[derive(Clone, Debug)]
pub struct LoopParts {
    pub plant: StateSpace,
    pub controller: StateSpace,
    pub chain: SignalChain,
}

impl LoopParts {
    /// The chain of each axis in the rotor file's table form (what the loop file writes for a
    /// reader of the rotor file's keys).
    pub fn chains(&self) -> Vec<crate::input::ChainSpec> {
        self.chain.axis_tables(self.plant.ninputs())
    }
}

/// Everything [`Designer`]'s acceptance stage finds.
#[derive(Clone, Debug, Serialize)]
pub struct Acceptance {
    /// PID alone at the controller input, exact chain.
    pub pid: ControllerVerdict,
    /// PID + LQG at the controller input (Padé chain).
    pub lqg: ControllerVerdict,
    /// True for a sampled-data loop (`sample_rate_hz`): the PID verdict is the discrete one.
    pub sampled: bool,
    /// The frequency grid of the verdicts, Hz.
    pub sensitivity_hz: Vec<f64>,
    /// `|S_kk|` of the PID loop at rest per axis over `sensitivity_hz` (exact chain).
    pub pid_sensitivity_at_rest: Vec<Vec<f64>>,
    /// The API 617 test unbalance, g·mm (None without a speed range).
    pub unbalance_g_mm: Option<f64>,
    /// API 617 peaks of PID alone.
    pub api617: Vec<UnbalancePeak>,
    /// The same for PID + LQG (the realisable vibration controller).
    pub api617_lqg: Vec<UnbalancePeak>,
    /// The same for PID + LQ (ideal: full state measured).
    pub api617_lq: Vec<UnbalancePeak>,
    /// Per controller: PID, PID+LQ, PID+LQG.
    pub closed_loop_critical_speeds: [Vec<ClosedLoopCritical>; 3],
    /// The PID loop at rest.
    #[serde(skip)]
    pub loop_at_rest: LoopParts,
}

/// Which loop a response is computed for: the library's one controller kind (PID alone, PID +
/// LQ with the full state measured, PID + LQG with the Kalman filter's estimate; its `label`
/// names them, its `label_for` by the rotor file's radial law).
pub use crate::control::ControllerKind as LoopController;

/// The LQ gain and the Kalman gain scheduled at the speeds of a grid (increasing), Hz.
#[derive(Clone, Debug, Default)]
pub struct GainTable {
    pub speeds_hz: Vec<f64>,
    pub k: Vec<Mat<f64>>,
    pub l: Vec<Mat<f64>>,
}

/// The gain tables of the design: on the design model (the closed-loop Campbell diagrams and
/// PID + LQ), and the DSP's (its LQ gain on the chain-free model and its filter gain: the
/// discrete `L_d` for a sampled loop, else the continuous `L`) for PID + LQG on the loop as
/// built; the same table twice with an ideal chain.
#[derive(Clone, Debug, Default)]
pub struct ScheduledGains {
    pub design: GainTable,
    pub dsp: GainTable,
}

impl GainTable {
    /// `(K, L)` at `speed_hz`, linear between the grid speeds, held outside.
    pub fn at(&self, speed_hz: f64) -> Option<(Mat<f64>, Mat<f64>)> {
        if self.speeds_hz.is_empty() {
            return None;
        }
        let ([j, up], w) = crate::closedloop::schedule::grid_ends(&self.speeds_hz, speed_hz);
        let lerp = |m: &[Mat<f64>]| crate::closedloop::schedule::lerp(&m[j], &m[up], w);
        Some((lerp(&self.k), lerp(&self.l)))
    }
}

/// `2π f` of each frequency (Hz → rad/s).
fn radians(hz: &[f64]) -> Vec<f64> {
    hz.iter().map(|f| 2.0 * PI * f).collect()
}

/// Keeps the worst (largest sensitivity peak) of `best` and `new`.
fn worse(best: &mut Option<AxisVerdict>, new: Option<AxisVerdict>) {
    if let Some(n) = new {
        if best
            .as_ref()
            .is_none_or(|b| n.stability.sensitivity_peak > b.stability.sensitivity_peak)
        {
            *best = Some(n);
        }
    }
}

/// `S_kk` at the sensor of the PID + LQG loop (module doc) of axis `axis`, as a SISO system from
/// the excitation `v_k` to the measured signal `y_m,k`.
pub fn lqg_sensitivity(
    a: &Augmented,
    k: &Mat<f64>,
    l: &Mat<f64>,
    axis: usize,
) -> Result<StateSpace, DesignError> {
    let closed = lqg_closed(a, a, k, l)?;
    let (n, np) = (a.n_states(), a.n_plant());
    let total = closed.nstates();
    if total != n + np {
        return Err(DesignError::StateCount {
            what: "LQG loop (the augmented system and the plant estimate)",
            got: total,
            expected: n + np,
        });
    }
    let bi_di = &a.b_i * &a.d_i;
    let b = Mat::from_fn(total, 1, |i, _| {
        if i < n {
            -a.b_u[(i, axis)]
        } else {
            l[(i - n, axis)] - bi_di[(i - n, axis)]
        }
    });
    let c = Mat::from_fn(1, total, |_, j| if j < n { a.c[(axis, j)] } else { 0.0 });
    Ok(StateSpace::new(
        closed.a().to_owned(),
        b,
        c,
        Mat::from_fn(1, 1, |_, _| 1.0),
        None,
    )?)
}

/// The one-to-one pairs `(m_0, m_1)` of the modes of two neighbouring Campbell points
/// ([`super::follow`]: nearest in the complex plane first; at rest the x and y copies of a mode
/// are one repeated pole that continues into both its branches).
fn followed<'a>(
    p0: &'a SpeedPoint,
    p1: &'a SpeedPoint,
) -> Vec<(&'a ClosedLoopMode, &'a ClosedLoopMode)> {
    let plane = |m: &ClosedLoopMode| s_plane(m.frequency_hz, m.damping_ratio);
    let s0: Vec<c64> = p0.modes.iter().map(plane).collect();
    let s1: Vec<c64> = p1.modes.iter().map(plane).collect();
    let (kept, capacity) = if p0.speed_hz == 0.0 {
        at_rest(&s0)
    } else {
        ((0..s0.len()).collect(), vec![1; s0.len()])
    };
    let step = p1.speed_hz - p0.speed_hz;
    one_to_one(kept.len(), s1.len(), &capacity, |i, j| {
        let (a, b) = (s0[kept[i]], s1[j]);
        within_reach(a, b, step).then_some((0, (a - b).norm()))
    })
    .into_iter()
    .map(|(i, j)| (&p0.modes[kept[i]], &p1.modes[j]))
    .collect()
}

/// Closed-loop critical speeds of one Campbell diagram (module doc).
pub fn crossings(points: &[SpeedPoint]) -> Vec<ClosedLoopCritical> {
    let mut out: Vec<ClosedLoopCritical> = Vec::new();
    for w in points.windows(2) {
        let (s0, s1) = (w[0].speed_hz, w[1].speed_hz);
        for (m0, m1) in followed(&w[0], &w[1]) {
            let (g0, g1) = (m0.frequency_hz - s0, m1.frequency_hz - s1);
            if g0 <= 0.0 || g1 > 0.0 {
                continue;
            }
            let t = g0 / (g0 - g1);
            let c = ClosedLoopCritical {
                speed_hz: s0 + t * (s1 - s0),
                damping_ratio: m0.damping_ratio + t * (m1.damping_ratio - m0.damping_ratio),
                frequency_slope: (m1.frequency_hz - m0.frequency_hz) / (s1 - s0),
                whirl: None,
            };
            if out
                .iter()
                .all(|o| (o.speed_hz / c.speed_hz - 1.0).abs() > 1e-9)
            {
                out.push(c);
            }
        }
    }
    out.sort_by(|a, b| a.speed_hz.total_cmp(&b.speed_hz));
    out
}

impl Designer<'_> {
    /// The sensitivity grid (Hz), below the Nyquist frequency for a sampled loop.
    fn acceptance_grid(&self) -> Vec<f64> {
        let [s0, s1] = self.options.sensitivity_grid_hz;
        let nyquist = self.chain.sample_rate_hz.unwrap_or(f64::INFINITY) * 0.5;
        let top = s1.min(0.999 * nyquist);
        log_grid(s0, top.max(1.01 * s0), self.options.sensitivity_points)
    }

    /// The exact loop of the PID alone at one speed (axis plant, controllers, chains).
    fn pid_loop(&self, speed_hz: f64) -> Result<LoopTransfer, DesignError> {
        let e = self.pid_loop_parts(speed_hz)?;
        Ok(LoopTransfer::new(&e.plant, &e.controller, &e.chain)?)
    }

    /// The parts of the PID loop (`Designer::pid_loop`): axis plant, block-diagonal controller,
    /// chains.
    pub fn pid_loop_parts(&self, speed_hz: f64) -> Result<LoopParts, DesignError> {
        let plant = rotor_plant(&self.lin, self.spec, 2.0 * PI * speed_hz, PlantKind::Amb)?;
        Ok(LoopParts {
            plant: axis_plant(&plant, &self.axes, false)?,
            controller: self.pid_controller()?,
            chain: self.chain.clone(),
        })
    }

    /// The verdict of every axis at one speed on the exact loop `lt` (PID alone's, or PID +
    /// LQG's); `grid`: its `S_kk` over `hz` per axis ([`LoopTransfer::axis_sensitivities`],
    /// one evaluation of the loop for all axes), the refinements between grid points evaluated
    /// axis by axis.
    fn pid_verdicts(
        &self,
        lt: &LoopTransfer,
        speed_hz: f64,
        hz: &[f64],
        grid: &[Vec<c64>],
    ) -> Result<Vec<Option<AxisVerdict>>, DesignError> {
        (0..self.axes.len())
            .map(|k| {
                let mut on_grid = Some(&grid[k]);
                let st = axis_stability(hz, |f: &[f64]| {
                    if let Some(g) = on_grid.take().filter(|_| f == hz) {
                        return Ok(g
                            .iter()
                            .map(|&s| LoopTransfer::loop_of_sensitivity(s))
                            .collect());
                    }
                    let w: Vec<f64> = f.iter().map(|v| 2.0 * PI * v).collect();
                    lt.axis_loop(k, &w)
                })?;
                Ok(st.map(|stability| AxisVerdict {
                    axis: self.axes[k].name.clone(),
                    speed_hz,
                    stability,
                }))
            })
            .collect()
    }

    /// The PID + LQG verdict of every axis at `speed_hz`: the exact loop (delay, sampling) of
    /// [`Designer::lqg_loop_controller`] (for a sampled loop the DSP's own difference equations)
    /// around the plant and chains of PID alone's.
    fn lqg_verdicts(
        &self,
        speed_hz: f64,
        weight: f64,
        est: &Estimator,
        hz: &[f64],
    ) -> Result<Vec<Option<AxisVerdict>>, DesignError> {
        let parts = self.pid_loop_parts(speed_hz)?;
        let ctrl = self.lqg_loop_controller(speed_hz, weight, est)?;
        let lt = LoopTransfer::new(&parts.plant, &ctrl, &parts.chain)?;
        let grid = lt.axis_sensitivities(&radians(hz))?;
        self.pid_verdicts(&lt, speed_hz, hz, &grid)
    }

    /// The crossings of the three closed-loop Campbell diagrams (PID, PID + LQ, PID + LQG),
    /// each with its whirl.
    fn classified(
        &self,
        campbell: [&[SpeedPoint]; 3],
        gains: &GainTable,
    ) -> Result<[Vec<ClosedLoopCritical>; 3], DesignError> {
        let mut out = campbell.map(crossings);
        for (list, ctrl) in
            out.iter_mut()
                .zip([LoopController::Pid, LoopController::Lq, LoopController::Lqg])
        {
            for c in list.iter_mut() {
                c.whirl = self.crossing_whirl(c, ctrl, gains)?;
            }
        }
        Ok(out)
    }

    /// The whirl of a crossing: the closed-loop mode nearest `λ = −ζω/√(1 − ζ²) + jω`,
    /// `ω = 2π × speed` (its damped frequency equals the speed there), and its rotor
    /// displacements `q_x`, `q_y` (the plant's x- and y-plane coordinates, paired): with
    /// `x = Re(v_x e^{λt})`, `y = Re(v_y e^{λt})`, `x = cos ωt, y = sin ωt` (turning from x to y)
    /// has `v_y = −j v_x`, so `Σ Im(v̄_x v_y) < 0`. That is forward whirl in the plant's
    /// convention (the spin's sense); checked against the FE Campbell's whirl and the gyroscopic
    /// split of the conical mode in `tests/suite/design_acceptance.rs`.
    fn crossing_whirl(
        &self,
        c: &ClosedLoopCritical,
        ctrl: LoopController,
        gains: &GainTable,
    ) -> Result<Option<Whirl>, DesignError> {
        let a = self.augmented(c.speed_hz)?;
        let sys = match (ctrl, gains.at(c.speed_hz)) {
            (LoopController::Lq, Some((k, _))) => a.closed_system(Some(&k))?,
            (LoopController::Lqg, Some((k, l))) => lqg_closed(&a, &a, &k, &l)?,
            _ => a.closed_system(None)?,
        };
        let Ok((ev, v)) = balanced_eigen(sys.a()) else {
            return Ok(None);
        };
        let w = 2.0 * PI * c.speed_hz;
        let z = c.damping_ratio.clamp(-0.99, 0.99);
        let target = c64::new(-z * w / (1.0 - z * z).sqrt(), w);
        let Some(k) = (0..ev.len())
            .filter(|&k| ev[k].im > 0.0)
            .min_by(|&i, &j| (ev[i] - target).norm().total_cmp(&(ev[j] - target).norm()))
        else {
            return Ok(None);
        };
        let nq = a.plant_states.len() / 2;
        let p = nq / 2;
        let turn: f64 = (0..p)
            .map(|i| {
                let (x, y) = (v[(a.plant_states[i], k)], v[(a.plant_states[p + i], k)]);
                (x.conj() * y).im
            })
            .sum();
        Ok(Some(if turn < 0.0 {
            Whirl::Forward
        } else {
            Whirl::Backward
        }))
    }

    /// Stage 4's acceptance checks (module doc); `campbell` per controller (PID, LQ, LQG).
    pub(super) fn acceptance(
        &self,
        crit: &CriticalSpeeds,
        weight: f64,
        est: &Estimator,
        speeds_hz: &[f64],
        campbell: [&[SpeedPoint]; 3],
        gains: &ScheduledGains,
    ) -> Result<Acceptance, DesignError> {
        let hz = self.acceptance_grid();
        let na = self.axes.len();
        let (mut pid, mut lqg) = (vec![None; na], vec![None; na]);
        let mut curves = Vec::new();
        for s in std::iter::once(0.0).chain(crit.speeds_hz.iter().copied()) {
            let lt = self.pid_loop(s)?;
            let grid = lt.axis_sensitivities(&radians(&hz))?;
            if s == 0.0 {
                curves = grid
                    .iter()
                    .map(|g| g.iter().map(|v| v.norm()).collect())
                    .collect();
            }
            for (b, n) in pid.iter_mut().zip(self.pid_verdicts(&lt, s, &hz, &grid)?) {
                worse(b, n);
            }
            for (b, n) in lqg.iter_mut().zip(self.lqg_verdicts(s, weight, est, &hz)?) {
                worse(b, n);
            }
        }
        let top = speeds_hz.iter().copied().fold(0.0, f64::max);
        let (mut unbalance, mut api617) = (None, [Vec::new(), Vec::new(), Vec::new()]);
        if top > 0.0 {
            for (i, c) in [LoopController::Pid, LoopController::Lqg, LoopController::Lq]
                .into_iter()
                .enumerate()
            {
                let (u, p) = self.api617(top, c, gains)?;
                unbalance = Some(u);
                api617[i] = p;
            }
        }
        let [api617, api617_lqg, api617_lq] = api617;
        Ok(Acceptance {
            pid: ControllerVerdict { axes: pid },
            lqg: ControllerVerdict { axes: lqg },
            sampled: self.chain.is_sampled(),
            sensitivity_hz: hz,
            pid_sensitivity_at_rest: curves,
            unbalance_g_mm: unbalance,
            api617,
            api617_lqg,
            api617_lq,
            closed_loop_critical_speeds: self.classified(campbell, &gains.design)?,
            loop_at_rest: self.pid_loop_parts(0.0)?,
        })
    }
}
