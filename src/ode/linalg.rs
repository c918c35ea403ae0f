//! Dense LU decomposition with partial pivoting on fixed-size arrays (no heap), for the
//! Rosenbrock iteration matrix W = I/(hγ) − J.

#![allow(clippy::needless_range_loop)] // index loops read like the matrix algebra they are

/// The factors L (unit lower, below the diagonal) and U (on and above it) of P·A, with the row
/// interchanges in LAPACK order (`pivot[k]` is the row swapped with row k at elimination step k).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lu<const N: usize> {
    factors: [[f64; N]; N],
    pivot: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorises `a`; `None` when a pivot is zero or non-finite (singular or overflowed matrix).
    pub(crate) fn factor(mut a: [[f64; N]; N]) -> Option<Self> {
        let mut pivot = [0usize; N];
        for k in 0..N {
            let mut p = k;
            let mut largest = a[k][k].abs();
            for (i, row) in a.iter().enumerate().skip(k + 1) {
                if row[k].abs() > largest {
                    largest = row[k].abs();
                    p = i;
                }
            }
            // `!(x > 0)` also catches NaN.
            if !(largest > 0.0 && largest.is_finite()) {
                return None;
            }
            pivot[k] = p;
            a.swap(k, p);
            let diag = a[k][k];
            let pivot_row = a[k];
            for row in a.iter_mut().skip(k + 1) {
                let l = row[k] / diag;
                row[k] = l;
                for j in k + 1..N {
                    row[j] -= l * pivot_row[j];
                }
            }
        }
        Some(Self { factors: a, pivot })
    }

    /// Solves A x = b.
    pub(crate) fn solve(&self, mut b: [f64; N]) -> [f64; N] {
        for k in 0..N {
            b.swap(k, self.pivot[k]);
        }
        for i in 1..N {
            let mut s = b[i];
            for j in 0..i {
                s -= self.factors[i][j] * b[j];
            }
            b[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = b[i];
            for j in i + 1..N {
                s -= self.factors[i][j] * b[j];
            }
            b[i] = s / self.factors[i][i];
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::Lu;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [4.0, -1.0, 3.0]];
        let x_true = [1.5, -2.0, 0.25];
        let mut b = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i] += a[i][j] * x_true[j];
            }
        }
        let x = Lu::factor(a).expect("regular").solve(b);
        for i in 0..3 {
            assert!((x[i] - x_true[i]).abs() < 1e-14, "{x:?}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        assert!(Lu::factor([[1.0, 2.0], [2.0, 4.0]]).is_none());
        assert!(Lu::factor([[f64::NAN, 0.0], [0.0, 1.0]]).is_none());
    }
}
