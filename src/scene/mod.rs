//! Scenes: an indexed triangle mesh with its bounds, loaded from OBJ / `.obj.gz` (`obj`), generated
//! (`default_scene`), checked (`Mesh::validate`), and seen through a pinhole `Camera`.
//!
//! Zero-area triangles are kept in the mesh (indices stay those of the file) but `is_degenerate`
//! marks them: builders leave them out of the tree and the reference never reports them as hits.
mod camera;
pub mod default_scene;
pub mod exact;
#[cfg(feature = "gltf")]
pub mod gltf;
pub mod instanced;
#[cfg(feature = "obj")]
mod obj;

pub use camera::Camera;
pub use instanced::{Instance, InstancedScene};
#[cfg(feature = "obj")]
pub use obj::{load_obj, load_obj_colors, parse_obj};

use crate::{Error, Result};
use glam::{DVec3, Vec3};

/// The most triangles one build accepts (30 bits of leaf count in the node format).
pub const MAX_TRIANGLES: usize = 1 << 28;

#[derive(Clone, Debug, Default)]
/// An indexed triangle mesh.
pub struct Mesh {
    /// Name used in messages (the file path).
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Triangle indices.
    pub indices: Vec<[u32; 3]>,
}

/// Axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Minimum corner.
    pub min: Vec3,
    /// Maximum corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (grows to the first point).
    pub const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };
    /// Grows the box to hold `p`.
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    /// The box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
    /// Size of the box per axis (zero if empty).
    pub fn extent(&self) -> Vec3 {
        (self.max - self.min).max(Vec3::ZERO)
    }
    /// Centre of the box.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// Surface area in f64 (flat boxes have the area of their two faces).
    pub fn area(&self) -> f64 {
        let e = self.extent().as_dvec3();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }
    /// Whether min <= max on every axis.
    pub fn is_valid(&self) -> bool {
        self.min.cmple(self.max).all()
    }
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The three vertices of triangle `i`.
    pub fn tri(&self, i: usize) -> [Vec3; 3] {
        let t = self.indices[i];
        [
            Vec3::from(self.positions[t[0] as usize]),
            Vec3::from(self.positions[t[1] as usize]),
            Vec3::from(self.positions[t[2] as usize]),
        ]
    }

    /// The three vertices of triangle `i` in f64.
    pub fn tri_f64(&self, i: usize) -> [DVec3; 3] {
        let [a, b, c] = self.tri(i);
        [a.as_dvec3(), b.as_dvec3(), c.as_dvec3()]
    }

    /// Bounds of triangle `i`.
    pub fn tri_bounds(&self, i: usize) -> Aabb {
        let [a, b, c] = self.tri(i);
        Aabb { min: a.min(b).min(c), max: a.max(b).max(c) }
    }

    /// Zero-area test shared by every builder, the GPU prep pass and the reference: the three
    /// vertices are collinear in exact arithmetic (`exact::collinear`).
    pub fn is_degenerate(&self, i: usize) -> bool {
        let [a, b, c] = self.indices[i];
        let p = &self.positions;
        exact::collinear(p[a as usize], p[b as usize], p[c as usize])
    }

    /// Bounds of the referenced vertices.
    pub fn bounds(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        for t in &self.indices {
            for &v in t {
                b.grow(Vec3::from(self.positions[v as usize]));
            }
        }
        b
    }

    /// Checks everything a build relies on: at least one triangle, indices in range, finite
    /// coordinates, and the size limits of the implementation. Errors name the offending element.
    pub fn validate(&self) -> Result<()> {
        let n = &self.name;
        if self.indices.is_empty() {
            return Err(Error::Scene(if self.positions.is_empty() {
                format!("{n}: the mesh is empty (no vertices and no faces)")
            } else {
                format!(
                    "{n}: the mesh has {} vertices but no triangles (no 'f' lines with three or more vertices)",
                    self.positions.len()
                )
            }));
        }
        if self.indices.len() > MAX_TRIANGLES {
            return Err(Error::TooLarge(format!(
                "{n}: {} triangles exceed the limit of {MAX_TRIANGLES}",
                self.indices.len()
            )));
        }
        let nv = self.positions.len();
        for (ti, t) in self.indices.iter().enumerate() {
            for &v in t {
                if v as usize >= nv {
                    return Err(Error::Scene(format!(
                        "{n}: triangle {ti} uses vertex index {} but there are only {nv} vertices",
                        v as u64 + 1
                    )));
                }
            }
        }
        for (vi, p) in self.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(Error::Scene(format!(
                    "{n}: vertex {} has a non-finite coordinate ({}, {}, {})",
                    vi + 1,
                    p[0],
                    p[1],
                    p[2]
                )));
            }
        }
        Ok(())
    }

    /// Appends another mesh (indices shifted).
    pub fn append(&mut self, o: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&o.positions);
        self.indices.extend(o.indices.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }

    /// Flat array of xyz floats (the GPU vertex buffer layout).
    pub fn flat_positions(&self) -> &[f32] {
        bytemuck::cast_slice(&self.positions)
    }
    /// Indices as a flat array (three per triangle).
    pub fn flat_indices(&self) -> &[u32] {
        bytemuck::cast_slice(&self.indices)
    }
}

/// Loads a scene by path: `.obj` or `.obj.gz` (feature `obj`).
#[cfg(feature = "obj")]
pub fn load(path: &std::path::Path) -> Result<Mesh> {
    let m = load_obj(path)?;
    m.validate()?;
    Ok(m)
}
