//! The digital controller written out for a DSP: its matrices as JSON and as portable C99
//! (`controller.h`, `controller.c`: one state struct, one step function, no allocation,
//! `double`, or `float` with `-DAMB_FLOAT`). The C step is the same arithmetic, in the same
//! order, as [`crate::sim::DigitalController::step`], on the same matrices, with its generalized
//! notch filter ([`crate::sim::notch`], compiled in when `AMB_NOTCH` is 1; link with `-lm`).

use crate::sim::{ControllerKind, DigitalController};
use std::fmt::Write;

/// The controller as JSON (every matrix row-major, with its dimensions).
pub fn to_json(c: &DigitalController) -> Result<String, serde_json::Error> {
    serde_json::to_string_pretty(c)
}

fn array(out: &mut String, name: &str, v: &[f64]) {
    let _ = write!(out, "static const amb_real {name}[{}] = {{", v.len().max(1));
    if v.is_empty() {
        out.push('0');
    }
    for (i, x) in v.iter().enumerate() {
        if i % 4 == 0 {
            out.push_str("\n    ");
        }
        let _ = write!(out, "{x:.17e}, ");
    }
    out.push_str("\n};\n");
}

/// Text from the rotor file made safe for a C comment: ASCII letters, digits, space and
/// `_-.,:+()[]` kept, every other character (`*`, `/`, `\`, quotes, `?`, line breaks, non-ASCII)
/// written as `<U+XXXX>`, so no name can close the comment, continue a line, form a trigraph
/// or reach the compiler as code.
pub fn c_comment_text(text: &str) -> String {
    text.chars()
        .map(|ch| {
            if ch.is_ascii_alphanumeric() || " _-.,:+()[]".contains(ch) {
                ch.to_string()
            } else {
                format!("<U+{:04X}>", u32::from(ch))
            }
        })
        .collect()
}

/// Why a controller cannot be written as C.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A matrix entry is NaN or infinite: the C array would not compile (or would run wild).
    #[error("{matrix}[{index}] of the {controller} controller is {value}: not exported as C")]
    NotFinite {
        controller: &'static str,
        matrix: &'static str,
        index: usize,
        value: f64,
    },
    #[error("cannot write the controller as JSON: {0}")]
    Json(#[from] serde_json::Error),
}

/// `(controller.h, controller.c)`; refused when an entry is not finite.
pub fn to_c_checked(c: &DigitalController) -> Result<(String, String), ExportError> {
    let k = c.k.concat();
    let phi_o = c.phi_o.concat();
    let gamma_o = c.gamma_o.concat();
    let tables: [(&'static str, &[f64]); 9] = [
        ("PHI_C", &c.phi_c),
        ("GAMMA_C", &c.gamma_c),
        ("C_C", &c.c_c),
        ("D_C", &c.d_c),
        ("GRID_HZ", &c.speeds_hz),
        ("K_TABLE", &k),
        ("PHI_O", &phi_o),
        ("GAMMA_O", &gamma_o),
        ("SAMPLE_RATE_HZ", std::slice::from_ref(&c.sample_rate_hz)),
    ];
    let notch = c.notch.as_ref().map(notch_arrays).unwrap_or_default();
    let notch_tables = notch.iter().map(|(n, v)| (*n, v.as_slice()));
    for (matrix, v) in tables.into_iter().chain(notch_tables) {
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ExportError::NotFinite {
                controller: c.kind.name(),
                matrix,
                index,
                value,
            });
        }
    }
    Ok(to_c(c))
}

/// `(controller.h, controller.c)`. Names from the rotor file reach only comments, through
/// [`c_comment_text`]; identifiers are the crate's own. Use [`to_c_checked`] unless every
/// entry is known finite.
pub fn to_c(c: &DigitalController) -> (String, String) {
    (header(c), source(c))
}

