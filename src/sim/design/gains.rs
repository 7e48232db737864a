//! The gains of the schedule (`super`): the LQ weight, the Kalman filter's recovery and the LQ
//! and Kalman gains at every schedule speed, each controller's stages run only when it is
//! wanted and each failed stage recorded.

use super::*;
use crate::sim::ControllerKind;

/// The LQ weight, the filter's recovery and the schedule's gains, each stage's failure kept.
pub(super) struct Gains {
    pub(super) weight: f64,
    pub(super) recovery: Option<RecoveryChoice>,
    pub(super) k: Vec<Mat<f64>>,
    pub(super) l: Vec<Mat<f64>>,
    pub(super) failures: Vec<ControllerFailure>,
}

fn failure(kind: ControllerKind, stage: String, e: &DesignError) -> ControllerFailure {
    ControllerFailure {
        controller: kind,
        stage,
        reason: e.to_string(),
    }
}

/// The LQ gains and Kalman filters at every schedule speed: each controller's stages run only
/// when it is wanted, and a failed stage is recorded, not returned.
pub(super) fn gains(
    designer: &Designer,
    (once, crit): Critical,
    on: &Schedule,
    plan: &Plan,
    nc: usize,
) -> Result<Gains, DesignError> {
    use ControllerKind::{Lq, Lqg};
    let (wanted, n) = (plan.wanted, on.grid_hz.len());
    let np = on.augmented.first().map_or(0, |a| plant_part(a).0.nrows());
    let zeros = |r: usize, c: usize| vec![Mat::<f64>::zeros(r, c); n];
    let mut g = Gains {
        weight: f64::NAN,
        recovery: None,
        k: zeros(designer.axes.len(), nc + np),
        l: zeros(np, designer.axes.len()),
        failures: Vec::new(),
    };
    let want_lq = wanted.contains(&Lq) || wanted.contains(&Lqg);
    let crit = || match once.get() {
        Some(c) => Ok(c),
        None => crit()
            .map(|c| once.get_or_init(|| c))
            .map_err(|e| failure(Lq, "responses at the critical speeds".into(), &e)),
    };
    let lq = if want_lq {
        weight(designer, plan.source, &crit).and_then(|w| Ok((w, lq_gains(designer, w, on)?)))
    } else {
        Err(not_asked(Lq))
    };
    let (weight, k) = match lq {
        Ok(v) => v,
        Err(f) => {
            for kind in [Lq, Lqg] {
                g.failures.push(ControllerFailure {
                    controller: kind,
                    ..f.clone()
                });
            }
            return Ok(g);
        }
    };
    (g.weight, g.k) = (weight, k);
    if !wanted.contains(&Lq) {
        g.failures.push(not_asked(Lq));
    }
    if !wanted.contains(&Lqg) {
        g.failures.push(not_asked(Lqg));
        return Ok(g);
    }
    let searched = |d: Option<&Design>| -> Result<_, ControllerFailure> {
        let c = crit().map_err(|f| ControllerFailure {
            controller: Lqg,
            ..f
        })?;
        kalman(
            designer,
            c,
            weight,
            d.map(|d| d.synthesis.rigid_band_hz),
            on,
        )
    };
    let filter = match plan.source {
        Source::Design(d) if judged_on(designer, on.chain) => {
            filters(&d.synthesis.recovery, on).map(|l| (d.synthesis.recovery.clone(), l))
        }
        Source::Design(d) => searched(Some(d)),
        Source::Search => searched(None),
    };
    match filter {
        Ok((rec, l)) => (g.recovery, g.l) = (Some(rec), l),
        Err(f) => g.failures.push(f),
    }
    Ok(g)
}

/// The LQ weight: the design's, or searched at the critical speeds.
fn weight<'c>(
    designer: &Designer,
    source: Source,
    crit: &dyn Fn() -> Result<&'c CriticalSpeeds, ControllerFailure>,
) -> Result<f64, ControllerFailure> {
    match source {
        Source::Design(d) => Ok(d.synthesis.weight.weight),
        Source::Search => designer
            .choose_weight(crit()?)
            .map(|w| w.weight)
            .map_err(|e| failure(ControllerKind::Lq, "LQ weight".into(), &e)),
    }
}

/// The design's recovery was judged on `chain`: the rotor file's sampled loop is the
/// simulation's (the same rate, rule and analog elements on every axis; the Padé order, which
/// the sampled loop does not use, aside).
fn judged_on(designer: &Designer, chain: &SignalChain) -> bool {
    let file = &designer.chain;
    let n = designer.axes.len();
    let (Ok(ours), Ok(theirs)) = (file.axes_of(n), chain.axes_of(n)) else {
        return false;
    };
    file.is_sampled()
        && file.sampling() == chain.sampling()
        && ours.iter().zip(&theirs).all(|(a, b)| {
            a.amplifier_bandwidth_hz == b.amplifier_bandwidth_hz
                && a.sensor_bandwidth_hz == b.sensor_bandwidth_hz
                && a.delay() == b.delay()
        })
}

fn not_asked(kind: ControllerKind) -> ControllerFailure {
    ControllerFailure {
        controller: kind,
        stage: "not asked for".into(),
        reason: "only other controllers were designed".into(),
    }
}

/// The discrete LQ gain for weight `weight` at every schedule speed.
fn lq_gains(
    designer: &Designer,
    weight: f64,
    on: &Schedule,
) -> Result<Vec<Mat<f64>>, ControllerFailure> {
    use ControllerKind::Lq;
    on.augmented
        .iter()
        .zip(on.grid_hz)
        .map(|(aug, s)| {
            designer
                .dsp_gain_on(aug, weight, on.chain)
                .map_err(|e| failure(Lq, format!("discrete LQ gain at {s:.1} Hz"), &e))
        })
        .collect()
}

/// The Kalman filter's recovery search (in the rigid-mode band `band`, the designer's own when
/// None) and the filter at every schedule speed.
fn kalman(
    designer: &Designer,
    crit: &CriticalSpeeds,
    weight: f64,
    band: Option<[f64; 2]>,
    on: &Schedule,
) -> Result<(RecoveryChoice, Vec<Mat<f64>>), ControllerFailure> {
    use ControllerKind::Lqg;
    let fail = |stage: String| move |e: DesignError| failure(Lqg, stage, &e);
    let band = match band {
        Some(b) => b,
        None => {
            designer
                .augmented(0.0)
                .and_then(|rest| designer.rigid_band(&rest))
                .map_err(fail("rigid-body band".into()))?
                .1
        }
    };
    let recovery = designer
        .choose_recovery(crit, weight, band, on.chain)
        .map_err(fail("Kalman filter recovery".into()))?;
    let l = filters(&recovery, on)?;
    Ok((recovery, l))
}

/// The Kalman filter of the noise model `recovery` at every schedule speed.
fn filters(recovery: &RecoveryChoice, on: &Schedule) -> Result<Vec<Mat<f64>>, ControllerFailure> {
    let t = on
        .chain
        .dsp_sampling()
        .map_err(|e| {
            failure(
                ControllerKind::Lqg,
                "sample time".into(),
                &DesignError::from(e),
            )
        })?
        .0;
    on.augmented
        .iter()
        .zip(on.grid_hz)
        .map(|(aug, s)| {
            discrete_kalman_filter(aug, &recovery.estimator, t)
                .map(|f| f.l)
                .map_err(|e| {
                    let stage = format!("Kalman filter at {s:.1} Hz");
                    failure(ControllerKind::Lqg, stage, &e.into())
                })
        })
        .collect()
}
