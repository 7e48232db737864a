//! The sampled-data loop: at every sample `t_k = k T` the controller reads the sensors (through
//! the sensor lag of the chain) and the speed and sets the current commands; each command is
//! held (zero-order hold) and reaches the amplifier after the chain's delay, while the
//! nonlinear rotor is integrated over `T` by RK4 steps of `h ≤ T / n` (the sample is split where
//! a delayed command switches), the chain's first-order lags stepped exactly over each RK4 step
//! ([`super::lags`]: the amplifier's current in closed form, the sensor's reading by the exact
//! kernel against the rotor's stages).
//!
//! Inner step: `h = T / n`, the fewest steps with `ω_fast h ≤ 0.4` ([`MAX_OMEGA_H`]), `ω_fast`
//! the fastest motion retained: the highest free-rotor frequency of the linear EROM at the top
//! speed and, for the samples that start with a backup station beyond half its clearance, the contact
//! frequency `√(k / m_eff)` of each backup bearing (`m_eff` from
//! [`NonlinearRotor::inverse_mass_at`]). RK4 is stable to `|λh| ≈ 2.8` on both axes; the bound
//! is set by accuracy. For an undamped oscillator RK4's amplification factor per step is
//! `1 − (ωh)⁶/144` and its phase error `(ωh)⁵/120`: a numerical damping ratio `(ωh)⁵/144`
//! ≤ 7·10⁻⁵ and a relative frequency error `(ωh)⁴/120` ≤ 2·10⁻⁴ at `ωh = 0.4`, far below the
//! modal damping and the closed loop's. The unbalance forcing (≤ the top speed) and the modes
//! near the critical speeds have `ωh` smaller still (their errors fall as `(ωh)⁴`). On the
//! example at 10 kHz, `ω_fast h = 2π·589 Hz·10⁻⁴ s = 0.37`: one step per sample (three near a
//! backup bearing, 1289 Hz); 1, 2 and 4 steps give the LQG run-up's largest displacement and
//! peak amplitudes to 5·10⁻⁵ relative (BENCHMARKS.md, "Time simulation").
//! Nothing is allocated per sample: the multibody right-hand side, the controller step and the
//! recording write into buffers made before the loop (the histories are reserved in full).

use super::contact::{Sample, TouchdownLog};
pub use super::contact::{Touchdown, Whirl};
use super::controller::DigitalController;
use super::rotor::NonlinearRotor;
use super::SimError;
use crate::multibody::{rk4_step_into, Rk4Work};
use std::f64::consts::PI;

mod history;
mod isa;
pub use history::{GapExit, History, RunResult};
pub use isa::InstructionSet;

/// The prescribed speed: from `start_hz`, rising at `rate_hz_per_s` up to `end_hz`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SpeedProfile {
    pub start_hz: f64,
    pub end_hz: f64,
    pub rate_hz_per_s: f64,
}

impl SpeedProfile {
    pub fn constant(hz: f64) -> Self {
        Self {
            start_hz: hz,
            end_hz: hz,
            rate_hz_per_s: 0.0,
        }
    }

    /// A coast-down from `start_hz` at `rate_hz_per_s` (> 0) to `end_hz` (< `start_hz`).
    pub fn coast_down(start_hz: f64, end_hz: f64, rate_hz_per_s: f64) -> Self {
        Self {
            start_hz,
            end_hz,
            rate_hz_per_s,
        }
    }

    /// Spin acceleration (rad/s²) at time t: `±2π rate` towards `end_hz` until it is reached.
    pub fn acceleration(&self, t: f64) -> f64 {
        if self.rate_hz_per_s > 0.0 && t < self.ramp_time() {
            2.0 * PI * self.rate_hz_per_s * (self.end_hz - self.start_hz).signum()
        } else {
            0.0
        }
    }

    pub fn ramp_time(&self) -> f64 {
        if self.rate_hz_per_s > 0.0 {
            (self.end_hz - self.start_hz).abs() / self.rate_hz_per_s
        } else {
            0.0
        }
    }

    /// The speed at time t, Hz.
    pub fn speed_at(&self, t: f64) -> f64 {
        let ramp = self.ramp_time();
        self.start_hz + (self.end_hz - self.start_hz).signum() * self.rate_hz_per_s * t.min(ramp)
    }
}

