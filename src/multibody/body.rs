//! One rigid body of the EROM and its kinematics under the constraints (eq. 13, 15).
//!
//! Frames. `N` is the non-spinning frame of the reference body A (its z axis is A's spin axis,
//! its angular velocity `ω_N = (Ω_x, Ω_y, 0)` has no component along that axis), `R_N` its
//! attitude (a unit quaternion, valid for any rotation). Body j (an element B_j, or A itself
//! with no elastic shape) has the non-spinning frame `E_j = R_N R_t(v_j)`, turned from N by
//! its elastic tilt, the rotation `R_t(v) = exp(ṽ)` about the lateral rotation vector
//! `v_j = (−ψ_j, φ_j, 0)`, `φ_j = Σ_r s_r(z_j) q_xr` (slope `dx/dz`), `ψ_j = Σ_r s_r(z_j) q_yr`
//! (slope `dy/dz`; the axis `R_t e_z ≈ (φ_j, ψ_j, 1)`), and the material frame `E_j R_z(θ)`:
//! every element spins with A (no torsion).
//!
//! The exponential map matters beyond first order: `R_t(R_z(χ) v) = R_z(χ) R_t(v) R_z(χ)ᵀ`, so
//! turning N about its axis by χ while turning the modal coordinates back by −χ leaves every
//! body where it was. The configuration is then a function of the physical state alone, the
//! "no spin of N" condition is a mere choice of generalised speeds, and the model is
//! holonomic: energy and angular momentum are conserved exactly. (A Cardan tilt
//! `R_y(φ) R_x(−ψ)` adds a twist `φψ/2` that depends on N's heading, which makes the
//! condition a nonholonomic constraint; angular momentum then drifts, at 10⁻⁸ here.)
//!
//! Position of body j: `p_j = r_O + R_N a_j`, `a_j = (Σ u_r(z_j) q_xr, Σ u_r(z_j) q_yr, ℓ_j)`,
//! with `r_O` the point of the axis at the rotor's centre of gravity and `ℓ_j = z_j − z_G`.
//!
//! Velocities `H_j = (V_j, ω_j)` (V inertial, ω in `E_j` components) are linear in
//! `S = (V_O, Ω, q̇_x, q̇_y)`, `H_j = H_S,j(Q) S` (eq. 15, `H_S̄ = 0` for a torque-driven rotor):
//!
//! ```text
//! V_j = V_O + R_N (ω_N × a_j + ȧ_j)
//! ω_j = R_tᵀ ω_N + ω_rel + Ω_z e_z,   ω_rel = J_r(v) v̇,
//! J_r(v) = I − c₁ ṽ + c₂ ṽ²,  c₁ = (1 − cos ϑ)/ϑ²,  c₂ = (ϑ − sin ϑ)/ϑ³,  ϑ = |v|
//! ```
//!
//! and the convective part of `dH/dt` (the `dH_S/dt S` of eq. 17), with `ċ_i = c_i'(ϑ²) 2 v·v̇`:
//!
//! ```text
//! c_V = R_N [ω_N × (ω_N × a_j) + 2 ω_N × ȧ_j]
//! c_ω = −ω_rel × (R_tᵀ ω_N) − ċ₁ v × v̇ + ċ₂ v × (v × v̇) + c₂ v̇ × (v × v̇)
//! ```
//!
//! Because the inertia `diag(J, J, P)` is the same in `E_j` and in the spinning material axes,
//! the body's Euler equation (eq. 6, 8) written in `E_j` reads `J ω̇ + ω_E × J ω = N` with
//! `ω_E = ω − Ω_z e_z` the frame rate: the spin angle θ appears nowhere.

use super::lanes::{horner, Real};

pub(crate) type V3 = [f64; 3];

#[inline(always)]
pub(crate) fn cross<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
pub(crate) fn add<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub(crate) fn scale<T: Real>(s: T, a: [T; 3]) -> [T; 3] {
    [s * a[0], s * a[1], s * a[2]]
}

