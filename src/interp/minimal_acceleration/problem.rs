//! The discretized minimal-acceleration problem: the unknowns of the piecewise polynomial, the
//! segment polynomial they make, its angular acceleration, and the quadrature of `∫|α|²`.
//!
//! Segment `i` (keys `i`, `i + 1`, duration `h`, `s = τ / h ∈ [0, 1]`) is
//! `R(τ) = R_i exp(φ(s))` with `φ` a polynomial of degree 5 + `bubbles` in the segment's own
//! rotation-vector chart:
//! `φ(s) = h ω_i H₁(s) + h² α_i H₂(s) + r H₃(s) + h φ'₁ H₄(s) + h² φ''₁ H₅(s) + h² Σ_j b_j s^{3+j}(1 − s)³`
//! where `H₀…H₅` are the quintic Hermite basis (value, first and second derivative at each end),
//! `r = log(R_i⁻¹ R_{i+1})`, and the right-end chart derivatives are the knot's body angular
//! velocity and acceleration pulled back through the right Jacobian `J_r(r)`:
//! `φ'₁ = J_r⁻¹(r) ω_{i+1}`, `φ''₁ = J_r⁻¹(r) (α_{i+1} − (dJ_r/dt) φ'₁)`. The curve therefore
//! passes through every key and has the knots' `ω` and `α` on both sides: it is C2 by
//! construction, whatever the unknowns. The bubbles `s³(1 − s)³ sʲ` vanish to second order at
//! both ends, so they add freedom inside a segment without touching the knots.
//!
//! Unknowns, `STRIDE = 6 + 3·bubbles` per knot: `[ω_k, α_k, b_k(3·bubbles)]` (the last knot's
//! bubbles are unused); segment `i` reads the contiguous block starting at `i · STRIDE`, so the
//! Gauss–Newton matrix is banded. `α` at the first and last key is pinned to zero (natural ends).

use glam::{DMat3, DVec3};

use crate::interp::rotation_spline::{
    GL8, acceleration_nonlinear_term, right_jacobian, right_jacobian_inverse,
};

/// The most bubble functions per segment (degree 5 + this).
pub(crate) const MAX_BUBBLES: usize = 3;
/// Polynomial coefficients per segment, `s⁰ … s^(5+MAX_BUBBLES)`.
pub(crate) const COEFFS: usize = 6 + MAX_BUBBLES;

/// 8-point Gauss–Legendre nodes and weights on [0, 1].
fn gl8_unit() -> [(f64, f64); 8] {
    GL8.map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
}

/// Sub-intervals per segment of the objective's quadrature (8 Gauss points each).
pub(crate) const QUADRATURE_PIECES: usize = 2;
/// Quadrature points per segment.
pub(crate) const QUADRATURE_POINTS: usize = 8 * QUADRATURE_PIECES;

