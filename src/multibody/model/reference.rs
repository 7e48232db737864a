//! The body-by-body assembly of `M^S` and `F^S` (eq. 16-17 as written: each body's `H_S` rows
//! summed), kept as the test oracle of the closed form in `assembly`.

use super::super::body::{add, axis_point, cross, point_jacobian_into, scale, BodyState};
use super::{MultibodyModel, SpinDrive};
use crate::erom::{Direction, Erom};
use crate::fe::FeModel;

impl MultibodyModel {
    /// `M^S` (full, row-major) and `F^S` summed body by body.
    fn generalized_by_bodies(&self, x: &[f64], u: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let ns = self.n_velocities();
        let n = self.n;
        let f = self.frame(x);
        let (mut m, mut fs) = (vec![0.0; ns * ns], vec![0.0; ns]);
        let axial = u[self.inputs.len()];
        let torque = match self.drive {
            SpinDrive::Torque => u[self.inputs.len() + 1],
            SpinDrive::Speed => 0.0,
        };
        let mut st = BodyState::new(ns);
        for (k, b) in self.bodies.iter().enumerate() {
            b.state_into(&f, &mut st);
            let mut force = [0.0, 0.0, -b.mass * self.gravity];
            let mut torque_b = [0.0; 3];
            if k == 0 {
                force[2] += axial;
                torque_b[2] = torque;
            }
            let ft = add(force, scale(-b.mass, st.cv));
            let jw = b.inertia_times(st.w);
            let fr = add(
                add(torque_b, scale(-1.0, cross(st.w_frame, jw))),
                scale(-1.0, b.inertia_times(st.cw)),
            );
            let jd = [b.diametral, b.diametral, b.polar];
            for i in 0..3 {
                for a in 0..ns {
                    fs[a] += st.hv[i][a] * ft[i] + st.hw[i][a] * fr[i];
                    for c in 0..ns {
                        m[a * ns + c] +=
                            b.mass * st.hv[i][a] * st.hv[i][c] + jd[i] * st.hw[i][a] * st.hw[i][c];
                    }
                }
            }
        }
        let mut rows = [vec![0.0; ns], vec![0.0; ns], vec![0.0; ns]];
        for (k, s) in self.inputs.iter().enumerate() {
            let (a, _) = axis_point(&s.u, s.z - self.cg_z, &f);
            point_jacobian_into(&s.u, a, &f.r_n, &mut rows);
            let e = direction_vector(s.direction);
            for (i, row) in rows.iter().enumerate() {
                for c in 0..ns {
                    fs[c] += row[c] * e[i] * u[k];
                }
            }
        }
        for r in 0..n {
            fs[6 + r] -= self.stiffness[r] * f.qx[r] + self.damping[r] * f.dqx[r];
            fs[6 + n + r] -= self.stiffness[r] * f.qy[r] + self.damping[r] * f.dqy[r];
        }
        (m, fs)
    }
}

/// The unit vector of a station direction.
fn direction_vector(d: Direction) -> [f64; 3] {
    match d {
        Direction::X => [1.0, 0.0, 0.0],
        Direction::Y => [0.0, 1.0, 0.0],
    }
}

/// The example rotor's EROM with gravity, forces at both AMBs, torque- or speed-driven.
fn example(drive: SpinDrive) -> MultibodyModel {
    let spec = crate::input::load(std::path::Path::new("examples/seed_rotor.toml")).unwrap();
    let fe = FeModel::new(&spec);
    let erom = Erom::identify_checked(&spec, &fe).unwrap();
    let inputs = [
        (0.5582, Direction::X),
        (0.5582, Direction::Y),
        (0.19539, Direction::X),
        (0.19539, Direction::Y),
    ];
    MultibodyModel::new(&erom, &inputs, &[(0.6, Direction::X)])
        .unwrap()
        .with_gravity(9.81)
        .unwrap()
        .with_drive(drive)
}

