//! Mass properties of solids: volume, centre of mass and principal moments of inertia of the
//! analytic shapes (sphere, box, cylinder, cone, torus, in the renderer's object axes) and of
//! closed triangle meshes by their volume integrals, then the principal axes by a symmetric 3x3
//! eigen-decomposition (cyclic Jacobi).
//!
//! All moments are about the centre of mass, for a uniform density. A body's state
//! ([`super::rigid`]) lives in its principal frame at its centre of mass; where that frame is not
//! the object's (the cone's centre of mass is at `height / 4`; a mesh's is wherever it is), the
//! caller places the object by `world_from_object = world_from_body · body_from_object`, with
//! `body_from_object` the inverse of ([`MassProperties::centre_of_mass`],
//! [`MassProperties::axes`]).
//!
//! The mesh integrals are Eberly's "Polyhedral Mass Properties (Revisited)" (Geometric Tools,
//! 2002), the divergence-theorem reduction of Mirtich, "Fast and Accurate Computation of
//! Polyhedral Mass Properties" (J. Graphics Tools 1(2), 1996) to sums over triangles; the
//! eigen-decomposition is Jacobi's method as in Golub & Van Loan, "Matrix Computations", §8.5.

use std::collections::HashMap;

use glam::{DMat3, DQuat, DVec3};
use thiserror::Error;

use crate::interp::rotation::quat_from_mat;

/// Why mass properties could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InertiaError {
    /// A size (radius, half extent, height) that is not a positive finite number.
    #[error("{what} must be positive and finite, got {value}")]
    NonPositiveSize { what: &'static str, value: f64 },
    /// A mass (or density) that is not a positive finite number.
    #[error("the mass must be positive and finite, got {0}")]
    NonPositiveMass(f64),
    /// A torus whose tube radius exceeds its major radius (a self-intersecting spindle torus).
    #[error("the torus' minor radius {minor} exceeds its major radius {major}")]
    SpindleTorus { major: f64, minor: f64 },
    /// A triangle refers to a vertex that does not exist, or a vertex is not finite.
    #[error("triangle {triangle} is invalid (an index out of range or a non-finite vertex)")]
    BadTriangle { triangle: usize },
    /// The mesh is not closed: a directed edge is not matched by its reverse.
    #[error(
        "the mesh is not closed and consistently oriented: edge {from} -> {to} appears {forward} times, its reverse {backward} times"
    )]
    OpenMesh {
        from: u32,
        to: u32,
        forward: i32,
        backward: i32,
    },
    /// The mesh encloses no volume (flat, empty or degenerate).
    #[error("the mesh encloses no volume (volume {volume:e})")]
    DegenerateMesh { volume: f64 },
}

/// The mass properties of a uniform solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// kg.
    pub mass: f64,
    /// m³.
    pub volume: f64,
    /// The centre of mass in object space, m.
    pub centre_of_mass: DVec3,
    /// The principal moments of inertia about the centre of mass, kg m², about the axes of
    /// [`Self::axes`] in order.
    pub principal: DVec3,
    /// `object_from_principal`: its columns are the principal axes in object space (a proper
    /// rotation). The identity for the analytic shapes.
    pub axes: DQuat,
}

/// The analytic solids, in the renderer's object axes (the cylinder, cone and torus around +Y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// Centred at the origin.
    Sphere { radius: f64 },
    /// Centred at the origin, axis aligned.
    Box { half_extents: DVec3 },
    /// Centred at the origin, from `y = -half_height` to `y = half_height`.
    Cylinder { radius: f64, half_height: f64 },
    /// Base disc at `y = 0`, apex at `y = height`; its centre of mass is at `y = height / 4`.
    Cone { radius: f64, height: f64 },
    /// In the xz-plane around the y axis, centred at the origin; `minor <= major`.
    Torus { major: f64, minor: f64 },
}

fn positive(what: &'static str, value: f64) -> Result<f64, InertiaError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(InertiaError::NonPositiveSize { what, value })
    }
}

fn check_mass(mass: f64) -> Result<f64, InertiaError> {
    if mass > 0.0 && mass.is_finite() {
        Ok(mass)
    } else {
        Err(InertiaError::NonPositiveMass(mass))
    }
}

