//! Gaussian elimination with partial pivoting on a small dense row-major matrix, in place and
//! without allocating: the kernel of the hot path of the time simulation (the multibody
//! `M^S Ṡ = F^S` of eq. 14, ~10 unknowns, solved four times per RK4 step), where building a
//! faer matrix per call would cost more than the elimination.
//!
//! [`lu_in_place`] overwrites `A` (n × n, row-major) with `L` (unit lower, below the diagonal)
//! and `U` (on and above it), the row exchanges in `perm`, so that `P A = L U` with
//! `(P A)[i] = A[perm[i]]`; [`lu_solve_in_place`] then solves `A x = b` by forward and back
//! substitution. A pivot at most `tol · max|A|` makes the matrix singular (`None`).

/// Factors `a` (n × n row-major) in place; `perm` (length n) receives the row order. `tol`:
/// the relative pivot threshold. Returns `None` if a pivot is at most `tol · max|a|` (or the
/// matrix holds a non-finite entry).
pub fn lu_in_place(a: &mut [f64], n: usize, perm: &mut [usize], tol: f64) -> Option<()> {
    debug_assert!(a.len() >= n * n && perm.len() >= n);
    let scale = a[..n * n].iter().fold(0.0f64, |s, v| s.max(v.abs()));
    if !scale.is_finite() {
        return None;
    }
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if a[r * n + col].abs() > a[piv * n + col].abs() {
                piv = r;
            }
        }
        if a[piv * n + col].abs() <= tol * scale {
            return None;
        }
        if piv != col {
            for c in 0..n {
                a.swap(piv * n + c, col * n + c);
            }
            perm.swap(piv, col);
        }
        let d = a[col * n + col];
        for r in col + 1..n {
            let l = a[r * n + col] / d;
            a[r * n + col] = l;
            if l != 0.0 {
                for c in col + 1..n {
                    a[r * n + c] -= l * a[col * n + c];
                }
            }
        }
    }
    Some(())
}

/// Solves `A x = b` with the factors of [`lu_in_place`]; `b` is overwritten by `x`, `work`
/// (length n) is scratch.
pub fn lu_solve_in_place(lu: &[f64], n: usize, perm: &[usize], b: &mut [f64], work: &mut [f64]) {
    for i in 0..n {
        work[i] = b[perm[i]];
    }
    for i in 0..n {
        let mut s = work[i];
        for c in 0..i {
            s -= lu[i * n + c] * work[c];
        }
        work[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = work[i];
        for c in i + 1..n {
            s -= lu[i * n + c] * work[c];
        }
        work[i] = s / lu[i * n + i];
    }
    b[..n].copy_from_slice(&work[..n]);
}

/// Work space of [`solve_in_place`] for systems of up to `n` unknowns.
#[derive(Clone, Debug)]
pub struct GaussWork {
    a: Vec<f64>,
    perm: Vec<usize>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
}

impl GaussWork {
    pub fn new(n: usize) -> Self {
        Self {
            a: vec![0.0; n * n],
            perm: vec![0; n],
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
        }
    }
}

/// What [`solve_in_place`] may assume of the matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symmetry {
    /// Any matrix: Gaussian elimination with partial pivoting ([`lu_in_place`]).
    General,
    /// Symmetric and normally positive definite (a generalised mass matrix; only the lower
    /// triangle is read): Cholesky ([`cholesky_in_place`]), and Gaussian elimination with
    /// pivoting where Cholesky meets a non-positive pivot (negative EROM element masses can make
    /// `M^S` indefinite far from the reference configuration).
    Symmetric,
}

