//! The rotor as a linear state-space plant (docs/method.md §4-5), from the linear EROM at spin Ω:
//!
//! ```text
//! ẋ = [ 0            I            ] x + [ 0         ] u,    x = (q, q̇),
//!     [ −M⁻¹ K_eff   −M⁻¹(D + Ω G) ]     [ M⁻¹ B_u   ]      y = C_y q
//! ```
//!
//! *Mechanical plant*: inputs are forces at the AMB stations (x, y), `K_eff = K`.
//! *AMB plant*: each AMB axis gives `f = k_i i + k_s x` (docs/method.md §5, `k_s > 0` destabilises), so
//! the inputs are the control currents (`B_u` columns `k_i t(z_amb)`) and `K_eff = K − Σ k_s t tᵀ`;
//! the forces at the AMB stations stay as disturbance inputs `f_<AMB>_x`, `f_<AMB>_y`. Each
//! axis's `k_i`, `k_s` are those of its [`OperatingPoint`] (a horizontal rotor's y axes carry the
//! weight: a larger `k_s`).
//! Outputs: displacements at the sensor stations, `<sensor>_x`, `<sensor>_y`.
//!
//! Two roads to the same model: [`rotor_plant`] from the analytic linear EROM,
//! [`rotor_plant_multibody`] from the numerical linearisation of the multibody equations.

use crate::erom::{Direction, Erom, LinearErom};
use crate::input::RotorSpec;
use crate::linalg::dense::solve_nonsingular;
use crate::multibody::{linearize, MultibodyError};
use crate::statespace::{StateSpace, StateSpaceError};
use faer::{Mat, MatRef};

pub mod operating_point;
pub use operating_point::{AxisPoint, OperatingPoint};

/// Why a plant could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error("station z = {0} m is not on the rotor")]
    Station(f64),
    #[error("the rotor has no {0}: the plant needs at least one")]
    Missing(&'static str),
    #[error("the EROM mass matrix is singular: an element or the reference body has no mass")]
    SingularMass,
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
    #[error(transparent)]
    Multibody(#[from] MultibodyError),
    /// The whole-rotor modal plant's residual flexibility cannot be condensed.
    #[error(transparent)]
    Modal(#[from] crate::modal::ModalError),
}

/// Which plant: the free mechanical rotor, or the rotor with its AMBs' force law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantKind {
    Mechanical,
    Amb,
}

const DIRS: [(Direction, &str); 2] = [(Direction::X, "x"), (Direction::Y, "y")];

/// The mechanical model at one speed: `ẋ = A x + B_f f`, sensor rows `C_s`, AMB-station rows
/// `C_a` (one per AMB axis, in the order of `B_f`'s columns), state names.
struct Mechanical {
    a: Mat<f64>,
    b_f: Mat<f64>,
    c_s: Mat<f64>,
    c_a: Mat<f64>,
    states: Vec<String>,
}

fn check(spec: &RotorSpec) -> Result<(), PlantError> {
    if spec.ambs.is_empty() {
        return Err(PlantError::Missing("[[amb]]"));
    }
    if spec.sensors.is_empty() {
        return Err(PlantError::Missing("[[sensor]]"));
    }
    Ok(())
}

fn amb_stations(spec: &RotorSpec) -> Vec<(f64, Direction)> {
    spec.ambs
        .iter()
        .flat_map(|a| DIRS.iter().map(move |(d, _)| (a.z, *d)))
        .collect()
}

fn sensor_stations(spec: &RotorSpec) -> Vec<(f64, Direction)> {
    spec.sensors
        .iter()
        .flat_map(|s| DIRS.iter().map(move |(d, _)| (s.z, *d)))
        .collect()
}

/// The name of the plant state that is the velocity of coordinate `coordinate` (`dq_x1`).
pub fn velocity_state(coordinate: &str) -> String {
    format!("d{coordinate}")
}

/// Builds the plant at spin `omega_rad_s` from the analytic linear EROM.
pub fn rotor_plant(
    lin: &LinearErom,
    spec: &RotorSpec,
    omega_rad_s: f64,
    kind: PlantKind,
) -> Result<StateSpace, PlantError> {
    check(spec)?;
    let n = lin.n_dof();
    let rows = |st: &[(f64, Direction)]| -> Result<Mat<f64>, PlantError> {
        let r: Vec<Vec<f64>> = st
            .iter()
            .map(|&(z, d)| lin.station_row(z, d).ok_or(PlantError::Station(z)))
            .collect::<Result<_, _>>()?;
        Ok(Mat::from_fn(r.len(), n, |i, j| r[i][j]))
    };
    let t_a = rows(&amb_stations(spec))?;
    let t_s = rows(&sensor_stations(spec))?;
    let minv = |rhs: MatRef<'_, f64>| {
        solve_nonsingular(lin.m.as_ref(), rhs).ok_or(PlantError::SingularMass)
    };
    let minv_k = minv(lin.k.as_ref())?;
    let minv_d = minv((&lin.d + &lin.g * omega_rad_s).as_ref())?;
    let minv_b = minv(t_a.transpose())?;
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(i == j - n)),
        (false, true) => -minv_k[(i - n, j)],
        (false, false) => -minv_d[(i - n, j - n)],
    });
    let b_f = Mat::from_fn(2 * n, t_a.nrows(), |i, j| {
        if i < n {
            0.0
        } else {
            minv_b[(i - n, j)]
        }
    });
    let pad =
        |t: &Mat<f64>| Mat::from_fn(t.nrows(), 2 * n, |i, j| if j < n { t[(i, j)] } else { 0.0 });
    let mut states: Vec<String> = lin.coordinates.clone();
    states.extend(lin.coordinates.iter().map(|s| velocity_state(s)));
    assemble(
        Mechanical {
            a,
            b_f,
            c_s: pad(&t_s),
            c_a: pad(&t_a),
            states,
        },
        spec,
        (&OperatingPoint::of(spec, lin.mass_properties()), kind),
    )
}

