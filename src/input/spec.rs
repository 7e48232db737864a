//! The validated rotor description, in SI units: what the FE model is built from.

use serde::Serialize;

/// Switches of the beam model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ModelOptions {
    /// Timoshenko shear deformation (Cowper's coefficient); `false` gives a Rayleigh beam.
    pub shear: bool,
    /// Rotary inertia of the shaft cross-sections.
    pub rotary_inertia: bool,
    /// Gyroscopic coupling (shaft and disks).
    pub gyroscopic: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            shear: true,
            rotary_inertia: true,
            gyroscopic: true,
        }
    }
}

/// An isotropic linear elastic material.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Material {
    pub name: String,
    /// kg/m³
    pub density: f64,
    /// Pa
    pub youngs_modulus: f64,
    /// Pa
    pub shear_modulus: f64,
    /// ν, from `E / (2G) − 1` when the file gives G.
    pub poisson_ratio: f64,
}

impl Material {
    /// A material from E, ν: `G = E / (2 (1 + ν))`.
    pub fn from_poisson(name: &str, density: f64, youngs_modulus: f64, poisson_ratio: f64) -> Self {
        Self {
            name: name.to_string(),
            density,
            youngs_modulus,
            shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson_ratio)),
            poisson_ratio,
        }
    }
}

/// A shaft section of annular cross-section, `z_start .. z_start + length`: cylindrical, or
/// tapered with diameters varying linearly from the start values to the end values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShaftSection {
    pub z_start: f64,
    pub length: f64,
    /// Outer diameter at `z_start`, m.
    pub outer_diameter: f64,
    /// Inner diameter at `z_start`, m.
    pub inner_diameter: f64,
    /// Outer diameter at the section's upper end, m (= `outer_diameter` when cylindrical).
    pub outer_diameter_end: f64,
    /// Inner diameter at the section's upper end, m (= `inner_diameter` when cylindrical).
    pub inner_diameter_end: f64,
    /// Index into [`RotorSpec::materials`].
    pub material: usize,
    /// Number of FE elements asked for (more appear where stations fall inside the section).
    pub elements: usize,
}

impl ShaftSection {
    pub fn z_end(&self) -> f64 {
        self.z_start + self.length
    }

    /// Outer and inner diameter at `z` (linear between the section's ends).
    pub fn diameters_at(&self, z: f64) -> (f64, f64) {
        let t = ((z - self.z_start) / self.length).clamp(0.0, 1.0);
        (
            self.outer_diameter + (self.outer_diameter_end - self.outer_diameter) * t,
            self.inner_diameter + (self.inner_diameter_end - self.inner_diameter) * t,
        )
    }
}

/// A rigid disk at a station: mass, polar and diametral inertia (about its own centre).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Disk {
    pub name: String,
    pub z: f64,
    pub mass: f64,
    pub polar_inertia: f64,
    pub diametral_inertia: f64,
}

impl Disk {
    /// A disk from its geometry: `m = ρ π (d_o² − d_i²) w / 4`, polar `m (d_o² + d_i²) / 8`,
    /// diametral `polar / 2 + m w² / 12`.
    pub fn from_geometry(name: &str, z: f64, width: f64, outer: f64, inner: f64, rho: f64) -> Self {
        let mass = rho * std::f64::consts::PI * (outer * outer - inner * inner) * width / 4.0;
        let polar = mass * (outer * outer + inner * inner) / 8.0;
        Self {
            name: name.to_string(),
            z,
            mass,
            polar_inertia: polar,
            diametral_inertia: polar / 2.0 + mass * width * width / 12.0,
        }
    }
}

/// A linear support at a station: `f = −K u − C u̇` with `u = (x, y)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bearing {
    pub name: String,
    pub z: f64,
    /// `[[kxx, kxy], [kyx, kyy]]`, N/m
    pub k: [[f64; 2]; 2],
    /// `[[cxx, cxy], [cyx, cyy]]`, N s/m
    pub c: [[f64; 2]; 2],
}

impl Bearing {
    /// True when the support is the same in every radial direction (kxx = kyy, kxy = −kyx and
    /// the same for damping): the rotor model then separates into forward and backward whirl.
    pub fn is_isotropic(&self) -> bool {
        let iso = |m: &[[f64; 2]; 2]| {
            let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
            let tol = 1e-12 * scale;
            (m[0][0] - m[1][1]).abs() <= tol && (m[0][1] + m[1][0]).abs() <= tol
        };
        iso(&self.k) && iso(&self.c)
    }
}

/// The magnetic circuit of a radial AMB axis (differential driving), docs/method.md §5.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MagneticCircuit {
    pub coil_turns: f64,
    /// m²
    pub pole_area: f64,
    /// m
    pub air_gap: f64,
    /// A
    pub bias_current: f64,
    /// degrees
    pub pole_angle_deg: f64,
}

/// Vacuum permeability μ0, H/m.
pub const MU0: f64 = 4.0e-7 * std::f64::consts::PI;

