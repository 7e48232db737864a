//! `[controller.low_pass]` ([`crate::input::low_pass`]): a positive corner below the Nyquist
//! frequency of every sampled axis, a damping ratio in `(0, 1]` (a larger one is two real
//! first-order lags, not a second-order section); only in `[controller]`, not in a per-AMB
//! override.

use super::{Checker, R};
use crate::input::low_pass::{LowPass, DEFAULT_LOW_PASS_DAMPING};
use crate::input::raw::RawController;
use crate::input::RadialControllers;

/// The validated table of `ctl` (None: the file gives none); `radial` are its validated laws
/// and chains.
pub(super) fn low_pass(
    c: &Checker,
    ctl: &RawController,
    radial: &RadialControllers,
) -> R<Option<LowPass>> {
    if let Some((name, o)) = ctl
        .amb
        .iter()
        .flatten()
        .find(|(_, o)| o.get_ref().low_pass.is_some())
    {
        return Err(c.err(
            o.span(),
            &format!("controller.amb.{name}.low_pass"),
            "the low-pass runs on every AMB: give it once, as [controller.low_pass]",
        ));
    }
    let Some(raw) = &ctl.low_pass else {
        return Ok(None);
    };
    let r = raw.get_ref();
    let key = "controller.low_pass.frequency_hz";
    let frequency_hz = c.positive(&r.frequency_hz, key)?;
    let rates = std::iter::once(&radial.chain)
        .chain(radial.overrides.iter().map(|o| &o.chain))
        .filter_map(|ch| ch.sample_rate_hz);
    if let Some(rate) = rates.filter(|f| frequency_hz >= 0.5 * f).reduce(f64::min) {
        return Err(c.err(
            r.frequency_hz.span(),
            key,
            format!(
                "a corner of {frequency_hz} Hz is not below the Nyquist frequency {} Hz of the \
                 DSP sampled at {rate} Hz",
                0.5 * rate
            ),
        ));
    }
    let damping_ratio = match &r.damping_ratio {
        Some(v) => {
            let key = "controller.low_pass.damping_ratio";
            let z = c.positive(v, key)?;
            if z > 1.0 {
                return Err(c.err(
                    v.span(),
                    key,
                    format!(
                        "a damping ratio of {z} makes two real first-order lags: give one in \
                         (0, 1]"
                    ),
                ));
            }
            z
        }
        None => DEFAULT_LOW_PASS_DAMPING,
    };
    Ok(Some(LowPass {
        frequency_hz,
        damping_ratio,
    }))
}
