//! The [`StateSpace`] type: construction, validation, names, sub-systems, poles and DC gain.

use faer::prelude::*;
use faer::{c64, Mat, MatRef};

use super::error::{SignalKind, StateSpaceError};
use super::names::{check_names, default_names};

/// A linear time-invariant system with named signals,
///
/// ```text
/// continuous (dt = None):    ẋ = A x + B u,          y = C x + D u
/// discrete   (dt = Some(T)): x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]
/// ```
///
/// with `n` states, `m` inputs and `p` outputs (`A` n×n, `B` n×m, `C` p×n, `D` p×m). Every value
/// of this type is valid: matrices are consistent and finite, the sample time is finite and
/// positive, and the names of each kind are non-empty and unique. The fields are private to keep
/// it so; read them with the accessors, rebuild with [`StateSpace::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    states: Vec<String>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    dt: Option<f64>,
}

fn check_shape(
    matrix: &str,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), StateSpaceError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(StateSpaceError::Dimension {
            matrix: matrix.to_string(),
            got_rows: m.nrows(),
            got_cols: m.ncols(),
            want_rows: rows,
            want_cols: cols,
        })
    }
}

fn check_finite(matrix: &'static str, m: MatRef<'_, f64>) -> Result<(), StateSpaceError> {
    for col in 0..m.ncols() {
        for row in 0..m.nrows() {
            if !m[(row, col)].is_finite() {
                return Err(StateSpaceError::NonFinite { matrix, row, col });
            }
        }
    }
    Ok(())
}

pub(crate) fn check_sample_time(dt: Option<f64>) -> Result<(), StateSpaceError> {
    match dt {
        Some(t) if !(t.is_finite() && t > 0.0) => Err(StateSpaceError::InvalidSampleTime(t)),
        _ => Ok(()),
    }
}

pub(crate) use crate::linalg::dense::solve_nonsingular;

impl StateSpace {
    /// A system with default names `x0.., u0.., y0..`; `dt = None` is continuous time, `Some(T)`
    /// discrete with sample time `T` seconds.
    ///
    /// Errors: [`StateSpaceError::Dimension`] if `A` is not square or `B`, `C`, `D` do not fit
    /// (`n`, `m`, `p` are taken from `A`, `B`'s columns and `C`'s rows),
    /// [`StateSpaceError::NonFinite`], [`StateSpaceError::InvalidSampleTime`].
    pub fn new(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        dt: Option<f64>,
    ) -> Result<Self, StateSpaceError> {
        let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
        let names = [
            default_names("x", n),
            default_names("u", m),
            default_names("y", p),
        ];
        Self::from_parts([a, b, c, d], names, dt)
    }

    /// The static system `y = D u` (no states, continuous). A static system may be combined with
    /// systems of any sample time.
    pub fn gain(d: Mat<f64>) -> Result<Self, StateSpaceError> {
        let (p, m) = d.shape();
        Self::new(
            Mat::zeros(0, 0),
            Mat::zeros(0, m),
            Mat::zeros(p, 0),
            d,
            None,
        )
    }

