//! Block-diagram algebra with python-control semantics: [`StateSpace::series`],
//! [`StateSpace::parallel`], [`StateSpace::append`], [`StateSpace::feedback`], and the general
//! interconnection `u = K y + E w`, `z = S y` that feedback and [`super::connect`] share.
//!
//! Sample times must be equal (exact comparison), except that a static system (no states) combines
//! with any sample time. Names of the result: see each method; state names are concatenated and,
//! if that would repeat a name, prefixed with the operand index (`s0.x0`, `s1.x0`).

use faer::{Mat, MatRef};

use super::error::{SignalKind, StateSpaceError};
use super::model::{solve_nonsingular, StateSpace};
use super::names::merge_names;

/// Sample time of a combination of `a` and `b`.
pub(crate) fn combined_dt(a: &StateSpace, b: &StateSpace) -> Result<Option<f64>, StateSpaceError> {
    match (a.is_static(), b.is_static()) {
        (true, _) => Ok(b.dt()),
        (_, true) => Ok(a.dt()),
        _ if a.dt() == b.dt() => Ok(a.dt()),
        _ => Err(StateSpaceError::SampleTimeMismatch(a.dt(), b.dt())),
    }
}

/// Block-diagonal `[[x, 0], [0, y]]`.
fn block_diag(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let (r, c) = x.shape();
    Mat::from_fn(r + y.nrows(), c + y.ncols(), |i, j| match (i < r, j < c) {
        (true, true) => x[(i, j)],
        (false, false) => y[(i - r, j - c)],
        _ => 0.0,
    })
}

/// `[[x, 0], [w, y]]` (block lower triangular).
fn block_lower(x: MatRef<'_, f64>, w: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let (r, c) = x.shape();
    Mat::from_fn(r + y.nrows(), c + y.ncols(), |i, j| match (i < r, j < c) {
        (true, true) => x[(i, j)],
        (true, false) => 0.0,
        (false, true) => w[(i - r, j)],
        (false, false) => y[(i - r, j - c)],
    })
}

/// `[x; y]` (stacked rows).
fn vstack(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let r = x.nrows();
    Mat::from_fn(r + y.nrows(), x.ncols(), |i, j| {
        if i < r {
            x[(i, j)]
        } else {
            y[(i - r, j)]
        }
    })
}

/// `[x, y]` (side by side).
fn hstack(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    vstack(x.transpose(), y.transpose()).transpose().to_owned()
}

fn dimension_error(matrix: &str, got: (usize, usize), want: (usize, usize)) -> StateSpaceError {
    StateSpaceError::Dimension {
        matrix: matrix.to_string(),
        got_rows: got.0,
        got_cols: got.1,
        want_rows: want.0,
        want_cols: want.1,
    }
}

/// Closes the interconnection `u = K y + E w` around `sys` and keeps `z = S y`:
///
/// ```text
/// y = F C x + F D E w,   F = (I − D K)⁻¹
/// ẋ = (A + B K F C) x + B (E + K F D E) w
/// z = S F C x + S F D E w
/// ```
///
/// `K` is m×p, `E` m×q, `S` r×p. Error [`StateSpaceError::AlgebraicLoop`] if `I − D K` is
/// singular. `inputs`/`outputs` name `w` and `z`.
pub(crate) fn interconnect(
    sys: &StateSpace,
    k: MatRef<'_, f64>,
    e: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    inputs: Vec<String>,
    outputs: Vec<String>,
) -> Result<StateSpace, StateSpaceError> {
    let p = sys.noutputs();
    let dk = sys.d() * k;
    let loop_matrix = Mat::<f64>::identity(p, p) - &dk;
    let rhs = hstack(sys.c(), (sys.d() * e).as_ref());
    let x = solve_nonsingular(loop_matrix.as_ref(), rhs.as_ref())
        .ok_or(StateSpaceError::AlgebraicLoop)?;
    let n = sys.nstates();
    let fc = x.as_ref().subcols(0, n);
    let fde = x.as_ref().subcols(n, e.ncols());
    let a = sys.a() + sys.b() * (k * fc);
    let b = sys.b() * (e + k * fde);
    StateSpace::from_parts(
        [a, b, s * fc, s * fde],
        [sys.states().to_vec(), inputs, outputs],
        sys.dt(),
    )
}

