//! `M^S` and `F^S` of eq. 16-17 in closed form: the translational part from the bodies' mass
//! moments, the rotational part from each body's tilt.
//!
//! Translation. Body j's partial velocities are `∂V_j/∂S = R_N G_j` with, in N components,
//!
//! ```text
//! G_j = [R_Nᵀ | e_x × a_j | e_y × a_j | 0 | e_x u_jᵀ | e_y u_jᵀ],   a_j = (u_j·q_x, u_j·q_y, ℓ_j)
//! ```
//!
//! and `R_N` is orthogonal, so `Σ m_j (∂V_j/∂S)ᵀ(∂V_j/∂S) = Σ m_j G_jᵀ G_j`: every entry is a
//! mass moment of the bodies, `M = Σ m`, `Σ m ℓ`, `Σ m ℓ²`, `Σ m u_r`, `Σ m ℓ u_r`,
//! `Σ m u_r u_s` (constant, computed once) contracted with the modal coordinates. The same holds
//! for the force: with `b = R_Nᵀ g` and the convective acceleration
//! `R_Nᵀ c_V = ω_N (ω_N·a) − |ω_N|² a + 2 ω_N × ȧ` (linear in `a`, `ȧ`),
//!
//! ```text
//! Σ G_jᵀ f_j:  V_O:  R_N (M b − c(Σ m a, Σ m ȧ))
//!              Ω_x, Ω_y:  components of  Σ m a × b − (A ω_N) × ω_N − 2 (ω_N tr D − Dᵀ ω_N)
//!              q̇_r:  (Σ m u_r) b − c(Σ m u_r a, Σ m u_r ȧ)
//! ```
//!
//! with `A = Σ m a aᵀ`, `D = Σ m a ȧᵀ`. This is the same sum as body by body, in another order:
//! the two agree to round-off (test), at a cost that no longer grows with the bodies.
//!
//! Rotation. `∂ω_j/∂S` has five distinct columns in E components (`e_x^E`, `e_y^E`, `e_z`,
//! `J_r e_y`, `−J_r e_x`, the last two times `s_r`); `M^S` gains their Gram matrix under
//! `diag(J, J, P)` and `F^S` their products with `N − ω_E × J ω − J c_ω` (eq. 6, 8, 17).
//! Written by hand: no linear-algebra crate exploits this structure, and the time simulation
//! evaluates it four times per controller sample.

use super::body::{add, cross, dot, scale, Body, Frame, Tilt, V3};
use super::lanes::Real;
use super::reduced::Partitioned;

/// The bodies' mass moments of the translational part (module doc).
#[derive(Clone, Debug)]
pub(crate) struct MassMoments {
    n: usize,
    mass: f64,
    m_ell: f64,
    m_ell2: f64,
    /// `Σ m u_r`, `Σ m ℓ u_r`, `Σ m u_r u_s` (n × n, row-major).
    m_u: Vec<f64>,
    m_ell_u: Vec<f64>,
    m_uu: Vec<f64>,
}

/// The translational external loads of one state: gravity per unit mass and the axial force
/// on the reference body, both in N components, and the reference body's lever `ℓ_A`.
pub(crate) struct Loads {
    pub gravity_n: V3,
    pub axial_n: V3,
    pub ell_a: f64,
}

/// `c(p, d) = ω (ω·p) − |ω|² p + 2 ω × d`.
#[inline(always)]
fn convective(w: V3, p: V3, d: V3) -> V3 {
    add(
        add(scale(dot(w, p), w), scale(-dot(w, w), p)),
        scale(2.0, cross(w, d)),
    )
}

impl MassMoments {
    pub fn new(bodies: &[Body], n: usize) -> Self {
        let mut m = MassMoments {
            n,
            mass: 0.0,
            m_ell: 0.0,
            m_ell2: 0.0,
            m_u: vec![0.0; n],
            m_ell_u: vec![0.0; n],
            m_uu: vec![0.0; n * n],
        };
        for b in bodies {
            m.mass += b.mass;
            m.m_ell += b.mass * b.ell;
            m.m_ell2 += b.mass * b.ell * b.ell;
            for (r, &ur) in b.u.iter().enumerate() {
                m.m_u[r] += b.mass * ur;
                m.m_ell_u[r] += b.mass * b.ell * ur;
                for (s, &us) in b.u.iter().enumerate() {
                    m.m_uu[r * n + s] += b.mass * ur * us;
                }
            }
        }
        m
    }