/// Builds the plant at spin `omega_rad_s` from the nonlinear multibody equations, linearised
/// numerically (eq. 24-26): the same model as [`rotor_plant`], by another road.
pub fn rotor_plant_multibody(
    erom: &Erom,
    spec: &RotorSpec,
    omega_rad_s: f64,
    kind: PlantKind,
) -> Result<StateSpace, PlantError> {
    check(spec)?;
    let inputs = amb_stations(spec);
    let mut outputs = sensor_stations(spec);
    let ns = outputs.len();
    outputs.extend(inputs.iter().copied());
    let lm = linearize(erom, omega_rad_s, &inputs, &outputs)?;
    let c_s = lm.c.subrows(0, ns).to_owned();
    let c_a = lm.c.subrows(ns, inputs.len()).to_owned();
    assemble(
        Mechanical {
            a: lm.a,
            b_f: lm.b,
            c_s,
            c_a,
            states: lm.state_names,
        },
        spec,
        (&OperatingPoint::of(spec, &erom.target), kind),
    )
}

/// Names the signals and, for the AMB plant, closes `f = k_i i + k_s x` at every AMB axis with
/// the axis's `k_i`, `k_s` at the operating point `op`: `A + B_f diag(k_s) C_a`, current inputs
/// `B_f diag(k_i)`, force inputs kept as disturbances.
fn assemble(
    m: Mechanical,
    spec: &RotorSpec,
    (op, kind): (&OperatingPoint, PlantKind),
) -> Result<StateSpace, PlantError> {
    let axes: Vec<(&crate::input::Amb, &str)> = spec
        .ambs
        .iter()
        .flat_map(|a| DIRS.iter().map(move |(_, dn)| (a, *dn)))
        .collect();
    let na = axes.len();
    let mut a = m.a;
    let mut inputs = Vec::new();
    let b = if kind == PlantKind::Amb {
        for (k, p) in op.axes.iter().enumerate() {
            for i in 0..a.nrows() {
                for j in 0..a.ncols() {
                    a[(i, j)] += m.b_f[(i, k)] * p.negative_stiffness * m.c_a[(k, j)];
                }
            }
        }
        inputs.extend(axes.iter().map(|(amb, d)| format!("i_{}_{d}", amb.name)));
        Mat::from_fn(a.nrows(), 2 * na, |i, j| {
            if j < na {
                m.b_f[(i, j)] * op.axes[j].current_gain
            } else {
                m.b_f[(i, j - na)]
            }
        })
    } else {
        m.b_f.clone()
    };
    inputs.extend(axes.iter().map(|(amb, d)| format!("f_{}_{d}", amb.name)));
    let outputs: Vec<String> = spec
        .sensors
        .iter()
        .flat_map(|s| DIRS.iter().map(move |(_, dn)| format!("{}_{dn}", s.name)))
        .collect();
    let d = Mat::zeros(m.c_s.nrows(), b.ncols());
    Ok(StateSpace::new(a, b, m.c_s, d, None)?
        .with_state_names(&m.states)?
        .with_input_names(&inputs)?
        .with_output_names(&outputs)?)
}