impl MagneticCircuit {
    /// `k = μ0 N² A cos α / 4` of the nonlinear force law
    /// `f = k [(i0 + i)² / (g0 − x)² − (i0 − i)² / (g0 + x)²]`.
    pub fn force_constant(&self) -> f64 {
        MU0 * self.coil_turns.powi(2) * self.pole_area * self.pole_angle_deg.to_radians().cos()
            / 4.0
    }

    /// `k_i = μ0 N² A i0 cos α / g0²`, N/A.
    pub fn current_gain(&self) -> f64 {
        4.0 * self.force_constant() * self.bias_current / self.air_gap.powi(2)
    }

    /// `k_s = μ0 N² A i0² cos α / g0³`, N/m (positive: destabilising).
    pub fn negative_stiffness(&self) -> f64 {
        4.0 * self.force_constant() * self.bias_current.powi(2) / self.air_gap.powi(3)
    }
}

/// An active magnetic bearing (both radial axes x and y at one station): `f = k_i i + k_s x`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Amb {
    pub name: String,
    pub z: f64,
    /// k_i, N/A
    pub current_gain: f64,
    /// k_s, N/m, positive (destabilising)
    pub negative_stiffness: f64,
    /// Given when k_i and k_s were derived from the magnetic circuit.
    pub circuit: Option<MagneticCircuit>,
    /// Peak control current, A (None: unlimited).
    pub current_limit: Option<f64>,
}

/// A displacement sensor (x and y) at a station.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensor {
    pub name: String,
    pub z: f64,
}

/// The `[erom]` table: retained elastic modes per plane and the rigid-body-element stations.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EromSpec {
    pub modes: usize,
    /// z of each element, as given (None: the default station set).
    pub stations: Option<Vec<f64>>,
    /// Element names (None: B1, B2, … from the top down).
    pub names: Option<Vec<String>>,
    /// Modal damping ratio of the retained elastic modes (default 0).
    pub damping_ratio: f64,
    /// Largest relative difference between an EROM natural frequency at rest and the FE mode it
    /// retains before the EROM is refused (default 0.05).
    pub max_frequency_error: f64,
}

impl Default for EromSpec {
    fn default() -> Self {
        Self {
            modes: 2,
            stations: None,
            names: None,
            damping_ratio: 0.0,
            max_frequency_error: 0.05,
        }
    }
}

/// The double lead-lag "PID" of eq. 27 with an optional integral:
/// `C(s) = K [ (α1 T1 s + 1)/(T1 s + 1) · (α2 T2 s + 1)/(T2 s + 1) + 1/(T_i s) ]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PidSpec {
    pub alpha1: f64,
    pub alpha2: f64,
    /// s
    pub t1: f64,
    /// s
    pub t2: f64,
    /// Integral time T_i, s (None: no integral).
    pub integral_time: Option<f64>,
    /// Gains K (A/m) per AMB in file order; None: tuned to `rigid_targets_hz`.
    pub gains: Option<Vec<f64>>,
    /// Closed-loop rigid-mode frequencies at rest the tuning aims at (parallel, conical), Hz.
    pub rigid_targets_hz: [f64; 2],
}

impl Default for PidSpec {
    fn default() -> Self {
        Self {
            alpha1: 5.77511299392671,
            alpha2: 3.22442479388603,
            t1: 8e-3,
            t2: 8e-3,
            integral_time: Some(0.1),
            gains: None,
            rigid_targets_hz: [35.0, 85.0],
        }
    }
}

/// The second-order sensor filter per axis, `ω_f² / (s² + 2 ζ ω_f s + ω_f²)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FilterSpec {
    pub frequency_hz: f64,
    pub damping: f64,
}

impl Default for FilterSpec {
    fn default() -> Self {
        Self {
            frequency_hz: 2000.0,
            damping: 0.7,
        }
    }
}

/// LQ vibration control weights (eq. 30-33): `Q = w · diag(μ_r ω_r², μ_r)` on the elastic modal
/// displacements and velocities, `R = r · I` on the control inputs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LqSpec {
    /// w (None: chosen by the design for ≥ 10 dB at the critical speeds).
    pub weight: Option<f64>,
    /// r
    pub input_weight: f64,
    /// Spin speed of the design model, Hz.
    pub design_speed_hz: f64,
}

impl Default for LqSpec {
    fn default() -> Self {
        Self {
            weight: None,
            input_weight: 1.0,
            design_speed_hz: 0.0,
        }
    }
}

/// The thrust (axial) AMB with its PD controller (paper §7, eq. 34): `m z̈ = k_s z + k_i i`,
/// `i = −(k_p z + k_d ż)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThrustSpec {
    /// k_i, N/A
    pub current_gain: f64,
    /// k_s, N/m (positive: destabilising)
    pub negative_stiffness: f64,
    /// A/m
    pub kp: f64,
    /// A s/m
    pub kd: f64,
    /// kg (None: the rotor's mass)
    pub mass: Option<f64>,
    /// Hz: the DSP's derivative filter `ω_d/2π` (None: `10 k_p/(2π k_d)`)
    pub derivative_filter_hz: Option<f64>,
    /// m: the thrust bearing's axial air gap (the sag of a vertical rotor is compared with it)
    pub air_gap: Option<f64>,
    /// A: the thrust AMB's bias current (a vertical rotor's axis is linearised at its load)
    pub bias_current: Option<f64>,
}