/// Solves `M x = f` (row-major `m`, size `n`) leaving out row and column `skip` (its entry of
/// `x` is set to 0), into `x`, by the factorisation `symmetry` allows; `m` and `f` are not
/// changed. `false` (and `x` NaN) if the matrix is singular (a pivot at most `1e-14 · max|M|`).
pub fn solve_in_place(
    m: &[f64],
    f: &[f64],
    n: usize,
    skip: Option<usize>,
    symmetry: Symmetry,
    x: &mut [f64],
    w: &mut GaussWork,
) -> bool {
    if symmetry == Symmetry::Symmetric {
        let k = gather(m, f, n, skip, true, w);
        if cholesky_in_place(&mut w.a, k, 1e-14).is_some() {
            cholesky_solve_in_place(&w.a, k, &mut w.rhs);
            scatter(&w.rhs, n, skip, x);
            return true;
        }
    }
    let k = gather(m, f, n, skip, false, w);
    if lu_in_place(&mut w.a, k, &mut w.perm, 1e-14).is_none() {
        x[..n].iter_mut().for_each(|v| *v = f64::NAN);
        return false;
    }
    lu_solve_in_place(&w.a, k, &w.perm, &mut w.rhs, &mut w.tmp);
    scatter(&w.rhs, n, skip, x);
    true
}

/// The index in the full system of row `p` of the system without row and column `skip`.
fn kept(p: usize, skip: Option<usize>) -> usize {
    match skip {
        Some(s) if p >= s => p + 1,
        _ => p,
    }
}

/// Copies `M` and `f` without row and column `skip` into `w.a` (all of it, or its lower
/// triangle only) and `w.rhs`; returns the reduced size.
fn gather(
    m: &[f64],
    f: &[f64],
    n: usize,
    skip: Option<usize>,
    lower: bool,
    w: &mut GaussWork,
) -> usize {
    let k = n - usize::from(skip.is_some_and(|s| s < n));
    for p in 0..k {
        let i = kept(p, skip);
        w.rhs[p] = f[i];
        let last = if lower { p + 1 } else { k };
        for q in 0..last {
            w.a[p * k + q] = m[i * n + kept(q, skip)];
        }
    }
    k
}

/// Writes the reduced solution `y` into `x` (length n), with 0 at `skip`.
fn scatter(y: &[f64], n: usize, skip: Option<usize>, x: &mut [f64]) {
    let k = n - usize::from(skip.is_some_and(|s| s < n));
    x[..n].iter_mut().for_each(|v| *v = 0.0);
    for p in 0..k {
        x[kept(p, skip)] = y[p];
    }
}

