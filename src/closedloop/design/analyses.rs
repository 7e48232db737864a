//! Stage 4's parts ([`Designer::analyse_on`]): the synthesis with the chosen weight (the LQ
//! gain at the design speed, the Kalman filter's recovery search and gain), the three
//! closed-loop Campbell diagrams with the scheduled gains, the frequency responses at the
//! reference and critical speeds with the peak reductions of each elastic mode (PID vs PID + LQ
//! on the design model, PID vs PID + LQG on the loop as built), and the sensitivity peaks
//! (ISO 14839-3) over rest and the speeds the LQ is designed for.

use super::{
    db, CriticalSpeeds, DesignError, Designer, GainTable, LqgRigidChange, PeakReduction, Response,
    ResponseKind, SpeedPoint,
};
use crate::closedloop::analysis::{log_grid, peak_in, sensitivity};
use crate::closedloop::augmented::Augmented;
use crate::closedloop::lq::{elastic_weights, lq_problem, lqg_closed, LqDesign};
use crate::closedloop::lqg::{kalman_filter, Estimator, RecoveryChoice};
use faer::Mat;

/// The controller synthesis with the chosen weight.
pub(super) struct LqgSynthesis {
    pub lq: LqDesign,
    pub lq_problem: [Mat<f64>; 4],
    pub recovery: RecoveryChoice,
    pub kalman: Mat<f64>,
    pub kalman_residual: f64,
}

/// The responses and what they give at the critical speeds.
pub(super) struct Responses {
    pub responses: Vec<Response>,
    pub reductions: Vec<PeakReduction>,
    pub rigid_change_db: Vec<(f64, f64)>,
    pub lqg_rigid_change_db: Vec<LqgRigidChange>,
    /// The LQ gain at each critical speed.
    pub crit_k: Vec<Mat<f64>>,
}

/// The largest |S| per axis (PID, PID + LQ) and the PID + LQ curves at rest over `hz`.
pub(super) struct Sensitivities {
    pub pid: Vec<f64>,
    pub lq: Vec<f64>,
    pub hz: Vec<f64>,
    pub curves: Vec<Vec<f64>>,
}

