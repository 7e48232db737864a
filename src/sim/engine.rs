//! The sampled-data loop: at every sample `t_k = k T` the controller reads the sensors and the
//! speed and sets the currents; the amplifier holds them (zero-order hold) while the nonlinear
//! rotor is integrated over `T` by `n` RK4 steps of `h = T / n`.
//!
//! Inner step: `h ≤ 1 / (20 f_fast)`, twenty steps per period of the fastest motion retained:
//! the highest free-rotor frequency of the linear EROM at the top speed and, for the samples
//! that start with a backup station beyond half its clearance, the contact frequency
//! `√(k / m_eff)` of each backup bearing (`m_eff` from [`NonlinearRotor::inverse_mass_at`]). At `ωh = 2π/20` RK4's amplification factor of an
//! undamped oscillator is `1 − (ωh)⁶/144`, its phase error `(ωh)⁵/120` per step: per period
//! `1.3·10⁻⁴` in amplitude and `5·10⁻⁴` rad in phase at the fastest motion, less below it.
//! The integration allocates nothing of its own per step (the multibody right-hand side returns
//! vectors, and the recorded samples are stored).

use super::controller::DigitalController;
use super::rotor::NonlinearRotor;
use super::SimError;
use crate::multibody::{rk4_step_into, Rk4Work};
use std::f64::consts::PI;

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

    /// Spin acceleration (rad/s²) at time t.
    pub fn acceleration(&self, t: f64) -> f64 {
        if self.rate_hz_per_s > 0.0 && t < self.ramp_time() {
            2.0 * PI * self.rate_hz_per_s
        } else {
            0.0
        }
    }

    pub fn ramp_time(&self) -> f64 {
        if self.rate_hz_per_s > 0.0 {
            (self.end_hz - self.start_hz).max(0.0) / self.rate_hz_per_s
        } else {
            0.0
        }
    }
}

/// A touchdown on a backup bearing.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Touchdown {
    pub time_s: f64,
    pub speed_hz: f64,
    pub station: String,
    pub peak_force_n: f64,
    pub duration_s: f64,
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
}

/// The time histories (every `record_every`-th sample) and what was seen over every sample.
#[derive(Clone, Debug, Default)]
pub struct History {
    pub time: Vec<f64>,
    pub speed_hz: Vec<f64>,
    /// Per sample: x, y of every sensor.
    pub sensors: Vec<Vec<f64>>,
    /// Per sample: the current command of every axis (A), after the amplifier's limit.
    pub currents: Vec<Vec<f64>>,
    /// Per sample: normal contact force at every backup bearing (N).
    pub contact: Vec<Vec<f64>>,
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub history: History,
    pub touchdowns: Vec<Touchdown>,
    /// Largest radial displacement `√(x² + y²)` per sensor, m.
    pub max_displacement_m: Vec<f64>,
    /// Largest |current command| per axis, A.
    pub max_current_a: Vec<f64>,
    pub current_saturated: bool,
    /// Per sample (every sample): speed and the radial displacement per sensor (the run-up
    /// envelope is read from these).
    pub amplitude: Vec<(f64, Vec<f64>)>,
    pub steps: usize,
    /// RK4 steps per sample away from the backup bearings and near them.
    pub substeps: usize,
    pub substeps_contact: usize,
    pub inner_step_s: f64,
    /// The time the state became non-finite (the motion ran away, e.g. into the pole faces);
    /// the run stops there and reports what it saw until then.
    pub diverged_at_s: Option<f64>,
}

/// The inner step count for a sample time `t`: `h ≤ 1/(20 f_fast)`.
pub fn substeps(t: f64, fastest_hz: f64) -> usize {
    ((20.0 * fastest_hz * t).ceil() as usize).max(1)
}

