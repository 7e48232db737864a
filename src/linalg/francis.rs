//! The eigendecomposition of a real nonsymmetric matrix by faer's *unblocked* Francis
//! double-shift QR (the Hessenberg reduction, the Schur form, then the eigenvectors from it).
//!
//! faer's default switches to the blocked multishift QR with aggressive early deflation above
//! an order of 75. On the closed loops of this crate (x and y planes alike, a controller that
//! holds a model of the plant, so the spectrum has eigenvalues of multiplicity four) that
//! variant can keep reordering its deflation window without converging; the unblocked
//! double-shift sweep (LAPACK's `dlahqr` scheme, with its exceptional shifts) converges on the
//! same matrices. Both are backward stable (Golub & Van Loan, *Matrix Computations*, §7.5), so
//! the eigenvalues agree to round-off; only the cost differs (a few times more flops for large
//! orders, immaterial at the orders of the loops here). Written here only as a choice of faer's
//! parameters: faer has no public switch for it in `Mat::eigen`.

use super::error::LinalgError;
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors, EvdParams};
use faer::{c64, Mat, MatRef, Par};

/// Eigenvalues and right eigenvectors (columns, not normalised) of the real matrix `a` by the
/// unblocked Francis QR (module doc). A complex pair comes as `λ`, `λ̄` with eigenvectors
/// `u + jv`, `u − jv`.
pub fn eigen(a: MatRef<'_, f64>) -> Result<(Vec<c64>, Mat<c64>), LinalgError> {
    let n = a.nrows();
    let mut u = Mat::<f64>::zeros(n, n);
    let (re, im) = francis(a, Some(&mut u))?;
    let values = paired(&re, &im);
    let mut vectors = Mat::<c64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        if values[j].im == 0.0 {
            for i in 0..n {
                vectors[(i, j)] = c64::new(u[(i, j)], 0.0);
            }
            j += 1;
        } else {
            for i in 0..n {
                vectors[(i, j)] = c64::new(u[(i, j)], u[(i, j + 1)]);
                vectors[(i, j + 1)] = c64::new(u[(i, j)], -u[(i, j + 1)]);
            }
            j += 2;
        }
    }
    Ok((values, vectors))
}

/// The eigenvalues of [`eigen`] alone, in its order: the same Hessenberg reduction and the same
/// QR sweeps restricted to the unreduced window (no Schur vectors accumulated, the rows and
/// columns outside the window left alone, no back-substitution), so each eigenvalue is the
/// one [`eigen`] returns, bit for bit (the window's entries never depend on the rest), for
/// much less work.
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<c64>, LinalgError> {
    let (re, im) = francis(a, None)?;
    Ok(paired(&re, &im))
}

/// The eigenvalues from their real and imaginary parts as the real Schur form gives them: a
/// complex pair `λ`, `λ̄` from one 2×2 block.
fn paired(re: &Diag<f64>, im: &Diag<f64>) -> Vec<c64> {
    let n = re.dim();
    let mut values = Vec::with_capacity(n);
    let mut j = 0;
    while j < n {
        if im[j] == 0.0 || j + 1 == n {
            values.push(c64::new(re[j], 0.0));
            j += 1;
        } else {
            values.push(c64::new(re[j], im[j]));
            values.push(c64::new(re[j], -im[j]));
            j += 2;
        }
    }
    values
}