/// The numbers of the control design (`[controller.design]`): bands, goals and grids of the
/// weight search and of the analyses. The defaults are the paper's reading (docs/method.md §5-6).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignOptions {
    /// Band around an elastic mode frequency where its resonance peak is looked for, as
    /// fractions of the mode frequency `[low, high]`.
    pub peak_band: [f64; 2],
    /// The reduction of every elastic peak at every critical speed the LQ weight aims at, dB.
    pub target_reduction_db: f64,
    /// The LQ weights tried, `10^e` for `e` from the first to the second exponent.
    pub weight_exponents: [i32; 2],
    /// Spin speeds of the reference responses (PID alone drawn), Hz.
    pub response_speeds_hz: Vec<f64>,
    /// Kalman filter process noise (force at each AMB station), N.
    pub kalman_force_noise_n: f64,
    /// Kalman filter sensor noise, m.
    pub kalman_sensor_noise_m: f64,
    /// The Kalman filter's prescribed degree of stability α, 1/s (None: the slowest decay of
    /// PID + LQ at rest and at the critical speeds; `closedloop::lqg`).
    pub kalman_min_decay_per_s: Option<f64>,
    /// Band of the rigid modes, as fractions `[low, high]` of the lowest and highest
    /// closed-loop rigid modes at rest.
    pub rigid_band: [f64; 2],
    /// Frequency grid of the responses `[from, to]` Hz and its point count (logarithmic).
    pub response_grid_hz: [f64; 2],
    pub response_points: usize,
    /// Frequency grid of the sensitivity functions.
    pub sensitivity_grid_hz: [f64; 2],
    pub sensitivity_points: usize,
    /// Speed step of the open-loop Campbell diagram that gives the critical speeds, Hz.
    pub critical_speed_step_hz: f64,
}

impl Default for DesignOptions {
    fn default() -> Self {
        Self {
            peak_band: [0.85, 1.15],
            target_reduction_db: 10.0,
            weight_exponents: [-8, 12],
            response_speeds_hz: vec![0.0, 30.0],
            kalman_force_noise_n: 1.0,
            kalman_sensor_noise_m: 1e-6,
            kalman_min_decay_per_s: None,
            rigid_band: [0.7, 1.3],
            response_grid_hz: [1.0, 1000.0],
            response_points: 2000,
            sensitivity_grid_hz: [1.0, 2000.0],
            sensitivity_points: 1500,
            critical_speed_step_hz: 2.0,
        }
    }
}

/// The `[controller]` tables.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ControllerSpec {
    pub pid: PidSpec,
    pub filter: FilterSpec,
    pub lq: LqSpec,
    pub design: DesignOptions,
    /// The radial law and signal chain of each AMB (`input/controller.rs`).
    pub radial: super::RadialControllers,
    /// `[controller.low_pass]`, in series after every radial law and its notch filters (None:
    /// none; `input/low_pass.rs`).
    pub low_pass: Option<super::LowPass>,
}

/// A validated rotor description.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RotorSpec {
    pub name: String,
    /// Free text from `[rotor] description`.
    pub description: String,
    pub options: ModelOptions,
    pub materials: Vec<Material>,
    pub sections: Vec<ShaftSection>,
    pub disks: Vec<Disk>,
    pub bearings: Vec<Bearing>,
    pub ambs: Vec<Amb>,
    pub sensors: Vec<Sensor>,
    pub erom: EromSpec,
    pub controller: ControllerSpec,
    pub thrust: Option<ThrustSpec>,
    /// `[operating]` (None: no separation verdict).
    pub operating: Option<super::OperatingRange>,
    /// `[rotor] orientation`.
    pub orientation: super::Orientation,
    /// `[[backup_bearing]]`, `[[unbalance]]`, `[runup]` (time simulation, `sim.rs`).
    pub sim: super::sim::SimSpec,
    /// `[[impeller]]` (aerodynamic data for the API 617 Level I stability analysis).
    pub impellers: Vec<super::Impeller>,
    /// Where the keys checked after parsing stand in the file (not part of the rotor).
    #[serde(skip)]
    pub locations: super::KeyLocations,
}

impl RotorSpec {
    /// Length of the rotor, m.
    pub fn length(&self) -> f64 {
        self.sections.last().map_or(0.0, ShaftSection::z_end)
    }

    /// The stations (z) that must be FE nodes: disks, bearings, AMBs, sensors, EROM stations.
    pub fn stations(&self) -> Vec<f64> {
        let mut z: Vec<f64> = self.disks.iter().map(|d| d.z).collect();
        z.extend(self.bearings.iter().map(|b| b.z));
        z.extend(self.ambs.iter().map(|a| a.z));
        z.extend(self.sensors.iter().map(|s| s.z));
        z.extend(self.impellers.iter().map(|i| i.z));
        if let Some(st) = &self.erom.stations {
            z.extend(st.iter().copied());
        }
        z
    }
}