    /// Validating constructor used by every operation that builds a system: the matrices
    /// `[A, B, C, D]`, the names `[states, inputs, outputs]` and the sample time.
    pub(crate) fn from_parts(
        [a, b, c, d]: [Mat<f64>; 4],
        [states, inputs, outputs]: [Vec<String>; 3],
        dt: Option<f64>,
    ) -> Result<Self, StateSpaceError> {
        let n = a.nrows();
        check_shape("A", a.as_ref(), n, n)?;
        let m = b.ncols();
        check_shape("B", b.as_ref(), n, m)?;
        let p = c.nrows();
        check_shape("C", c.as_ref(), p, n)?;
        check_shape("D", d.as_ref(), p, m)?;
        for (name, mat) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check_finite(name, mat.as_ref())?;
        }
        check_sample_time(dt)?;
        check_names(SignalKind::State, &states, n)?;
        check_names(SignalKind::Input, &inputs, m)?;
        check_names(SignalKind::Output, &outputs, p)?;
        Ok(Self {
            a,
            b,
            c,
            d,
            states,
            inputs,
            outputs,
            dt,
        })
    }

    /// State matrix `A` (n×n).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }
    /// Input matrix `B` (n×m).
    pub fn b(&self) -> MatRef<'_, f64> {
        self.b.as_ref()
    }
    /// Output matrix `C` (p×n).
    pub fn c(&self) -> MatRef<'_, f64> {
        self.c.as_ref()
    }
    /// Feed-through matrix `D` (p×m).
    pub fn d(&self) -> MatRef<'_, f64> {
        self.d.as_ref()
    }
    /// Number of states `n`.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs `m`.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs `p`.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    /// State names.
    pub fn states(&self) -> &[String] {
        &self.states
    }
    /// Input names.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// Output names.
    pub fn outputs(&self) -> &[String] {
        &self.outputs
    }
    /// Sample time in seconds, `None` for continuous time.
    pub fn dt(&self) -> Option<f64> {
        self.dt
    }
    /// `true` for continuous time.
    pub fn is_continuous(&self) -> bool {
        self.dt.is_none()
    }
    /// `true` if the system has no states (`y = D u`).
    pub fn is_static(&self) -> bool {
        self.nstates() == 0
    }
    /// The matrices `(A, B, C, D)`.
    pub fn into_matrices(self) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        (self.a, self.b, self.c, self.d)
    }

    pub(crate) fn names(&self, kind: SignalKind) -> &[String] {
        match kind {
            SignalKind::State => &self.states,
            SignalKind::Input => &self.inputs,
            SignalKind::Output => &self.outputs,
        }
    }

    fn names_mut(&mut self, kind: SignalKind) -> &mut Vec<String> {
        match kind {
            SignalKind::State => &mut self.states,
            SignalKind::Input => &mut self.inputs,
            SignalKind::Output => &mut self.outputs,
        }
    }

    /// Replaces all names of one kind (one name per signal, non-empty, unique).
    pub fn with_names<S: AsRef<str>>(
        mut self,
        kind: SignalKind,
        names: &[S],
    ) -> Result<Self, StateSpaceError> {
        let names: Vec<String> = names.iter().map(|s| s.as_ref().to_string()).collect();
        check_names(kind, &names, self.names(kind).len())?;
        *self.names_mut(kind) = names;
        Ok(self)
    }

    /// Replaces the state names.
    pub fn with_state_names<S: AsRef<str>>(self, names: &[S]) -> Result<Self, StateSpaceError> {
        self.with_names(SignalKind::State, names)
    }
    /// Replaces the input names.
    pub fn with_input_names<S: AsRef<str>>(self, names: &[S]) -> Result<Self, StateSpaceError> {
        self.with_names(SignalKind::Input, names)
    }
    /// Replaces the output names.
    pub fn with_output_names<S: AsRef<str>>(self, names: &[S]) -> Result<Self, StateSpaceError> {
        self.with_names(SignalKind::Output, names)
    }

    /// Renames one signal; the new name must not be in use by another signal of the same kind.
    pub fn rename(
        &mut self,
        kind: SignalKind,
        old: &str,
        new: &str,
    ) -> Result<(), StateSpaceError> {
        let index = self.index_of(kind, old)?;
        let mut names = self.names(kind).to_vec();
        names[index] = new.to_string();
        check_names(kind, &names, names.len())?;
        *self.names_mut(kind) = names;
        Ok(())
    }

    /// Index of the signal of `kind` called `name`.
    pub fn index_of(&self, kind: SignalKind, name: &str) -> Result<usize, StateSpaceError> {
        self.names(kind)
            .iter()
            .position(|s| s == name)
            .ok_or_else(|| StateSpaceError::UnknownName {
                kind,
                name: name.to_string(),
            })
    }
    /// Index of the state called `name`.
    pub fn state_index(&self, name: &str) -> Result<usize, StateSpaceError> {
        self.index_of(SignalKind::State, name)
    }
    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Result<usize, StateSpaceError> {
        self.index_of(SignalKind::Input, name)
    }
    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Result<usize, StateSpaceError> {
        self.index_of(SignalKind::Output, name)
    }

    /// The system from the named inputs to the named outputs, in the order given (all states
    /// kept): `B` columns, `C` rows and `D` entries are selected. A name may not repeat.
    pub fn subsystem(&self, inputs: &[&str], outputs: &[&str]) -> Result<Self, StateSpaceError> {
        let iu = inputs
            .iter()
            .map(|s| self.input_index(s))
            .collect::<Result<Vec<_>, _>>()?;
        let iy = outputs
            .iter()
            .map(|s| self.output_index(s))
            .collect::<Result<Vec<_>, _>>()?;
        let n = self.nstates();
        Self::from_parts(
            [
                self.a.clone(),
                Mat::from_fn(n, iu.len(), |i, j| self.b[(i, iu[j])]),
                Mat::from_fn(iy.len(), n, |i, j| self.c[(iy[i], j)]),
                Mat::from_fn(iy.len(), iu.len(), |i, j| self.d[(iy[i], iu[j])]),
            ],
            [
                self.states.clone(),
                iu.iter().map(|&j| self.inputs[j].clone()).collect(),
                iy.iter().map(|&i| self.outputs[i].clone()).collect(),
            ],
            self.dt,
        )
    }

    /// Poles: the eigenvalues of `A`, computed after diagonal balancing (exact similarity), in
    /// the order faer returns them (no sorting).
    pub fn poles(&self) -> Result<Vec<c64>, StateSpaceError> {
        if self.nstates() == 0 {
            return Ok(Vec::new());
        }
        // Balanced first (faer does not balance; AMB models mix 1e5 N/m and 1e-6 m scales).
        crate::linalg::balance::balanced_eigenvalues(self.a.as_ref())
            .map_err(|_| StateSpaceError::Eigen)
    }

    /// Asymptotic stability: every pole has `Re λ < 0` (continuous) or `|λ| < 1` (discrete).
    /// Poles on the boundary count as unstable. A static system is stable.
    pub fn is_stable(&self) -> Result<bool, StateSpaceError> {
        let poles = self.poles()?;
        Ok(match self.dt {
            None => poles.iter().all(|z| z.re < 0.0),
            Some(_) => poles.iter().all(|z| z.norm() < 1.0),
        })
    }

    /// Steady-state gain `G(0) = D − C A⁻¹ B` (continuous) or `G(1) = D + C (I − A)⁻¹ B`
    /// (discrete). Error [`StateSpaceError::Singular`] if there is a pole at `s = 0` / `z = 1`.
    pub fn dc_gain(&self) -> Result<Mat<f64>, StateSpaceError> {
        let n = self.nstates();
        let (shifted, sign, what) = match self.dt {
            None => (self.a.clone(), -1.0, "A (pole at s = 0)"),
            Some(_) => (
                Mat::<f64>::identity(n, n) - &self.a,
                1.0,
                "I − A (pole at z = 1)",
            ),
        };
        let x = solve_nonsingular(shifted.as_ref(), self.b.as_ref())
            .ok_or(StateSpaceError::Singular(what))?;
        Ok(&self.d + (&self.c * &x) * Scale(sign))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The system of zero matrices of shapes `[A, B, C, D]` (rows, columns), checked as given.
    fn zeros(shapes: [(usize, usize); 4], dt: Option<f64>) -> Result<StateSpace, StateSpaceError> {
        let [a, b, c, d] = shapes.map(|(r, k)| Mat::<f64>::zeros(r, k));
        StateSpace::new(a, b, c, d, dt)
    }

    fn first_order(a: f64) -> StateSpace {
        StateSpace::new(
            Mat::from_fn(1, 1, |_, _| -a),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::zeros(1, 1),
            None,
        )
        .unwrap()
    }

    #[test]
    fn constructor_reports_bad_dimensions() {
        let err = zeros([(2, 2), (3, 1), (1, 2), (1, 1)], None).unwrap_err();
        assert_eq!(
            err,
            StateSpaceError::Dimension {
                matrix: "B".into(),
                got_rows: 3,
                got_cols: 1,
                want_rows: 2,
                want_cols: 1
            }
        );
        let err = zeros([(2, 3), (2, 1), (1, 2), (1, 1)], None).unwrap_err();
        assert!(matches!(err, StateSpaceError::Dimension { ref matrix, .. } if matrix == "A"));
        let err = zeros([(2, 2), (2, 1), (1, 2), (2, 1)], None).unwrap_err();
        assert!(matches!(err, StateSpaceError::Dimension { ref matrix, .. } if matrix == "D"));
    }

    #[test]
    fn constructor_reports_non_finite_and_bad_dt() {
        let mut c = Mat::<f64>::zeros(1, 2);
        c[(0, 1)] = f64::NAN;
        let err = StateSpace::new(
            Mat::zeros(2, 2),
            Mat::zeros(2, 1),
            c,
            Mat::zeros(1, 1),
            None,
        )
        .unwrap_err();
        assert_eq!(
            err,
            StateSpaceError::NonFinite {
                matrix: "C",
                row: 0,
                col: 1
            }
        );
        let mut d = Mat::<f64>::zeros(1, 1);
        d[(0, 0)] = f64::INFINITY;
        assert!(matches!(
            StateSpace::gain(d),
            Err(StateSpaceError::NonFinite { matrix: "D", .. })
        ));
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = zeros([(1, 1), (1, 1), (1, 1), (1, 1)], Some(t)).unwrap_err();
            assert!(matches!(err, StateSpaceError::InvalidSampleTime(_)));
        }
    }

    #[test]
    fn names_defaults_renaming_and_lookup() {
        let sys = zeros([(2, 2), (2, 3), (1, 2), (1, 3)], None).unwrap();
        assert_eq!(sys.states(), ["x0", "x1"]);
        assert_eq!(sys.inputs(), ["u0", "u1", "u2"]);
        assert_eq!(sys.outputs(), ["y0"]);
        let mut sys = sys.with_input_names(&["f", "g", "h"]).unwrap();
        assert_eq!(sys.input_index("g"), Ok(1));
        sys.rename(SignalKind::Input, "g", "force").unwrap();
        assert_eq!(sys.input_index("force"), Ok(1));
        assert_eq!(
            sys.input_index("g"),
            Err(StateSpaceError::UnknownName {
                kind: SignalKind::Input,
                name: "g".into()
            })
        );
        assert!(matches!(
            sys.rename(SignalKind::Input, "f", "h"),
            Err(StateSpaceError::BadName { .. })
        ));
        assert!(matches!(
            sys.clone().with_state_names(&["a"]),
            Err(StateSpaceError::NameCount {
                want: 2,
                got: 1,
                ..
            })
        ));
        assert!(matches!(
            sys.clone().with_output_names(&[""]),
            Err(StateSpaceError::BadName { .. })
        ));
        assert!(matches!(
            sys.state_index("x9"),
            Err(StateSpaceError::UnknownName {
                kind: SignalKind::State,
                ..
            })
        ));
    }

    #[test]
    fn subsystem_selects_by_name() {
        let sys = StateSpace::new(
            Mat::from_fn(2, 2, |i, j| (i + 2 * j) as f64),
            Mat::from_fn(2, 3, |i, j| (10 * i + j) as f64),
            Mat::from_fn(2, 2, |i, j| (100 + 10 * i + j) as f64),
            Mat::from_fn(2, 3, |i, j| (1000 + 10 * i + j) as f64),
            None,
        )
        .unwrap();
        let sub = sys.subsystem(&["u2", "u0"], &["y1"]).unwrap();
        assert_eq!(sub.inputs(), ["u2", "u0"]);
        assert_eq!(sub.outputs(), ["y1"]);
        assert_eq!(sub.b()[(1, 0)], 12.0);
        assert_eq!(sub.b()[(1, 1)], 10.0);
        assert_eq!(sub.c()[(0, 1)], 111.0);
        assert_eq!(sub.d()[(0, 0)], 1012.0);
        assert_eq!(sub.a(), sys.a());
        assert!(matches!(
            sys.subsystem(&["u0", "u0"], &[]),
            Err(StateSpaceError::BadName { .. })
        ));
        assert!(matches!(
            sys.subsystem(&["nope"], &[]),
            Err(StateSpaceError::UnknownName { .. })
        ));
    }

    #[test]
    fn poles_stability_and_dc_gain() {
        // 1/(s + 2): pole −2, DC gain 1/2 (exact in binary floating point).
        let g = first_order(2.0);
        assert_eq!(g.poles().unwrap(), vec![c64::new(-2.0, 0.0)]);
        assert!(g.is_stable().unwrap());
        assert_eq!(g.dc_gain().unwrap()[(0, 0)], 0.5);
        // An integrator has no DC gain and is not asymptotically stable.
        let integrator = first_order(0.0);
        assert!(!integrator.is_stable().unwrap());
        assert!(matches!(
            integrator.dc_gain(),
            Err(StateSpaceError::Singular(_))
        ));
        // Discrete x+ = 0.5 x + u, y = x: pole 0.5, G(1) = 1 / (1 − 0.5) = 2.
        let dz = StateSpace::new(
            Mat::from_fn(1, 1, |_, _| 0.5),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::zeros(1, 1),
            Some(0.1),
        )
        .unwrap();
        assert!(dz.is_stable().unwrap());
        assert_eq!(dz.dc_gain().unwrap()[(0, 0)], 2.0);
        // A static gain: no poles, stable, DC gain D.
        let k = StateSpace::gain(Mat::from_fn(2, 1, |i, _| i as f64 + 3.0)).unwrap();
        assert!(k.poles().unwrap().is_empty() && k.is_stable().unwrap());
        assert_eq!(k.dc_gain().unwrap(), k.d().to_owned());
    }
}