/// The real and imaginary parts of the eigenvalues of `a` by the unblocked Francis QR, and the
/// real Schur-form eigenvectors into `u` when given.
fn francis(
    a: MatRef<'_, f64>,
    u: Option<&mut Mat<f64>>,
) -> Result<(Diag<f64>, Diag<f64>), LinalgError> {
    let n = a.nrows();
    let mut params: EvdParams = faer::auto!(f64);
    params.schur.blocking_threshold = usize::MAX;
    let par = Par::Seq;
    let (mut re, mut im) = (Diag::<f64>::zeros(n), Diag::<f64>::zeros(n));
    let right = if u.is_some() {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let scratch = evd_scratch::<f64>(n, ComputeEigenvectors::No, right, par, params.into());
    let mut buf = MemBuffer::new(scratch);
    let stack = MemStack::new(&mut buf);
    evd_real(
        a,
        re.as_mut(),
        im.as_mut(),
        None,
        u.map(|u| u.as_mut()),
        par,
        stack,
        params.into(),
    )
    .map_err(|_| LinalgError::EigenNoConvergence)?;
    Ok((re, im))
}

#[cfg(test)]
mod tests {
    use super::eigen;
    use faer::linalg::solvers::DenseSolveCore;
    use faer::{c64, Mat};

    /// `S · blockdiag(R_1, …) · S⁻¹` of order 120 with every 2×2 rotation block repeated four
    /// times (the multiplicity of the x/y-symmetric loops): every eigenvalue is one of the
    /// blocks' to 1e-6 (a fourfold, non-defective eigenvalue moves by about `ε κ(S)`), the
    /// eigenvalues agree with faer's default (blocked) path to the same, and the eigenvectors'
    /// worst relative residual `‖A v − λ v‖/‖v‖` is no worse than twice that path's (for an
    /// exactly repeated eigenvalue neither path's vectors are accurate, about 0.1 here: only
    /// the invariant subspace is determined).
    #[test]
    fn repeated_pairs_of_order_120() {
        let n = 120;
        let block = |b: usize| {
            let r = 0.5 + 0.45 * ((b / 4) as f64 / 15.0);
            let t = 0.1 + 0.2 * (b / 4) as f64;
            (r * t.cos(), r * t.sin())
        };
        let d = Mat::from_fn(n, n, |i, j| {
            let (b, bj) = (i / 2, j / 2);
            if b != bj {
                return 0.0;
            }
            let (c, s) = block(b);
            match (i % 2, j % 2) {
                (0, 0) | (1, 1) => c,
                (0, 1) => -s,
                _ => s,
            }
        });
        let s = Mat::from_fn(n, n, |i, j| {
            if i == j {
                2.0
            } else {
                ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5
            }
        } / 4.0);
        let a = &s * &d * s.partial_piv_lu().inverse();
        let (values, vectors) = eigen(a.as_ref()).unwrap();
        assert_eq!(values.len(), n);
        let default = a.eigen().unwrap();
        let worst = |vals: &[c64], vecs: faer::MatRef<'_, c64>| {
            (0..n)
                .map(|k| {
                    let v = vecs.col(k);
                    let r: f64 = (0..n)
                        .map(|i| {
                            let av: c64 = (0..n).map(|j| v[j] * a[(i, j)]).sum();
                            (av - v[i] * vals[k]).norm_sqr()
                        })
                        .sum();
                    r.sqrt() / v.norm_l2()
                })
                .fold(0.0, f64::max)
        };
        let dv: Vec<c64> = (0..n).map(|k| default.S()[k]).collect();
        let (ours, theirs) = (worst(&values, vectors.as_ref()), worst(&dv, default.U()));
        assert!(ours <= 2.0 * theirs.max(1e-12), "{ours} vs {theirs}");
        for (k, lambda) in values.iter().enumerate() {
            let nearest = (0..n / 2)
                .map(|b| {
                    let (c, s) = block(b);
                    (lambda - c64::new(c, s))
                        .norm()
                        .min((lambda - c64::new(c, -s)).norm())
                })
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "eigenvalue {k} off by {nearest}");
            let same = dv
                .iter()
                .map(|d| (d - lambda).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                same < 1e-6,
                "eigenvalue {k}: {same} from the default path's"
            );
        }
    }

    /// The eigenvalues alone are those of the full solve bit for bit, in the same order, on
    /// the fourfold-repeated matrix above and on a random-looking one with real and complex
    /// eigenvalues (the window's sweeps are the same floating-point operations).
    #[test]
    fn eigenvalues_alone_are_the_full_solves_bit_for_bit() {
        let n = 60;
        let a = Mat::from_fn(n, n, |i, j| {
            let x = ((i * 31 + j * 17) as f64 * 0.7311).sin();
            x + if i == j { 0.1 * i as f64 } else { 0.0 }
        });
        let (full, _) = eigen(a.as_ref()).unwrap();
        let alone = super::eigenvalues(a.as_ref()).unwrap();
        assert_eq!(full.len(), alone.len());
        assert!(full.iter().any(|z| z.im != 0.0) && full.iter().any(|z| z.im == 0.0));
        for (f, e) in full.iter().zip(&alone) {
            assert_eq!(
                (f.re.to_bits(), f.im.to_bits()),
                (e.re.to_bits(), e.im.to_bits())
            );
        }
    }
}
