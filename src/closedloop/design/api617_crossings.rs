//! The API 617 separation check at the critical speeds of the machine: per controller, one row
//! at each of its closed-loop crossings with 1× ([`MachineCriticals`]), forward and backward
//! (a forward and a backward crossing a fraction of a hertz apart are two rows, each with its
//! whirl), for any controller kind of the rotor file.
//!
//! The amplification factor of a row is the API 617 unbalance response's (`api617.rs`: the
//! test unbalance rotating forward, in phase and in anti-phase) when that response has a peak
//! at a forward crossing (the forward unbalance excites forward whirl): a peak of the same
//! controller within the crossing's half-power band, `|N_peak − N_c| ≤ b N_c` with
//! `b = ζ` clamped to [`MIN_BAND`, `MAX_BAND`] (a lightly damped mode's half-power points lie
//! at `N_c (1 ± ζ)`), the nearest one. A crossing the forward unbalance does not excite (a
//! backward one, or one whose peak another hides) gets the single mode's `AF = 1/(2ζ)`
//! (`N_c/(N_2 − N_1)` with `N_2 − N_1 = 2ζ N_c`), stated as such. A crossing with `ζ ≤ 0`
//! (the loop unstable there: its response is no steady state) has none, and the separation
//! check then requires the standard's largest margin ([`crate::standards::separation`]).
//!
//! *The linear range.* Each row of PID alone and PID + LQG carries the 1× control current of
//! every AMB under the same test unbalance, the largest over its axes and both placements, on
//! a grid across the crossing's band (at least [`MIN_BAND`] either side): the loop as built's
//! steady 1× sensor displacements `y` ([`DisturbanceLoop`]) on the whole rotor the crossings
//! were found on ([`Designer::crossing_rotor`]; the design model when there is none), the
//! controller as the DSP runs it `K(z = e^{jΩT})` (or `K(jΩ)` when analog), the hold's share
//! of the held sequence at `Ω` ([`zoh_fundamental`]) and the amplifier's and sensor's lags:
//! `|i_k| = |A_k(jΩ)| |H₀(Ω)| |S_k(jΩ)| |Σ_j K_kj y_j|` (a delay on every axis alike changes no
//! modulus; the sampled sequence is taken as its fundamental, the aliases of the held signal
//! being attenuated by the plant's roll-off). Where it exceeds the AMB's bias the row flags
//! it (`current_beyond_bias`) with the speeds of the grid where it does: the AMB's force is no
//! longer linear in the current there. PID + LQ (ideal, on the design model's full state) has
//! none.

use super::api617::UnbalancePeak;
use super::exact::axis_plant;
use super::whole_campbell::{MachineCritical, MachineCriticals};
use super::{DesignError, Designer, GainTable, LoopController};
use crate::closedloop::modal_plant::ModalRotor;
use crate::control::{zoh_fundamental, DisturbanceLoop};
use crate::input::OperatingRange;
use crate::modal::Whirl;
use crate::plant::{rotor_plant, PlantKind};
use crate::standards::{separation, unbalance_g_mm, ResponsePeak, SeparationCheck};
use crate::statespace::StateSpace;
use faer::c64;
use serde::Serialize;
use std::f64::consts::PI;

/// The narrowest band (relative to the crossing speed) a response peak is matched in.
pub const MIN_BAND: f64 = 0.02;
/// The widest: beyond it a heavily damped mode's peak is no longer near its crossing.
pub const MAX_BAND: f64 = 0.2;
/// Speeds of the grid across a crossing's band on which the 1× control current is computed.
pub const CURRENT_SPEEDS: usize = 21;

/// An AMB whose 1× control current near a crossing exceeds its bias current (an AMB given by
/// its current gain and negative stiffness alone has no bias to compare with).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurrentBeyondBias {
    pub amb: String,
    pub bias_current_a: f64,
    /// The largest 1× control current amplitude on the grid, A, and its speed, Hz.
    pub peak_current_a: f64,
    pub peak_speed_hz: f64,
    /// The lowest and highest grid speed where the current exceeds the bias, Hz.
    pub speed_range_hz: [f64; 2],
}

/// Where a row's amplification factor comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AmplificationSource {
    /// The API 617 unbalance response's peak at the crossing.
    Response,
    /// `1/(2ζ)` of the crossing's pole (the unbalance response has no peak there).
    Damping,
    /// None: the pole is not damped at the crossing.
    None,
}

