//! The digital controller the design stands for: what the simulation runs and the C export
//! writes, and what the loop-transfer recovery judges its Kalman filter on when the loop is
//! sampled.
//!
//! The DSP runs, per axis, the law without the signal chain (the paper's sensor filter and
//! eq. 27, or the law of `[controller] kind`): the amplifier, the sensor, the delay and the hold
//! are the hardware around it and belong to the sampled plant
//! ([`crate::closedloop::sampled_loop`]). Its LQ gain is designed on that model
//! ([`Designer::dsp_augmented`]: the DSP's own states and the plant's), in discrete time on
//! the sampled model for a sampled loop ([`Designer::discrete_lq`], DARE), its Kalman filter is
//! designed in discrete time on the ZOH-sampled plant part with the chosen noise model
//! ([`crate::closedloop::lqg::discrete_kalman_filter`], one-step predictor: stable by
//! construction), and the law is discretised by the chain's rule
//! (`discretisation`, Tustin by default; the simulation's controller uses ZOH and says so).
//! With an ideal chain this model is the design's augmented system itself.

use super::{DesignError, Designer};
use crate::closedloop::augmented::{Augmented, AxisPath};
use crate::closedloop::lqg::{
    discrete_kalman_filter, plant_part, plant_zoh, predictor_observer, Estimator,
};
use crate::closedloop::sampled_loop::{spectral_radius, transition, DigitalLaw, SampledPlant};
use crate::control::{discrete_controller, SignalChain};
use crate::plant::{rotor_plant, PlantKind};
use crate::statespace::StateSpace;
use faer::Mat;
use std::f64::consts::PI;

/// The continuous law of the DSP `ẋ_c = A_c x_c + B_c e`, `i = C_c x_c + D_c e`.
#[derive(Clone, Debug)]
pub struct DspLaw {
    pub a_c: Mat<f64>,
    pub b_c: Mat<f64>,
    pub c_c: Mat<f64>,
    pub d_c: Mat<f64>,
}

/// What the sampled loop needs at one speed and does not depend on the Kalman filter.
pub struct SampledCase {
    pub speed_hz: f64,
    pub augmented: Augmented,
    pub k: Mat<f64>,
    plant: SampledPlant,
}

