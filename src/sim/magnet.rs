//! The force law of one AMB axis in the time simulation: the differential law of
//! [`crate::control::Actuator::force`] with the flux density of each magnet saturating, so that
//! the force stays bounded however close the rotor comes to a pole face (or beyond it, where
//! the backup bearing's penetration could put a station numerically).
//!
//! One electromagnet (two poles of area `A` at the half angle α, `N` turns, gap `g` on each
//! pole, coil current `i_c`): with unsaturated iron the flux density in the gap is
//! `B_l = μ0 N i_c / (2 g)` (T) and the magnet pulls with `F = B² A cos α / μ0` (N), which for
//! `B = B_l` is `k i_c² / g²`, `k = μ0 N² A cos α / 4`: the law the linear analyses use. The
//! lamination iron saturates at `B_s`: the flux density that reaches the gap is
//!
//! ```text
//! B = B_l / (1 + (B_l / B_s)^p)^(1/p),   p = 8
//! ```
//!
//! a sharp knee: `B/B_l = 1 − (B_l/B_s)^p / p + …`, so the force is today's law to
//! `2 (B_l/B_s)^8 / 8` relative (2.4·10⁻⁶ at `B_l = 0.25 B_s`, 4·10⁻³ at `0.5 B_s`) and
//! `B → B_s` above the knee: no magnet pulls harder than `F_s = B_s² A cos α / μ0`. The axis
//! force is `F_up − F_down` with the gaps `g0 − x` and `g0 + x` (each kept ≥ `g0 / 1000`: the
//! saturated magnet's force does not depend on it) and the coil currents
//! `i0 ± i` held in `[0, i0 + i_max]` (the amplifier delivers no negative current and the
//! control current is limited to `±i_max`).
//!
//! The amplifier drives each coil from a supply of voltage `V` ([`DEFAULT_SUPPLY_V`]). The coil
//! voltage is the rate of its flux linkage, `u = dλ/dt`, `λ = L(g) i_c`, `L(g) = μ0 N² A / (2 g)`
//! (two poles in series, each across `g`; iron reluctance and coil resistance left out), so
//! `|dλ/dt| ≤ V`: over a sample `T` a coil's flux linkage changes by at most `V T`
//! ([`MagnetAxis::supply_limited`]). The bound holds both for changing the current at a fixed
//! gap (`di/dt ≤ V / L`, [`MagnetAxis::slew_a_per_s`]) and for the motional EMF `i_c dL/dt =
//! −i_c L ġ / g` of a gap that changes: holding the current of a magnet whose gap opens or
//! closes costs voltage, and beyond `V` the flux stays nearly constant (the current follows the
//! gap, `i_c ∝ g`). Without it an ideal current source would hold kilo-ampere-turns against a
//! rotor whirling at a kilohertz in its backup clearance — a motional EMF near 1 kV on the
//! example, a power no 150 V amplifier delivers — and would feed that whirl.
//!
//! Default `B_s` = 1.5 T: the knee of the non-oriented silicon steel AMB laminations are made
//! of (e.g. EN 10106 grade M270-35A reaches about 1.5 T at 2.5 kA/m; designers keep the bias
//! plus control flux below it). Without a magnetic circuit in the rotor file the axis keeps the
//! linear law `k_i i + k_s x` with the current limit (no pole geometry to saturate).

use crate::control::Actuator;
use crate::input::{Amb, MU0};

/// Saturation flux density of the lamination iron used when the rotor file gives none, T.
pub const DEFAULT_SATURATION_T: f64 = 1.5;

/// Supply voltage of the amplifiers used when the rotor file gives none, V: the DC bus of a
/// common PWM AMB amplifier (150-300 V); the lower end, so the slew limit is not optimistic.
pub const DEFAULT_SUPPLY_V: f64 = 150.0;

/// Exponent of the saturation knee (module doc).
pub const KNEE: i32 = 8;

/// The saturating force law of one AMB axis (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct MagnetAxis {
    /// The linearised and unsaturated laws (k_i, k_s, circuit, current limit).
    pub actuator: Actuator,
    /// `A cos α / μ0` of one magnet, m²/(H/m), and `μ0 N / 2`, T m/A: `None` without a circuit.
    geometry: Option<(f64, f64)>,
    /// `B_s`, T.
    pub saturation_t: f64,
    /// `μ0 N² A / 2` of one magnet (H m: its inductance times its gap), `None` without a circuit.
    inductance_gap: Option<f64>,
    /// The amplifier's supply voltage, V.
    pub supply_v: f64,
}

impl MagnetAxis {
    /// The axis of `amb` with saturation flux density `saturation_t` (T).
    pub fn new(amb: &Amb, saturation_t: f64) -> Self {
        Self {
            actuator: Actuator::new(amb),
            geometry: amb.circuit.as_ref().map(|c| {
                let a = c.pole_area * c.pole_angle_deg.to_radians().cos() / MU0;
                (a, 0.5 * MU0 * c.coil_turns)
            }),
            saturation_t,
            inductance_gap: amb
                .circuit
                .as_ref()
                .map(|c| 0.5 * MU0 * c.coil_turns * c.coil_turns * c.pole_area),
            supply_v: DEFAULT_SUPPLY_V,
        }
    }