/// The monomial coefficients (`s⁰ … s⁵`) of the quintic Hermite basis `H₁ … H₅` (`H₀`, the
/// left value, is multiplied by `φ(0) = 0`).
const HERMITE: [[f64; 6]; 5] = [
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
    [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
    [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
];

/// The fixed data of one problem: segment durations, chord rotation vectors and Jacobians, the
/// quadrature, and the bubble count.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub(crate) h: Vec<f64>,
    pub(crate) r: Vec<DVec3>,
    jac_inv: Vec<DMat3>,
    pub(crate) bubbles: usize,
    nodes: [(f64, f64); QUADRATURE_POINTS],
}

impl Problem {
    pub(crate) fn new(h: Vec<f64>, r: Vec<DVec3>, bubbles: usize) -> Self {
        assert!(bubbles <= MAX_BUBBLES);
        let jac_inv = r.iter().map(|&v| right_jacobian_inverse(v)).collect();
        let gl = gl8_unit();
        let mut nodes = [(0.0, 0.0); QUADRATURE_POINTS];
        let w = 1.0 / QUADRATURE_PIECES as f64;
        for p in 0..QUADRATURE_PIECES {
            for (k, &(x, wt)) in gl.iter().enumerate() {
                nodes[p * 8 + k] = ((p as f64 + x) * w, wt * w);
            }
        }
        Self {
            h,
            r,
            jac_inv,
            bubbles,
            nodes,
        }
    }

    /// An energy below which the curve is straight to rounding: `10⁻²⁶ Σ |r_i|² / h_i³` (the
    /// chords' own scale of `∫|α|²`, times the square of rounding error).
    pub(crate) fn energy_floor(&self) -> f64 {
        1e-26
            * self
                .r
                .iter()
                .zip(&self.h)
                .map(|(r, h)| r.length_squared() / (h * h * h))
                .sum::<f64>()
    }

    /// Unknowns per knot.
    pub(crate) fn stride(&self) -> usize {
        6 + 3 * self.bubbles
    }

    /// Unknowns one segment reads (its two knots and its bubbles).
    pub(crate) fn segment_len(&self) -> usize {
        12 + 3 * self.bubbles
    }

    pub(crate) fn segments(&self) -> usize {
        self.h.len()
    }

    /// Total unknowns (the last knot's bubble slots included, unused).
    pub(crate) fn len(&self) -> usize {
        (self.segments() + 1) * self.stride()
    }

    /// Whether unknown `j` is free: not a pinned end acceleration, not an unused bubble slot.
    pub(crate) fn is_free(&self, j: usize) -> bool {
        let stride = self.stride();
        let (knot, slot) = (j / stride, j % stride);
        let last = self.segments();
        let end = knot == 0 || knot == last;
        !(((3..6).contains(&slot) && end) || (knot == last && slot >= 6))
    }

    /// The segment polynomial's coefficients `a[k]` of `s^k` (in the segment's chart) from its
    /// block of unknowns `x = [ω_i, α_i, b…, ω_{i+1}, α_{i+1}]`.
    pub(crate) fn coefficients(&self, segment: usize, x: &[f64]) -> [DVec3; COEFFS] {
        let v = |j: usize| DVec3::new(x[j], x[j + 1], x[j + 2]);
        let (h, r, ji) = (self.h[segment], self.r[segment], self.jac_inv[segment]);
        let right = 6 + 3 * self.bubbles;
        let w0 = v(0);
        let a0 = v(3);
        let d1 = ji * v(right);
        let dd1 = ji * (v(right + 3) - acceleration_nonlinear_term(r, d1));
        let data = [w0 * h, a0 * (h * h), r, d1 * h, dd1 * (h * h)];
        let mut a = [DVec3::ZERO; COEFFS];
        for (basis, d) in HERMITE.iter().zip(data) {
            for (k, &c) in basis.iter().enumerate() {
                a[k] += d * c;
            }
        }
        for j in 0..self.bubbles {
            let b = v(6 + 3 * j) * (h * h);
            for (k, c) in [1.0, -3.0, 3.0, -1.0].into_iter().enumerate() {
                a[3 + j + k] += b * c;
            }
        }
        a
    }

    /// The body angular acceleration at `s` of the segment with coefficients `a`.
    #[inline]
    pub(crate) fn acceleration(h: f64, a: &[DVec3; COEFFS], s: f64) -> DVec3 {
        let (phi, d, dd) = chart_derivatives(a, s);
        let (d, dd) = (d / h, dd / (h * h));
        right_jacobian(phi) * dd + acceleration_nonlinear_term(phi, d)
    }

    /// The quadrature residuals of one segment, `√(w h) α(s_q)`, into `out` (3 per point).
    pub(crate) fn segment_residuals(&self, segment: usize, x: &[f64], out: &mut [f64]) {
        let h = self.h[segment];
        let a = self.coefficients(segment, x);
        for (q, &(s, w)) in self.nodes.iter().enumerate() {
            let acc = Self::acceleration(h, &a, s) * (w * h).sqrt();
            out[3 * q..3 * q + 3].copy_from_slice(&acc.to_array());
        }
    }

    /// The discretized objective `E_d(x) = Σ_segments Σ_q w_q h |α(s_q)|²`.
    pub(crate) fn energy(&self, x: &[f64]) -> f64 {
        let stride = self.stride();
        let mut res = [0.0; 3 * QUADRATURE_POINTS];
        (0..self.segments())
            .map(|i| {
                self.segment_residuals(i, &x[i * stride..], &mut res);
                res.iter().map(|v| v * v).sum::<f64>()
            })
            .sum()
    }
}

/// `φ(s)`, `dφ/ds`, `d²φ/ds²` by Horner's rule.
#[inline]
pub(crate) fn chart_derivatives(a: &[DVec3; COEFFS], s: f64) -> (DVec3, DVec3, DVec3) {
    let mut p = a[COEFFS - 1];
    let mut d = DVec3::ZERO;
    let mut dd = DVec3::ZERO;
    for k in (0..COEFFS - 1).rev() {
        dd = dd * s + d * 2.0;
        d = d * s + p;
        p = p * s + a[k];
    }
    (p, d, dd)
}