/// What to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub duration_s: f64,
    pub speed: SpeedProfile,
    /// Initial offset of the rotor centre (m).
    pub offset: (f64, f64),
    /// Lift-off: the position reference of every sensor signal falls linearly from the initial
    /// offset to the centre over this time (s); 0 asks for the centre at once (a step).
    pub lift_ramp_s: f64,
    /// Keep every `record_every`-th sample in the history (1: all).
    pub record_every: usize,
    /// Inner RK4 steps per sample (None: from the fastest motion, module doc), the same with
    /// and without contact.
    pub substeps: Option<usize>,
    /// The amplifiers lose power at this time (s): every coil current is zero from then on.
    pub power_loss_s: Option<f64>,
    /// Per axis, a constant current the DSP adds to its command (A): the static current that
    /// holds a horizontal rotor's weight (empty: none).
    pub static_current_a: Vec<f64>,
}

impl RunOptions {
    /// A positive finite duration, and a static current per axis (`na`) or none.
    fn check(&self, na: usize) -> Result<(), SimError> {
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(SimError::BadValue {
                what: "the duration",
                must: "positive",
                value: self.duration_s,
                unit: "s",
            });
        }
        if !(self.static_current_a.is_empty() || self.static_current_a.len() == na) {
            return Err(SimError::StaticCurrents {
                currents: self.static_current_a.len(),
                axes: na,
            });
        }
        Ok(())
    }
}

/// The largest `ω h` of the fastest retained motion (module doc).
pub const MAX_OMEGA_H: f64 = 0.4;

/// The inner step count for a sample time `t`: the fewest `n` with `2π f_fast t / n ≤ 0.4`.
pub fn substeps(t: f64, fastest_hz: f64) -> usize {
    let z = 2.0 * PI * fastest_hz * t / MAX_OMEGA_H;
    ((z * (1.0 - 1e-12)).ceil() as usize).max(1)
}

/// The command delay of each axis as whole samples `d` and a fraction `f` (s, `0 ≤ f < T`):
/// `τ = d T + f` (a fraction within 1e-12 T of a whole sample counts as whole).
fn split_delay(tau: f64, t: f64) -> (usize, f64) {
    let q = tau / t;
    let whole = (q + 1e-12).floor();
    let frac = ((q - whole) * t).max(0.0);
    (whole as usize, if frac < 1e-12 * t { 0.0 } else { frac })
}

/// The held commands of every axis: the last `d + 2` commands of each, newest first, and the
/// delay split of each axis (module doc).
struct Commands {
    queue: Vec<Vec<f64>>,
    delays: Vec<(usize, f64)>,
    /// The delay fractions within a sample, increasing, then `T`.
    breaks: Vec<f64>,
    applied: Vec<f64>,
}

impl Commands {
    fn new(ctrl: &DigitalController, na: usize, t_s: f64) -> Self {
        let delays: Vec<(usize, f64)> = (0..na)
            .map(|k| split_delay(ctrl.chain.axis(k).delay_s, t_s))
            .collect();
        let depth = delays.iter().map(|d| d.0 + 2).max().unwrap_or(2);
        let mut breaks: Vec<f64> = delays.iter().map(|d| d.1).filter(|&f| f > 0.0).collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        breaks.push(t_s);
        Self {
            queue: vec![vec![0.0; depth]; na],
            delays,
            breaks,
            applied: vec![0.0; na],
        }
    }

    #[inline(always)]
    fn push(&mut self, a: usize, c: f64) {
        self.queue[a].rotate_right(1);
        self.queue[a][0] = c;
    }

    /// Sets `applied` to the commands held from `t0` into the sample.
    #[inline(always)]
    fn at(&mut self, t0: f64) {
        for (a, q) in self.queue.iter().enumerate() {
            let (d, f) = self.delays[a];
            self.applied[a] = if f > 0.0 && t0 < f { q[d + 1] } else { q[d] };
        }
    }
}

/// Sets each backup's friction regularisation for a sample with contact steps `h`
/// ([`super::contact::slip_scale`]): the normal force it can reach is bounded by the penalty
/// law at the station's radius after a sample at its present speed.
#[inline(always)]
fn set_slip_scales(rotor: &mut NonlinearRotor, x: &[f64], h: f64, t_s: f64) {
    rotor.observe(x);
    for b in 0..rotor.backups.len() {
        let (px, py) = rotor.backup_position(b);
        let v = rotor.backup_speed(x, b);
        let bb = &rotor.backups[b];
        let reach = px.hypot(py) + v * t_s - bb.clearance;
        let peak = (bb.stiffness * reach.max(0.0) + bb.damping * v).max(rotor.contact[b]);
        rotor.slip_scale[b] = super::contact::slip_scale(bb, peak, h, rotor.backup_inverse_mass[b]);
    }
}