impl Solid {
    fn validate(&self) -> Result<(), InertiaError> {
        match *self {
            Solid::Sphere { radius } => positive("the sphere's radius", radius).map(|_| ()),
            Solid::Box { half_extents: h } => {
                positive("the box's half extent x", h.x)?;
                positive("the box's half extent y", h.y)?;
                positive("the box's half extent z", h.z).map(|_| ())
            }
            Solid::Cylinder {
                radius,
                half_height,
            } => {
                positive("the cylinder's radius", radius)?;
                positive("the cylinder's half height", half_height).map(|_| ())
            }
            Solid::Cone { radius, height } => {
                positive("the cone's radius", radius)?;
                positive("the cone's height", height).map(|_| ())
            }
            Solid::Torus { major, minor } => {
                positive("the torus' major radius", major)?;
                positive("the torus' minor radius", minor)?;
                if minor > major {
                    return Err(InertiaError::SpindleTorus { major, minor });
                }
                Ok(())
            }
        }
    }

    /// The volume, m³.
    pub fn volume(&self) -> Result<f64, InertiaError> {
        use std::f64::consts::PI;
        self.validate()?;
        Ok(match *self {
            Solid::Sphere { radius: r } => 4.0 / 3.0 * PI * r * r * r,
            Solid::Box { half_extents: h } => 8.0 * h.x * h.y * h.z,
            Solid::Cylinder {
                radius: r,
                half_height: hh,
            } => PI * r * r * 2.0 * hh,
            Solid::Cone {
                radius: r,
                height: h,
            } => PI * r * r * h / 3.0,
            Solid::Torus { major, minor } => 2.0 * PI * PI * major * minor * minor,
        })
    }

    /// The centre of mass in object space (the origin, except the cone's `(0, height/4, 0)`).
    pub fn centre_of_mass(&self) -> DVec3 {
        match *self {
            Solid::Cone { height, .. } => DVec3::new(0.0, height / 4.0, 0.0),
            _ => DVec3::ZERO,
        }
    }

    /// The principal moments of inertia about the centre of mass, along object x, y, z, for
    /// `mass` kg (standard tables, e.g. Goldstein, "Classical Mechanics"; the cone's about its
    /// centre of mass by the parallel-axis theorem: `3/20 m r² + 3/80 m h²`; the torus
    /// `m (R² + ¾ a²)` about its axis and `m (½ R² + ⅝ a²)` across it).
    pub fn principal_moments(&self, mass: f64) -> Result<DVec3, InertiaError> {
        self.validate()?;
        let m = check_mass(mass)?;
        Ok(match *self {
            Solid::Sphere { radius: r } => DVec3::splat(0.4 * m * r * r),
            Solid::Box { half_extents: h } => {
                let (x2, y2, z2) = (h.x * h.x, h.y * h.y, h.z * h.z);
                DVec3::new(y2 + z2, x2 + z2, x2 + y2) * (m / 3.0)
            }
            Solid::Cylinder {
                radius: r,
                half_height: hh,
            } => {
                let across = m * (3.0 * r * r + 4.0 * hh * hh) / 12.0;
                DVec3::new(across, 0.5 * m * r * r, across)
            }
            Solid::Cone {
                radius: r,
                height: h,
            } => {
                let across = m * (3.0 / 20.0 * r * r + 3.0 / 80.0 * h * h);
                DVec3::new(across, 0.3 * m * r * r, across)
            }
            Solid::Torus { major, minor } => {
                let (r2, a2) = (major * major, minor * minor);
                let across = m * (0.5 * r2 + 0.625 * a2);
                DVec3::new(across, m * (r2 + 0.75 * a2), across)
            }
        })
    }

    /// Every mass property for `mass` kg (principal axes: the object axes).
    pub fn properties(&self, mass: f64) -> Result<MassProperties, InertiaError> {
        Ok(MassProperties {
            mass,
            volume: self.volume()?,
            centre_of_mass: self.centre_of_mass(),
            principal: self.principal_moments(mass)?,
            axes: DQuat::IDENTITY,
        })
    }
}

