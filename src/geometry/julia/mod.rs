//! The quaternion Julia set as a shape: a 3D slice of the set of quaternions whose orbit under
//! `z ← z² + c` stays bounded, found by sphere tracing (Hart 1996) on the distance estimate of
//! Hart, Sandin & Kauffman 1989.
//!
//! References:
//! - J. C. Hart, D. J. Sandin, L. H. Kauffman, "Ray tracing deterministic 3-D fractals",
//!   SIGGRAPH '89, Computer Graphics 23(3), 289–296, 1989: the distance estimate
//!   `|z| ln|z| / (2 |z'|)`, `z' ← 2 z z'`, and the unbounding-sphere ray marcher.
//! - J. C. Hart, "Sphere tracing: a geometric method for the antialiased ray tracing of implicit
//!   surfaces", The Visual Computer 12(10), 527–545, 1996: sphere tracing, and the epsilon that
//!   grows with distance to a fraction of the pixel footprint.
//! - K. Crane, "Ray tracing quaternion Julia sets on the GPU", 2005: the (x real, y i, z j,
//!   w0 k) slice convention, shared with POV-Ray's `julia_fractal`.
//! - I. Quilez, distance-estimated ambient occlusion (probes along the normal).
//!
//! # The surface
//!
//! An object point `p = (x, y, z)` is the quaternion `q = left · (x + y i + z j + w0 k) · right`
//! ([`JuliaSlice`]); `left` and `right` are unit, so the map is an isometry of R⁴ onto a 3-plane
//! at distance `|w0|` from the origin (distances measured in R⁴ are object-space distances).
//!
//! The orbit `z₀ = q`, `z ← z² + c` is followed until `|z|` exceeds the escape radius `E` or for
//! `iterations = N` steps. The points that never pass `E` within `N` steps are the set as
//! rendered (for `N → ∞` the filled Julia set). The estimate, with `n` the step at which the
//! orbit escaped (or `N`) and `|z'|` the running derivative (`z' ← 2 z z'`, `z'₀ = 1`):
//!
//! ```text
//! d(p) = |z_n| (ln|z_n| − 2^(n−N) ln E) / (2 |z'_n|)
//! ```
//!
//! The first term is Hart, Sandin & Kauffman's `|z| ln|z| / (2 |z'|)`: the potential
//! `G ≈ 2⁻ⁿ ln|z_n|` over twice its gradient `|∇G| ≈ 2⁻ⁿ |z'_n| / |z_n|`, a lower bound of the
//! distance to the set near complex Julia sets (by Koebe's 1/4 theorem) and a good estimate for
//! quaternions. The second term, `2^(n−N)` times smaller than the first for orbits
//! that escape early, turns it into the estimate `(G − G_N) / (2 |∇G|)` of the distance to the
//! level set `G_N = 2⁻ᴺ ln E` of the potential, which is where the iteration limit puts the
//! boundary of the set as rendered. Without it, at low iteration counts (`N` ≲ 10, Crane's usual
//! range) the estimate would count the distance to the true set, far inside the blob that `N`
//! iterations actually draw, and the marcher would step deep into the blob and stop at ragged
//! depths. With it the estimate is continuous across that boundary, zero on it and negative
//! inside. (`|z'|` is tracked as `|z'|² ← 4 |z|² |z'|²`: quaternion norms are multiplicative, so
//! this is exactly the norm of `2 z z'`, without a product or a square root per step. It is also
//! an upper bound of the norm of the true Jacobian `δ ↦ z δ + δ z`, whose norm is at most
//! `2 |z|`, so the estimate errs small.)
//!
//! The surface is where the estimate falls below `ε = max(threshold, pixel_angle · d / 2)`, `d`
//! the object-space distance from the ray's origin: half a pixel's footprint (Hart 1996).
//!
//! # Tracing
//!
//! 1. The ray's chord of the bounding sphere ([`Julia::radius`]); a ray that misses it costs that
//!    test only (`cost.steps` stays 0).
//! 2. From the entry point (or from `t_min` when that is inside), sphere tracing on the safe
//!    radius `r = d − ` [`SHELL_FRACTION`] `· ε`, until the estimate is below ε (a hit) or the ray
//!    leaves the sphere or `t_max`, for at most [`MAX_STEPS`] evaluations (a ray that enters the
//!    sphere where the estimate is already below ε hits there: the ε-shell of a set that reaches
//!    its bound, the unit ball of `c = 0`, is cut by the sphere). Plain sphere tracing (steps of
//!    the estimate, or of a fixed fraction of it, POV-Ray's way) stops where the estimate is
//!    below ε but can step clean over a place where it only dips below ε, a thin sheet or a
//!    grazing silhouette: from an estimate `d` a step of `k d` only guarantees, were the estimate
//!    1-Lipschitz, that it stays above `(1 − k) d`. Stepping within `d − 0.95 ε` instead
//!    guarantees it stays above `0.95 ε` (Lipschitz 1; Hart's estimate near the set changes at
//!    about half that rate, being about half the distance), so only dips of less than 5 % of ε
//!    can be missed, and the steps never shrink below `0.05 ε` (no Zeno crawl onto the shell).
//!    The steps are over-relaxed (Keinert et al. 2014; `march.rs`): `ω r` with `ω` from the
//!    estimate's slope along the ray, kept only where the safe spheres of the two ends overlap,
//!    so every point passed over is covered by a safe sphere as in the plain march; where they
//!    do not, the march goes back and steps `r`. The hit is the first crossing of `d = ε` between
//!    the last covered point and the first point in the shell, refined by Illinois regula falsi
//!    to within [`REFINE_TOLERANCE`] `· ε`. Measured in the tests: on 2 × 2000 random rays the
//!    tracer never passes the first crossing found by marching in steps of 1e-4 by more than
//!    4.6e-4 (ε = 1e-3; 9e-5 with plain steps, which land in more of the dips by chance); 160×120
//!    silhouettes agree with the dense march on every pixel. On the benchmark frame
//!    (`benches/scenes/julia_benchmark.toml`) it takes 28.8 estimates a pixel where plain steps
//!    took 45.4, and plain steps about 30 % fewer than steps of `d / 2`.
//! 3. A ray that starts inside the sphere with the estimate already below ε starts on (or in) the
//!    surface: secondary rays leave a hit point by much less than ε. It walks in steps of ε until
//!    the estimate rises above ε. If the walk met negative estimates (the origin was inside the
//!    set, as a refracted ray is), the point where it left is the hit: a ray from inside a solid
//!    gets the far surface. Otherwise (a shadow ray leaving its own surface) the walk is not a hit
//!    and tracing goes on from there.
//!
//! The normal is the gradient of the potential, `∇ ln|z_n|`, from the Jacobian of the iteration
//! applied to the slice's three object axes (three tangent vectors pushed through `δ ← z δ + δ z`
//! alongside the orbit). [`central_difference_normal`] (six estimates) is kept for the tests and
//! the benchmark; the analytic one is faster (`benches/julia.rs`). uv are the spherical angles of
//! the normal: `u = φ / 2π` about +y (as the other shapes), `v = θ / π` from +y.
//!
//! Nothing here allocates, locks or dispatches dynamically.