/// Runs the controller `ctrl` on `rotor` (its state reset) as `opt` says; `fastest_hz`: the
/// fastest free motion and the fastest contact motion (Hz). The chain is the controller's: each
/// axis' command reaches its amplifier `τ` after the sample that computed it (over a sample,
/// the command of sample `k − d − 1` until `t_k + f`, then that of `k − d`). The loop runs on
/// [`InstructionSet::detected`].
pub fn run(
    rotor: &mut NonlinearRotor,
    ctrl: &mut DigitalController,
    opt: &RunOptions,
    fastest_hz: (f64, f64),
    progress: impl FnMut(usize, usize),
) -> Result<RunResult, SimError> {
    let job = Job {
        rotor,
        ctrl,
        opt,
        fastest_hz,
    };
    #[cfg(target_arch = "x86_64")]
    if InstructionSet::detected() == InstructionSet::Avx2 {
        // SAFETY: `detected` gives AVX2 only where the CPU has it.
        return unsafe { isa::loop_avx2(job, progress) };
    }
    isa::loop_baseline(job, progress)
}

/// What [`run`] is given (its arguments but the progress callback).
struct Job<'a> {
    rotor: &'a mut NonlinearRotor,
    ctrl: &'a mut DigitalController,
    opt: &'a RunOptions,
    fastest_hz: (f64, f64),
}

/// The body of [`run`], inlined into each instruction set's copy of the loop, with that copy's
/// right-hand side `E` ([`InstructionSet`]).
#[inline(always)]
fn sample_loop<E: isa::Rhs>(
    job: Job<'_>,
    mut progress: impl FnMut(usize, usize),
) -> Result<RunResult, SimError> {
    let Job {
        rotor,
        ctrl,
        opt,
        fastest_hz,
    } = job;
    let t_s = 1.0 / ctrl.sample_rate_hz;
    let na = rotor.n_axes();
    opt.check(na)?;
    let steps = crate::input::limits::simulation_steps(opt.duration_s, ctrl.sample_rate_hz)?;
    // The chain's first-order lags are stepped exactly (`super::lags`): they set no bound.
    let free_hz = fastest_hz.0;
    let n_free = opt.substeps.unwrap_or_else(|| substeps(t_s, free_hz));
    let n_contact = opt
        .substeps
        .unwrap_or_else(|| substeps(t_s, free_hz.max(fastest_hz.1)));
    ctrl.reset();
    rotor.power_lost = false;
    let omega0 = 2.0 * PI * opt.speed.start_hz;
    let mut x = rotor.initial_state(omega0, opt.offset.0, opt.offset.1)?;
    let static_a: Vec<f64> = (0..na)
        .map(|a| opt.static_current_a.get(a).copied().unwrap_or(0.0))
        .collect();
    if opt.offset == (0.0, 0.0) && !opt.static_current_a.is_empty() {
        // Started centred: from the static equilibrium the static currents hold.
        rotor.hang(&mut x, &static_a);
        rotor.settle_chain(&mut x);
    }
    rotor.hold_coil_currents(&mut x, &static_a);
    let n_sensors = rotor.n_sensor_outputs() / 2;
    let nb = rotor.backups.len();
    let every = opt.record_every.max(1);
    let mut out = RunResult::empty(
        (steps, every),
        (n_sensors, na, nb),
        (n_free, n_contact),
        t_s,
    );
    let mut loop_state = LoopState::new(rotor, ctrl, na, t_s);
    loop_state.last.clone_from(&static_a);
    if !opt.static_current_a.is_empty() && ctrl.needs_plant_state() {
        // A state-feedback law is linearised at the static equilibrium: it feeds back the
        // state's deviation from the rotor hanging at the static currents (the shaft's sag and
        // the rigid offset that centres the sensors), not from the undeformed rotor.
        rotor.hung_radial_state(omega0, &static_a, &mut loop_state.reference)?;
    }
    let mut log = TouchdownLog::new(&rotor.backups);
    rotor.model.set_wide_packs(E::WIDE_PACKS);
    for k in 0..steps {
        let t = k as f64 * t_s;
        if opt.power_loss_s.is_some_and(|tf| t >= tf) {
            rotor.power_lost = true;
        }
        loop_state.control(rotor, ctrl, opt, &x, (k, t_s), &mut out);
        loop_state.record(rotor, &x, k % every == 0, t, &mut out, &mut log, t_s);
        let near = n_contact > n_free && rotor.near_contact(0.5);
        let n_sub = if near {
            set_slip_scales(rotor, &x, t_s / n_contact as f64, t_s);
            n_contact
        } else {
            n_free
        };
        loop_state.integrate::<E>(rotor, opt, &mut x, t, t_s, n_sub);
        if x.iter().any(|v| !v.is_finite()) {
            out.diverged_at_s = Some(t + t_s);
            break;
        }
        if k % 1000 == 0 {
            progress(k, steps);
        }
    }
    rotor.model.set_wide_packs(false);
    progress(steps, steps);
    Ok(finished(rotor, x, log, out))
}

