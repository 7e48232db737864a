//! Stage 2 of the design: the LQ weight `w` of `Q = w diag(μ_r ω_r², μ_r)`, given or searched
//! over powers of ten for the target reduction of every elastic peak at every critical speed.
//! When the target cannot be judged (no critical speed, no finite peak) the choice says why
//! instead of reporting it met.

use super::{db, respond, CriticalSpeeds, DesignError, Designer};
use crate::closedloop::analysis::peak_in;
use crate::linalg::CareError;

/// The outcome of the LQ weight choice.
#[derive(Clone, Debug, serde::Serialize)]
pub struct WeightChoice {
    pub weight: f64,
    /// Every weight tried and the smallest reduction it gave over the critical speeds and elastic
    /// modes, dB (None: not measurable, see `unmet`).
    pub search: Vec<(f64, Option<f64>)>,
    /// The target reduction reached at every elastic peak of every critical speed.
    pub met: bool,
    /// Why the target was not met (None when met).
    pub unmet: Option<String>,
}

/// When no weight reaches the target, the weight taken is the smallest whose reduction is within
/// this of the largest found, dB: the LQ peak reduction saturates as the weight grows (the
/// gain grows as about `√w`, the peak no longer falls), and a larger weight then only raises
/// the gains until the DSP's discrete Riccati problem has no solution.
pub const SATURATION_DB: f64 = 0.5;

impl Designer<'_> {
    pub(super) fn band(&self, f: f64) -> (f64, f64) {
        let [lo, hi] = self.options.peak_band;
        (lo * f, hi * f)
    }

    /// The smallest reduction over the critical speeds and their elastic modes for a weight `w`
    /// (the LQ gain scheduled: designed at each critical speed), or why there is none.
    fn worst(&self, crit: &CriticalSpeeds, w: f64) -> Result<Result<f64, String>, DesignError> {
        if crit.speeds_hz.is_empty() {
            return Ok(Err(
                "no elastic critical speed in the speed range: no resonance to reduce".into(),
            ));
        }
        let mut worst = f64::INFINITY;
        for (i, a) in crit.augmented.iter().enumerate() {
            let k = self.lq_at(a, w)?.k;
            let lq = respond(a.closed_system(Some(&k))?, &crit.hz)?;
            if crit.modes_hz[i].is_empty() {
                return Ok(Err(format!(
                    "no elastic mode of the EROM found at the critical speed {:.1} Hz",
                    crit.speeds_hz[i]
                )));
            }
            for &f in &crit.modes_hz[i] {
                let (lo, hi) = self.band(f);
                let r = db(
                    peak_in(&crit.hz, &crit.pid[i], lo, hi),
                    peak_in(&crit.hz, &lq, lo, hi),
                );
                if !r.is_finite() {
                    return Ok(Err(format!(
                        "the resonance of the {f:.1} Hz mode at the critical speed {:.1} Hz has no finite peak in {lo:.1}-{hi:.1} Hz (outside the response grid, or not finite)",
                        crit.speeds_hz[i]
                    )));
                }
                worst = worst.min(r);
            }
        }
        Ok(Ok(worst))
    }

    /// Stage 2: the LQ weight, given (`[controller.lq] weight`) or the smallest power of ten in
    /// the search range that reaches the target reduction (else the smallest within
    /// [`SATURATION_DB`] of the best found).
    pub fn choose_weight(&self, crit: &CriticalSpeeds) -> Result<WeightChoice, DesignError> {
        crate::computations::count_weight_search();
        let target = self.options.target_reduction_db;
        let mut search = Vec::new();
        let verdict = |r: &Result<f64, String>| match r {
            Ok(v) if *v >= target => None,
            Ok(v) => Some(format!(
                "the smallest reduction is {v:.1} dB, below the {target} dB target"
            )),
            Err(why) => Some(why.clone()),
        };
        if let Some(w) = self.spec.controller.lq.weight {
            let r = self.worst(crit, w)?;
            search.push((w, r.clone().ok()));
            let unmet = verdict(&r);
            return Ok(WeightChoice {
                weight: w,
                search,
                met: unmet.is_none(),
                unmet,
            });
        }
        let [e0, e1] = self.options.weight_exponents;
        let mut best: Option<(f64, Result<f64, String>)> = None;
        for e in e0..=e1 {
            let w = 10f64.powi(e);
            // A weight whose Riccati equation has no stabilising solution is skipped.
            let Ok(r) = self.worst(crit, w) else { continue };
            search.push((w, r.clone().ok()));
            if let Err(why) = &r {
                // Not measurable: no weight will be.
                return Ok(WeightChoice {
                    weight: w,
                    search,
                    met: false,
                    unmet: Some(why.clone()),
                });
            }
            let better = match (&best, &r) {
                (None, _) => true,
                (Some((_, Ok(b))), Ok(v)) => v > b,
                _ => false,
            };
            let reached = verdict(&r).is_none();
            if better || reached {
                best = Some((w, r));
            }
            if reached {
                break;
            }
        }
        let Some((mut weight, mut r)) = best else {
            return Err(CareError::NotStabilising.into());
        };
        if let (Some(_), Ok(top)) = (verdict(&r), &r) {
            // Unmet: the smallest weight within SATURATION_DB of the largest reduction.
            if let Some(&(w, v)) = search
                .iter()
                .find(|(_, v)| v.is_some_and(|v| v >= top - SATURATION_DB))
            {
                (weight, r) = (w, Ok(v.unwrap_or(*top)));
            }
        }
        let unmet = verdict(&r).map(|why| {
            format!(
                "{why} for every weight 1e{e0}..1e{e1}; weight {weight:e} is the smallest \
                 within {SATURATION_DB} dB of the largest"
            )
        });
        Ok(WeightChoice {
            weight,
            search,
            met: unmet.is_none(),
            unmet,
        })
    }
}
