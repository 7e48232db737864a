//! The augmented system of eq. 30-31: per axis a second-order filter, the PID of eq. 27, and the
//! AMB plant, in series, with `X = (X_f, X_h, X_p)`:
//!
//! ```text
//! A = [ A_f          0          0   ]   B_U = [ B_f ]   B_d = [ 0   ]   C = [ 0  0  P C_p ]
//!     [ B_h C_f      A_h        0   ]         [ 0   ]         [ 0   ]
//!     [ B_i D_h C_f  B_i C_h    A_p ]         [ 0   ]         [ B_d ]
//! ```
//!
//! (the `B_i D_h C_f` block is the lead-lag's feed-through, absent from the paper's garbled
//! print). `U` enters the filters; the loop is `U = −(C + K) X + v` (method.md §5): `K = 0` is
//! PID alone, `K = [K_f, K_h, K_lq]` the LQ term. `P` orders the sensor outputs by axis: axis k
//! (AMB a, direction d) is fed by the sensor nearest to AMB a, same direction.

use crate::control::{LeadLag, SensorFilter};
use crate::statespace::{SignalKind, StateSpace, StateSpaceError};
use faer::Mat;

/// One controlled axis: an AMB's x or y, and the sensor signal that feeds it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Axis {
    /// e.g. `B2_x`
    pub name: String,
    pub sensor: String,
    /// Plant input index of the axis current, plant output index of its sensor.
    pub current_input: usize,
    pub sensor_output: usize,
}

/// The axes of an AMB plant built by [`crate::plant::rotor_plant`]: every `i_<AMB>_<d>` input,
/// paired with the output of the sensor nearest to that AMB.
pub fn axes(
    plant: &StateSpace,
    spec: &crate::input::RotorSpec,
) -> Result<Vec<Axis>, StateSpaceError> {
    let mut out = Vec::new();
    for a in &spec.ambs {
        let sensor = spec
            .sensors
            .iter()
            .min_by(|p, q| (p.z - a.z).abs().total_cmp(&(q.z - a.z).abs()))
            .map(|s| s.name.clone())
            .unwrap_or_default();
        for d in ["x", "y"] {
            out.push(Axis {
                name: format!("{}_{d}", a.name),
                current_input: plant.index_of(SignalKind::Input, &format!("i_{}_{d}", a.name))?,
                sensor_output: plant.index_of(SignalKind::Output, &format!("{sensor}_{d}"))?,
                sensor: sensor.clone(),
            });
        }
    }
    Ok(out)
}

/// The augmented open system (filters → PIDs → plant).
#[derive(Clone, Debug)]
pub struct Augmented {
    pub a: Mat<f64>,
    /// Controller inputs U (one per axis, into the filters).
    pub b_u: Mat<f64>,
    /// Disturbance force inputs of the plant (`f_*`).
    pub b_d: Mat<f64>,
    pub disturbances: Vec<String>,
    /// Sensor outputs by axis.
    pub c: Mat<f64>,
    /// Filter, PID and plant state counts.
    pub n_f: usize,
    pub n_h: usize,
    pub n_p: usize,
    pub states: Vec<String>,
}

fn blockdiag(blocks: &[Mat<f64>]) -> Mat<f64> {
    let r: usize = blocks.iter().map(|b| b.nrows()).sum();
    let c: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut m = Mat::zeros(r, c);
    let (mut i0, mut j0) = (0, 0);
    for b in blocks {
        for i in 0..b.nrows() {
            for j in 0..b.ncols() {
                m[(i0 + i, j0 + j)] = b[(i, j)];
            }
        }
        i0 += b.nrows();
        j0 += b.ncols();
    }
    m
}

