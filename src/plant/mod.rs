//! The rotor as a linear state-space plant (method.md §4-5), from the linear EROM at spin Ω:
//!
//! ```text
//! ẋ = [ 0            I            ] x + [ 0         ] u,    x = (q, q̇),
//!     [ −M⁻¹ K_eff   −M⁻¹(D + Ω G) ]     [ M⁻¹ B_u   ]      y = C_y q
//! ```
//!
//! *Mechanical plant*: inputs are forces at the AMB stations (x, y), `K_eff = K`.
//! *AMB plant*: each AMB axis gives `f = k_i i + k_s x` (method.md §5, `k_s > 0` destabilises), so
//! the inputs are the control currents (`B_u` columns `k_i t(z_amb)`) and `K_eff = K − Σ k_s t tᵀ`;
//! the forces at the AMB stations stay as disturbance inputs `f_<AMB>_x`, `f_<AMB>_y`.
//! Outputs: displacements at the sensor stations, `<sensor>_x`, `<sensor>_y`.

use crate::erom::{Direction, LinearErom};
use crate::input::RotorSpec;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Why a plant could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error("station z = {0} m is not on the rotor")]
    Station(f64),
    #[error("the rotor has no {0}: the plant needs at least one")]
    Missing(&'static str),
    #[error(transparent)]
    StateSpace(#[from] StateSpaceError),
}

/// Which plant: the free mechanical rotor, or the rotor with its AMBs' force law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantKind {
    Mechanical,
    Amb,
}

const DIRS: [(Direction, &str); 2] = [(Direction::X, "x"), (Direction::Y, "y")];

/// Builds the plant at spin `speed` (rad/s).
pub fn rotor_plant(
    lin: &LinearErom,
    spec: &RotorSpec,
    speed: f64,
    kind: PlantKind,
) -> Result<StateSpace, PlantError> {
    if spec.ambs.is_empty() {
        return Err(PlantError::Missing("[[amb]]"));
    }
    if spec.sensors.is_empty() {
        return Err(PlantError::Missing("[[sensor]]"));
    }
    let n = lin.n_dof();
    let row = |z: f64, d: Direction| lin.station_row(z, d).ok_or(PlantError::Station(z));
    let mut k_eff = lin.k.clone();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut inputs: Vec<String> = Vec::new();
    let mut force_cols = Vec::new();
    let mut force_names = Vec::new();
    for a in &spec.ambs {
        for (d, dn) in DIRS {
            let t = row(a.z, d)?;
            if kind == PlantKind::Amb {
                for i in 0..n {
                    for j in 0..n {
                        k_eff[(i, j)] -= a.negative_stiffness * t[i] * t[j];
                    }
                }
                cols.push(t.iter().map(|v| v * a.current_gain).collect());
                inputs.push(format!("i_{}_{dn}", a.name));
            }
            force_cols.push(t);
            force_names.push(format!("f_{}_{dn}", a.name));
        }
    }
    cols.extend(force_cols);
    inputs.extend(force_names);
    let mut outputs = Vec::new();
    let mut c_rows = Vec::new();
    for s in &spec.sensors {
        for (d, dn) in DIRS {
            c_rows.push(row(s.z, d)?);
            outputs.push(format!("{}_{dn}", s.name));
        }
    }
    let lu = lin.m.partial_piv_lu();
    let minv_k = lu.solve(&k_eff);
    let damp = &lin.d + &lin.g * speed;
    let minv_d = lu.solve(&damp);
    let bu = Mat::from_fn(n, cols.len(), |i, j| cols[j][i]);
    let minv_b = lu.solve(&bu);
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(i == j - n)),
        (false, true) => -minv_k[(i - n, j)],
        (false, false) => -minv_d[(i - n, j - n)],
    });
    let b = Mat::from_fn(2 * n, cols.len(), |i, j| {
        if i < n {
            0.0
        } else {
            minv_b[(i - n, j)]
        }
    });
    let c = Mat::from_fn(
        c_rows.len(),
        2 * n,
        |i, j| if j < n { c_rows[i][j] } else { 0.0 },
    );
    let d = Mat::zeros(c_rows.len(), cols.len());
    let mut states: Vec<String> = lin.coordinates.clone();
    states.extend(lin.coordinates.iter().map(|s| format!("d{s}")));
    Ok(StateSpace::new(a, b, c, d, None)?
        .with_state_names(&states)?
        .with_input_names(&inputs)?
        .with_output_names(&outputs)?)
}