#[inline(always)]
pub(crate) fn dot<T: Real>(a: [T; 3], b: [T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `R v` for a row-major 3×3 matrix.
pub(crate) fn mul(r: &[V3; 3], v: V3) -> V3 {
    [dot(r[0], v), dot(r[1], v), dot(r[2], v)]
}

/// `Rᵀ v`.
pub(crate) fn mul_t(r: &[V3; 3], v: V3) -> V3 {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

/// Rotation matrix (body → inertial) of the quaternion `e = (w, x, y, z)`, normalised first.
pub(crate) fn rotation(e: &[f64]) -> [V3; 3] {
    let n = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]).sqrt();
    let (w, x, y, z) = (e[0] / n, e[1] / n, e[2] / n, e[3] / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// `sin ϑ/ϑ`, `c₁`, `c₂` and `c₁'`, `c₂'` (derivatives with respect to `t = ϑ²`), by their
/// Taylor series below `t = 10⁻²` (first neglected terms below 10⁻¹⁸) and closed forms above.
pub(crate) fn exp_coefficients(t: f64) -> [f64; 5] {
    if t < SERIES_BELOW {
        exp_series(t)
    } else {
        let th = t.sqrt();
        let (s, c) = th.sin_cos();
        [
            s / th,
            (1.0 - c) / t,
            (th - s) / (t * th),
            (0.5 * th * s - (1.0 - c)) / (t * t),
            ((1.0 - c) * th - 3.0 * (th - s)) / (2.0 * t * t * th),
        ]
    }
}

/// Below this `t = ϑ²` [`exp_coefficients`] takes its Taylor series.
pub(crate) const SERIES_BELOW: f64 = 1e-2;

/// The Taylor series of [`exp_coefficients`] (for `t` below [`SERIES_BELOW`]), one body or a
/// pack of them.
#[inline(always)]
pub(crate) fn exp_series<T: Real>(t: T) -> [T; 5] {
    [
        horner(
            &[1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0],
            t,
        ),
        horner(
            &[
                0.5,
                -1.0 / 24.0,
                1.0 / 720.0,
                -1.0 / 40320.0,
                1.0 / 3628800.0,
            ],
            t,
        ),
        horner(
            &[
                1.0 / 6.0,
                -1.0 / 120.0,
                1.0 / 5040.0,
                -1.0 / 362880.0,
                1.0 / 39916800.0,
            ],
            t,
        ),
        horner(
            &[-1.0 / 24.0, 2.0 / 720.0, -3.0 / 40320.0, 4.0 / 3628800.0],
            t,
        ),
        horner(
            &[
                -1.0 / 120.0,
                2.0 / 5040.0,
                -3.0 / 362880.0,
                4.0 / 39916800.0,
            ],
            t,
        ),
    ]
}

/// `exp(ṽ) = I + (sin ϑ/ϑ) ṽ + c₁ ṽ²` (Rodrigues), for any `v` (the tests' oracle and frames).
#[cfg(test)]
pub(crate) fn exp_rotation(v: V3) -> [V3; 3] {
    let [s0, c1, ..] = exp_coefficients(dot(v, v));
    let mut r = [[0.0; 3]; 3];
    let k = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    for i in 0..3 {
        for j in 0..3 {
            let k2: f64 = (0..3).map(|m| k[i][m] * k[m][j]).sum();
            r[i][j] = f64::from(i == j) + s0 * k[i][j] + c1 * k2;
        }
    }
    r
}

/// A rigid body of the EROM: the reference body A (`u`, `s` empty) or an element B_j.
#[derive(Clone, Debug)]
pub(crate) struct Body {
    pub mass: f64,
    /// Diametral inertia J (about the body's x and y axes), kg m².
    pub diametral: f64,
    /// Polar inertia P (about the body's spin axis), kg m².
    pub polar: f64,
    /// `ℓ = z − z_G`, m.
    pub ell: f64,
    /// Mode translations `u_r(z_j)` and slopes `s_r(z_j)`, one per retained mode.
    pub u: Vec<f64>,
    pub s: Vec<f64>,
}

/// The configuration-dependent quantities shared by every body.
pub(crate) struct Frame<'a> {
    /// Position and velocity of the axis point O at the centre of gravity (inertial).
    pub r_o: V3,
    pub v_o: V3,
    pub r_n: [V3; 3],
    /// `ω_N = (Ω_x, Ω_y, 0)` in N components.
    pub omega_n: V3,
    pub spin: f64,
    pub qx: &'a [f64],
    pub qy: &'a [f64],
    pub dqx: &'a [f64],
    pub dqy: &'a [f64],
}

/// What the constraint addition method needs from one body at one state.
#[derive(Clone, Debug)]
pub(crate) struct BodyState {
    /// `∂V/∂S` and `∂ω/∂S` (rows of `H_S`), each 3 × n_S, row-major.
    pub hv: [Vec<f64>; 3],
    pub hw: [Vec<f64>; 3],
    pub v: V3,
    pub w: V3,
    /// Convective accelerations `(dH_S/dt) S`.
    pub cv: V3,
    pub cw: V3,
    /// Frame rate `ω_E` (for the gyroscopic term).
    pub w_frame: V3,
    /// Position (inertial) and the frame `E = R_N R_t` (for momenta and energy).
    pub p: V3,
    pub r_e: [V3; 3],
}

/// The translation, velocity and partial velocities of the axis point with shape values `u`
/// at `ℓ` (bodies and force/sensor stations alike): returns `(a, ȧ)` in N components.
pub(crate) fn axis_point(u: &[f64], ell: f64, f: &Frame) -> (V3, V3) {
    let mut a = [0.0, 0.0, ell];
    let mut da = [0.0; 3];
    for (r, &ur) in u.iter().enumerate() {
        a[0] += ur * f.qx[r];
        a[1] += ur * f.qy[r];
        da[0] += ur * f.dqx[r];
        da[1] += ur * f.dqy[r];
    }
    (a, da)
}

/// Rows `∂V/∂S` of the axis point with shape values `u` and N-frame offset `a`, written into
/// `hv` (three rows of length n_S, zeroed first: the reference body has no modes).
pub(crate) fn point_jacobian_into(u: &[f64], a: V3, r_n: &[V3; 3], hv: &mut [Vec<f64>; 3]) {
    let n = u.len();
    let cx = mul(r_n, cross([1.0, 0.0, 0.0], a));
    let cy = mul(r_n, cross([0.0, 1.0, 0.0], a));
    for (i, row) in hv.iter_mut().enumerate() {
        row.iter_mut().for_each(|v| *v = 0.0);
        row[i] = 1.0;
        row[3] = cx[i];
        row[4] = cy[i];
        for (r, &ur) in u.iter().enumerate() {
            row[6 + r] = r_n[i][0] * ur;
            row[6 + n + r] = r_n[i][1] * ur;
        }
    }
}

/// The rotational kinematics of one body at one state (E components): `∂ω/∂Ω_x = e_x^E`,
/// `∂ω/∂Ω_y = e_y^E`, `∂ω/∂Ω_z = e_z`, `∂ω/∂q̇_xr = s_r J_r e_y`, `∂ω/∂q̇_yr = −s_r J_r e_x`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tilt<T = f64> {
    /// The elastic tilt `R_t(v)` (E → N).
    pub rt: [[T; 3]; 3],
    pub ex: [T; 3],
    pub ey: [T; 3],
    /// `J_r e_x`, `J_r e_y`.
    pub jx: [T; 3],
    pub jy: [T; 3],
    /// Frame rate `ω_E`, angular velocity `ω = ω_E + Ω_z e_z`, convective `c_ω`.
    pub w_frame: [T; 3],
    pub w: [T; 3],
    pub cw: [T; 3],
}

/// A body's slopes and their rates `(φ, ψ, φ̇, ψ̇)` (one body or a pack of them).
pub(crate) type Slopes<T> = [T; 4];

impl Tilt {
    /// [`Body::tilt`] of a body without shape values (the reference body): `R_t = J_r = I`,
    /// `ω_E` the frame's rate and no convective term; the general form gives the same values
    /// (its products with the zero tilt vanish).
    fn untilted(f: &Frame) -> Self {
        let [wx, wy, _] = f.omega_n;
        let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        Tilt {
            rt: eye,
            ex: eye[0],
            ey: eye[1],
            jx: eye[0],
            jy: eye[1],
            w_frame: [wx, wy, 0.0],
            w: [wx, wy, f.spin],
            cw: [0.0; 3],
        }
    }
}

impl BodyState {
    /// A state with rows of length `ns` (filled by [`Body::state_into`]).
    pub fn new(ns: usize) -> Self {
        let rows = || [vec![0.0; ns], vec![0.0; ns], vec![0.0; ns]];
        Self {
            hv: rows(),
            hw: rows(),
            v: [0.0; 3],
            w: [0.0; 3],
            cv: [0.0; 3],
            cw: [0.0; 3],
            w_frame: [0.0; 3],
            p: [0.0; 3],
            r_e: [[0.0; 3]; 3],
        }
    }
}

impl Body {
    /// `H_S`, `H`, the convective terms and the frame rate of this body (see the module doc).
    pub fn state(&self, f: &Frame, ns: usize) -> BodyState {
        let mut st = BodyState::new(ns);
        self.state_into(f, &mut st);
        st
    }

    /// [`Self::state`] into a state made by [`BodyState::new`] (no allocation).
    pub fn state_into(&self, f: &Frame, st: &mut BodyState) {
        let n = self.u.len();
        let (a, da) = axis_point(&self.u, self.ell, f);
        point_jacobian_into(&self.u, a, &f.r_n, &mut st.hv);
        let w_n = f.omega_n;
        let v_rel = add(cross(w_n, a), da);
        st.v = add(f.v_o, mul(&f.r_n, v_rel));
        st.cv = mul(
            &f.r_n,
            add(cross(w_n, cross(w_n, a)), scale(2.0, cross(w_n, da))),
        );
        let t = self.tilt(f);
        st.w_frame = t.w_frame;
        st.w = t.w;
        st.cw = t.cw;
        for (i, row) in st.hw.iter_mut().enumerate() {
            row.iter_mut().for_each(|v| *v = 0.0);
            row[3] = t.ex[i];
            row[4] = t.ey[i];
            for r in 0..n {
                row[6 + r] = self.s[r] * t.jy[i];
                row[6 + n + r] = -self.s[r] * t.jx[i];
            }
        }
        st.hw[2][5] = 1.0;
        let rt = t.rt;
        for (i, row) in st.r_e.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|m| f.r_n[i][m] * rt[m][k]).sum();
            }
        }
        st.p = add(f.r_o, mul(&f.r_n, a));
    }

    /// The body's rotational kinematics (module doc): its elastic tilt `R_t(v)`, the columns
    /// of `∂ω/∂S` in E components and the rates `ω_E`, `ω`, `c_ω`, in closed form for the
    /// lateral `v = (−ψ, φ, 0)`: with `ṽ² = v vᵀ − ϑ² I`,
    ///
    /// ```text
    /// R_t = | 1 − c₁φ²   −c₁φψ      s₀φ     |    J_r = | 1 − c₂φ²   −c₂φψ      −c₁φ    |
    ///       | −c₁φψ      1 − c₁ψ²   s₀ψ     |          | −c₂φψ      1 − c₂ψ²   −c₁ψ    |
    ///       | −s₀φ       −s₀ψ       1 − c₁ϑ²|          | c₁φ        c₁ψ        1 − c₂ϑ²|
    /// ```
    ///
    /// (`s₀ = sin ϑ/ϑ`), `e_x^E`, `e_y^E` the first two rows of `R_t`, `J_r e_x`, `J_r e_y` the
    /// first two columns of `J_r`, and `v × v̇ = κ e_z`, `κ = φ ψ̇ − ψ φ̇`.
    #[inline(always)]
    pub fn tilt(&self, f: &Frame) -> Tilt {
        if self.s.is_empty() {
            return Tilt::untilted(f);
        }
        let (mut phi, mut psi, mut dphi, mut dpsi) = (0.0, 0.0, 0.0, 0.0);
        for (r, &s) in self.s.iter().enumerate() {
            phi += s * f.qx[r];
            psi += s * f.qy[r];
            dphi += s * f.dqx[r];
            dpsi += s * f.dqy[r];
        }
        let coefficients = exp_coefficients(phi * phi + psi * psi);
        let [wx, wy, _] = f.omega_n;
        tilt_of([phi, psi, dphi, dpsi], coefficients, [wx, wy], f.spin)
    }

    /// `J ω` in body (E) axes.
    pub fn inertia_times(&self, w: V3) -> V3 {
        [
            self.diametral * w[0],
            self.diametral * w[1],
            self.polar * w[2],
        ]
    }
}