/// One API 617 row at a closed-loop crossing.
#[derive(Clone, Debug, Serialize)]
pub struct CrossingCheck {
    #[serde(flatten)]
    pub crossing: MachineCritical,
    pub amplification_source: AmplificationSource,
    /// The separation check at the crossing speed with that amplification factor.
    pub check: SeparationCheck,
    /// The response peak matched (speed, Hz), when there is one.
    pub response_peak_hz: Option<f64>,
    /// The largest 1× control current of each AMB (file order) across the crossing under the
    /// test unbalance, A (module doc); empty for PID + LQ and for an undamped crossing.
    pub control_current_a: Vec<f64>,
    /// The AMBs whose 1× control current there exceeds the bias, with the speeds.
    pub current_beyond_bias: Vec<CurrentBeyondBias>,
    /// The loop as built is unstable at the crossing speed: the row is no separation of a
    /// stable loop's resonance (set by the design's verdicts).
    pub loop_unstable: bool,
}

/// The rows of every controller: PID alone, PID + LQ (ideal, design model), PID + LQG.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Api617Crossings {
    pub pid: Vec<CrossingCheck>,
    pub lq: Vec<CrossingCheck>,
    pub lqg: Vec<CrossingCheck>,
}

/// The row of crossing `c` given its controller's response peaks `peaks` (module doc).
pub fn crossing_check(
    c: &MachineCritical,
    peaks: &[UnbalancePeak],
    range: Option<&OperatingRange>,
) -> CrossingCheck {
    let band = c.damping_ratio.clamp(MIN_BAND, MAX_BAND) * c.speed_hz;
    let excited = c.whirl != Some(Whirl::Backward) && c.damping_ratio > 0.0;
    let matched = peaks
        .iter()
        .filter(|_| excited)
        .filter(|p| p.check.amplification_factor.is_some())
        .filter(|p| (p.check.speed_hz - c.speed_hz).abs() <= band)
        .min_by(|a, b| {
            (a.check.speed_hz - c.speed_hz)
                .abs()
                .total_cmp(&(b.check.speed_hz - c.speed_hz).abs())
        });
    let (af, source) = match matched {
        Some(p) => (p.check.amplification_factor, AmplificationSource::Response),
        None if c.damping_ratio > 0.0 => {
            (Some(0.5 / c.damping_ratio), AmplificationSource::Damping)
        }
        None => (None, AmplificationSource::None),
    };
    let peak = ResponsePeak {
        speed_hz: c.speed_hz,
        amplitude: matched.map_or(0.0, |p| p.amplitude_m),
        amplification_factor: af,
        half_power_hz: None,
    };
    CrossingCheck {
        crossing: *c,
        amplification_source: source,
        check: separation(&peak, range),
        response_peak_hz: matched.map(|p| p.check.speed_hz),
        control_current_a: Vec::new(),
        current_beyond_bias: Vec::new(),
        loop_unstable: false,
    }
}

impl Api617Crossings {
    /// The rows of every controller's crossings `critical` with its response peaks
    /// `[pid, lq, lqg]`.
    pub fn of(
        critical: &MachineCriticals,
        peaks: [&[UnbalancePeak]; 3],
        range: Option<&OperatingRange>,
    ) -> Self {
        let rows = |list: &[MachineCritical], p: &[UnbalancePeak]| {
            list.iter().map(|c| crossing_check(c, p, range)).collect()
        };
        Self {
            pid: rows(&critical.pid, peaks[0]),
            lq: rows(&critical.lq, peaks[1]),
            lqg: rows(&critical.lqg, peaks[2]),
        }
    }
}