use glam::{Quat, Vec2, Vec3A};

use super::intersect::{Aabb, Cost, Intersect, SurfaceHit};

use super::ray::Ray;
use super::shapes::{BOUNDS_PAD, ShapeError, atan2_turns, turn_about_y};

mod ln;
mod march;
mod packet;
mod quat;

pub use march::{MAX_OMEGA, REFINE_TOLERANCE, RELAX};
pub use packet::{LANES, Query};
use quat::{Q4, SliceMap};

/// The largest iteration limit.
pub const MAX_JULIA_ITERATIONS: u32 = 1000;
/// The smallest and largest `threshold`: below 1e-5 the steps near the surface approach the f32
/// resolution of points a few units from the origin.
pub const MIN_JULIA_THRESHOLD: f32 = 1e-5;
pub const MAX_JULIA_THRESHOLD: f32 = 1.0;
/// The largest `|c|` and `|w0|`.
pub const MAX_JULIA_C: f32 = 1e3;
/// The largest `pixel_angle` (radians).
pub const MAX_JULIA_PIXEL_ANGLE: f32 = 1.0;
/// How far from unit length `left` and `right` may be (they are then normalized).
pub const JULIA_UNIT_TOLERANCE: f32 = 1e-3;

/// The sphere tracer steps by the estimate less this fraction of ε (module docs, "Tracing").
pub const SHELL_FRACTION: f32 = 0.95;
/// The most estimates one ray evaluates.
pub const MAX_STEPS: u32 = 10_000;
/// The escape radius is at least this.
const MIN_ESCAPE: f32 = 4.0;
/// Ambient occlusion: probes along the normal, spaced by this fraction of the set's radius.
const AO_PROBES: u32 = 5;
const AO_SPACING: f32 = 0.025;

