//! What a run keeps: the time histories and the outcome ([`super::run`]).

use super::Touchdown;

/// The time histories (every `record_every`-th sample), one column per signal, and what was
/// seen over every sample. Preallocated: recording does not allocate per sample.
#[derive(Clone, Debug, Default)]
pub struct History {
    pub time_s: Vec<f64>,
    pub speed_hz: Vec<f64>,
    /// Per sensor signal (x, y of every sensor): its value at each recorded sample, m.
    pub sensor_m: Vec<Vec<f64>>,
    /// Per axis: the current command at each recorded sample (A), after the amplifier's limit.
    pub current_a: Vec<Vec<f64>>,
    /// Per backup bearing: the normal contact force at each recorded sample, N.
    pub contact_n: Vec<Vec<f64>>,
    /// Per backup bearing, x then y: the station's displacement at each recorded sample, m.
    pub backup_m: Vec<Vec<f64>>,
}

impl History {
    pub(super) fn with_capacity(n: usize, sensors: usize, axes: usize, backups: usize) -> Self {
        let cols = |k: usize| (0..k).map(|_| Vec::with_capacity(n)).collect();
        Self {
            time_s: Vec::with_capacity(n),
            speed_hz: Vec::with_capacity(n),
            sensor_m: cols(sensors),
            current_a: cols(axes),
            contact_n: cols(backups),
            backup_m: cols(2 * backups),
        }
    }

    /// Number of recorded samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Every `every`-th recorded sample.
    pub fn decimated(&self, every: usize) -> History {
        let every = every.max(1);
        let pick = |v: &[f64]| v.iter().step_by(every).copied().collect::<Vec<f64>>();
        let cols = |c: &[Vec<f64>]| c.iter().map(|v| pick(v)).collect();
        History {
            time_s: pick(&self.time_s),
            speed_hz: pick(&self.speed_hz),
            sensor_m: cols(&self.sensor_m),
            current_a: cols(&self.current_a),
            contact_n: cols(&self.contact_n),
            backup_m: cols(&self.backup_m),
        }
    }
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
    /// The measured speed at every sample, Hz, and per sensor the radial displacement at every
    /// sample, m (the run-up envelope is read from these).
    pub speed_hz: Vec<f64>,
    pub amplitude_m: Vec<Vec<f64>>,
    /// Per AMB, the radial displacement of its station at every sample, m, and its largest.
    pub amb_amplitude_m: Vec<Vec<f64>>,
    pub max_amb_displacement_m: Vec<f64>,
    /// The first sample at which an AMB's station reached its air gap (the rotor left it).
    pub left_gap: Option<GapExit>,
    pub steps: usize,
    /// RK4 steps per sample away from the backup bearings and near them.
    pub substeps: usize,
    pub substeps_contact: usize,
    pub inner_step_s: f64,
    /// The time the state became non-finite (the motion ran away, e.g. into the pole faces);
    /// the run stops there and reports what it saw until then.
    pub diverged_at_s: Option<f64>,
    /// Per backup bearing: the largest normal contact force (N), the friction heat over the run
    /// (J) and the largest penetration beyond the clearance (m).
    pub peak_contact_force_n: Vec<f64>,
    pub friction_energy_j: Vec<f64>,
    pub max_penetration_m: Vec<f64>,
    /// The first sample with no contact on any bearing, s (0 for a run that starts free;
    /// `None`: in contact throughout).
    pub free_at_s: Option<f64>,
    /// The state at the end of the run.
    pub final_state: Vec<f64>,
    /// Per axis, the speeds (Hz, lowest and highest) at which the control current beyond the
    /// static one exceeded the AMB's bias current (one coil off: the force law left its linear
    /// range); `None`: never.
    pub beyond_bias_hz: Vec<Option<(f64, f64)>>,
}

/// Where and when the rotor first reached an AMB's air gap
/// ([`super::NonlinearRotor::outside_air_gap`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GapExit {
    /// The AMB (file order), its station's radial displacement (m), the time (s) and speed (Hz).
    pub amb: usize,
    pub displacement_m: f64,
    pub time_s: f64,
    pub speed_hz: f64,
    /// The samples recorded in the history before it.
    pub recorded: usize,
}

impl RunResult {
    /// Nothing seen yet: `steps` samples recorded every `every`, the histories reserved in full.
    pub(super) fn empty(
        (steps, every): (usize, usize),
        (n_sensors, na, nb): (usize, usize, usize),
        (n_free, n_contact): (usize, usize),
        t_s: f64,
    ) -> Self {
        Self {
            history: History::with_capacity(steps / every + 1, 2 * n_sensors, na, nb),
            touchdowns: Vec::new(),
            max_displacement_m: vec![0.0; n_sensors],
            max_current_a: vec![0.0; na],
            current_saturated: false,
            speed_hz: Vec::with_capacity(steps),
            amplitude_m: (0..n_sensors).map(|_| Vec::with_capacity(steps)).collect(),
            amb_amplitude_m: (0..na / 2).map(|_| Vec::with_capacity(steps)).collect(),
            max_amb_displacement_m: vec![0.0; na / 2],
            left_gap: None,
            steps,
            substeps: n_free,
            substeps_contact: n_contact,
            inner_step_s: t_s / n_free as f64,
            diverged_at_s: None,
            peak_contact_force_n: vec![0.0; nb],
            friction_energy_j: vec![0.0; nb],
            max_penetration_m: vec![0.0; nb],
            free_at_s: None,
            final_state: Vec::new(),
            beyond_bias_hz: vec![None; na],
        }
    }
}