impl Designer<'_> {
    /// The 1× control current amplitude of each AMB at `speed_hz` (the largest over its axes
    /// and both placements) under the unbalance `u_kg_m`, A, with `ctrl` (PID alone or PID +
    /// LQG with the DSP's gains `dsp`) on the loop as built around `rotor` (None: the design
    /// model) (module doc).
    pub fn one_x_currents(
        &self,
        rotor: Option<&ModalRotor>,
        speed_hz: f64,
        (ctrl, dsp): (LoopController, &GainTable),
        u_kg_m: f64,
    ) -> Result<Vec<f64>, DesignError> {
        let omega = 2.0 * PI * speed_hz;
        let (in_loop, as_run): (StateSpace, StateSpace) = match ctrl {
            LoopController::Lqg => {
                let c = self.lqg_from_table(speed_hz, dsp)?;
                (c.clone(), c)
            }
            _ => (self.pid_controller()?, self.pid_as_run()?),
        };
        let plant = match rotor {
            Some(r) => r.plant(self.spec, omega)?,
            None => rotor_plant(&self.lin, self.spec, omega, PlantKind::Amb)?,
        };
        let na = self.axes.len();
        let plant = axis_plant(&plant, &self.axes, true)?;
        let names = plant.inputs()[na..].to_vec();
        let h = DisturbanceLoop::new(&plant, na, &in_loop, &self.chain)?
            .response(&[omega])?
            .remove(0);
        let k = match as_run.dt() {
            Some(t) => as_run.evaluate(c64::from_polar(1.0, omega * t))?,
            None => as_run.evaluate(c64::new(0.0, omega))?,
        };
        let hold = self
            .chain
            .sample_time_s()
            .map_or(1.0, |t| zoh_fundamental(omega, t).norm());
        let lag =
            |f: Option<f64>| f.map_or(1.0, |f| 1.0 / c64::new(1.0, omega / (2.0 * PI * f)).norm());
        let n = self.spec.ambs.len();
        let f = u_kg_m / n as f64 * omega * omega;
        let mut out = vec![0.0f64; n];
        for anti in [false, true] {
            let mut force = vec![c64::new(0.0, 0.0); names.len()];
            for (j, amb) in self.spec.ambs.iter().enumerate() {
                let sign = if anti && j % 2 == 1 { -f } else { f };
                for (d, v) in [("x", c64::new(sign, 0.0)), ("y", c64::new(0.0, -sign))] {
                    if let Some(col) = names
                        .iter()
                        .position(|x| *x == format!("f_{}_{d}", amb.name))
                    {
                        force[col] = v;
                    }
                }
            }
            let y: Vec<c64> = (0..na)
                .map(|r| (0..names.len()).map(|j| h[(r, j)] * force[j]).sum())
                .collect();
            for (a, axis) in self.axes.iter().enumerate() {
                let cmd: c64 = (0..na).map(|j| k[(a, j)] * y[j]).sum();
                let chain = &self.loops[a].chain;
                let i = lag(chain.amplifier_bandwidth_hz)
                    * hold
                    * lag(chain.sensor_bandwidth_hz)
                    * cmd.norm();
                out[axis.amb_index] = out[axis.amb_index].max(i);
            }
        }
        Ok(out)
    }

    /// The 1× control currents of the row `row` of `ctrl` across its crossing's band (module
    /// doc) and the AMBs beyond their bias there.
    fn row_currents(
        &self,
        row: &mut CrossingCheck,
        rotor: Option<&ModalRotor>,
        ctrl: (LoopController, &GainTable),
        u_kg_m: f64,
    ) -> Result<(), DesignError> {
        let c = &row.crossing;
        if c.damping_ratio <= 0.0 {
            return Ok(());
        }
        let b = c.damping_ratio.clamp(MIN_BAND, MAX_BAND) * c.speed_hz;
        let grid: Vec<f64> = (0..CURRENT_SPEEDS)
            .map(|i| c.speed_hz - b + 2.0 * b * i as f64 / (CURRENT_SPEEDS - 1) as f64)
            .filter(|s| *s > 0.0)
            .collect();
        let per_speed = grid
            .iter()
            .map(|&s| self.one_x_currents(rotor, s, ctrl, u_kg_m))
            .collect::<Result<Vec<_>, _>>()?;
        for (j, amb) in self.spec.ambs.iter().enumerate() {
            let bias = amb.circuit.as_ref().map_or(0.0, |m| m.bias_current);
            let (mut peak, mut at) = (0.0f64, c.speed_hz);
            let mut beyond: Vec<f64> = Vec::new();
            for (s, i) in grid.iter().zip(&per_speed) {
                if i[j] > peak {
                    (peak, at) = (i[j], *s);
                }
                if bias > 0.0 && i[j] > bias {
                    beyond.push(*s);
                }
            }
            row.control_current_a.push(peak);
            if let (Some(lo), Some(hi)) = (beyond.first(), beyond.last()) {
                row.current_beyond_bias.push(CurrentBeyondBias {
                    amb: amb.name.clone(),
                    bias_current_a: bias,
                    peak_current_a: peak,
                    peak_speed_hz: at,
                    speed_range_hz: [*lo, *hi],
                });
            }
        }
        Ok(())
    }

    /// The 1× control currents of the rows of PID alone and PID + LQG (module doc) under the
    /// API 617 test unbalance for the speeds up to `top_hz`, with the DSP's gains `dsp`, on the
    /// whole rotor the crossings were found on (None: the design model).
    pub fn with_control_currents(
        &self,
        mut rows: Api617Crossings,
        top_hz: f64,
        dsp: &GainTable,
        rotor: Option<&ModalRotor>,
    ) -> Result<Api617Crossings, DesignError> {
        use rayon::prelude::*;
        let n_max = self
            .spec
            .operating
            .as_ref()
            .map_or(top_hz, |r| r.max_speed_hz);
        let u_kg_m = unbalance_g_mm(self.mass_kg, n_max) * 1e-6;
        for (list, ctrl) in [
            (&mut rows.pid, LoopController::Pid),
            (&mut rows.lqg, LoopController::Lqg),
        ] {
            list.par_iter_mut()
                .try_for_each(|row| self.row_currents(row, rotor, (ctrl, dsp), u_kg_m))?;
        }
        Ok(rows)
    }
}