    /// `Σ m u_r a` and `Σ m u_r ȧ` of mode r.
    #[inline(always)]
    fn modal_moments(&self, f: &Frame, r: usize) -> (V3, V3) {
        let row = &self.m_uu[r * self.n..(r + 1) * self.n];
        let d = |q: &[f64]| -> f64 { row.iter().zip(q).map(|(a, b)| a * b).sum() };
        (
            [d(f.qx), d(f.qy), self.m_ell_u[r]],
            [d(f.dqx), d(f.dqy), 0.0],
        )
    }

    /// Adds the translational part of `M^S` and `F^S` to `g` (partitioned form, [`Partitioned`]).
    #[inline(always)]
    pub fn add_translation(&self, f: &Frame, loads: &Loads, g: &mut Partitioned) {
        let n = self.n;
        let nr = g.nr;
        let dotq = |v: &[f64], q: &[f64]| -> f64 { v.iter().zip(q).map(|(a, b)| a * b).sum() };
        let a1 = [dotq(&self.m_u, f.qx), dotq(&self.m_u, f.qy), self.m_ell];
        let d1 = [dotq(&self.m_u, f.dqx), dotq(&self.m_u, f.dqy), 0.0];
        // Second moments A = Σ m a aᵀ (symmetric) and D = Σ m a ȧᵀ (third column zero).
        let mut aa = [[0.0; 3]; 3];
        let mut ad = [[0.0; 3]; 3];
        aa[2][2] = self.m_ell2;
        let w = f.omega_n;
        let b = loads.gravity_n;
        let (c, f_r) = (&mut g.c, &mut g.f_r);
        for r in 0..n {
            let (pa, pd) = self.modal_moments(f, r);
            for (i, qi) in [f.qx[r], f.qy[r]].into_iter().enumerate() {
                for k in 0..2 {
                    aa[i][k] += qi * pa[k];
                    ad[i][k] += qi * pd[k];
                }
            }
            ad[2][0] += self.m_ell_u[r] * f.dqx[r];
            ad[2][1] += self.m_ell_u[r] * f.dqy[r];
            let gr = add(scale(self.m_u[r], b), scale(-1.0, convective(w, pa, pd)));
            f_r[3 + r] += gr[0];
            f_r[3 + n + r] += gr[1];
            g.b[0][3 + r] = self.m_u[r];
            g.b[1][3 + n + r] = self.m_u[r];
            c[3 + n + r] -= self.m_ell_u[r];
            c[nr + 3 + r] += self.m_ell_u[r];
            let row = &self.m_uu[r * n..(r + 1) * n];
            for (s, &uu) in row.iter().enumerate().skip(r) {
                c[(3 + r) * nr + 3 + s] += uu;
                c[(3 + n + r) * nr + 3 + n + s] += uu;
            }
        }
        aa[0][2] = dotq(&self.m_ell_u, f.qx);
        aa[1][2] = dotq(&self.m_ell_u, f.qy);
        // e_x × Σ m a and e_y × Σ m a: the columns Ω_x, Ω_y of B.
        for (k, (cx, cy)) in [(0.0, self.m_ell), (-self.m_ell, 0.0), (a1[1], -a1[0])]
            .into_iter()
            .enumerate()
        {
            g.b[k][0] = cx;
            g.b[k][1] = cy;
        }
        c[0] += aa[2][2] + aa[1][1];
        c[1] -= aa[0][1];
        c[nr + 1] += aa[2][2] + aa[0][0];
        g.f_v = add(
            g.f_v,
            add(
                add(scale(self.mass, b), scale(-1.0, convective(w, a1, d1))),
                loads.axial_n,
            ),
        );
        let a_w = [
            aa[0][0] * w[0] + aa[0][1] * w[1] + aa[0][2] * w[2],
            aa[0][1] * w[0] + aa[1][1] * w[1] + aa[1][2] * w[2],
            aa[0][2] * w[0] + aa[1][2] * w[1] + aa[2][2] * w[2],
        ];
        let tr_d = ad[0][0] + ad[1][1] + ad[2][2];
        let dt_w = [0, 1, 2].map(|k| ad[0][k] * w[0] + ad[1][k] * w[1] + ad[2][k] * w[2]);
        let tau = add(
            add(cross(a1, b), scale(-1.0, cross(a_w, w))),
            add(
                scale(-2.0, add(scale(tr_d, w), scale(-1.0, dt_w))),
                cross([0.0, 0.0, loads.ell_a], loads.axial_n),
            ),
        );
        f_r[0] += tau[0];
        f_r[1] += tau[1];
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }
}

/// How many rotational modal terms one elastic body gives ([`add_rotation`]): the columns
/// `p_x`, `p_y` (3 each), the forces `f_x`, `f_y` and the Gram entries `xx`, `xy`, `yy`.
pub(crate) const MODAL_TERMS: usize = 11;

