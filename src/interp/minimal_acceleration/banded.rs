//! Symmetric positive definite banded matrices and their Cholesky solve: the normal equations of
//! the minimal-acceleration spline's Gauss–Newton steps, whose unknowns couple only within one
//! segment, so the matrix is banded with a bandwidth of one segment's unknowns.
//!
//! Storage is the lower band by rows: entry `(i, i − d)` for `d ≤ bandwidth` at
//! `i · (bandwidth + 1) + d`. Factorization costs `O(N b²)` and the solve `O(N b)`.

/// A symmetric matrix of size `n` with `A[i][j] = 0` for `|i − j| > bandwidth`.
#[derive(Debug, Clone)]
pub(crate) struct Banded {
    n: usize,
    bandwidth: usize,
    band: Vec<f64>,
}

impl Banded {
    /// The zero matrix.
    pub(crate) fn zeros(n: usize, bandwidth: usize) -> Self {
        Self {
            n,
            bandwidth,
            band: vec![0.0; n * (bandwidth + 1)],
        }
    }

    pub(crate) fn clear(&mut self) {
        self.band.fill(0.0);
    }

    /// Adds `v` to `A[i][j]` for `j ≤ i` (the lower triangle; the upper is its mirror).
    /// Precondition: `i − j ≤ bandwidth`.
    #[inline]
    pub(crate) fn add_lower(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j <= i && i - j <= self.bandwidth);
        self.band[i * (self.bandwidth + 1) + (i - j)] += v;
    }

    #[cfg(test)]
    pub(crate) fn get_lower(&self, i: usize, j: usize) -> f64 {
        self.band[i * (self.bandwidth + 1) + (i - j)]
    }

    /// `A[i][i]`.
    #[inline]
    pub(crate) fn diagonal(&self, i: usize) -> f64 {
        self.band[i * (self.bandwidth + 1)]
    }

    /// Solves `A x = b` in place by Cholesky factorization (`A = L Lᵀ`, `L` overwriting the
    /// band). Returns `false` (leaving garbage) if `A` is not positive definite.
    pub(crate) fn cholesky_solve(&mut self, b: &mut [f64]) -> bool {
        let (n, w) = (self.n, self.bandwidth);
        let stride = w + 1;
        for i in 0..n {
            let first = i.saturating_sub(w);
            for j in first..=i {
                let mut sum = self.band[i * stride + (i - j)];
                let lo = first.max(j.saturating_sub(w));
                for k in lo..j {
                    sum -= self.band[i * stride + (i - k)] * self.band[j * stride + (j - k)];
                }
                if i == j {
                    if !(sum > 0.0) {
                        return false;
                    }
                    self.band[i * stride] = sum.sqrt();
                } else {
                    self.band[i * stride + (i - j)] = sum / self.band[j * stride];
                }
            }
        }
        // L y = b, then Lᵀ x = y.
        for i in 0..n {
            let mut sum = b[i];
            for k in i.saturating_sub(w)..i {
                sum -= self.band[i * stride + (i - k)] * b[k];
            }
            b[i] = sum / self.band[i * stride];
        }
        for i in (0..n).rev() {
            let mut sum = b[i];
            for k in i + 1..(i + w + 1).min(n) {
                sum -= self.band[k * stride + (k - i)] * b[k];
            }
            b[i] = sum / self.band[i * stride];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_banded_system_exactly() {
        // A pentadiagonal SPD matrix (bandwidth 2), checked against A x = b by multiplication.
        let n = 9;
        let mut a = Banded::zeros(n, 2);
        for i in 0..n {
            a.add_lower(i, i, 6.0 + i as f64 * 0.1);
            if i >= 1 {
                a.add_lower(i, i - 1, -1.5);
            }
            if i >= 2 {
                a.add_lower(i, i - 2, 0.25 * (i as f64).sin());
            }
        }
        let full = |i: usize, j: usize| {
            let (i, j) = if i >= j { (i, j) } else { (j, i) };
            if i - j <= 2 { a.get_lower(i, j) } else { 0.0 }
        };
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| full(i, j) * x_true[j]).sum())
            .collect();
        let mut f = a.clone();
        assert!(f.cholesky_solve(&mut b));
        for (x, t) in b.iter().zip(&x_true) {
            assert!((x - t).abs() < 1e-14, "{x} vs {t}");
        }
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        let mut a = Banded::zeros(2, 1);
        a.add_lower(0, 0, 1.0);
        a.add_lower(1, 0, 2.0);
        a.add_lower(1, 1, 1.0);
        assert!(!a.cholesky_solve(&mut [1.0, 1.0]));
    }
}