impl Designer<'_> {
    /// The LQ gain at `[controller.lq] design_speed_hz`, its problem, and the Kalman filter of
    /// the recovery searched for the PID + LQG targets at the critical speeds.
    pub(super) fn synthesis(
        &self,
        crit: &CriticalSpeeds,
        w: f64,
        rigid_band_hz: [f64; 2],
    ) -> Result<LqgSynthesis, DesignError> {
        let r_in = self.spec.controller.lq.input_weight;
        let aug_d = self.augmented(self.spec.controller.lq.design_speed_hz)?;
        let lq = self.lq_at(&aug_d, w)?;
        let lq_problem = lq_problem(&aug_d, &elastic_weights(&aug_d, &self.elastic)?, w, r_in);
        let recovery = self.choose_recovery(crit, w, rigid_band_hz, &self.chain)?;
        let kal = kalman_filter(&aug_d, &recovery.estimator)?;
        Ok(LqgSynthesis {
            lq,
            lq_problem,
            recovery,
            kalman: kal.l,
            kalman_residual: kal.residual,
        })
    }

    /// The closed-loop Campbell diagrams of PID, PID + LQ and PID + LQG on the design model over
    /// `speeds_hz`, and the gains scheduled there (sorted by speed, each speed once).
    pub(super) fn campbells(
        &self,
        speeds_hz: &[f64],
        w: f64,
        est: &Estimator,
    ) -> Result<([Vec<SpeedPoint>; 3], GainTable), DesignError> {
        let mut campbell = [Vec::new(), Vec::new(), Vec::new()];
        let mut scheduled = Vec::new();
        for &s in speeds_hz {
            let a = self.augmented(s)?;
            let (k, l) = self.scheduled(&a, w, est)?;
            campbell[0].push(self.point(s, &a.closed(None))?);
            campbell[1].push(self.point(s, &a.closed(Some(&k)))?);
            campbell[2].push(self.point(s, &lqg_closed(&a, &a, &k, &l)?.a().to_owned())?);
            scheduled.push((s, k, l));
        }
        scheduled.sort_by(|a, b| a.0.total_cmp(&b.0));
        scheduled.dedup_by(|a, b| a.0 == b.0);
        let mut gains = GainTable::default();
        for (s, k, l) in scheduled {
            gains.speeds_hz.push(s);
            gains.k.push(k);
            gains.l.push(l);
        }
        Ok((campbell, gains))
    }

    /// The responses at the reference speeds and at the critical speeds, with the reductions of
    /// each elastic mode's peak and the change in the rigid band `rigid_band_hz` there.
    pub(super) fn responses_at(
        &self,
        crit: &CriticalSpeeds,
        rigid_band_hz: [f64; 2],
        w: f64,
        est: &Estimator,
    ) -> Result<Responses, DesignError> {
        let hz = &crit.hz;
        let mut out = Responses {
            responses: Vec::new(),
            reductions: Vec::new(),
            rigid_change_db: Vec::new(),
            lqg_rigid_change_db: Vec::new(),
            crit_k: Vec::new(),
        };
        for &s in &self.options.response_speeds_hz {
            let a = self.augmented(s)?;
            let r = self.response(&a, s, ResponseKind::Reference, w, est, hz)?.0;
            out.responses.push(r);
        }
        for (i, a) in crit.augmented.iter().enumerate() {
            let speed = crit.speeds_hz[i];
            let (r, k) = self.response(a, speed, ResponseKind::CriticalSpeed, w, est, hz)?;
            out.crit_k.push(k);
            let [lo, hi] = rigid_band_hz;
            let pid_model = r.pid_design_model.as_ref().unwrap_or(&r.pid);
            out.rigid_change_db.push((
                r.speed_hz,
                db(peak_in(hz, &r.lq, lo, hi), peak_in(hz, pid_model, lo, hi)),
            ));
            out.lqg_rigid_change_db.push(LqgRigidChange {
                critical_speed_hz: speed,
                change_db: db(peak_in(hz, &r.lqg, lo, hi), peak_in(hz, &r.pid, lo, hi)),
            });
            for &f in &crit.modes_hz[i] {
                let (lo, hi) = self.band(f);
                let (p, pm, l, g) = (
                    peak_in(hz, &r.pid, lo, hi),
                    peak_in(hz, pid_model, lo, hi),
                    peak_in(hz, &r.lq, lo, hi),
                    peak_in(hz, &r.lqg, lo, hi),
                );
                out.reductions.push(PeakReduction {
                    critical_speed_hz: r.speed_hz,
                    mode_hz: f,
                    pid_peak: p,
                    pid_design_model_peak: pm,
                    lq_peak: l,
                    lqg_peak: g,
                    reduction_db: db(pm, l),
                    lqg_reduction_db: db(p, g),
                });
            }
            out.responses.push(r);
        }
        Ok(out)
    }

    /// The sensitivity peaks per axis over rest (`aug0`) and the critical speeds (their LQ gains
    /// `crit_k`), PID and PID + LQ, and the PID + LQ curves at rest.
    pub(super) fn sensitivities(
        &self,
        aug0: &Augmented,
        crit: &CriticalSpeeds,
        crit_k: &[Mat<f64>],
        w: f64,
    ) -> Result<Sensitivities, DesignError> {
        let [s0, s1] = self.options.sensitivity_grid_hz;
        let s_hz = log_grid(s0, s1, self.options.sensitivity_points);
        let na = self.axes.len();
        let (mut sens_pid, mut sens_lq) = (vec![0.0f64; na], vec![0.0f64; na]);
        let mut curves = Vec::new();
        let k0 = self.lq_at(aug0, w)?.k;
        for (i, (a, k)) in std::iter::once((aug0, &k0))
            .chain(crit.augmented.iter().zip(crit_k))
            .enumerate()
        {
            let ck = &a.c + k;
            let sp = sensitivity(&a.closed(None), &a.b_u, &a.c, &s_hz)?;
            let sl = sensitivity(&a.closed(Some(k)), &a.b_u, &ck, &s_hz)?;
            for k in 0..na {
                sens_pid[k] = sens_pid[k].max(sp[k].iter().copied().fold(0.0, f64::max));
                sens_lq[k] = sens_lq[k].max(sl[k].iter().copied().fold(0.0, f64::max));
            }
            if i == 0 {
                curves = sl;
            }
        }
        Ok(Sensitivities {
            pid: sens_pid,
            lq: sens_lq,
            hz: s_hz,
            curves,
        })
    }
}