/// [`Body::tilt`] from the body's slopes, the coefficients [`exp_coefficients`] of
/// `φ² + ψ²` and the frame's rates `(Ω_x, Ω_y)`, `Ω_z`: one body or a pack of them, the same
/// operations in the same order.
#[inline(always)]
pub(crate) fn tilt_of<T: Real>(
    [phi, psi, dphi, dpsi]: Slopes<T>,
    [s0, c1, c2, d1, d2]: [T; 5],
    [wx, wy]: [T; 2],
    spin: T,
) -> Tilt<T> {
    let one = T::splat(1.0);
    let (pp, qq, pq) = (phi * phi, psi * psi, phi * psi);
    let t = pp + qq;
    let rt = [
        [one - c1 * pp, -c1 * pq, s0 * phi],
        [-c1 * pq, one - c1 * qq, s0 * psi],
        [-s0 * phi, -s0 * psi, one - c1 * t],
    ];
    let jx = [one - c2 * pp, -c2 * pq, c1 * phi];
    let jy = [-c2 * pq, one - c2 * qq, c1 * psi];
    let wn_e = add(scale(wx, rt[0]), scale(wy, rt[1]));
    let w_rel = add(scale(-dpsi, jx), scale(dphi, jy));
    let w_frame = add(wn_e, w_rel);
    let kappa = phi * dpsi - psi * dphi;
    let rate = T::splat(2.0) * (phi * dphi + psi * dpsi);
    let lateral = d2 * rate * kappa;
    let cw = add(
        scale(T::splat(-1.0), cross(w_rel, wn_e)),
        [
            lateral * phi + c2 * kappa * dphi,
            lateral * psi + c2 * kappa * dpsi,
            -d1 * rate * kappa,
        ],
    );
    let zero = T::splat(0.0);
    Tilt {
        ex: rt[0],
        ey: rt[1],
        jx,
        jy,
        rt,
        w_frame,
        w: add(w_frame, [zero, zero, spin]),
        cw,
    }
}

#[cfg(test)]
mod tests;