/// A state with everything moving: a tilted, whirling, spinning rotor with large modal
/// coordinates (tilts of the elements up to about 0.2 rad, beyond the small-angle series).
fn moving_state(model: &MultibodyModel, scale_q: f64) -> Vec<f64> {
    let mut x = vec![0.0; model.n_states()];
    let o = model.q_offset();
    let ns = model.n_velocities();
    for (i, v) in x.iter_mut().take(ns).enumerate() {
        *v = 0.3 * ((i as f64) * 1.7 + 0.4).sin() * if i == 5 { 2000.0 } else { 10.0 };
    }
    x[o..o + 3].copy_from_slice(&[1e-4, -2e-4, 3e-4]);
    let e = [0.97, 0.12, -0.2, 0.05];
    let norm = e.iter().map(|v: &f64| v * v).sum::<f64>().sqrt();
    for (k, v) in e.iter().enumerate() {
        x[o + 3 + k] = v / norm;
    }
    x[o + 7] = 0.8;
    for r in 0..2 * model.n_modes() {
        x[o + 8 + r] = scale_q * ((r as f64) * 2.3 + 1.1).cos();
    }
    x
}

/// The closed form equals the body-by-body sums to round-off (relative to the largest entry
/// of `M^S`, of `F^S`: 1e-13, some hundred ulps of the cancelling sums), for small and large
/// elastic deflections, torque and speed drive, with every input loaded.
#[test]
fn closed_form_equals_the_sum_over_bodies() {
    for drive in [SpinDrive::Torque, SpinDrive::Speed] {
        let model = example(drive);
        for scale_q in [1e-7, 1e-3, 3e-2] {
            let x = moving_state(&model, scale_q);
            let u = [3.0, -2.0, 1.5, 4.0, 20.0, 0.7];
            let (m_ref, f_ref) = model.generalized_by_bodies(&x, &u);
            let (m, fs) = model.generalized(&x, &u);
            let big = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let (sm, sf) = (big(&m_ref), big(&f_ref));
            for (i, (a, b)) in m.iter().zip(&m_ref).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-13 * sm,
                    "M^S[{i}] {a} vs {b} ({scale_q})"
                );
            }
            for (i, (a, b)) in fs.iter().zip(&f_ref).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-13 * sf,
                    "F^S[{i}] {a} vs {b} ({scale_q})"
                );
            }
        }
    }
}

/// The right-hand side's reduced solve (`reduced`: the translation eliminated in closed form)
/// equals Gaussian elimination with pivoting of the full `M^S Ṡ = F^S` summed body by body, for
/// small and large elastic deflections, torque and speed drive: `Ṡ` to 1e-12 of its largest
/// entry (the two eliminations' round-off on a system of condition number about 1e3).
#[test]
fn reduced_solve_equals_the_full_solve() {
    use crate::linalg::gauss::{solve_in_place, GaussWork, Symmetry};
    for drive in [SpinDrive::Torque, SpinDrive::Speed] {
        let model = example(drive);
        let ns = model.n_velocities();
        for scale_q in [1e-7, 1e-3, 3e-2] {
            let x = moving_state(&model, scale_q);
            let u = [3.0, -2.0, 1.5, 4.0, 20.0, 0.7];
            let dx = model.rhs(&x, &u);
            let (m, mut f) = model.generalized_by_bodies(&x, &u);
            let mut ds = vec![0.0; ns];
            let skip = (drive == SpinDrive::Speed).then(|| {
                for (a, fa) in f.iter_mut().enumerate() {
                    *fa -= m[a * ns + 5] * u[5];
                }
                5
            });
            assert!(solve_in_place(
                &m,
                &f,
                ns,
                skip,
                Symmetry::General,
                &mut ds,
                &mut GaussWork::new(ns)
            ));
            if skip.is_some() {
                ds[5] = u[5];
            }
            let big = ds.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            for (i, (a, b)) in dx[..ns].iter().zip(&ds).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * big,
                    "{drive:?} {scale_q}: dS[{i}] {a} vs {b} ({:.1e} of the largest)",
                    (a - b).abs() / big
                );
            }
        }
    }
}