impl Augmented {
    /// Builds eq. 30-31 from the AMB plant, its axes, one filter per axis and one PID per axis.
    pub fn new(plant: &StateSpace, axes: &[Axis], filter: &SensorFilter, pids: &[LeadLag]) -> Self {
        let na = axes.len();
        let fm: Vec<_> = (0..na).map(|_| filter.matrices()).collect();
        let hm: Vec<_> = pids.iter().map(|p| p.matrices()).collect();
        let af = blockdiag(&fm.iter().map(|m| m.0.clone()).collect::<Vec<_>>());
        let bf = blockdiag(&fm.iter().map(|m| m.1.clone()).collect::<Vec<_>>());
        let cf = blockdiag(&fm.iter().map(|m| m.2.clone()).collect::<Vec<_>>());
        let ah = blockdiag(&hm.iter().map(|m| m.0.clone()).collect::<Vec<_>>());
        let bh = blockdiag(&hm.iter().map(|m| m.1.clone()).collect::<Vec<_>>());
        let ch = blockdiag(&hm.iter().map(|m| m.2.clone()).collect::<Vec<_>>());
        let dh = blockdiag(&hm.iter().map(|m| m.3.clone()).collect::<Vec<_>>());
        let ap = plant.a().to_owned();
        let bi = Mat::from_fn(ap.nrows(), na, |i, k| plant.b()[(i, axes[k].current_input)]);
        let cp = Mat::from_fn(na, ap.nrows(), |k, j| plant.c()[(axes[k].sensor_output, j)]);
        let dist: Vec<usize> = (0..plant.ninputs())
            .filter(|&j| plant.inputs()[j].starts_with("f_"))
            .collect();
        let (n_f, n_h, n_p) = (af.nrows(), ah.nrows(), ap.nrows());
        let n = n_f + n_h + n_p;
        let mut a = Mat::zeros(n, n);
        let put = |a: &mut Mat<f64>, i0: usize, j0: usize, m: &Mat<f64>| {
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    a[(i0 + i, j0 + j)] += m[(i, j)];
                }
            }
        };
        put(&mut a, 0, 0, &af);
        put(&mut a, n_f, 0, &(&bh * &cf));
        put(&mut a, n_f, n_f, &ah);
        put(&mut a, n_f + n_h, 0, &(&bi * &dh * &cf));
        put(&mut a, n_f + n_h, n_f, &(&bi * &ch));
        put(&mut a, n_f + n_h, n_f + n_h, &ap);
        let mut b_u = Mat::zeros(n, na);
        put(&mut b_u, 0, 0, &bf);
        let b_d = Mat::from_fn(n, dist.len(), |i, j| {
            if i >= n_f + n_h {
                plant.b()[(i - n_f - n_h, dist[j])]
            } else {
                0.0
            }
        });
        let mut c = Mat::zeros(na, n);
        put(&mut c, 0, n_f + n_h, &cp);
        let mut states = Vec::with_capacity(n);
        for ax in axes {
            states.push(format!("filter_{}", ax.name));
            states.push(format!("dfilter_{}", ax.name));
        }
        for (ax, h) in axes.iter().zip(&hm) {
            states.extend((0..h.0.nrows()).map(|i| format!("pid_{}_{i}", ax.name)));
        }
        states.extend(plant.states().iter().cloned());
        Self {
            a,
            b_u,
            b_d,
            disturbances: dist.iter().map(|&j| plant.inputs()[j].clone()).collect(),
            c,
            n_f,
            n_h,
            n_p,
            states,
        }
    }

    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// The closed loop `A − B_U (C + K)` (K = None: PID alone).
    pub fn closed(&self, k: Option<&Mat<f64>>) -> Mat<f64> {
        let mut ck = self.c.clone();
        if let Some(k) = k {
            ck += k;
        }
        &self.a - &self.b_u * &ck
    }

    /// The PID-closed system with a given disturbance input and sensor output as a state space:
    /// input `disturbance`, outputs the axis sensor signals.
    pub fn disturbance_response(
        &self,
        k: Option<&Mat<f64>>,
        disturbance: usize,
    ) -> Result<StateSpace, StateSpaceError> {
        let b = self.b_d.subcols(disturbance, 1).to_owned();
        StateSpace::new(
            self.closed(k),
            b,
            self.c.clone(),
            Mat::zeros(self.c.nrows(), 1),
            None,
        )
    }
}