/// The slice of R⁴: object (x, y, z) -> left * (x + y i + z j + w0 k) * right.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JuliaSlice {
    pub w0: f32,
    pub left: Quat,
    pub right: Quat,
}

impl Default for JuliaSlice {
    /// The `k = 0` slice: `w0 = 0`, `left = right = 1`.
    fn default() -> Self {
        Self {
            w0: 0.0,
            left: Quat::IDENTITY,
            right: Quat::IDENTITY,
        }
    }
}

/// What defines a [`Julia`] shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JuliaParams {
    /// `c = c[0] + c[1] i + c[2] j + c[3] k` (real part first, as the scene file's `c_wxyz`).
    pub c: [f32; 4],
    /// Iteration limit, 1..=MAX_JULIA_ITERATIONS.
    pub iterations: u32,
    /// The smallest surface distance epsilon, object-space units, > 0 (e.g. 1e-3).
    pub threshold: f32,
    /// `>= 0`: the epsilon also grows with distance along the ray as pixel_angle * d / 2, d the
    /// object-space distance from the ray origin (|t * dir|), so that it is a fixed fraction
    /// (half) of a pixel's footprint; the scene sets it to the camera's angular pixel size, 0
    /// disables.
    pub pixel_angle: f32,
    pub slice: JuliaSlice,
}

/// A quaternion Julia set, sliced to 3D (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Julia {
    params: JuliaParams,
    c: Q4,
    slice: SliceMap,
    /// `E²`, and `ln E²`.
    escape2: f32,
    ln_escape2: f32,
    /// The radius in R⁴ of a ball around the origin that holds the set as rendered.
    radius4: f32,
    /// The object-space bounding sphere's radius (0 when the slice misses the ball).
    radius: f32,
    half_pixel: f32,
}

fn non_finite(param: &'static str, value: f32) -> ShapeError {
    ShapeError::NonFinite {
        shape: "julia",
        param,
        value,
    }
}

fn in_range(param: &'static str, value: f32, min: f32, max: f32) -> Result<f32, ShapeError> {
    if !value.is_finite() {
        Err(non_finite(param, value))
    } else if !(min..=max).contains(&value) {
        Err(ShapeError::NotInRange {
            shape: "julia",
            param,
            value,
            min,
            max,
        })
    } else {
        Ok(value)
    }
}

fn unit(param: &'static str, q: Quat) -> Result<Quat, ShapeError> {
    if !q.is_finite() {
        let bad = q.to_array().into_iter().find(|v| !v.is_finite());
        return Err(non_finite(param, bad.unwrap_or(f32::NAN)));
    }
    let length = q.length();
    if !((length - 1.0).abs() <= JULIA_UNIT_TOLERANCE) {
        return Err(ShapeError::NotUnit {
            shape: "julia",
            param,
            length,
        });
    }
    Ok(q / length)
}

/// `2^e` for an integer `e ≤ 0`, exactly, as 0 below f32's normal range.
#[inline(always)]
fn exp2_neg(e: i32) -> f32 {
    if e < -126 {
        0.0
    } else {
        f32::from_bits(((127 + e) as u32) << 23)
    }
}

