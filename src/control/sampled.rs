//! The sampled-data loop: a digital controller at sample time `T` between an A/D converter and a
//! zero-order hold, around the continuous plant (with amplifier and sensor).
//!
//! The continuous part with an input delay `τ_j = d_j T + f_j` (`0 ≤ f_j < T`) on input `j` is
//! discretised exactly for inputs held constant over each sample (Åström & Wittenmark, Computer-
//! Controlled Systems, §2.3, "systems with time delay"):
//!
//! ```text
//! x[k+1] = Φ x[k] + Σ_j ( Γ0_j u_j[k − d_j] + Γ1_j u_j[k − d_j − 1] )
//! Φ = e^{AT},  Γ0_j = ∫₀^{T−f_j} e^{As} ds b_j,  Γ1_j = e^{A(T−f_j)} ∫₀^{f_j} e^{As} ds b_j
//! y[k] = C x[k] + Σ_j D_j u_j[k − d_j − (f_j > 0)]
//! ```
//!
//! realised with shift registers `v_{j,r}[k] = u_j[k − r]`, `r = 1 … d_j + (f_j > 0)`, after the
//! plant states. The integrals `∫₀^h e^{As} ds B` of all the inputs that share a delay fraction
//! come from one `exp([[A, B], [0, 0]] h)`, like [`StateSpace::c2d_zoh`]. The controller is
//! discretised by the chain's rule: Tustin (bilinear,
//! the default) or zero-order hold. The frequency response of the result on the unit circle,
//! `G(e^{jωT})`, is then exact for the sampled loop (as seen at the sampling instants).

use super::chain::{analog_plant, check_axes, SignalChain};
use super::ControllerError;
use crate::input::Discretisation;
use crate::linalg::expm::hold_integrals;
use crate::statespace::{StateSpace, StateSpaceError};
use faer::{ColRef, Mat};

/// `(e^{Ah}, ∫₀^h e^{As} ds B)` for every column of `b`.
fn hold(
    a: faer::MatRef<'_, f64>,
    b: faer::MatRef<'_, f64>,
    h: f64,
) -> Result<(Mat<f64>, Mat<f64>), ControllerError> {
    Ok(hold_integrals(a, b, h).map_err(StateSpaceError::from)?)
}

/// Per distinct delay fraction `f` (in order of first appearance): `f`, `e^{A(T−f)}`, the
/// columns `Γ0 = ∫₀^{T−f} e^{As} ds B` and, for `f > 0`, `Γ1 = e^{A(T−f)} ∫₀^f e^{As} ds B`
/// (module doc), each for all inputs at once.
type Holds = Vec<(f64, Mat<f64>, Mat<f64>, Option<Mat<f64>>)>;

/// `Φ = e^{AT}` and the [`Holds`] of the delays split as `(whole samples, fraction)`.
fn holds(
    sys: &StateSpace,
    t: f64,
    split: &[(usize, f64)],
) -> Result<(Mat<f64>, Holds), ControllerError> {
    let mut out: Holds = Vec::new();
    for &(_, f) in split {
        if out.iter().any(|h| h.0 == f) {
            continue;
        }
        let (phi1, g0) = hold(sys.a(), sys.b(), t - f)?;
        let g1 = if f > 0.0 {
            Some(&phi1 * hold(sys.a(), sys.b(), f)?.1)
        } else {
            None
        };
        out.push((f, phi1, g0, g1));
    }
    let phi = match out.iter().find(|h| h.0 == 0.0) {
        Some(h) => h.1.clone(),
        None => hold(sys.a(), Mat::<f64>::zeros(sys.nstates(), 0).as_ref(), t)?.0,
    };
    Ok((phi, out))
}

/// Zero-order-hold discretisation of the continuous `sys` at sample time `t` with the input
/// delays `delays[j]` (s, ≥ 0), per the module doc. States: `sys`'s, then the registers
/// `<input>_z<r>`; inputs and outputs keep their names.
pub fn zoh_with_delays(
    sys: &StateSpace,
    t: f64,
    delays: &[f64],
) -> Result<StateSpace, ControllerError> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    if delays.len() != m || delays.iter().any(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(ControllerError::Delays {
            delays: delays.len(),
            inputs: m,
        });
    }
    if !(t.is_finite() && t > 0.0) {
        return Err(StateSpaceError::InvalidSampleTime(t).into());
    }
    if let Some(dt) = sys.dt() {
        return Err(StateSpaceError::NotContinuous(dt).into());
    }
    if let Some(why) = delays
        .iter()
        .find_map(|&d| crate::input::limits::delay_beyond_limit(d, 1.0 / t))
    {
        return Err(ControllerError::DelayTooLong { why });
    }
    let reg = Registers::new(delays, t, n);
    let (phi, holds) = holds(sys, t, &reg.split)?;
    let mut abcd = [
        Mat::<f64>::zeros(reg.total, reg.total),
        Mat::<f64>::zeros(reg.total, m),
        Mat::<f64>::zeros(p, reg.total),
        Mat::<f64>::zeros(p, m),
    ];
    for i in 0..n {
        for j in 0..n {
            abcd[0][(i, j)] = phi[(i, j)];
        }
        for k in 0..p {
            abcd[2][(k, i)] = sys.c()[(k, i)];
        }
    }
    for j in 0..m {
        let frac = reg.split[j].1;
        let h = holds
            .iter()
            .find(|h| h.0 == frac)
            .expect("a hold per fraction");
        reg.wire(&mut abcd, sys, j, (&h.2, h.3.as_ref()));
    }
    let mut states = sys.states().to_vec();
    for (j, &r) in reg.count.iter().enumerate() {
        states.extend((1..=r).map(|q| format!("{}_z{q}", sys.inputs()[j])));
    }
    let [a, b, c, d] = abcd;
    Ok(StateSpace::new(a, b, c, d, Some(t))?
        .with_state_names(&states)?
        .with_input_names(sys.inputs())?
        .with_output_names(sys.outputs())?)
}