/// `controller.h`: the sizes, the state and the two functions.
fn header(c: &DigitalController) -> String {
    let kind = match c.kind {
        ControllerKind::Pid => 0,
        ControllerKind::Lq => 1,
        ControllerKind::Lqg => 2,
    };
    let ng = c.speeds_hz.len();
    let mut h = String::new();
    let _ = write!(
        h,
        r#"/* The digital AMB controller exported by ambrotor ({name}, {fs} Hz, {disc} discretisation of
 * the continuous design; see the crate's sim::controller module for the equations).
 *   e[k] = -(y[k] + K(speed) [x_c; x_p]);  i[k] = clip(C_c x_c[k] + D_c e[k]);  x_c[k+1] = Phi_c x_c + Gamma_c e
 *   (clip: to +-CURRENT_LIMIT, the amplifier's limit, so the filter sees the current the coils get)
 *   LQG: x_o[k+1] = Phi_o(speed) x_o + Gamma_o(speed) [i; y]   (x_p = x_o)
 * Gains interpolated linearly in the measured speed, held outside the grid. C99, no allocation.
 * Define AMB_FLOAT for single precision. */
#ifndef AMB_CONTROLLER_H
#define AMB_CONTROLLER_H

#ifdef AMB_FLOAT
typedef float amb_real;
#else
typedef double amb_real;
#endif

#define AMB_KIND {kind} /* 0 PID, 1 PID + LQ (plant state measured), 2 PID + LQG */
#define AMB_SAMPLE_RATE_HZ {fs:.17e}
#define AMB_N_AXES {na}
#define AMB_N_CTRL {nc}
#define AMB_N_PLANT {np}
#define AMB_N_GRID {ng}
#define AMB_NOTCH {notch} /* 1: the generalized notch filter (unbalance rejection) runs */
#define AMB_NOTCH_N_GRID {nng}
#define AMB_NOTCH_N_BANDS {nb}

typedef struct {{
    amb_real x_c[AMB_N_CTRL];
    amb_real x_o[AMB_N_PLANT];
    amb_real q_re[AMB_N_AXES]; /* the notch filter's complex state per axis */
    amb_real q_im[AMB_N_AXES];
}} amb_controller;

void amb_controller_reset(amb_controller *s);

/* One sample: y[AMB_N_AXES] sensor signals (m) in the axis order [{axes}], speed (Hz), x_p the
 * plant state for AMB_KIND 1 (else may be NULL), current[AMB_N_AXES] the commands (A). */
void amb_controller_step(amb_controller *s, const amb_real *y, amb_real speed_hz,
                         const amb_real *x_p, amb_real *current);

#endif
"#,
        name = c.kind.name(),
        fs = c.sample_rate_hz,
        disc = match c.discretisation {
            crate::sim::Discretisation::Zoh => "ZOH",
            crate::sim::Discretisation::Tustin => "Tustin",
        },
        na = c.n_axes,
        nc = c.n_controller,
        np = c.n_plant,
        notch = u8::from(c.notch.is_some()),
        nng = c.notch.as_ref().map_or(1, |n| n.speeds_hz.len()),
        nb = c.notch.as_ref().map_or(0, |n| n.spec.off_bands_hz.len()),
        axes = c
            .axes
            .iter()
            .map(|a| c_comment_text(a))
            .collect::<Vec<_>>()
            .join(", "),
    );
    h
}

/// `controller.c`: the tables and the step.
fn source(c: &DigitalController) -> String {
    let mut s =
        String::from("#include \"controller.h\"\n#include <stddef.h>\n#include <math.h>\n\n");
    array(&mut s, "PHI_C", &c.phi_c);
    array(&mut s, "GAMMA_C", &c.gamma_c);
    array(&mut s, "C_C", &c.c_c);
    array(&mut s, "D_C", &c.d_c);
    // The amplifier's limits (1e300: none), where the commands are clipped.
    let limits: Vec<f64> = c
        .current_limit_a
        .iter()
        .map(|l| if l.is_finite() { *l } else { 1e300 })
        .collect();
    array(&mut s, "CURRENT_LIMIT", &limits);
    array(&mut s, "GRID_HZ", &c.speeds_hz);
    array(&mut s, "K_TABLE", &c.k.concat());
    array(&mut s, "PHI_O", &c.phi_o.concat());
    array(&mut s, "GAMMA_O", &c.gamma_o.concat());
    if let Some(n) = &c.notch {
        for (name, v) in notch_arrays(n) {
            array(&mut s, name, &v);
        }
        s.push_str(NOTCH_C);
    }
    s.push_str(STEP_C);
    s
}

/// The notch filter's tables: `NOTCH_PARAMS` = (ε, t_s, on_above_hz, fade_hz, mode: 0
/// force-free, 1 displacement-free), the off bands (lo, hi pairs), the phase table's speeds and
/// `T` (re, im; row-major per speed).
fn notch_arrays(n: &crate::sim::notch::DspNotch) -> Vec<(&'static str, Vec<f64>)> {
    let mode = match n.mode {
        crate::input::RejectionMode::ForceFree => 0.0,
        crate::input::RejectionMode::DisplacementFree => 1.0,
    };
    vec![
        (
            "NOTCH_PARAMS",
            vec![
                n.gain_per_s,
                n.sample_time_s,
                n.spec.on_above_hz,
                n.spec.fade_hz,
                mode,
            ],
        ),
        ("NOTCH_BANDS", n.spec.off_bands_hz.concat()),
        ("NOTCH_GRID_HZ", n.speeds_hz.clone()),
        ("NOTCH_T_RE", n.t_re.concat()),
        ("NOTCH_T_IM", n.t_im.concat()),
    ]
}

const NOTCH_C: &str = r#"
/* The generalized notch filter (crate::sim::notch): hat = 2 Re(T q) is subtracted from the
 * current command; q[k+1] = phi q + gamma eps w r, phi = exp((-sigma + j W) ts),
 * gamma = (phi - 1) / (-sigma + j W), sigma = eps (1 - w), W = 2 pi speed. */
static amb_real notch_ramp(amb_real x) {
    if (x < 0) x = 0;
    if (x > 1) x = 1;
    return 0.5 - 0.5 * cos(3.14159265358979323846 * x);
}

static amb_real notch_activity(amb_real speed) {
    amb_real f = NOTCH_PARAMS[3], w = notch_ramp((speed - NOTCH_PARAMS[2]) / f);
    int b;
    for (b = 0; b < AMB_NOTCH_N_BANDS; ++b) {
        amb_real below = notch_ramp((NOTCH_BANDS[2 * b] - speed) / f);
        amb_real above = notch_ramp((speed - NOTCH_BANDS[2 * b + 1]) / f);
        w *= below > above ? below : above;
    }
    return w;
}

static void notch_interpolation(amb_real speed, int *j, amb_real *w, int *up) {
    int n = AMB_NOTCH_N_GRID;
    *j = 0;
    *w = 0;
    if (n >= 2 && speed > NOTCH_GRID_HZ[0]) {
        if (speed >= NOTCH_GRID_HZ[n - 1]) { *j = n - 2; *w = 1; }
        else {
            while (*j + 1 < n && NOTCH_GRID_HZ[*j + 1] <= speed) ++*j;
            *w = (speed - NOTCH_GRID_HZ[*j]) / (NOTCH_GRID_HZ[*j + 1] - NOTCH_GRID_HZ[*j]);
        }
    }
    *up = (*j + 1 < n) ? *j + 1 : n - 1;
}

static void notch_estimate(const amb_controller *s, amb_real speed, amb_real *hat) {
    enum { NA = AMB_N_AXES };
    int j, up, r, c;
    amb_real w;
    notch_interpolation(speed, &j, &w, &up);
    for (r = 0; r < NA; ++r) {
        amb_real v = 0;
        for (c = 0; c < NA; ++c) {
            int k = r * NA + c;
            amb_real tr = (1 - w) * NOTCH_T_RE[j * NA * NA + k] + w * NOTCH_T_RE[up * NA * NA + k];
            amb_real ti = (1 - w) * NOTCH_T_IM[j * NA * NA + k] + w * NOTCH_T_IM[up * NA * NA + k];
            v += tr * s->q_re[c] - ti * s->q_im[c];
        }
        hat[r] = 2 * v;
    }
}

static void notch_update(amb_controller *s, const amb_real *r, amb_real speed) {
    amb_real w = notch_activity(speed), eps = NOTCH_PARAMS[0], ts = NOTCH_PARAMS[1];
    amb_real pr = -eps * (1 - w), pi = 2.0 * 3.14159265358979323846 * speed;
    amb_real mag = exp(pr * ts), phr = mag * cos(pi * ts), phi_ = mag * sin(pi * ts);
    amb_real gr, gi;
    int k;
    if (hypot(pr, pi) * ts < 1e-8) { gr = ts; gi = 0; }
    else {
        amb_real nr = phr - 1, ni = phi_, d = pr * pr + pi * pi;
        gr = (nr * pr + ni * pi) / d;
        gi = (ni * pr - nr * pi) / d;
    }
    gr *= eps * w;
    gi *= eps * w;
    for (k = 0; k < AMB_N_AXES; ++k) {
        amb_real u = s->q_re[k], v = s->q_im[k];
        s->q_re[k] = phr * u - phi_ * v + gr * r[k];
        s->q_im[k] = phi_ * u + phr * v + gi * r[k];
    }
}
"#;

const STEP_C: &str = r#"
void amb_controller_reset(amb_controller *s) {
    int i;
    for (i = 0; i < AMB_N_CTRL; ++i) s->x_c[i] = 0;
    for (i = 0; i < AMB_N_PLANT; ++i) s->x_o[i] = 0;
    for (i = 0; i < AMB_N_AXES; ++i) s->q_re[i] = s->q_im[i] = 0;
}

static void interpolation(amb_real speed, int *j, amb_real *w) {
    int n = AMB_N_GRID;
    *j = 0;
    *w = 0;
    if (n < 2 || speed <= GRID_HZ[0]) return;
    if (speed >= GRID_HZ[n - 1]) { *j = n - 2; *w = 1; return; }
    while (*j + 1 < n && GRID_HZ[*j + 1] <= speed) ++*j;
    *w = (speed - GRID_HZ[*j]) / (GRID_HZ[*j + 1] - GRID_HZ[*j]);
}

void amb_controller_step(amb_controller *s, const amb_real *y, amb_real speed_hz,
                         const amb_real *x_p, amb_real *current) {
    enum { NA = AMB_N_AXES, NC = AMB_N_CTRL, NP = AMB_N_PLANT, NK = AMB_N_CTRL + AMB_N_PLANT };
    amb_real e[AMB_N_AXES], next[AMB_N_CTRL > AMB_N_PLANT ? AMB_N_CTRL : AMB_N_PLANT];
    int i, k, m, j = 0, up = 0;
    amb_real w = 0;
    const amb_real *xp = (AMB_KIND == 1) ? x_p : s->x_o;
    if (AMB_KIND != 0) {
        interpolation(speed_hz, &j, &w);
        up = (j + 1 < AMB_N_GRID) ? j + 1 : AMB_N_GRID - 1;
    }
    for (k = 0; k < NA; ++k) {
        amb_real v = y[k];
        if (AMB_KIND != 0) {
            const amb_real *lo = K_TABLE + (size_t)j * NA * NK, *hi = K_TABLE + (size_t)up * NA * NK;
            for (m = 0; m < NC; ++m) v += ((1 - w) * lo[k * NK + m] + w * hi[k * NK + m]) * s->x_c[m];
            for (m = 0; m < NP; ++m) v += ((1 - w) * lo[k * NK + NC + m] + w * hi[k * NK + NC + m]) * xp[m];
        }
        e[k] = -v;
    }
    amb_real cmd[AMB_N_AXES];
#if AMB_NOTCH
    amb_real hat[AMB_N_AXES];
    notch_estimate(s, speed_hz, hat);
#endif
    for (k = 0; k < NA; ++k) {
        amb_real c = 0, lim = CURRENT_LIMIT[k];
        for (m = 0; m < NC; ++m) c += C_C[k * NC + m] * s->x_c[m];
        for (m = 0; m < NA; ++m) c += D_C[k * NA + m] * e[m];
        cmd[k] = c > lim ? lim : (c < -lim ? -lim : c);
#if AMB_NOTCH
        c -= hat[k];
        current[k] = c > lim ? lim : (c < -lim ? -lim : c);
#else
        current[k] = cmd[k];
#endif
    }
#if AMB_NOTCH
    notch_update(s, NOTCH_PARAMS[4] == 0 ? current : y, speed_hz);
#endif
    if (AMB_KIND == 2) {
        const amb_real *pl = PHI_O + (size_t)j * NP * NP, *ph = PHI_O + (size_t)up * NP * NP;
        const amb_real *gl = GAMMA_O + (size_t)j * NP * 2 * NA, *gh = GAMMA_O + (size_t)up * NP * 2 * NA;
        for (i = 0; i < NP; ++i) {
            amb_real v = 0;
            for (m = 0; m < NP; ++m) v += ((1 - w) * pl[i * NP + m] + w * ph[i * NP + m]) * s->x_o[m];
            for (m = 0; m < 2 * NA; ++m) {
                amb_real u = (m < NA) ? cmd[m] : y[m - NA];
                v += ((1 - w) * gl[i * 2 * NA + m] + w * gh[i * 2 * NA + m]) * u;
            }
            next[i] = v;
        }
        for (i = 0; i < NP; ++i) s->x_o[i] = next[i];
    }
    for (i = 0; i < NC; ++i) {
        amb_real v = 0;
        for (m = 0; m < NC; ++m) v += PHI_C[i * NC + m] * s->x_c[m];
        for (m = 0; m < NA; ++m) v += GAMMA_C[i * NA + m] * e[m];
        next[i] = v;
    }
    for (i = 0; i < NC; ++i) s->x_c[i] = next[i];
}
"#;