/// Runs the controller `ctrl` on `rotor` (its state reset) as `opt` says; `fastest_hz`: the
/// fastest free motion and the fastest contact motion (Hz).
pub fn run(
    rotor: &mut NonlinearRotor,
    ctrl: &mut DigitalController,
    opt: &RunOptions,
    fastest_hz: (f64, f64),
    mut progress: impl FnMut(usize, usize),
) -> Result<RunResult, SimError> {
    let t_s = 1.0 / ctrl.sample_rate_hz;
    if !(opt.duration_s.is_finite() && opt.duration_s > 0.0) {
        return Err(SimError::Invalid(format!(
            "duration must be positive, got {} s",
            opt.duration_s
        )));
    }
    let steps = (opt.duration_s / t_s).round() as usize;
    let n_free = opt.substeps.unwrap_or_else(|| substeps(t_s, fastest_hz.0));
    let n_contact = opt
        .substeps
        .unwrap_or_else(|| substeps(t_s, fastest_hz.0.max(fastest_hz.1)));
    let h = t_s / n_free as f64;
    ctrl.reset();
    let mut x = rotor.initial_state(2.0 * PI * opt.speed.start_hz, opt.offset.0, opt.offset.1)?;
    let na = rotor.n_axes();
    let n_sensor_out = rotor.n_sensor_outputs();
    let mut y = vec![0.0; n_sensor_out];
    let mut radial = vec![0.0; 4 * (2 + rotor.model.n_modes())];
    let mut current = vec![0.0; na];
    let mut axis_y = vec![0.0; na];
    let sensor_of = ctrl.sensor_outputs.clone();
    let limits: Vec<f64> = rotor
        .actuators
        .iter()
        .map(|a| a.current_limit.unwrap_or(f64::INFINITY))
        .collect();
    let mut work = Rk4Work::new(x.len());
    let mut out = RunResult {
        history: History::default(),
        touchdowns: Vec::new(),
        max_displacement_m: vec![0.0; n_sensor_out / 2],
        max_current_a: vec![0.0; na],
        current_saturated: false,
        amplitude: Vec::with_capacity(steps),
        steps,
        substeps: n_free,
        substeps_contact: n_contact,
        inner_step_s: h,
        diverged_at_s: None,
    };
    let names: Vec<String> = rotor.backups.iter().map(|b| b.name.clone()).collect();
    let mut open: Vec<Option<usize>> = vec![None; names.len()];
    let every = opt.record_every.max(1);
    for k in 0..steps {
        let t = k as f64 * t_s;
        rotor.sensors(&x, &mut y);
        let speed_hz = x[5] / (2.0 * PI);
        let left = if opt.lift_ramp_s > 0.0 {
            (1.0 - t / opt.lift_ramp_s).max(0.0)
        } else {
            0.0
        };
        for (a, &s) in sensor_of.iter().enumerate() {
            let r = if s % 2 == 0 {
                opt.offset.0
            } else {
                opt.offset.1
            };
            axis_y[a] = y[s] - left * r;
        }
        if ctrl.needs_plant_state() {
            // The same reference on the rigid translations x_A, y_A of the measured state.
            rotor.radial_state(&x, &mut radial);
            let p = 2 + rotor.model.n_modes();
            radial[0] -= left * opt.offset.0;
            radial[p] -= left * opt.offset.1;
        }
        ctrl.step(&axis_y, speed_hz, &radial, &mut current);
        for (a, c) in current.iter_mut().enumerate() {
            out.max_current_a[a] = out.max_current_a[a].max(c.abs());
            if c.abs() >= limits[a] {
                out.current_saturated = true;
            }
            *c = c.clamp(-limits[a], limits[a]);
        }
        let amps: Vec<f64> = y.chunks(2).map(|p| p[0].hypot(p[1])).collect();
        for (m, a) in out.max_displacement_m.iter_mut().zip(&amps) {
            *m = m.max(*a);
        }
        out.amplitude.push((speed_hz, amps));
        let contact = rotor.contact_at(&x, &current).to_vec();
        for (b, &f) in contact.iter().enumerate() {
            match (open[b], f > 0.0) {
                (None, true) => {
                    open[b] = Some(out.touchdowns.len());
                    out.touchdowns.push(Touchdown {
                        time_s: t,
                        speed_hz,
                        station: names[b].clone(),
                        peak_force_n: f,
                        duration_s: 0.0,
                    });
                }
                (Some(i), true) => {
                    let td = &mut out.touchdowns[i];
                    td.peak_force_n = td.peak_force_n.max(f);
                    td.duration_s = t - td.time_s;
                }
                (Some(_), false) => open[b] = None,
                (None, false) => {}
            }
        }
        if k % every == 0 {
            let hist = &mut out.history;
            hist.time.push(t);
            hist.speed_hz.push(speed_hz);
            hist.sensors.push(y.clone());
            hist.currents.push(current.clone());
            hist.contact.push(contact);
        }
        let n_sub = if n_contact > n_free && rotor.near_contact(&x, 0.5) {
            n_contact
        } else {
            n_free
        };
        let h = t_s / n_sub as f64;
        for s in 0..n_sub {
            let t0 = t + s as f64 * h;
            let mut f = |tt: f64, xx: &[f64], dx: &mut [f64]| {
                rotor.derivative(xx, &current, opt.speed.acceleration(tt), dx)
            };
            rk4_step_into(&mut f, t0, &mut x, h, &mut work);
        }
        if x.iter().any(|v| !v.is_finite()) {
            out.diverged_at_s = Some(t + t_s);
            break;
        }
        if k % 1000 == 0 {
            progress(k, steps);
        }
    }
    progress(steps, steps);
    Ok(out)
}
