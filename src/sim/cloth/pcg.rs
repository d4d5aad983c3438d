//! The linear solve of the implicit step: a symmetric block-sparse matrix (one 3×3 block per
//! particle on the diagonal, one per spring off it) and Baraff & Witkin's modified
//! preconditioned conjugate gradient method (Baraff & Witkin 1998, §5.3): a particle's unknown
//! may be prescribed in all three directions (a pin) or along one (a contact's normal), with
//! the prescribed part given in the start value `x = z`, and every residual and search
//! direction is filtered (the filter `S` zeroes the prescribed directions), so the iteration
//! solves for the free directions only.
//! The preconditioner is the inverse of each particle's diagonal 3×3 block (block Jacobi).
//!
//! Every product and sum runs over the particles and springs in their order, on one thread: the
//! result is the same bits on every run (no parallel reduction).

use glam::{DMat3, DVec3};

/// A symmetric matrix of 3×3 blocks: `diagonal[i]` and, for each `(a, b)` of `pairs`, the block
/// `off[s]` at `(a, b)` and at `(b, a)` (symmetric blocks).
#[derive(Debug, Clone, Default)]
pub struct BlockMatrix {
    pub diagonal: Vec<DMat3>,
    pub pairs: Vec<(u32, u32)>,
    pub off: Vec<DMat3>,
}

impl BlockMatrix {
    /// `y = A x`.
    pub fn mul(&self, x: &[DVec3], y: &mut [DVec3]) {
        for ((yi, d), xi) in y.iter_mut().zip(&self.diagonal).zip(x) {
            *yi = *d * *xi;
        }
        for (&(a, b), o) in self.pairs.iter().zip(&self.off) {
            let (a, b) = (a as usize, b as usize);
            y[a] += *o * x[b];
            y[b] += *o * x[a];
        }
    }
}

/// The conjugate gradient's work vectors, kept between steps (no allocation per step).
#[derive(Debug, Clone, Default)]
pub struct Pcg {
    r: Vec<DVec3>,
    c: Vec<DVec3>,
    q: Vec<DVec3>,
    s: Vec<DVec3>,
    inverse: Vec<DMat3>,
}

/// Which directions of a particle's unknown are prescribed (Baraff & Witkin's `S`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Filter {
    /// None: `S = I`.
    Free,
    /// All three: `S = 0`.
    Fixed,
    /// Along the unit normal: `S = I − n nᵀ`.
    Normal(DVec3),
}

impl Filter {
    /// `S v`.
    #[inline]
    pub fn apply(self, v: DVec3) -> DVec3 {
        match self {
            Filter::Free => v,
            Filter::Fixed => DVec3::ZERO,
            Filter::Normal(n) => v - v.dot(n) * n,
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solve {
    pub iterations: usize,
    /// `√(rᵀ P r / bᵀ P b)` at the end (preconditioned, filtered residual).
    pub relative_residual: f64,
}

impl Pcg {
    /// Work vectors for `n` particles.
    pub fn new(n: usize) -> Pcg {
        Pcg {
            r: vec![DVec3::ZERO; n],
            c: vec![DVec3::ZERO; n],
            q: vec![DVec3::ZERO; n],
            s: vec![DVec3::ZERO; n],
            inverse: vec![DMat3::ZERO; n],
        }
    }

    /// Solves `S (A x − b) = 0` with `(I − S) x` prescribed by the start value of `x` (see
    /// the module), until the preconditioned residual has fallen by `tolerance` relative to
    /// `b`'s, or after `max_iterations`. `A` must be symmetric and positive definite on the
    /// free directions.
    pub fn solve(
        &mut self,
        a: &BlockMatrix,
        b: &[DVec3],
        filters: &[Filter],
        x: &mut [DVec3],
        tolerance: f64,
        max_iterations: usize,
    ) -> Solve {
        let n = b.len();
        for (inv, d) in self.inverse.iter_mut().zip(&a.diagonal) {
            *inv = d.inverse();
        }
        let filter = |v: &mut [DVec3]| {
            for (vi, f) in v.iter_mut().zip(filters) {
                *vi = f.apply(*vi);
            }
        };
        // δ0 = filter(b)ᵀ P filter(b).
        let mut delta0 = 0.0;
        for i in 0..n {
            let sb = filters[i].apply(b[i]);
            delta0 += sb.dot(self.inverse[i] * sb);
        }
        // r = filter(b − A x)
        a.mul(x, &mut self.q);
        for i in 0..n {
            self.r[i] = b[i] - self.q[i];
        }
        filter(&mut self.r);
        for i in 0..n {
            self.c[i] = self.inverse[i] * self.r[i];
        }
        filter(&mut self.c);
        let mut delta = dot(&self.r, &self.c);
        let limit = tolerance * tolerance * delta0;
        let mut iterations = 0;
        while iterations < max_iterations && delta > limit && delta > 0.0 {
            a.mul(&self.c, &mut self.q);
            filter(&mut self.q);
            let cq = dot(&self.c, &self.q);
            if !(cq > 0.0) {
                break;
            }
            let alpha = delta / cq;
            for i in 0..n {
                x[i] += alpha * self.c[i];
                self.r[i] -= alpha * self.q[i];
                self.s[i] = self.inverse[i] * self.r[i];
            }
            let next = dot(&self.r, &self.s);
            let beta = next / delta;
            for i in 0..n {
                self.c[i] = self.s[i] + beta * self.c[i];
            }
            filter(&mut self.c);
            delta = next;
            iterations += 1;
        }
        Solve {
            iterations,
            relative_residual: if delta0 > 0.0 {
                (delta.max(0.0) / delta0).sqrt()
            } else {
                0.0
            },
        }
    }
}

/// `r = b − A x`: on prescribed directions, minus what the constraint had to add (Baraff &
/// Witkin's constraint force times the step is `A x − b` there).
pub fn residual(a: &BlockMatrix, b: &[DVec3], x: &[DVec3], r: &mut [DVec3]) {
    a.mul(x, r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = *bi - *ri;
    }
}

/// `Σ aᵢ·bᵢ`, in order.
fn dot(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(*y)).sum()
}
