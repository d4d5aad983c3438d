//! Shapes of the scene file, checked and built once: analytic shapes with positive sizes, meshes
//! (OBJ, STL or PLY by extension) loaded relative to the scene file (each file read once, shared
//! by every object using it; what the mesh loader notes becomes the scene's notes),
//! point clouds (CSV or PLY, relative to the scene file) and the placeholders of particle
//! systems (their spheres come from the bake, per frame).

use super::*;
use crate::geometry::gltf::GltfFile;
use crate::geometry::mesh::{GltfPart, MeshFormat};
use crate::geometry::spheres::SphereSet;

impl Loader<'_> {
    pub(super) fn shape(
        &self,
        s: &ShapeFile,
        p: &FieldPath,
        meshes: &mut BTreeMap<MeshKey, Arc<Mesh>>,
        notes: &mut Vec<String>,
    ) -> Result<Shape> {
        let p = p.key(s.kind());
        let finite = |v: f64, field: &str| -> Result<f32> {
            if v.is_finite() && v.abs() < 1e30 {
                Ok(v as f32)
            } else {
                Err(self.error(
                    &p.key(field),
                    format!("{} {field} must be a finite number, found {v}", s.kind()),
                ))
            }
        };
        let at = |field: &str, e: crate::geometry::shapes::ShapeError| {
            self.error(&p.key(field), e.to_string())
        };
        Ok(match s {
            ShapeFile::Sphere { radius } => {
                Shape::Sphere(Sphere::new(finite(*radius, "radius")?).map_err(|e| at("radius", e))?)
            }
            ShapeFile::Box { half_size } => {
                let h = Vec3::new(
                    finite(half_size[0], "half_size")?,
                    finite(half_size[1], "half_size")?,
                    finite(half_size[2], "half_size")?,
                );
                Shape::Cuboid(Cuboid::new(h).map_err(|e| at("half_size", e))?)
            }
            ShapeFile::Plane { normal, offset } => {
                let n = normal.unwrap_or([0.0, 1.0, 0.0]);
                let n = Vec3::new(
                    finite(n[0], "normal")?,
                    finite(n[1], "normal")?,
                    finite(n[2], "normal")?,
                );
                Shape::Plane(
                    Plane::new(n, finite(offset.unwrap_or(0.0), "offset")?)
                        .map_err(|e| at("normal", e))?,
                )
            }
            ShapeFile::Disk { radius } => {
                Shape::Disk(Disk::new(finite(*radius, "radius")?).map_err(|e| at("radius", e))?)
            }
            ShapeFile::Cylinder {
                radius,
                half_height,
            } => Shape::Cylinder(
                Cylinder::new(
                    finite(*radius, "radius")?,
                    finite(*half_height, "half_height")?,
                )
                .map_err(|e| at("radius", e))?,
            ),
            ShapeFile::Cone { radius, height } => Shape::Cone(
                Cone::new(finite(*radius, "radius")?, finite(*height, "height")?)
                    .map_err(|e| at("radius", e))?,
            ),
            ShapeFile::Torus {
                major_radius,
                minor_radius,
            } => Shape::Torus(
                Torus::new(
                    finite(*major_radius, "major_radius")?,
                    finite(*minor_radius, "minor_radius")?,
                )
                .map_err(|e| at("minor_radius", e))?,
            ),
            ShapeFile::Cloth { .. } | ShapeFile::Rope { .. } => {
                // A placeholder: the bake's meshes replace it per frame.
                Shape::Sphere(Sphere::new(1.0).map_err(|e| at("size", e))?)
            }
            ShapeFile::Particles { radius, .. } => {
                // A placeholder of the right size: the bake's spheres replace it per frame.
                Shape::Sphere(Sphere::new(finite(*radius, "radius")?).map_err(|e| at("radius", e))?)
            }
            ShapeFile::Spheres { path, radius } => {
                let radius = match radius {
                    Some(r) => Some(
                        Sphere::new(finite(*r, "radius")?)
                            .map_err(|e| at("radius", e))?
                            .radius,
                    ),
                    None => None,
                };
                let folder = self.file.parent().unwrap_or(Path::new(""));
                let full = folder.join(path);
                if !full.is_file() {
                    return Err(self.error(
                        &p.key("path"),
                        format!(
                            "sphere file {} not found (paths are relative to the scene file's folder)",
                            full.display()
                        ),
                    ));
                }
                let set = SphereSet::from_file(&full, radius)
                    .map_err(|e| self.error(&p.key("path"), e.to_string()))?;
                Shape::Spheres(Arc::new(set))
            }
            ShapeFile::Julia(_) => {
                // Its parameters move: `Loader::julia` builds it with them.
                return Err(self.error(
                    &p,
                    "a Julia set's shape is built with its animated parameters",
                ));
            }
            ShapeFile::Mesh {
                path,
                smooth,
                gltf_mesh,
                gltf_primitive,
            } => {
                let folder = self.file.parent().unwrap_or(Path::new(""));
                let full = folder.join(path);
                let smooth = smooth.unwrap_or(false);
                let is_gltf = MeshFormat::of_path(&full) == Some(MeshFormat::Gltf);
                let part = match (gltf_mesh, gltf_primitive) {
                    (None, Some(_)) => {
                        return Err(self.error(
                            &p.key("gltf_primitive"),
                            "`gltf_primitive` needs `gltf_mesh`",
                        ));
                    }
                    (Some(_), _) if !is_gltf => {
                        return Err(self.error(
                            &p.key("gltf_mesh"),
                            "`gltf_mesh` applies to glTF files (.gltf, .glb) only",
                        ));
                    }
                    (Some(m), prim) => Some(GltfPart::Mesh {
                        mesh: usize::try_from(*m).unwrap_or(usize::MAX),
                        primitive: prim.map(|q| usize::try_from(q).unwrap_or(usize::MAX)),
                    }),
                    (None, None) if is_gltf => Some(GltfPart::Scene),
                    (None, None) => None,
                };
                let cache_key = (full.clone(), smooth, part);
                if let Some(m) = meshes.get(&cache_key) {
                    return Ok(Shape::Mesh(m.clone()));
                }
                let cached = self.gltf.borrow().get(&full).cloned();
                if cached.is_none() && !full.is_file() {
                    return Err(self.error(
                        &p.key("path"),
                        format!(
                            "mesh file {} not found (mesh paths are relative to the scene file's folder)",
                            full.display()
                        ),
                    ));
                }
                let loaded = match part {
                    Some(part) => {
                        let file = match cached {
                            Some(f) => f,
                            None => {
                                let f = Arc::new(
                                    GltfFile::open(&full)
                                        .map_err(|e| self.error(&p.key("path"), e.to_string()))?,
                                );
                                self.gltf.borrow_mut().insert(full.clone(), f.clone());
                                f
                            }
                        };
                        let at = if gltf_mesh.is_some() {
                            "gltf_mesh"
                        } else {
                            "path"
                        };
                        Mesh::from_gltf_file(&file, smooth, part)
                            .map_err(|e| self.error(&p.key(at), e.to_string()))?
                    }
                    None => Mesh::from_file(&full, smooth)
                        .map_err(|e| self.error(&p.key("path"), e.to_string()))?,
                };
                notes.extend(loaded.notes);
                let mesh = Arc::new(loaded.mesh);
                meshes.insert(cache_key, mesh.clone());
                Shape::Mesh(mesh)
            }
        })
    }
}