impl StateSpace {
    /// Series connection `next ∘ self`: the outputs of `self` drive the inputs of `next`
    /// (python-control `series(self, next)`, transfer function `G_next · G_self`):
    ///
    /// ```text
    /// A = [[A₁, 0], [B₂C₁, A₂]],  B = [B₁; B₂D₁],  C = [D₂C₁, C₂],  D = D₂D₁
    /// ```
    ///
    /// States: `self`'s then `next`'s. Inputs named as `self`'s, outputs as `next`'s.
    pub fn series(&self, next: &StateSpace) -> Result<StateSpace, StateSpaceError> {
        if next.ninputs() != self.noutputs() {
            return Err(dimension_error(
                "series: next.B",
                next.b().shape(),
                (next.nstates(), self.noutputs()),
            ));
        }
        let dt = combined_dt(self, next)?;
        let a = block_lower(self.a(), (next.b() * self.c()).as_ref(), next.a());
        let b = vstack(self.b(), (next.b() * self.d()).as_ref());
        let c = hstack((next.d() * self.c()).as_ref(), next.c());
        let states = merge_names(SignalKind::State, &[self.states(), next.states()]);
        StateSpace::from_parts(
            [a, b, c, next.d() * self.d()],
            [states, self.inputs().to_vec(), next.outputs().to_vec()],
            dt,
        )
    }

    /// Parallel connection: same inputs, outputs summed (`G_self + G_other`):
    /// `A = diag(A₁, A₂)`, `B = [B₁; B₂]`, `C = [C₁, C₂]`, `D = D₁ + D₂`. Names of inputs and
    /// outputs are `self`'s.
    pub fn parallel(&self, other: &StateSpace) -> Result<StateSpace, StateSpaceError> {
        if other.d().shape() != self.d().shape() {
            return Err(dimension_error(
                "parallel: other.D",
                other.d().shape(),
                self.d().shape(),
            ));
        }
        let dt = combined_dt(self, other)?;
        let abcd = [
            block_diag(self.a(), other.a()),
            vstack(self.b(), other.b()),
            hstack(self.c(), other.c()),
            self.d() + other.d(),
        ];
        let states = merge_names(SignalKind::State, &[self.states(), other.states()]);
        let names = [states, self.inputs().to_vec(), self.outputs().to_vec()];
        StateSpace::from_parts(abcd, names, dt)
    }

    /// Block-diagonal combination: inputs `[u₁; u₂]`, outputs `[y₁; y₂]`, no coupling. Names are
    /// concatenated (prefixed `s0.`/`s1.` per kind where they would repeat).
    pub fn append(&self, other: &StateSpace) -> Result<StateSpace, StateSpaceError> {
        let dt = combined_dt(self, other)?;
        let pairs = [
            (self.a(), other.a()),
            (self.b(), other.b()),
            (self.c(), other.c()),
            (self.d(), other.d()),
        ];
        let names = [
            (SignalKind::State, [self.states(), other.states()]),
            (SignalKind::Input, [self.inputs(), other.inputs()]),
            (SignalKind::Output, [self.outputs(), other.outputs()]),
        ];
        StateSpace::from_parts(
            pairs.map(|(x, y)| block_diag(x, y)),
            names.map(|(kind, both)| merge_names(kind, &both)),
            dt,
        )
    }

    /// Feedback loop (python-control `feedback(self, other, sign)`): `u₁ = r + sign · y₂`,
    /// `u₂ = y₁`, output `y₁`. For SISO systems the transfer function is
    /// `G / (1 − sign · G H)`; `sign = −1.0` is negative feedback.
    ///
    /// Errors: [`StateSpaceError::Dimension`] unless `other` has `self`'s output count as inputs
    /// and its input count as outputs,
    /// [`StateSpaceError::AlgebraicLoop`] if `I − sign · D₁ D₂` is singular.
    pub fn feedback(&self, other: &StateSpace, sign: f64) -> Result<StateSpace, StateSpaceError> {
        let (p1, m1) = (self.noutputs(), self.ninputs());
        if other.ninputs() != p1 || other.noutputs() != m1 {
            return Err(dimension_error(
                "feedback: other.D",
                other.d().shape(),
                (m1, p1),
            ));
        }
        let (m2, p2) = (p1, m1);
        let both = self.append(other)?;
        // u = [u₁; u₂] = K [y₁; y₂] + E r, output S [y₁; y₂] = y₁.
        let k = Mat::from_fn(m1 + m2, p1 + p2, |i, j| {
            if i < m1 && j >= p1 && j - p1 == i {
                sign
            } else if i >= m1 && j < p1 && i - m1 == j {
                1.0
            } else {
                0.0
            }
        });
        let e = Mat::from_fn(m1 + m2, m1, |i, j| if i == j { 1.0 } else { 0.0 });
        let s = Mat::from_fn(p1, p1 + p2, |i, j| if i == j { 1.0 } else { 0.0 });
        interconnect(
            &both,
            k.as_ref(),
            e.as_ref(),
            s.as_ref(),
            self.inputs().to_vec(),
            self.outputs().to_vec(),
        )
    }

    /// Negative feedback, `feedback(other, −1)`: `G / (1 + G H)` for SISO.
    pub fn feedback_neg(&self, other: &StateSpace) -> Result<StateSpace, StateSpaceError> {
        self.feedback(other, -1.0)
    }
}