    /// The fastest change of the control current the amplifier can drive at the displacement
    /// `x` (m), A/s: `V / L` of the magnet with the smaller gap, `L = μ0 N² A / (2 g)` (two
    /// poles in series, each across `g`; the iron's reluctance, the coil resistance and the
    /// motion's back-EMF left out, so the bound is the largest the supply allows). ∞ without a
    /// circuit.
    #[inline(always)]
    pub fn slew_a_per_s(&self, x: f64) -> f64 {
        let (Some(lg), Some((_, _, g0))) = (self.inductance_gap, self.actuator.circuit) else {
            return f64::INFINITY;
        };
        let g = (g0 - x.abs()).max(1e-3 * g0);
        self.supply_v * g / lg
    }

    /// The control current (A) the amplifiers can apply from this sample on, closest to the
    /// command `cmd` (A): each coil's flux linkage `λ = L(g) i_c` (module doc) within `V T` of
    /// its value at the last sample (current `last_i` at displacement `last_x`, m), now at the
    /// displacement `x` (m), over the sample `t_s` (s); a coil's current stays ≥ 0. When the two
    /// coils' ranges do not meet, the middle of the gap between them. `cmd` without a circuit.
    #[inline(always)]
    pub fn supply_limited(&self, cmd: f64, (last_i, last_x): (f64, f64), x: f64, t_s: f64) -> f64 {
        let (Some(lg), Some((_, i0, g0))) = (self.inductance_gap, self.actuator.circuit) else {
            return cmd;
        };
        let g_min = 1e-3 * g0;
        let (gu0, gd0) = ((g0 - last_x).max(g_min), (g0 + last_x).max(g_min));
        let (gu, gd) = ((g0 - x).max(g_min), (g0 + x).max(g_min));
        let dl = self.supply_v * t_s;
        // The range of a coil's current at its new gap: flux within V T of the last one, ≥ 0.
        let range = |coil: f64, g_last: f64, g: f64| {
            let l = lg * coil.max(0.0) / g_last;
            (((l - dl) * g / lg).max(0.0), (l + dl) * g / lg)
        };
        let (lo_u, hi_u) = range(i0 + last_i, gu0, gu);
        let (lo_d, hi_d) = range(i0 - last_i, gd0, gd);
        // i0 + i in [lo_u, hi_u] (a coil held off counts as 0); i0 − i in [lo_d, hi_d].
        let lo = if lo_u > 0.0 {
            lo_u - i0
        } else {
            f64::NEG_INFINITY
        }
        .max(i0 - hi_d);
        let hi = (hi_u - i0).min(if lo_d > 0.0 { i0 - lo_d } else { f64::INFINITY });
        if lo <= hi {
            cmd.clamp(lo, hi)
        } else {
            0.5 * (lo + hi)
        }
    }

    /// The largest pull of one magnet, `B_s² A cos α / μ0`, N (∞ without a circuit).
    pub fn saturation_force_n(&self) -> f64 {
        self.geometry
            .map_or(f64::INFINITY, |(a, _)| a * self.saturation_t.powi(2))
    }

    /// The pull of one magnet with coil current `coil` (A, ≥ 0) across the gap `gap` (m):
    /// `A cos α B² / μ0` with `B² = B_l² / (1 + r⁸)^(1/4)`, `r = B_l / B_s` (module doc), the
    /// fourth root taken as two square roots.
    #[inline(always)]
    fn pull(&self, a: f64, n_half: f64, coil: f64, gap: f64) -> f64 {
        const _: () = assert!(KNEE == 8, "the pull takes the knee's root as square roots");
        let b_l = n_half * coil / gap;
        let r2 = (b_l / self.saturation_t).powi(2);
        let r8 = (r2 * r2) * (r2 * r2);
        a * (b_l * b_l) / (1.0 + r8).sqrt().sqrt()
    }

    /// The axis force (N) for the control current `i` (A) at the displacement `x` (m), any `x`.
    #[inline(always)]
    pub fn force(&self, i: f64, x: f64) -> f64 {
        let (Some((a, n_half)), Some((_, i0, g0))) = (self.geometry, self.actuator.circuit) else {
            return self.actuator.linear_force(i, x);
        };
        let i = self.actuator.limit(i);
        let top = i0 + self.actuator.current_limit.unwrap_or(f64::INFINITY);
        let (up, down) = ((i0 + i).clamp(0.0, top), (i0 - i).clamp(0.0, top));
        let g_min = 1e-3 * g0;
        self.pull(a, n_half, up, (g0 - x).max(g_min))
            - self.pull(a, n_half, down, (g0 + x).max(g_min))
    }

    /// The flux density of the stronger magnet, T (0 without a circuit): what the linear-range
    /// check compares with `B_s`.
    pub fn flux_density_t(&self, i: f64, x: f64) -> f64 {
        let (Some((_, n_half)), Some((_, i0, g0))) = (self.geometry, self.actuator.circuit) else {
            return 0.0;
        };
        let i = self.actuator.limit(i);
        let g_min = 1e-3 * g0;
        let up = n_half * (i0 + i).max(0.0) / (g0 - x).max(g_min);
        let down = n_half * (i0 - i).max(0.0) / (g0 + x).max(g_min);
        up.max(down)
    }
}