/// The run's result after its last sample at state `x`: the touchdowns, each backup's friction
/// energy, the final state.
fn finished(
    rotor: &NonlinearRotor,
    x: Vec<f64>,
    log: TouchdownLog,
    mut out: RunResult,
) -> RunResult {
    out.touchdowns = log.touchdowns;
    for b in 0..rotor.backups.len() {
        out.friction_energy_j[b] = rotor.friction_energy(&x, b);
    }
    out.final_state = x;
    out
}

/// The loop's buffers over a run (nothing is allocated per sample).
struct LoopState {
    radial: Vec<f64>,
    /// The radial state of the static equilibrium the state feedback is linearised at.
    reference: Vec<f64>,
    current: Vec<f64>,
    axis_y: Vec<f64>,
    sensor_of: Vec<usize>,
    limits: Vec<f64>,
    bias: Vec<f64>,
    /// The command of the previous sample per axis (A), from which the amplifier slews.
    last: Vec<f64>,
    /// The axis displacement at the previous sample (m; `None` before the first).
    last_x: Vec<Option<f64>>,
    commands: Commands,
    work: Rk4Work,
}

impl LoopState {
    fn new(rotor: &NonlinearRotor, ctrl: &DigitalController, na: usize, t_s: f64) -> Self {
        Self {
            radial: vec![0.0; 4 * (2 + rotor.model.n_modes())],
            reference: vec![0.0; 4 * (2 + rotor.model.n_modes())],
            current: vec![0.0; na],
            axis_y: vec![0.0; na],
            sensor_of: ctrl.sensor_outputs.clone(),
            limits: rotor
                .actuators
                .iter()
                .map(|a| a.current_limit.unwrap_or(f64::INFINITY))
                .collect(),
            bias: rotor
                .actuators
                .iter()
                .map(|a| a.circuit.map_or(f64::INFINITY, |c| c.1))
                .collect(),
            last: vec![0.0; na],
            last_x: vec![None; na],
            commands: Commands::new(ctrl, na, t_s),
            work: Rk4Work::new(rotor.n_states()),
        }
    }

    /// One controller sample at `t`: readings, the law, the commands queued.
    #[inline(always)]
    fn control(
        &mut self,
        rotor: &mut NonlinearRotor,
        ctrl: &mut DigitalController,
        opt: &RunOptions,
        x: &[f64],
        (k, t_s): (usize, f64),
        out: &mut RunResult,
    ) {
        let t = k as f64 * t_s;
        rotor.observe(x);
        rotor.readings(x, &mut self.axis_y);
        let left = if opt.lift_ramp_s > 0.0 {
            (1.0 - t / opt.lift_ramp_s).max(0.0)
        } else {
            0.0
        };
        for (a, &s) in self.sensor_of.iter().enumerate() {
            let r = if s % 2 == 0 {
                opt.offset.0
            } else {
                opt.offset.1
            };
            self.axis_y[a] -= left * r;
        }
        if ctrl.needs_plant_state() {
            // The same reference on the rigid translations x_A, y_A of the measured state.
            rotor.radial_state(x, &mut self.radial);
            for (v, r) in self.radial.iter_mut().zip(&self.reference) {
                *v -= r;
            }
            let p = 2 + rotor.model.n_modes();
            self.radial[0] -= left * opt.offset.0;
            self.radial[p] -= left * opt.offset.1;
        }
        let speed_hz = x[5] / (2.0 * PI);
        ctrl.step(&self.axis_y, speed_hz, &self.radial, &mut self.current);
        for (a, c) in self.current.iter_mut().enumerate() {
            if c.abs() > self.bias[a] && !rotor.power_lost {
                let r = out.beyond_bias_hz[a].get_or_insert((speed_hz, speed_hz));
                *r = (r.0.min(speed_hz), r.1.max(speed_hz));
            }
            *c += opt.static_current_a.get(a).copied().unwrap_or(0.0);
            if rotor.power_lost {
                *c = 0.0;
            }
            out.max_current_a[a] = out.max_current_a[a].max(c.abs());
            if c.abs() >= self.limits[a] {
                out.current_saturated = true;
            }
            *c = c.clamp(-self.limits[a], self.limits[a]);
            let x_now = rotor.amb_position(a);
            if !rotor.power_lost {
                // The supply changes each coil's flux linkage by at most V T over a sample.
                let last = (self.last[a], self.last_x[a].unwrap_or(x_now));
                *c = rotor.magnets[a]
                    .supply_limited(*c, last, x_now, t_s)
                    .clamp(-self.limits[a], self.limits[a]);
            }
            self.last[a] = *c;
            self.last_x[a] = Some(x_now);
            self.commands.push(a, *c);
        }
    }

