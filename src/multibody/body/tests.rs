//! Tests of the body kinematics: the closed forms against the general vector forms and
//! central differences.

use super::*;

/// A body with two modes, used by the tests below.
fn test_body() -> Body {
    Body {
        mass: 1.0,
        diametral: 0.1,
        polar: 0.05,
        ell: 0.2,
        u: vec![0.8, -0.5],
        s: vec![3.0, -7.0],
    }
}

/// The general vector form of [`Body::tilt`] (any `v`), the oracle of its closed form.
fn tilt_general(body: &Body, f: &Frame) -> Tilt {
    let (mut phi, mut psi, mut dphi, mut dpsi) = (0.0, 0.0, 0.0, 0.0);
    for r in 0..body.s.len() {
        phi += body.s[r] * f.qx[r];
        psi += body.s[r] * f.qy[r];
        dphi += body.s[r] * f.dqx[r];
        dpsi += body.s[r] * f.dqy[r];
    }
    let rv = [-psi, phi, 0.0];
    let dv = [-dpsi, dphi, 0.0];
    let rt = exp_rotation(rv);
    let [_, c1, c2, d1, d2] = exp_coefficients(dot(rv, rv));
    // J_r columns along e_x (−ψ) and e_y (φ): J_r e = e − c₁ v × e + c₂ v × (v × e).
    let jr = |e: V3| {
        add(
            add(e, scale(-c1, cross(rv, e))),
            scale(c2, cross(rv, cross(rv, e))),
        )
    };
    let w_rel = jr(dv);
    let wn_e = mul_t(&rt, f.omega_n);
    let w_frame = add(wn_e, w_rel);
    let vdv = cross(rv, dv);
    let rate = 2.0 * dot(rv, dv);
    let cw = add(
        add(scale(-1.0, cross(w_rel, wn_e)), scale(-d1 * rate, vdv)),
        add(scale(d2 * rate, cross(rv, vdv)), scale(c2, cross(dv, vdv))),
    );
    Tilt {
        ex: mul_t(&rt, [1.0, 0.0, 0.0]),
        ey: mul_t(&rt, [0.0, 1.0, 0.0]),
        jx: jr([1.0, 0.0, 0.0]),
        jy: jr([0.0, 1.0, 0.0]),
        rt,
        w_frame,
        w: add(w_frame, [0.0, 0.0, f.spin]),
        cw,
    }
}

fn mat_mul(a: &[V3; 3], b: &[V3; 3]) -> [V3; 3] {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

/// `H = H_S S` and the convective terms equal central differences of H along the motion
/// with `Ṡ = 0`, and ω is the angular velocity of the body's frame plus the spin (h = 1e-5 s: O(h²) ≈ 1e-10 truncation), for small tilts (series branch)
/// and large ones (closed forms), to 1e-7 relative.
#[test]
fn convective_terms_are_the_time_derivative_of_h() {
    for (q0, dq) in [(2e-4, 0.3), (0.15, 2.0)] {
        let body = test_body();
        let ns = 10;
        let r0 = exp_rotation([0.3, -0.4, 0.2]);
        let w_n = [1.7, -2.3, 0.0];
        let qx0 = [q0, -0.5 * q0];
        let qy0 = [0.7 * q0, q0];
        let dqx = [dq, -0.4 * dq];
        let dqy = [-0.6 * dq, 0.9 * dq];
        let v_o = [0.2, 0.1, -0.3];
        let spin = 40.0;
        let at = |t: f64| {
            let qx: Vec<f64> = (0..2).map(|r| qx0[r] + t * dqx[r]).collect();
            let qy: Vec<f64> = (0..2).map(|r| qy0[r] + t * dqy[r]).collect();
            let r_n = mat_mul(&r0, &exp_rotation(scale(t, w_n)));
            let f = Frame {
                r_o: scale(t, v_o),
                v_o,
                r_n,
                omega_n: w_n,
                spin,
                qx: &qx,
                qy: &qy,
                dqx: &dqx,
                dqy: &dqy,
            };
            let st = body.state(&f, ns);
            let mut s = vec![0.0; ns];
            s[..3].copy_from_slice(&v_o);
            s[3..5].copy_from_slice(&w_n[..2]);
            s[5] = spin;
            s[6..8].copy_from_slice(&dqx);
            s[8..10].copy_from_slice(&dqy);
            let hs = |h: &[Vec<f64>; 3]| -> V3 {
                [0, 1, 2].map(|i| (0..ns).map(|k| h[i][k] * s[k]).sum())
            };
            (
                st.v,
                st.w,
                hs(&st.hv),
                hs(&st.hw),
                st.cv,
                st.cw,
                st.p,
                st.r_e,
            )
        };
        let h = 1e-5;
        let (v, w, hv, hw, cv, cw, _, re) = at(0.0);
        let (vp, wp, _, _, _, _, pp, rp) = at(h);
        let (vm, wm, _, _, _, _, pm, rm) = at(-h);
        // Angular velocity of the frame E from Rᵀ dR/dt (skew), plus the spin.
        let mut rdot = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                rdot[i][j] = (rp[i][j] - rm[i][j]) / (2.0 * h);
            }
        }
        let mut ret = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                ret[i][j] = (0..3).map(|k| re[k][i] * rdot[k][j]).sum();
            }
        }
        let w_fd = [ret[2][1], ret[0][2], ret[1][0] + spin];
        let close = |a: V3, b: V3, what: &str| {
            let scale = dot(b, b).sqrt().max(1.0);
            for i in 0..3 {
                assert!(
                    (a[i] - b[i]).abs() < 1e-7 * scale,
                    "{what} (q0 {q0}): {a:?} vs {b:?}"
                );
            }
        };
        close(w_fd, w, "ω = frame rate + spin");
        close(hv, v, "H_S S = V");
        close(hw, w, "H_S S = ω");
        close(scale(0.5 / h, add(pp, scale(-1.0, pm))), v, "dp/dt = V");
        close(scale(0.5 / h, add(vp, scale(-1.0, vm))), cv, "c_V");
        close(scale(0.5 / h, add(wp, scale(-1.0, wm))), cw, "c_ω");
    }
}