impl Designer<'_> {
    /// The axis paths of the DSP: each loop's filter and law, no chain block.
    pub(super) fn dsp_paths(&self) -> Vec<AxisPath> {
        self.loops
            .iter()
            .map(|l| AxisPath {
                measurement: l.filter.iter().cloned().collect(),
                controller: l.law.clone(),
                actuation: Vec::new(),
            })
            .collect()
    }

    /// The augmented system of the DSP's model at `speed_hz` (module doc).
    pub fn dsp_augmented(&self, speed_hz: f64) -> Result<Augmented, DesignError> {
        let plant = rotor_plant(&self.lin, self.spec, 2.0 * PI * speed_hz, PlantKind::Amb)?;
        Ok(Augmented::from_paths(
            &plant,
            &self.axes,
            &self.dsp_paths(),
        )?)
    }

    /// The continuous LQ gain of the DSP at the speed of `aug` (a [`Designer::dsp_augmented`])
    /// for weight `w` (the CARE of `closedloop::lq`).
    pub fn dsp_gain(&self, aug: &Augmented, w: f64) -> Result<Mat<f64>, DesignError> {
        Ok(self.lq_at(aug, w)?.k)
    }

    /// The LQ gain the DSP runs: on the DSP's loop of `chain` the discrete LQ of its own
    /// sampled model ([`Designer::discrete_lq`]), on the analog loop the continuous one
    /// ([`Designer::dsp_gain`]).
    pub fn dsp_gain_on(
        &self,
        aug: &Augmented,
        w: f64,
        chain: &SignalChain,
    ) -> Result<Mat<f64>, DesignError> {
        if chain.is_sampled() {
            Ok(self.discrete_lq(aug, w, chain)?.k)
        } else {
            self.dsp_gain(aug, w)
        }
    }

    /// The discrete LQ gain of the DSP on the DSP's loop of `chain` (error for the analog loop):
    /// the law discretised by the chain's rule (`Φ_c, Γ_c, C_d, D_d`) and the plant part held over `T` (`Φ_p, Γ_p`, ZOH), with
    /// the LQ term `v` added to the law's input (`e = −C_p x_p + v`, `v = −K z`, `z = (x_c, x_p)`):
    ///
    /// ```text
    /// z[k+1] = F z + G v,   F = [Φ_c, −Γ_c C_p; Γ_p C_d, Φ_p − Γ_p D_d C_p],  G = [Γ_c; Γ_p D_d]
    /// min Σ zᵀ Q T z + vᵀ R T v          (Q, R of the continuous problem, `closedloop::lq`)
    /// ```
    ///
    /// by the DARE (`linalg::dare`): `F − G K` is Schur stable by construction, so PID + LQ on
    /// the sampled model (ideal chain) is stable at any sample rate, where the continuous gain run
    /// by the DSP is not when the loop has poles beyond the Nyquist frequency (the UFU rig's
    /// controllers give PID + LQ real poles at −5e4 and −2e5 1/s). As `T → 0` it tends to the
    /// continuous gain (`tests/suite/design_exact.rs`). The chain's lags and delay are left out,
    /// as in the continuous design.
    pub fn discrete_lq(
        &self,
        aug: &Augmented,
        w: f64,
        chain: &SignalChain,
    ) -> Result<crate::linalg::dare::Dare, DesignError> {
        let (t, _) = chain.dsp_sampling()?;
        let d = self.discrete_law(aug, chain)?;
        let (a_p, c_p, _) = plant_part(aug);
        let zoh = plant_zoh(&a_p, &aug.b_i, &c_p, t)?;
        let (phi_c, gamma_c, c_d, d_d) = (d.a(), d.b(), d.c(), d.d());
        let (phi_p, gamma_p) = (zoh.a(), zoh.b());
        let f = blocks([
            [phi_c.to_owned(), -(gamma_c * &c_p)],
            [gamma_p * c_d, phi_p - gamma_p * d_d * &c_p],
        ]);
        let g = blocks([[gamma_c.to_owned()], [gamma_p * d_d]]);
        let [_, _, q, r] = self.dsp_lq_problem(aug, w)?;
        crate::linalg::dare::Dare::solve(f.as_ref(), g.as_ref(), (q * t).as_ref(), (r * t).as_ref())
            .map_err(|source| DesignError::Dare {
                what: "discrete LQ of the DSP",
                source,
            })
    }

    /// The continuous LQ problem `(A − B_U C, B_U, Q, R)` of `closedloop::lq` on the DSP's
    /// model `aug` for weight `w`: the `Q` and `R` [`Designer::discrete_lq`] samples.
    pub fn dsp_lq_problem(&self, aug: &Augmented, w: f64) -> Result<[Mat<f64>; 4], DesignError> {
        Ok(crate::closedloop::lq::lq_problem(
            aug,
            &crate::closedloop::lq::elastic_weights(aug, &self.elastic)?,
            w,
            self.spec.controller.lq.input_weight,
        ))
    }

    /// The DSP's law on `aug` (filter + controller of each axis) discretised by `chain`'s rule
    /// at its sample time (error for the analog loop).
    pub fn discrete_law(
        &self,
        aug: &Augmented,
        chain: &SignalChain,
    ) -> Result<StateSpace, DesignError> {
        let (t, rule) = chain.dsp_sampling()?;
        let law = self.dsp_law(aug)?;
        let block = StateSpace::new(law.a_c, law.b_c, law.c_c, law.d_c, None)?;
        Ok(discrete_controller(&block, t, rule)?)
    }

    /// The DSP's model at `speed_hz` and the LQ gain it runs for weight `w` on the loop of the
    /// rotor file ([`Designer::dsp_gain_on`]).
    pub fn dsp_model(&self, speed_hz: f64, w: f64) -> Result<(Augmented, Mat<f64>), DesignError> {
        let aug = self.dsp_augmented(speed_hz)?;
        let k = self.dsp_gain_on(&aug, w, &self.chain)?;
        Ok((aug, k))
    }

    /// The continuous law of the DSP: the controller-side block of `aug` (a
    /// [`Designer::dsp_augmented`]), whose plant states must come last.
    pub fn dsp_law(&self, aug: &Augmented) -> Result<DspLaw, DesignError> {
        let n = aug.n_states();
        let off = n - aug.n_plant();
        if aug.plant_states != (off..n).collect::<Vec<_>>() {
            return Err(DesignError::PlantStatesNotLast);
        }
        let na = self.axes.len();
        Ok(DspLaw {
            a_c: aug.a.submatrix(0, 0, off, off).to_owned(),
            b_c: aug.b_u.submatrix(0, 0, off, na).to_owned(),
            c_c: aug.c_i.submatrix(0, 0, na, off).to_owned(),
            d_c: aug.d_i.clone(),
        })
    }

    /// The estimator-independent part of the DSP's loop of `chain` (error for the analog
    /// loop) at `speed_hz` for LQ weight `w`.
    pub fn sampled_case(
        &self,
        speed_hz: f64,
        w: f64,
        chain: &SignalChain,
    ) -> Result<SampledCase, DesignError> {
        let (t, _) = chain.dsp_sampling()?;
        let augmented = self.dsp_augmented(speed_hz)?;
        let k = self.dsp_gain_on(&augmented, w, chain)?;
        let (a_p, c_p, _) = plant_part(&augmented);
        let na = self.axes.len();
        let plant = StateSpace::new(a_p, augmented.b_i.clone(), c_p, Mat::zeros(na, na), None)?;
        Ok(SampledCase {
            speed_hz,
            augmented,
            k,
            plant: crate::closedloop::rejection::sampled_part(&plant, chain, t)?,
        })
    }

    /// The spectral radius of the sampled PID + LQG loop of `case` with the Kalman filter of
    /// `est`, or (`None`) of PID + LQ on the measured plant state.
    pub fn sampled_radius(
        &self,
        case: &SampledCase,
        est: Option<&Estimator>,
        chain: &SignalChain,
    ) -> Result<f64, DesignError> {
        let m = self.sampled_transition(case, est, chain)?;
        spectral_radius(&m).map_err(|source| DesignError::Eigen {
            of: "the sampled loop",
            source,
        })
    }

    /// The one-sample transition matrix of the loop [`Designer::sampled_radius`] judges
    /// ([`transition`]).
    pub fn sampled_transition(
        &self,
        case: &SampledCase,
        est: Option<&Estimator>,
        chain: &SignalChain,
    ) -> Result<Mat<f64>, DesignError> {
        let aug = &case.augmented;
        let (t, _) = chain.dsp_sampling()?;
        let d = self.discrete_law(aug, chain)?;
        let observer = match est {
            Some(est) => {
                let kal = discrete_kalman_filter(aug, est, t)?;
                Some((kal.phi_o, kal.gamma_o))
            }
            None => None,
        };
        Ok(transition(
            &case.plant,
            &DigitalLaw {
                phi_c: d.a().to_owned(),
                gamma_c: d.b().to_owned(),
                c_c: d.c().to_owned(),
                d_c: d.d().to_owned(),
                k: Some(case.k.clone()),
                observer,
            },
        ))
    }

    /// PID + LQG as one controller from the measured displacements `y_m` to the currents, in
    /// [`crate::control::LoopTransfer`]'s form `i = −K(s) y_m` (so that its loop with the plant
    /// and the chain is exact in the delay and in the sampling, as PID alone's): on the DSP's
    /// model at `speed_hz` ([`Designer::dsp_augmented`]), its LQ gain for weight `w` and the
    /// continuous Kalman filter of `est` ([`Designer::lqg_controller_of`]). A sampled loop
    /// discretises it by the chain's rule; [`Designer::lqg_loop_controller`] gives the DSP's own
    /// difference equations instead.
    pub fn lqg_controller(
        &self,
        speed_hz: f64,
        w: f64,
        est: &Estimator,
    ) -> Result<StateSpace, DesignError> {
        let aug = self.dsp_augmented(speed_hz)?;
        let k = self.dsp_gain(&aug, w)?;
        let l = crate::closedloop::lqg::kalman_filter(&aug, est)?.l;
        self.lqg_controller_of(&aug, &k, &l, &self.chain.analog())
    }

    /// PID + LQG at `speed_hz` as the loop as built runs it: with `sample_rate_hz` the DSP's
    /// difference equations (the law discretised by the chain's rule, the discrete Kalman
    /// predictor, [`discrete_kalman_filter`]: the controller the simulation and the C export
    /// run, whose loop [`Designer::sampled_radius`] judges), else [`Designer::lqg_controller`].
    pub fn lqg_loop_controller(
        &self,
        speed_hz: f64,
        w: f64,
        est: &Estimator,
    ) -> Result<StateSpace, DesignError> {
        let (aug, k) = self.dsp_model(speed_hz, w)?;
        self.lqg_loop_controller_on(&aug, &k, est)
    }

    /// [`Designer::lqg_loop_controller`] on the DSP model `aug` with its LQ gain `k`.
    pub fn lqg_loop_controller_on(
        &self,
        aug: &Augmented,
        k: &Mat<f64>,
        est: &Estimator,
    ) -> Result<StateSpace, DesignError> {
        let l = match self.chain.sample_time_s() {
            Some(t) => discrete_kalman_filter(aug, est, t)?.l,
            None => crate::closedloop::lqg::kalman_filter(aug, est)?.l,
        };
        self.lqg_controller_of(aug, k, &l, &self.chain)
    }

    /// PID + LQG on the DSP model `aug` with the LQ gain `k = [K_c, K_p]` and the filter gain
    /// `l`, states `ξ = (x_c, x̂)`, as `i = −K y_m`:
    ///
    /// ```text
    /// U = −y_m − K_c x_c − K_p x̂,   i = C_c x_c + D_c U,
    /// x_c' = Φ_c x_c + Γ_c U,        x̂' = Φ_o x̂ + Γ_i i + Γ_y y_m,
    /// K: ξ' = [Φ_c − Γ_c K_c, −Γ_c K_p; Γ_i (C_c − D_c K_c), Φ_o − Γ_i D_c K_p] ξ
    ///         + [−Γ_c; Γ_y − Γ_i D_c] y_m,     −i = [−(C_c − D_c K_c), D_c K_p] ξ + D_c y_m,
    /// ```
    ///
    /// continuous (the analog loop of `chain`: `'` = d/dt, `(Φ_c, Γ_c) = (A_c, B_c)`,
    /// `Φ_o = A_p − L C_p`, `Γ_i = B_i`, `Γ_y = L`) or the DSP's one-sample step (its sampled
    /// loop: `'` = next sample, the law discretised by the chain's rule, `(Φ_o, [Γ_i, Γ_y])` the predictor of
    /// [`crate::closedloop::lqg::predictor_observer`] for `l = L_d`).
    pub fn lqg_controller_of(
        &self,
        aug: &Augmented,
        k: &Mat<f64>,
        l: &Mat<f64>,
        chain: &SignalChain,
    ) -> Result<StateSpace, DesignError> {
        let (a_p, c_p, _) = plant_part(aug);
        let Some(t) = chain.sample_time_s() else {
            let law = self.dsp_law(aug)?;
            let observer = [&a_p - l * &c_p, aug.b_i.clone(), l.clone()];
            return assemble([law.a_c, law.b_c, law.c_c, law.d_c], observer, k, None);
        };
        let (phi_o, gamma_o) = predictor_observer(&a_p, &aug.b_i, &c_p, l, t)?;
        self.dsp_lqg_controller(aug, k, &phi_o, &gamma_o, chain)
    }

    /// PID + LQG as the DSP of the sampled loop of `chain` runs it, from its tables at one
    /// speed: the LQ gain `k`, the Kalman predictor `(Φ_o, Γ_o = [Γ_i, Γ_y])` (as
    /// [`crate::closedloop::lqg::predictor_observer`] makes them at a grid speed, or read
    /// between grid speeds by [`crate::closedloop::schedule`]) and the law of `aug`
    /// discretised by the chain's rule; the form of [`Designer::lqg_controller_of`].
    pub fn dsp_lqg_controller(
        &self,
        aug: &Augmented,
        k: &Mat<f64>,
        phi_o: &Mat<f64>,
        gamma_o: &Mat<f64>,
        chain: &SignalChain,
    ) -> Result<StateSpace, DesignError> {
        let (t, _) = chain.dsp_sampling()?;
        let d = self.discrete_law(aug, chain)?;
        lqg_of_law(&d, k, phi_o, gamma_o, t)
    }
}

