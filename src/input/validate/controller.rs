//! `[controller.pid]`, `[controller.filter]`, `[controller.lq]`, `[controller.design]` and
//! `[thrust]`.

use super::{Checker, R};
use crate::input::raw::{RawFile, RawPid, S};
use crate::input::spec::*;

pub(super) fn controller(c: &Checker, raw: &RawFile) -> R<ControllerSpec> {
    let mut out = ControllerSpec::default();
    let Some(ctl) = &raw.controller else {
        return Ok(out);
    };
    let ambs: Vec<String> = raw
        .amb
        .iter()
        .map(|a| a.get_ref().name.get_ref().clone())
        .collect();
    out.radial = crate::input::controller::radial(c, ctl, &ambs)?;
    out.low_pass = super::low_pass::low_pass(c, ctl, &out.radial)?;
    if let Some(p) = &ctl.pid {
        pid(c, p, raw.amb.len(), &mut out.pid)?;
    }
    if let Some(f) = &ctl.filter {
        if let Some(v) = &f.frequency_hz {
            out.filter.frequency_hz = c.positive(v, "controller.filter.frequency_hz")?;
        }
        if let Some(v) = &f.damping {
            out.filter.damping = c.positive(v, "controller.filter.damping")?;
        }
    }
    if let Some(l) = &ctl.lq {
        if let Some(v) = &l.weight {
            out.lq.weight = Some(c.positive(v, "controller.lq.weight")?);
        }
        if let Some(v) = &l.input_weight {
            out.lq.input_weight = c.positive(v, "controller.lq.input_weight")?;
        }
        if let Some(v) = &l.design_speed_hz {
            out.lq.design_speed_hz = c.non_negative(v, "controller.lq.design_speed_hz")?;
        }
    }
    if let Some(d) = &ctl.design {
        design(c, d, &mut out.design)?;
    }
    Ok(out)
}

/// `[controller.pid]` over the defaults in `out`: the lead-lag numbers, the integral time (0:
/// none), one gain per AMB (`ambs` of them) and the two rigid-mode targets.
fn pid(c: &Checker, p: &RawPid, ambs: usize, out: &mut PidSpec) -> R<()> {
    let pos =
        |v: &Option<S<f64>>, key: &str, d: f64| v.as_ref().map_or(Ok(d), |v| c.positive(v, key));
    out.alpha1 = pos(&p.alpha1, "controller.pid.alpha1", out.alpha1)?;
    out.alpha2 = pos(&p.alpha2, "controller.pid.alpha2", out.alpha2)?;
    out.t1 = pos(&p.t1, "controller.pid.t1", out.t1)?;
    out.t2 = pos(&p.t2, "controller.pid.t2", out.t2)?;
    if let Some(v) = &p.integral_time {
        let t = c.non_negative(v, "controller.pid.integral_time")?;
        out.integral_time = (t > 0.0).then_some(t);
    }
    if let Some(g) = &p.gains {
        let gains = c.each(g, "controller.pid.gains", Checker::positive)?;
        if gains.len() != ambs {
            return Err(c.err(
                g.span(),
                "controller.pid.gains",
                format!(
                    "{} gains for {ambs} AMBs: give one per AMB, in file order",
                    gains.len(),
                ),
            ));
        }
        out.gains = Some(gains);
    }
    if let Some(t) = &p.rigid_targets_hz {
        let key = "controller.pid.rigid_targets_hz";
        let v = c.each(t, key, Checker::positive)?;
        if v.len() != 2 || v[0] >= v[1] {
            return Err(c.err(
                t.span(),
                key,
                "give two increasing frequencies [parallel, conical] in Hz",
            ));
        }
        out.rigid_targets_hz = [v[0], v[1]];
    }
    Ok(())
}

/// An increasing pair of positive numbers.
fn pair(c: &Checker, v: &S<Vec<S<f64>>>, key: &str) -> R<[f64; 2]> {
    match c.each(v, key, Checker::finite)?.as_slice() {
        &[a, b] if a > 0.0 && a < b => Ok([a, b]),
        _ => Err(c.err(
            v.span(),
            key,
            "give two increasing positive numbers [low, high]",
        )),
    }
}

/// `[controller.design]`.
fn design(c: &Checker, d: &crate::input::raw::RawDesign, out: &mut DesignOptions) -> R<()> {
    if let Some(v) = &d.peak_band {
        out.peak_band = pair(c, v, "controller.design.peak_band")?;
    }
    if let Some(v) = &d.target_reduction_db {
        out.target_reduction_db = c.positive(v, "controller.design.target_reduction_db")?;
    }
    if let Some(v) = &d.weight_range {
        let key = "controller.design.weight_range";
        let [lo, hi] = pair(c, v, key)?;
        let (a, b) = (lo.log10(), hi.log10());
        if a.fract() != 0.0 || b.fract() != 0.0 || a < -300.0 || b > 300.0 {
            return Err(c.err(v.span(), key, "give two powers of ten, e.g. [1e-8, 1e12]"));
        }
        out.weight_exponents = [a as i32, b as i32];
    }
    if let Some(v) = &d.response_speeds_hz {
        let key = "controller.design.response_speeds_hz";
        let speeds = c.each(v, key, Checker::finite)?;
        if speeds.iter().any(|s| *s < 0.0) {
            return Err(c.err(v.span(), key, "speeds must not be negative"));
        }
        out.response_speeds_hz = speeds;
    }
    if let Some(v) = &d.kalman_force_noise {
        out.kalman_force_noise_n = c.positive(v, "controller.design.kalman_force_noise")?;
    }
    if let Some(v) = &d.kalman_sensor_noise {
        out.kalman_sensor_noise_m = c.positive(v, "controller.design.kalman_sensor_noise")?;
    }
    if let Some(v) = &d.kalman_min_decay {
        out.kalman_min_decay_per_s = Some(c.non_negative(v, "controller.design.kalman_min_decay")?);
    }
    if let Some(v) = &d.rigid_band {
        out.rigid_band = pair(c, v, "controller.design.rigid_band")?;
    }
    Ok(())
}

/// `[thrust]`.
pub(super) fn thrust(c: &Checker, raw: &RawFile) -> R<Option<ThrustSpec>> {
    Ok(match &raw.thrust {
        None => None,
        Some(t) => {
            let t = t.get_ref();
            let opt =
                |v: &Option<S<f64>>, key: &str| v.as_ref().map(|v| c.positive(v, key)).transpose();
            Some(ThrustSpec {
                current_gain: c.positive(&t.current_gain, "thrust.current_gain")?,
                negative_stiffness: c
                    .non_negative(&t.negative_stiffness, "thrust.negative_stiffness")?,
                kp: c.positive(&t.kp, "thrust.kp")?,
                kd: c.positive(&t.kd, "thrust.kd")?,
                mass: opt(&t.mass, "thrust.mass")?,
                derivative_filter_hz: opt(&t.derivative_filter_hz, "thrust.derivative_filter_hz")?,
                air_gap: opt(&t.air_gap, "thrust.air_gap")?,
                bias_current: opt(&t.bias_current, "thrust.bias_current")?,
            })
        }
    })
}