/// The closed form of [`Body::tilt`] equals the general vector form for small tilts (the
/// series branch) and large ones (closed forms), moving and spinning: every field to
/// 1e-15 of its scale (a few ulps: the two differ only in the order of the products).
#[test]
fn closed_form_tilt_equals_the_vector_form() {
    let body = test_body();
    for q0 in [0.0, 3e-7, 2e-4, 0.15] {
        let qx = [q0, -0.5 * q0];
        let qy = [0.7 * q0, q0];
        let dqx = [0.3, -0.12];
        let dqy = [-0.18, 0.27];
        let f = moving_frame(&qx, &qy, &dqx, &dqy);
        let (a, b) = (body.tilt(&f), tilt_general(&body, &f));
        for (x, y) in fields(&a).into_iter().zip(fields(&b)) {
            let scale = dot(y, y).sqrt().max(1.0);
            for i in 0..3 {
                assert!(
                    (x[i] - y[i]).abs() <= 1e-15 * scale,
                    "q0 {q0}: {x:?} vs {y:?}"
                );
            }
        }
    }
}

/// A frame turned, moving and spinning, with the modal coordinates and rates given.
fn moving_frame<'a>(qx: &'a [f64], qy: &'a [f64], dqx: &'a [f64], dqy: &'a [f64]) -> Frame<'a> {
    Frame {
        r_o: [0.0; 3],
        v_o: [0.2, 0.1, -0.3],
        r_n: exp_rotation([0.3, -0.4, 0.2]),
        omega_n: [1.7, -2.3, 0.0],
        spin: 40.0,
        qx,
        qy,
        dqx,
        dqy,
    }
}

/// Every vector of a [`Tilt`].
fn fields(t: &Tilt) -> [V3; 10] {
    let [r0, r1, r2] = t.rt;
    [t.ex, t.ey, t.jx, t.jy, t.w_frame, t.w, t.cw, r0, r1, r2]
}

/// The reference body has no shape values: its tilt (taken without the series) equals the
/// vector form exactly, moving and spinning.
#[test]
fn untilted_body_equals_the_vector_form() {
    let body = Body {
        mass: 2.0,
        diametral: 0.3,
        polar: 0.1,
        ell: -0.1,
        u: Vec::new(),
        s: Vec::new(),
    };
    let f = moving_frame(&[], &[], &[], &[]);
    let (a, b) = (body.tilt(&f), tilt_general(&body, &f));
    assert_eq!(fields(&a), fields(&b));
}