/// The radius of a ball that holds every point whose orbit stays within `escape` for
/// `iterations` steps, for `|c| = c_norm` (in f64).
///
/// With `R_c = (1 + sqrt(1 + 4 |c|)) / 2`, the fixed point of `x ↦ x² − |c|`: if `|z| ≥ x ≥ R_c`
/// then `|z² + c| ≥ |z|² − |c| ≥ x² − |c| ≥ x`, so the orbit of any `|q| = ρ ≥ R_c` stays above the
/// non-decreasing sequence `x₀ = ρ`, `x_{k+1} = x_k² − |c|`, which grows without bound when
/// `ρ > R_c`. `R_c` therefore bounds the filled Julia set itself (it is at most `1 + |c|`, and at
/// most 2 for `|c| ≤ 2`, POV-Ray's bounds); for a finite limit the ball is the smallest `ρ ≥ R_c`
/// whose lower sequence passes `escape` within `iterations` steps, found by bisection (the
/// sequence is increasing in `ρ`). That is `escape^(2⁻ᴺ)` for `c = 0`, exactly the rendered ball.
fn set_radius(c_norm: f64, escape: f64, iterations: u32) -> f64 {
    let r_c = 0.5 * (1.0 + (1.0 + 4.0 * c_norm).sqrt());
    let escapes = |rho: f64| {
        let mut x = rho;
        for _ in 0..iterations {
            if x > escape {
                return true;
            }
            x = x * x - c_norm;
        }
        x > escape
    };
    let (mut lo, mut hi) = (r_c, escape.max(r_c) * (1.0 + 1e-9));
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if escapes(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

impl Julia {
    pub fn new(params: JuliaParams) -> Result<Julia, ShapeError> {
        for v in params.c {
            if !v.is_finite() {
                return Err(non_finite("c", v));
            }
        }
        let c = Q4::from_wxyz(params.c);
        let c_norm = c.norm2().sqrt();
        in_range("|c|", c_norm, 0.0, MAX_JULIA_C)?;
        let iterations = params.iterations;
        if !(1..=MAX_JULIA_ITERATIONS).contains(&iterations) {
            return Err(ShapeError::NotInRange {
                shape: "julia",
                param: "iterations",
                value: iterations as f32,
                min: 1.0,
                max: MAX_JULIA_ITERATIONS as f32,
            });
        }
        in_range(
            "threshold",
            params.threshold,
            MIN_JULIA_THRESHOLD,
            MAX_JULIA_THRESHOLD,
        )?;
        in_range(
            "pixel_angle",
            params.pixel_angle,
            0.0,
            MAX_JULIA_PIXEL_ANGLE,
        )?;
        let w0 = in_range("w0", params.slice.w0, -MAX_JULIA_C, MAX_JULIA_C)?;
        let left = unit("left", params.slice.left)?;
        let right = unit("right", params.slice.right)?;

        // The escape radius: past the set's bound R_c (so that escaping means escaping), and at
        // least MIN_ESCAPE, where 2⁻ⁿ ln|z_n| is within a few per cent of the potential for
        // |c| ≲ 1 (the error of the estimate is of order |c| / |z|²).
        let r_c = 0.5 * (1.0 + (1.0 + 4.0 * f64::from(c_norm)).sqrt());
        let escape = (2.0 * r_c).max(f64::from(MIN_ESCAPE));
        let escape2 = (escape * escape) as f32;
        // f32 rounding in the orbit: one part in 10⁴ of margin.
        let radius4 = set_radius(f64::from(c_norm), escape, iterations) * (1.0 + 1e-4);
        let w0_64 = f64::from(w0);
        let radius = (radius4 * radius4 - w0_64 * w0_64).max(0.0).sqrt();
        let params = JuliaParams {
            slice: JuliaSlice { w0, left, right },
            ..params
        };
        Ok(Julia {
            params,
            c,
            slice: SliceMap::new(w0, Q4::from_glam(left), Q4::from_glam(right)),
            escape2,
            ln_escape2: ln::ln(escape2),
            radius4: radius4 as f32,
            radius: radius as f32,
            half_pixel: 0.5 * params.pixel_angle,
        })
    }

    /// The parameters (with `left` and `right` normalized).
    pub fn params(&self) -> &JuliaParams {
        &self.params
    }

    /// The radius of the object-space bounding sphere about the origin, which holds every point
    /// of the set as rendered (0 when the slice misses the set).
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// The distance estimate at an object-space point (Hart, Sandin & Kauffman 1989):
    /// |z| ln|z| / (2 |z'|).
    ///
    /// With the iteration limit's correction (module docs): positive outside the set as
    /// rendered, zero on its boundary, negative inside. Never NaN.
    pub fn distance_estimate(&self, p: Vec3A) -> f32 {
        self.estimate(self.slice.map(p))
    }

    /// The estimate at a quaternion (module docs). Hart, Sandin & Kauffman 1989, §3.
    #[inline(always)]
    fn estimate(&self, q: Q4) -> f32 {
        let n_max = self.params.iterations;
        let c = self.c;
        let mut z = q;
        let mut m2 = z.norm2();
        let mut dz2 = 1.0f32; // |z'|²
        let mut n = 0;
        while n < n_max && m2 <= self.escape2 {
            dz2 *= 4.0 * m2; // |z'| ← |2 z z'| = 2 |z| |z'|
            z = z.square().add(c);
            m2 = z.norm2();
            n += 1;
        }
        self.finish_estimate(m2, (m2 / dz2).sqrt(), n)
    }

    /// The estimate from the orbit's end: `|z_n|²`, `|z_n| / |z'_n|` (as `sqrt(|z_n|² /
    /// |z'_n|²)`) and the step `n` at which it escaped (or the iteration limit). Shared by the
    /// scalar and the packet estimates, so that both take the same logarithm.
    #[inline(always)]
    fn finish_estimate(&self, m2: f32, root: f32, n: u32) -> f32 {
        let n_max = self.params.iterations;
        // Escaped at step n, or not within n_max steps (then m2 ≤ E² and the estimate is ≤ 0).
        let level = exp2_neg(n as i32 - n_max as i32) * self.ln_escape2;
        let de = 0.25 * root * (ln::ln(m2) - level);
        // NaN only from 0 · ∞ (an orbit through 0 or a derivative that overflowed): on the set.
        if de.is_nan() { 0.0 } else { de }
    }

    /// The unit outward normal at an object-space point: the gradient of the potential
    /// `ln|z_n|`, by the Jacobian of the iteration applied to the slice's object axes.
    pub fn normal(&self, p: Vec3A) -> Vec3A {
        let n_max = self.params.iterations;
        let c = self.c;
        let mut z = self.slice.map(p);
        let [mut dx, mut dy, mut dz] = self.slice.axes;
        let mut m2 = z.norm2();
        let mut n = 0;
        while n < n_max && m2 <= self.escape2 {
            dx = z.square_derivative(dx);
            dy = z.square_derivative(dy);
            dz = z.square_derivative(dz);
            // Only the direction matters: keep the tangents within f32's range.
            let big = dx.norm2().max(dy.norm2()).max(dz.norm2());
            if big > 1e30 {
                (dx, dy, dz) = (dx.scale(1e-20), dy.scale(1e-20), dz.scale(1e-20));
            }
            z = z.square().add(c);
            m2 = z.norm2();
            n += 1;
        }
        // ∂(|z|²/2)/∂p_a = z · (J e_a), the same direction as ∇ ln|z|.
        let g = Vec3A::new(z.dot(dx), z.dot(dy), z.dot(dz));
        g.try_normalize()
            .or_else(|| p.try_normalize())
            .unwrap_or(Vec3A::Y)
    }

    /// `ε` at object-space distance `d` from the ray's origin (the march computes it lane-wise,
    /// `march.rs`; the tests' dense march here).
    #[cfg(test)]
    fn epsilon(&self, d: f32) -> f32 {
        self.params.threshold.max(self.half_pixel * d)
    }

    /// The nearest hit as `(t, object point)`, without its normal and uv: what
    /// [`Intersect::occluded`] computes, and [`Intersect::intersect`] before the normal (module
    /// docs, "Tracing"). Public for the benchmark of the two normals.
    pub fn hit_point(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        cost: &mut Cost,
    ) -> Option<(f32, Vec3A)> {
        let [hit] =
            self.hit_points_packet(&[Some((*ray, t_min, t_max))], std::array::from_mut(cost));
        hit
    }

    /// The surface hit at `(t, p)` found by the tracer: the analytic normal (once per hit) and
    /// uv; `None` if they are not finite.
    #[inline]
    pub fn surface_hit(&self, t: f32, p: Vec3A) -> Option<SurfaceHit> {
        let normal = self.normal(p);
        let uv = Self::uv(normal);
        (normal.is_finite() && uv.is_finite()).then_some(SurfaceHit { t, normal, uv })
    }

    /// The spherical angles of a unit normal: `(φ / 2π about +y, θ / π from +y)`.
    #[inline]
    fn uv(n: Vec3A) -> Vec2 {
        let rho = (n.x * n.x + n.z * n.z).sqrt();
        Vec2::new(
            turn_about_y(n.x, n.z),
            (2.0 * atan2_turns(rho, n.y)).clamp(0.0, 1.0),
        )
    }
}

/// The unit normal by central differences of the estimate with step `h` (six estimates); the
/// alternative to [`Julia::normal`], kept for the tests and the benchmark.
pub fn central_difference_normal(julia: &Julia, p: Vec3A, h: f32) -> Vec3A {
    let de = |v: Vec3A| julia.distance_estimate(v);
    let g = Vec3A::new(
        de(p + Vec3A::X * h) - de(p - Vec3A::X * h),
        de(p + Vec3A::Y * h) - de(p - Vec3A::Y * h),
        de(p + Vec3A::Z * h) - de(p - Vec3A::Z * h),
    );
    g.try_normalize()
        .or_else(|| p.try_normalize())
        .unwrap_or(Vec3A::Y)
}

impl Intersect for Julia {
    fn bounds(&self) -> Option<Aabb> {
        let r = self.radius * (1.0 + BOUNDS_PAD) + 1e-6;
        Some(Aabb::new(Vec3A::splat(-r), Vec3A::splat(r)))
    }

    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> Option<SurfaceHit> {
        cost.primitives += 1;
        let (t, p) = self.hit_point(ray, t_min, t_max, cost)?;
        self.surface_hit(t, p)
    }

    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32, cost: &mut Cost) -> bool {
        cost.primitives += 1;
        let [blocked] =
            self.occluded_packet(&[Some((*ray, t_min, t_max))], std::array::from_mut(cost));
        blocked
    }

    /// Distance-estimated ambient occlusion (Hart et al. 1989 used the estimate for shading as
    /// well; the probe sum is Quilez's): `AO_PROBES` (5) points along the normal at `h_i = i δ`,
    /// each comparing twice the estimate (near the set Hart's estimate is about half the
    /// distance) with `h_i`, the distance it would have were the surface a plane; closer probes
    /// weigh more (`2⁻ⁱ`). 1 in the open, falling towards 0 in creases.
    fn ambient_occlusion(&self, point: Vec3A, normal: Vec3A) -> f32 {
        let spacing = AO_SPACING * self.radius4;
        // The probes' estimates in one packet (lane for lane the scalar estimate).
        let mut probes = [packet::IDLE; LANES];
        for (i, q) in (1..=AO_PROBES).zip(&mut probes) {
            *q = self.slice.map(point + normal * (spacing * i as f32));
        }
        let des = self.estimate_packet(&probes, (1 << AO_PROBES) - 1);
        let (mut occlusion, mut total, mut weight) = (0.0f32, 0.0f32, 1.0f32);
        for (i, de) in (1..=AO_PROBES).zip(des) {
            let h = spacing * i as f32;
            occlusion += weight * (1.0 - 2.0 * de / h).clamp(0.0, 1.0);
            total += weight;
            weight *= 0.5;
        }
        let ao = 1.0 - occlusion / total;
        if ao.is_nan() { 1.0 } else { ao.clamp(0.0, 1.0) }
    }
}

#[cfg(test)]
mod tests;