/// [`Designer::dsp_lqg_controller`] from the law `d` already discretised (sample time `t`).
pub(super) fn lqg_of_law(
    d: &StateSpace,
    k: &Mat<f64>,
    phi_o: &Mat<f64>,
    gamma_o: &Mat<f64>,
    t: f64,
) -> Result<StateSpace, DesignError> {
    let (np, na) = (phi_o.nrows(), d.ninputs());
    let observer = [
        phi_o.to_owned(),
        gamma_o.submatrix(0, 0, np, na).to_owned(),
        gamma_o.submatrix(0, na, np, na).to_owned(),
    ];
    let law = [d.a(), d.b(), d.c(), d.d()].map(|m| m.to_owned());
    assemble(law, observer, k, Some(t))
}

/// PID + LQG of [`Designer::lqg_controller_of`] from the law `[Φ_c, Γ_c, C_c, D_c]`, the
/// observer `[Φ_o, Γ_i, Γ_y]` and the LQ gain `k = [K_c, K_p]` (`dt`: the sample time of a
/// DSP's difference equations, `None` continuous).
fn assemble(
    [phi_c, gamma_c, c_c, d_c]: [Mat<f64>; 4],
    [phi_o, g_i, g_y]: [Mat<f64>; 3],
    k: &Mat<f64>,
    dt: Option<f64>,
) -> Result<StateSpace, DesignError> {
    let (nc, np) = (phi_c.nrows(), phi_o.nrows());
    let k_c = k.submatrix(0, 0, k.nrows(), nc).to_owned();
    let k_p = k.submatrix(0, nc, k.nrows(), np).to_owned();
    let c_x = &c_c - &d_c * &k_c;
    let a = blocks([
        [&phi_c - &gamma_c * &k_c, -(&gamma_c * &k_p)],
        [&g_i * &c_x, &phi_o - &g_i * &d_c * &k_p],
    ]);
    let b = blocks([[-&gamma_c], [&g_y - &g_i * &d_c]]);
    let c = blocks([[-&c_x, &d_c * &k_p]]);
    Ok(StateSpace::new(a, b, c, d_c, dt)?)
}

/// The block matrix `[[M_00, M_01, …], [M_10, …], …]`: the blocks of one row share their row
/// count, those of one column their column count.
fn blocks<const R: usize, const C: usize>(b: [[Mat<f64>; C]; R]) -> Mat<f64> {
    let rows: Vec<usize> = b.iter().map(|r| r[0].nrows()).collect();
    let cols: Vec<usize> = b[0].iter().map(Mat::ncols).collect();
    let locate = |sizes: &[usize], mut i: usize| {
        let mut k = 0;
        while i >= sizes[k] {
            i -= sizes[k];
            k += 1;
        }
        (k, i)
    };
    Mat::from_fn(rows.iter().sum(), cols.iter().sum(), |i, j| {
        let ((r, ii), (c, jj)) = (locate(&rows, i), locate(&cols, j));
        b[r][c][(ii, jj)]
    })
}