    /// What the sample shows: amplitudes, history (when `keep`), contacts.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        rotor: &mut NonlinearRotor,
        x: &[f64],
        keep: bool,
        t: f64,
        out: &mut RunResult,
        log: &mut TouchdownLog,
        t_s: f64,
    ) {
        let speed_hz = x[5] / (2.0 * PI);
        let ys = rotor.sensors();
        out.speed_hz.push(speed_hz);
        for (s, col) in out.amplitude_m.iter_mut().enumerate() {
            let a = ys[2 * s].hypot(ys[2 * s + 1]);
            out.max_displacement_m[s] = out.max_displacement_m[s].max(a);
            col.push(a);
        }
        for (a, col) in out.amb_amplitude_m.iter_mut().enumerate() {
            let r = rotor.amb_radius(a);
            out.max_amb_displacement_m[a] = out.max_amb_displacement_m[a].max(r);
            col.push(r);
        }
        if out.left_gap.is_none() {
            out.left_gap = rotor.outside_air_gap().map(|(amb, r)| GapExit {
                amb,
                displacement_m: r,
                time_s: t,
                speed_hz,
                recorded: out.history.len(),
            });
        }
        let hist = &mut out.history;
        if keep {
            hist.time_s.push(t);
            hist.speed_hz.push(speed_hz);
            for (col, &v) in hist.sensor_m.iter_mut().zip(ys) {
                col.push(v);
            }
            for (col, &v) in hist.current_a.iter_mut().zip(&self.current) {
                col.push(if rotor.power_lost { 0.0 } else { v });
            }
        }
        self.commands.at(0.0);
        // `control` observed this state: its outputs are reused.
        rotor.contact_observed(x);
        let mut any = false;
        for b in 0..rotor.backups.len() {
            let f = rotor.contact_detail[b];
            let pos = rotor.backup_position(b);
            any |= f.normal > 0.0;
            if keep {
                out.history.contact_n[b].push(f.normal);
                out.history.backup_m[2 * b].push(pos.0);
                out.history.backup_m[2 * b + 1].push(pos.1);
            }
            out.peak_contact_force_n[b] = out.peak_contact_force_n[b].max(f.normal);
            let pen = pos.0.hypot(pos.1) - rotor.backups[b].clearance;
            out.max_penetration_m[b] = out.max_penetration_m[b].max(pen.max(0.0));
            let sample = Sample {
                time_s: t,
                speed_hz,
                position: pos,
                force: f,
                friction_energy_j: rotor.friction_energy(x, b),
            };
            log.record(b, &sample, t_s);
        }
        if !any && out.free_at_s.is_none() {
            out.free_at_s = Some(t);
        }
    }

    /// Integrates the rotor over one sample from `t` with `n_sub` steps per sample (the sample
    /// split where a delayed command switches).
    #[inline(always)]
    fn integrate<E: isa::Rhs>(
        &mut self,
        rotor: &mut NonlinearRotor,
        opt: &RunOptions,
        x: &mut [f64],
        t: f64,
        t_s: f64,
        n_sub: usize,
    ) {
        let h_max = t_s / n_sub as f64;
        let mut t0 = 0.0;
        for bi in 0..self.commands.breaks.len() {
            let t1 = self.commands.breaks[bi];
            // Over [t0, t1) axis a holds the command whose delay fraction is ≤ t0.
            self.commands.at(t0);
            let applied = &self.commands.applied;
            let n = (((t1 - t0) / h_max) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
            let hh = (t1 - t0) / n as f64;
            for s in 0..n {
                let ts = t + t0 + s as f64 * hh;
                rotor.start_lag_step(x, hh);
                let mut f = |tt: f64, xx: &[f64], dx: &mut [f64]| {
                    E::derivative(rotor, (xx, applied, opt.speed.acceleration(tt)), dx)
                };
                rk4_step_into(&mut f, ts, x, hh, &mut self.work);
                rotor.finish_lag_step(x, applied);
                rotor.spin_races(x, hh);
            }
            t0 = t1;
        }
    }
}