/// The shift registers of the delayed inputs after the `n` plant states: per input the whole
/// samples and fraction of its delay, its register count and the index of its first register.
struct Registers {
    split: Vec<(usize, f64)>,
    count: Vec<usize>,
    offsets: Vec<usize>,
    total: usize,
}

impl Registers {
    fn new(delays: &[f64], t: f64, n: usize) -> Self {
        // Whole samples and fraction of each delay (a fraction within 1e-12 T of a whole sample
        // counts as whole, so that τ = T is one register, not one plus an empty fraction).
        let split: Vec<(usize, f64)> = delays
            .iter()
            .map(|&tau| {
                let q = tau / t;
                let whole = (q + 1e-12).floor();
                let frac = ((q - whole) * t).max(0.0);
                (whole as usize, if frac < 1e-12 * t { 0.0 } else { frac })
            })
            .collect();
        let count: Vec<usize> = split
            .iter()
            .map(|&(d, f)| d + usize::from(f > 0.0))
            .collect();
        let offsets: Vec<usize> = count
            .iter()
            .scan(n, |acc, r| {
                let o = *acc;
                *acc += r;
                Some(o)
            })
            .collect();
        let total = n + count.iter().sum::<usize>();
        Registers {
            split,
            count,
            offsets,
            total,
        }
    }

    /// Adds column `v` (`rows` long) where `u_j[k − r]` enters: the input (r = 0) or register r.
    fn place(&self, [a, b, ..]: &mut [Mat<f64>; 4], j: usize, r: usize, v: ColRef<'_, f64>) {
        for i in 0..v.nrows() {
            if r == 0 {
                b[(i, j)] += v[i];
            } else {
                a[(i, self.offsets[j] + r - 1)] += v[i];
            }
        }
    }

    /// Wires input `j` of `sys` into `abcd`: its hold's columns (`g0`, and `g1` for a
    /// fractional delay), its shift registers and its feed-through.
    fn wire(
        &self,
        abcd: &mut [Mat<f64>; 4],
        sys: &StateSpace,
        j: usize,
        (g0, g1): (&Mat<f64>, Option<&Mat<f64>>),
    ) {
        let whole = self.split[j].0;
        self.place(abcd, j, whole, g0.col(j));
        if let Some(g1) = g1 {
            self.place(abcd, j, whole + 1, g1.col(j));
        }
        let [a, b, c, d] = abcd;
        // Shift registers: v_1[k+1] = u[k], v_r[k+1] = v_{r−1}[k].
        for r in 1..=self.count[j] {
            let row = self.offsets[j] + r - 1;
            if r == 1 {
                b[(row, j)] = 1.0;
            } else {
                a[(row, row - 1)] = 1.0;
            }
        }
        let feed = Mat::from_fn(sys.noutputs(), 1, |k, _| sys.d()[(k, j)]);
        let r = self.count[j];
        for k in 0..sys.noutputs() {
            if r == 0 {
                d[(k, j)] += feed[(k, 0)];
            } else {
                c[(k, self.offsets[j] + r - 1)] += feed[(k, 0)];
            }
        }
    }
}

/// The digital controller: `controller` discretised at `t` by `rule`.
pub fn discrete_controller(
    controller: &StateSpace,
    t: f64,
    rule: Discretisation,
) -> Result<StateSpace, ControllerError> {
    Ok(match rule {
        Discretisation::Tustin => controller.c2d_tustin(t, None)?,
        Discretisation::Zoh => controller.c2d_zoh(t)?,
    })
}

/// The sampled continuous part: amplifier, plant and sensor with the delays of `chain`'s
/// axes, by [`zoh_with_delays`] at the sample time `t` (the chain's own, or one a study tries).
pub fn sampled_plant(
    plant: &StateSpace,
    chain: &SignalChain,
    t: f64,
) -> Result<StateSpace, ControllerError> {
    let analog = analog_plant(plant, chain, false)?;
    let delays: Vec<f64> = check_axes(plant, chain)?
        .iter()
        .map(|c| c.delay_s)
        .collect();
    zoh_with_delays(&analog, t, &delays)
}

/// The part of the loop between the controller's output and its input as `chain` builds it
/// around `plant`: for the DSP's loop the [`sampled_plant`] at the chain's sample time, for the
/// analog loop the [`analog_plant`] with each delay by its Padé approximant (the form eigenvalue
/// analyses close with the controller).
pub fn loop_plant(plant: &StateSpace, chain: &SignalChain) -> Result<StateSpace, ControllerError> {
    match chain.sample_time_s() {
        Some(t) => sampled_plant(plant, chain, t),
        None => analog_plant(plant, chain, true),
    }
}