/// How many rotational terms one body adds to the first three rows of `C` and `f_r`
/// ([`rotation_terms`]): `C_00`, `C_01`, `C_02`, `C_11`, `C_12`, `C_22`, `f_0`, `f_1`, `f_2`.
pub(crate) const DIRECT_TERMS: usize = 9;

/// Adds body `b`'s rotational part of the first three rows of `C` and `f_r` ([`Partitioned`])
/// at its tilt `t`, with the external torque `torque` (E components), and returns its modal
/// terms ([`rotation_terms`]).
#[inline(always)]
pub(crate) fn add_rotation(
    b: &Body,
    t: &Tilt,
    torque: V3,
    g: &mut Partitioned,
) -> [f64; MODAL_TERMS] {
    let (direct, modal) = rotation_terms(b.diametral, b.polar, t, torque);
    add_direct(&direct, g);
    modal
}

/// Adds one body's [`DIRECT_TERMS`] (from [`rotation_terms`]) to `C` and `f_r`.
#[inline(always)]
pub(crate) fn add_direct(d: &[f64; DIRECT_TERMS], g: &mut Partitioned) {
    let nr = g.nr;
    let (c, f_r) = (&mut g.c, &mut g.f_r);
    c[0] += d[0];
    c[1] += d[1];
    c[2] += d[2];
    c[nr + 1] += d[3];
    c[nr + 2] += d[4];
    c[2 * nr + 2] += d[5];
    f_r[0] += d[6];
    f_r[1] += d[7];
    f_r[2] += d[8];
}

/// The rotational terms of a body of diametral and polar inertia `dj`, `dp` at its tilt `t`,
/// with the external torque `torque` (E components): the Gram matrix of the columns `e_x^E`,
/// `e_y^E`, `e_z`, `J_r e_y`, `−J_r e_x` (the last two times `s_r`) under `diag(J, J, P)` and
/// their products with `N − ω_E × J ω − J c_ω`. Returned as the [`DIRECT_TERMS`] of the first
/// three rows and the modal terms before the shape values `s_r` ([`MODAL_TERMS`], contracted
/// over the bodies by [`ShapeProducts::add_modal`]; the reference body has no shape values and
/// its modal terms are unused). One body or a pack of them (`lanes`).
#[inline(always)]
pub(crate) fn rotation_terms<T: Real>(
    dj: T,
    dp: T,
    t: &Tilt<T>,
    torque: [T; 3],
) -> ([T; DIRECT_TERMS], [T; MODAL_TERMS]) {
    let w = |a: [T; 3], b: [T; 3]| dj * (a[0] * b[0] + a[1] * b[1]) + dp * a[2] * b[2];
    let jw = [dj * t.w[0], dj * t.w[1], dp * t.w[2]];
    let jc = [dj * t.cw[0], dj * t.cw[1], dp * t.cw[2]];
    let minus = T::splat(-1.0);
    let fr = add(
        add(torque, scale(minus, cross(t.w_frame, jw))),
        scale(minus, jc),
    );
    let (ex, ey, jx, jy) = (t.ex, t.ey, t.jx, t.jy);
    let direct = [
        w(ex, ex),
        w(ex, ey),
        dp * ex[2],
        w(ey, ey),
        dp * ey[2],
        dp,
        dot(ex, fr),
        dot(ey, fr),
        fr[2],
    ];
    let modal = [
        w(ex, jy),
        w(ey, jy),
        dp * jy[2],
        -w(ex, jx),
        -w(ey, jx),
        -dp * jx[2],
        dot(jy, fr),
        -dot(jx, fr),
        w(jy, jy),
        -w(jy, jx),
        w(jx, jx),
    ];
    (direct, modal)
}

/// The elastic bodies' shape values `s_jr` and products `s_jr s_js` (fixed by the bodies,
/// computed once): the rotational modal part of `C` and `f_r` is
/// `C_{p, q̇_xr} = Σ_j s_jr p_x,j[p]`, `f_{q̇_xr} = Σ_j s_jr f_x,j`,
/// `C_{q̇_xr, q̇_xs} = Σ_j s_jr s_js xx_j` (and likewise for y and the x-y block), each a sum
/// over the bodies of their [`add_rotation`] terms.
#[derive(Clone, Debug)]
pub(crate) struct ShapeProducts {
    n: usize,
    /// `s_jr`, mode-major (`r * bodies + j`).
    s: Vec<f64>,
    /// `s_jr s_js`, pair-major (`(r * n + s) * bodies + j`).
    ss: Vec<f64>,
}