/// Factors a symmetric positive definite `a` (n × n row-major, lower triangle read) in place as
/// `L Lᵀ` (Cholesky, `L` in the lower triangle): half the work of [`lu_in_place`] and no
/// pivoting. `None` if a pivot is at most `tol · max|a_ii|` (not positive definite, or not
/// finite).
#[inline(always)]
pub fn cholesky_in_place(a: &mut [f64], n: usize, tol: f64) -> Option<()> {
    let scale = (0..n).fold(0.0f64, |s, i| s.max(a[i * n + i].abs()));
    if !scale.is_finite() {
        return None;
    }
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= tol * scale {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Some(())
}

/// Solves `L Lᵀ x = b` with the factor of [`cholesky_in_place`]; `b` is overwritten by `x`.
#[inline(always)]
pub fn cholesky_solve_in_place(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(n: usize) -> Vec<f64> {
        // Non-symmetric, needs pivoting (small leading entries).
        (0..n * n)
            .map(|p| {
                let (i, j) = (p / n, p % n);
                let base = 1.0 / (1.0 + i as f64 + 2.0 * j as f64);
                if i == j {
                    base * 1e-3
                } else {
                    base + 0.1 * ((i * 7 + j * 3) % 5) as f64
                }
            })
            .collect()
    }

    /// The faer way: the factors rebuild the input, `L U = P A` entry by entry to 1e-14 of
    /// max|A| (round-off of a 6 × 6 elimination, growth below 10 here).
    #[test]
    fn factors_rebuild_the_input() {
        let n = 6;
        let a = matrix(n);
        let mut lu = a.clone();
        let mut perm = vec![0; n];
        lu_in_place(&mut lu, n, &mut perm, 1e-14).expect("nonsingular");
        assert_ne!(
            perm,
            (0..n).collect::<Vec<_>>(),
            "the test matrix needs pivoting"
        );
        let big = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for i in 0..n {
            for j in 0..n {
                let s: f64 = (0..n)
                    .map(|k| {
                        let l = match k.cmp(&i) {
                            std::cmp::Ordering::Less => lu[i * n + k],
                            std::cmp::Ordering::Equal => 1.0,
                            std::cmp::Ordering::Greater => 0.0,
                        };
                        let u = if k <= j { lu[k * n + j] } else { 0.0 };
                        l * u
                    })
                    .sum();
                let pa = a[perm[i] * n + j];
                assert!((s - pa).abs() <= 1e-14 * big, "({i}, {j}): {s} vs {pa}");
            }
        }
    }

    /// The solution satisfies `M x = f` to 1e-13 relative residual, with and without a skipped
    /// row/column (whose entry is 0); a singular matrix gives NaN and `false`.
    #[test]
    fn solves_with_a_skipped_unknown_and_refuses_a_singular_matrix() {
        let n = 6;
        let m = matrix(n);
        let f: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut w = GaussWork::new(n);
        for skip in [None, Some(0), Some(3), Some(5)] {
            let mut x = vec![0.0; n];
            assert!(solve_in_place(
                &m,
                &f,
                n,
                skip,
                Symmetry::General,
                &mut x,
                &mut w
            ));
            for i in (0..n).filter(|&i| Some(i) != skip) {
                let r: f64 = (0..n).map(|j| m[i * n + j] * x[j]).sum();
                assert!((r - f[i]).abs() <= 1e-13 * f[i].abs(), "{skip:?} row {i}");
            }
            if let Some(s) = skip {
                assert_eq!(x[s], 0.0);
            }
        }
        let mut sing = m.clone();
        for j in 0..n {
            sing[2 * n + j] = 2.0 * sing[j];
        }
        let mut x = vec![0.0; n];
        assert!(!solve_in_place(
            &sing,
            &f,
            n,
            None,
            Symmetry::General,
            &mut x,
            &mut w
        ));
        assert!(x.iter().all(|v| v.is_nan()));
    }

    /// Cholesky of an SPD matrix solves to round-off (1e-12 relative residual), with and
    /// without a skipped row, and an indefinite matrix falls back to pivoting.
    #[test]
    fn symmetric_solve() {
        let n = 7;
        let b: Vec<f64> = (0..n * n).map(|p| ((p * 37 % 11) as f64) - 5.0).collect();
        let mut spd = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                spd[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f64>()
                    + if i == j { 1e-3 } else { 0.0 };
            }
        }
        let f: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut indefinite = spd.clone();
        indefinite[0] = -indefinite[0];
        for m in [&spd, &indefinite] {
            for skip in [None, Some(3)] {
                let mut w = GaussWork::new(n);
                let mut x = vec![0.0; n];
                assert!(solve_in_place(
                    m,
                    &f,
                    n,
                    skip,
                    Symmetry::Symmetric,
                    &mut x,
                    &mut w
                ));
                let mut y = vec![0.0; n];
                assert!(solve_in_place(
                    m,
                    &f,
                    n,
                    skip,
                    Symmetry::General,
                    &mut y,
                    &mut w
                ));
                for i in 0..n {
                    assert!(
                        (x[i] - y[i]).abs() <= 1e-10 * y[i].abs().max(1.0),
                        "{i}: {x:?} {y:?}"
                    );
                }
                for i in (0..n).filter(|&i| Some(i) != skip) {
                    let r: f64 = (0..n).map(|j| m[i * n + j] * x[j]).sum::<f64>() - f[i];
                    assert!(r.abs() <= 1e-12 * m.iter().fold(0.0f64, |a, v| a.max(v.abs())));
                }
            }
        }
    }
}