/// Checks a triangle list: indices in range, finite vertices, every directed edge matched by
/// its reverse as often (closed and consistently oriented).
fn check_closed(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Result<(), InertiaError> {
    let mut edges: HashMap<(u32, u32), i32> = HashMap::with_capacity(triangles.len() * 3);
    for (k, t) in triangles.iter().enumerate() {
        if t.iter()
            .any(|&i| vertices.get(i as usize).is_none_or(|v| !v.is_finite()))
        {
            return Err(InertiaError::BadTriangle { triangle: k });
        }
        for e in 0..3 {
            *edges.entry((t[e], t[(e + 1) % 3])).or_insert(0) += 1;
        }
    }
    let mut keys: Vec<_> = edges.keys().copied().collect();
    keys.sort_unstable();
    for (a, b) in keys {
        let forward = edges[&(a, b)];
        let backward = edges.get(&(b, a)).copied().unwrap_or(0);
        if forward != backward {
            return Err(InertiaError::OpenMesh {
                from: a,
                to: b,
                forward,
                backward,
            });
        }
    }
    Ok(())
}

/// Eberly's per-coordinate subexpressions of the triangle integrals.
fn subexpressions(w0: f64, w1: f64, w2: f64) -> (f64, f64, f64, f64, f64, f64) {
    let temp0 = w0 + w1;
    let f1 = temp0 + w2;
    let temp1 = w0 * w0;
    let temp2 = temp1 + w1 * temp0;
    let f2 = temp2 + w2 * f1;
    let f3 = w0 * temp1 + w1 * temp2 + w2 * f2;
    let g0 = f2 + w0 * (f1 + w0);
    let g1 = f2 + w1 * (f1 + w1);
    let g2 = f2 + w2 * (f1 + w2);
    (f1, f2, f3, g0, g1, g2)
}

/// The enclosed volume of a closed, consistently oriented triangle mesh (m³; always positive: an
/// inside-out mesh is taken as its outward twin).
pub fn mesh_volume(vertices: &[DVec3], triangles: &[[u32; 3]]) -> Result<f64, InertiaError> {
    Ok(mesh_integrals(vertices, triangles)?.0)
}

/// Volume, centre of mass and inertia tensor (about the centre of mass, unit density).
fn mesh_integrals(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
) -> Result<(f64, DVec3, DMat3), InertiaError> {
    check_closed(vertices, triangles)?;
    // Integrate about a point near the mesh (the mean vertex) for accuracy far from the origin.
    let origin = if vertices.is_empty() {
        DVec3::ZERO
    } else {
        vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64
    };
    let mut s = [0.0f64; 10];
    for t in triangles {
        let p0 = vertices[t[0] as usize] - origin;
        let p1 = vertices[t[1] as usize] - origin;
        let p2 = vertices[t[2] as usize] - origin;
        let d = (p1 - p0).cross(p2 - p0);
        let (f1x, f2x, f3x, g0x, g1x, g2x) = subexpressions(p0.x, p1.x, p2.x);
        let (_, f2y, f3y, g0y, g1y, g2y) = subexpressions(p0.y, p1.y, p2.y);
        let (_, f2z, f3z, g0z, g1z, g2z) = subexpressions(p0.z, p1.z, p2.z);
        s[0] += d.x * f1x;
        s[1] += d.x * f2x;
        s[2] += d.y * f2y;
        s[3] += d.z * f2z;
        s[4] += d.x * f3x;
        s[5] += d.y * f3y;
        s[6] += d.z * f3z;
        s[7] += d.x * (p0.y * g0x + p1.y * g1x + p2.y * g2x);
        s[8] += d.y * (p0.z * g0y + p1.z * g1y + p2.z * g2y);
        s[9] += d.z * (p0.x * g0z + p1.x * g1z + p2.x * g2z);
    }
    const MULT: [f64; 10] = [
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 24.0,
        1.0 / 24.0,
        1.0 / 60.0,
        1.0 / 60.0,
        1.0 / 60.0,
        1.0 / 120.0,
        1.0 / 120.0,
        1.0 / 120.0,
    ];
    for k in 0..10 {
        s[k] *= MULT[k];
    }
    // An inside-out mesh gives every integral with the opposite sign.
    if s[0] < 0.0 {
        s.iter_mut().for_each(|v| *v = -*v);
    }
    let volume = s[0];
    let extent = vertices
        .iter()
        .fold(0.0f64, |m, v| m.max((*v - origin).abs().max_element()));
    if !(volume > 1e-12 * (2.0 * extent).powi(3)) || !volume.is_finite() {
        return Err(InertiaError::DegenerateMesh { volume });
    }
    let c = DVec3::new(s[1], s[2], s[3]) / volume;
    let ixx = s[5] + s[6] - volume * (c.y * c.y + c.z * c.z);
    let iyy = s[4] + s[6] - volume * (c.z * c.z + c.x * c.x);
    let izz = s[4] + s[5] - volume * (c.x * c.x + c.y * c.y);
    let ixy = -(s[7] - volume * c.x * c.y);
    let iyz = -(s[8] - volume * c.y * c.z);
    let ixz = -(s[9] - volume * c.z * c.x);
    let tensor = DMat3::from_cols(
        DVec3::new(ixx, ixy, ixz),
        DVec3::new(ixy, iyy, iyz),
        DVec3::new(ixz, iyz, izz),
    );
    Ok((volume, c + origin, tensor))
}

/// The mass properties of a closed triangle mesh (object-space vertices, counter-clockwise
/// triangles seen from outside; an inside-out mesh is accepted) of uniform density and total
/// `mass` kg. Errors: [`InertiaError::BadTriangle`], [`InertiaError::OpenMesh`],
/// [`InertiaError::DegenerateMesh`], [`InertiaError::NonPositiveMass`].
pub fn mesh_properties(
    vertices: &[DVec3],
    triangles: &[[u32; 3]],
    mass: f64,
) -> Result<MassProperties, InertiaError> {
    let m = check_mass(mass)?;
    let (volume, centre_of_mass, tensor) = mesh_integrals(vertices, triangles)?;
    let (moments, axes) = symmetric_eigen(&(tensor * (m / volume)));
    Ok(MassProperties {
        mass: m,
        volume,
        centre_of_mass,
        principal: moments,
        axes: quat_from_mat(&axes).normalize(),
    })
}

/// The eigen-decomposition `A = V diag(λ) Vᵀ` of a symmetric 3x3 matrix by cyclic Jacobi
/// rotations (Golub & Van Loan §8.5), to rounding: returns `λ` and `V` (columns: unit
/// eigenvectors, a proper rotation, det = +1). The eigenvalues are not sorted: a matrix that is
/// already diagonal keeps its axes.
pub fn symmetric_eigen(a: &DMat3) -> (DVec3, DMat3) {
    let mut m = a.to_cols_array_2d(); // m[col][row]; symmetric, so m[i][j] = A_ij
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]; // v[col][row]
    for _sweep in 0..50 {
        let off = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
        let diag = m[0][0].powi(2) + m[1][1].powi(2) + m[2][2].powi(2);
        if off <= 1e-36 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q] == 0.0 {
                continue;
            }
            // The rotation that zeroes m[p][q] (Golub & Van Loan, Algorithm 8.5.1).
            let tau = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (mkp, mkq) = (m[k][p], m[k][q]);
                m[k][p] = c * mkp - s * mkq;
                m[k][q] = s * mkp + c * mkq;
            }
            for k in 0..3 {
                let (mpk, mqk) = (m[p][k], m[q][k]);
                m[p][k] = c * mpk - s * mqk;
                m[q][k] = s * mpk + c * mqk;
            }
            for k in 0..3 {
                let (vkp, vkq) = (v[p][k], v[q][k]);
                v[p][k] = c * vkp - s * vkq;
                v[q][k] = s * vkp + c * vkq;
            }
        }
    }
    let mut vecs = DMat3::from_cols_array_2d(&v);
    if vecs.determinant() < 0.0 {
        vecs.z_axis = -vecs.z_axis;
    }
    (DVec3::new(m[0][0], m[1][1], m[2][2]), vecs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box as 12 outward triangles.
    pub(crate) fn box_mesh(h: DVec3, offset: DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        for i in 0..8 {
            let s = |b: usize| if i & (1 << b) != 0 { 1.0 } else { -1.0 };
            v.push(DVec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z) + offset);
        }
        // Faces as quads (counter-clockwise from outside), split in two.
        let quads = [
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
        ];
        let mut t = Vec::new();
        for q in quads {
            t.push([q[0], q[1], q[2]]);
            t.push([q[0], q[2], q[3]]);
        }
        (v, t)
    }

    #[test]
    fn analytic_shapes() {
        let m = 2.0;
        let s = Solid::Sphere { radius: 0.5 };
        assert_eq!(s.principal_moments(m).unwrap(), DVec3::splat(0.2));
        let b = Solid::Box {
            half_extents: DVec3::new(1.0, 2.0, 3.0),
        };
        // (2b)² + (2c)² over 12 times m: x: (16 + 36)/12 · 2.
        let i = b.principal_moments(m).unwrap();
        assert!((i - DVec3::new(52.0, 40.0, 20.0) / 6.0).abs().max_element() < 1e-14);
        assert_eq!(b.volume().unwrap(), 48.0);
        let c = Solid::Cylinder {
            radius: 1.0,
            half_height: 1.5,
        };
        let i = c.principal_moments(m).unwrap();
        assert!(
            (i - DVec3::new(2.0 * (3.0 + 9.0) / 12.0, 1.0, 2.0))
                .abs()
                .max_element()
                < 1e-14
        );
        let k = Solid::Cone {
            radius: 1.0,
            height: 4.0,
        };
        assert_eq!(k.centre_of_mass(), DVec3::new(0.0, 1.0, 0.0));
        let i = k.principal_moments(m).unwrap();
        let across = 2.0 * (0.15 + 3.0 / 80.0 * 16.0);
        assert!((i - DVec3::new(across, 0.6, across)).abs().max_element() < 1e-14);
        let t = Solid::Torus {
            major: 2.0,
            minor: 0.5,
        };
        let i = t.principal_moments(m).unwrap();
        assert!((i.y - 2.0 * (4.0 + 0.1875)).abs() < 1e-14);
        assert!((t.volume().unwrap() - 2.0 * std::f64::consts::PI.powi(2) * 0.5).abs() < 1e-13);
    }

    #[test]
    fn bad_sizes_and_masses() {
        assert!(matches!(
            Solid::Sphere { radius: -1.0 }.volume(),
            Err(InertiaError::NonPositiveSize { .. })
        ));
        assert!(matches!(
            Solid::Sphere { radius: 1.0 }.principal_moments(0.0),
            Err(InertiaError::NonPositiveMass(_))
        ));
        assert!(matches!(
            Solid::Box {
                half_extents: DVec3::new(1.0, f64::NAN, 1.0)
            }
            .volume(),
            Err(InertiaError::NonPositiveSize { .. })
        ));
        assert!(matches!(
            Solid::Torus {
                major: 1.0,
                minor: 2.0
            }
            .volume(),
            Err(InertiaError::SpindleTorus { .. })
        ));
    }

    #[test]
    fn box_mesh_matches_the_analytic_box_anywhere() {
        let h = DVec3::new(0.5, 1.0, 1.5);
        let offset = DVec3::new(10.0, -3.0, 7.0);
        let (v, t) = box_mesh(h, offset);
        let p = mesh_properties(&v, &t, 3.0).unwrap();
        let exact = Solid::Box { half_extents: h }
            .principal_moments(3.0)
            .unwrap();
        assert!((p.volume - 6.0).abs() < 1e-12);
        assert!((p.centre_of_mass - offset).length() < 1e-12);
        // Axis aligned: the axes stay the object's and the moments are in x, y, z order.
        assert!((p.principal - exact).abs().max_element() < 1e-12 * exact.max_element());
        assert!(crate::interp::rotation::angle_between(p.axes, DQuat::IDENTITY) < 1e-12);
    }

    #[test]
    fn rotated_box_mesh_finds_its_principal_axes() {
        let h = DVec3::new(0.5, 1.0, 1.5);
        let (v, t) = box_mesh(h, DVec3::ZERO);
        let r = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let v: Vec<DVec3> = v.iter().map(|p| r * *p + DVec3::X).collect();
        let p = mesh_properties(&v, &t, 1.0).unwrap();
        let exact = Solid::Box { half_extents: h }
            .principal_moments(1.0)
            .unwrap();
        let mut got = p.principal.to_array();
        got.sort_by(f64::total_cmp);
        let mut want = exact.to_array();
        want.sort_by(f64::total_cmp);
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-12, "{got:?} {want:?}");
        }
        // The tensor rebuilt from the decomposition is the rotated box's.
        let axes = DMat3::from_quat(p.axes);
        let rebuilt = axes * DMat3::from_diagonal(p.principal) * axes.transpose();
        let rm = DMat3::from_quat(r);
        let want = rm * DMat3::from_diagonal(exact) * rm.transpose();
        for c in 0..3 {
            assert!((rebuilt.col(c) - want.col(c)).abs().max_element() < 1e-12);
        }
        assert!((p.centre_of_mass - DVec3::X).length() < 1e-12);
    }

    #[test]
    fn open_inside_out_and_flat_meshes() {
        let (v, mut t) = box_mesh(DVec3::ONE, DVec3::ZERO);
        let inside_out: Vec<[u32; 3]> = t.iter().map(|f| [f[0], f[2], f[1]]).collect();
        let p = mesh_properties(&v, &inside_out, 1.0).unwrap();
        assert!((p.volume - 8.0).abs() < 1e-12);
        t.pop();
        assert!(matches!(
            mesh_properties(&v, &t, 1.0),
            Err(InertiaError::OpenMesh { .. })
        ));
        assert!(matches!(
            mesh_properties(&v, &[[0, 1, 9]], 1.0),
            Err(InertiaError::BadTriangle { triangle: 0 })
        ));
        // Two triangles back to back: closed, no volume.
        let flat = [[0, 1, 2], [0, 2, 1]];
        assert!(matches!(
            mesh_properties(&v, &flat, 1.0),
            Err(InertiaError::DegenerateMesh { .. })
        ));
    }

    #[test]
    fn fine_sphere_mesh_approaches_the_sphere() {
        // A UV sphere of radius 1 with 256 x 128 quads: the inscribed polyhedron's volume and
        // moments differ from the sphere's by O(1/n²); with n = 128 about 4e-4 relative.
        let (nu, nv) = (256u32, 128u32);
        let mut v = vec![DVec3::Y, -DVec3::Y];
        for j in 1..nv {
            let th = std::f64::consts::PI * j as f64 / nv as f64;
            for i in 0..nu {
                let ph = 2.0 * std::f64::consts::PI * i as f64 / nu as f64;
                v.push(DVec3::new(
                    th.sin() * ph.cos(),
                    th.cos(),
                    -th.sin() * ph.sin(),
                ));
            }
        }
        let ring = |j: u32, i: u32| 2 + (j - 1) * nu + (i % nu);
        let mut t = Vec::new();
        for i in 0..nu {
            t.push([0, ring(1, i), ring(1, i + 1)]);
            t.push([1, ring(nv - 1, i + 1), ring(nv - 1, i)]);
        }
        for j in 1..nv - 1 {
            for i in 0..nu {
                t.push([ring(j, i), ring(j + 1, i), ring(j + 1, i + 1)]);
                t.push([ring(j, i), ring(j + 1, i + 1), ring(j, i + 1)]);
            }
        }
        let p = mesh_properties(&v, &t, 1.0).unwrap();
        let vol = Solid::Sphere { radius: 1.0 }.volume().unwrap();
        assert!((p.volume - vol).abs() / vol < 1e-3, "{}", p.volume);
        for k in 0..3 {
            assert!(
                (p.principal[k] - 0.4).abs() / 0.4 < 1e-3,
                "{:?}",
                p.principal
            );
        }
        assert!(p.centre_of_mass.length() < 1e-12);
    }
}