impl ShapeProducts {
    /// From the elastic bodies (the reference body left out).
    pub fn new(bodies: &[Body], n: usize) -> Self {
        let nb = bodies.len();
        let mut s = vec![0.0; n * nb];
        let mut ss = vec![0.0; n * n * nb];
        for (j, b) in bodies.iter().enumerate() {
            for r in 0..n {
                s[r * nb + j] = b.s[r];
                for q in 0..n {
                    ss[(r * n + q) * nb + j] = b.s[r] * b.s[q];
                }
            }
        }
        Self { n, s, ss }
    }

    /// Adds the modal rows and columns of `C` and `f_r` from `terms` (one row of
    /// [`MODAL_TERMS`] per elastic body, in the order of [`Self::new`]): the sums of
    /// [`Self::accumulate`] over the bodies, added by [`Self::finish`].
    #[cfg(test)]
    pub fn add_modal(&self, terms: &[f64], g: &mut Partitioned) {
        let mut sums = self.sums();
        for (j, t) in terms.chunks_exact(MODAL_TERMS).enumerate() {
            self.accumulate(j, t.try_into().unwrap(), &mut sums);
        }
        self.finish(&sums, g);
    }

    /// The zeroed sums of [`Self::accumulate`]: `n × 8` linear, `n × n × 3` quadratic.
    pub fn sums(&self) -> Vec<f64> {
        vec![0.0; self.n * 8 + self.n * self.n * 3]
    }

    /// Adds elastic body `j`'s modal terms times its shape values to `sums` (the bodies in
    /// their order, one after the other: each sum over the bodies in that order).
    #[inline(always)]
    pub fn accumulate(&self, j: usize, t: &[f64; MODAL_TERMS], sums: &mut [f64]) {
        let (n, nb) = (self.n, self.s.len() / self.n.max(1));
        let (lin, quad) = sums.split_at_mut(n * 8);
        for (r, l) in lin.chunks_exact_mut(8).enumerate() {
            let sr = self.s[r * nb + j];
            for (v, tt) in l.iter_mut().zip(t) {
                *v += sr * tt;
            }
        }
        for (rq, q) in quad.chunks_exact_mut(3).enumerate() {
            let p = self.ss[rq * nb + j];
            for (v, tt) in q.iter_mut().zip(&t[8..]) {
                *v += p * tt;
            }
        }
    }

    /// Adds the sums of [`Self::accumulate`] to the modal rows and columns of `C` and `f_r`.
    #[inline(always)]
    pub fn finish(&self, sums: &[f64], g: &mut Partitioned) {
        let (nr, n) = (g.nr, self.n);
        let (c, f_r) = (&mut g.c, &mut g.f_r);
        let (lin, quads) = sums.split_at(n * 8);
        for r in 0..n {
            let lin = &lin[r * 8..(r + 1) * 8];
            for p in 0..3 {
                c[p * nr + 3 + r] += lin[p];
                c[p * nr + 3 + n + r] += lin[3 + p];
            }
            f_r[3 + r] += lin[6];
            f_r[3 + n + r] += lin[7];
            for q in 0..n {
                let quad = &quads[(r * n + q) * 3..(r * n + q + 1) * 3];
                c[(3 + r) * nr + 3 + n + q] += quad[1];
                if q >= r {
                    c[(3 + r) * nr + 3 + q] += quad[0];
                    c[(3 + n + r) * nr + 3 + n + q] += quad[2];
                }
            }
        }
    }
}

/// Adds the generalised force of a lateral force `force` along the inertial axis `i` (0: x,
/// 1: y) at the axis point with shape values `u` and lever `ℓ`: `(∂V/∂S)ᵀ e_i force`; in N
/// components `e_i` is row `i` of `R_N`.
#[inline(always)]
pub(crate) fn add_station_force(
    u: &[f64],
    ell: f64,
    i: usize,
    force: f64,
    f: &Frame,
    g: &mut Partitioned,
) {
    let n = u.len();
    let mut a = [0.0, 0.0, ell];
    for ((&ur, &qx), &qy) in u.iter().zip(f.qx).zip(f.qy) {
        a[0] += ur * qx;
        a[1] += ur * qy;
    }
    let e_n = scale(force, f.r_n[i]);
    let lever = cross(a, e_n);
    g.f_v = add(g.f_v, e_n);
    g.f_r[0] += lever[0];
    g.f_r[1] += lever[1];
    let (fx, fy) = g.f_r[3..3 + 2 * n].split_at_mut(n);
    for ((x, y), &ur) in fx.iter_mut().zip(fy).zip(u) {
        *x += ur * e_n[0];
        *y += ur * e_n[1];
    }
}
