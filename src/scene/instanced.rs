//! Two-level scenes: meshes, each with a kd-tree of its own, and instances placing them in the world
//! with a 3x4 object-to-world transform and a visibility mask (what `VK_KHR_acceleration_structure`
//! gives engines as BLAS and TLAS). `InstancedScene::validate` checks what the GPU build relies on;
//! the GPU's top-level build also checks each instance itself (an engine writes them on the GPU) and
//! counts the bad ones instead of tracing them.
use super::{Aabb, Mesh};
use crate::gpu_types::KdInstance;
use crate::{Error, Result};
use glam::{Affine3A, DMat3, DVec3, Vec3};

/// An instance: which mesh, where (object to world), and its mask.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Index into `InstancedScene::meshes`.
    pub mesh: u32,
    /// Object-to-world transform.
    pub transform: Affine3A,
    /// Visibility mask: a ray sees the instance when their masks share a bit.
    pub mask: u32,
}

impl Instance {
    /// Mesh `mesh` placed by `transform`, visible to every ray.
    pub fn new(mesh: u32, transform: Affine3A) -> Instance {
        Instance { mesh, transform, mask: u32::MAX }
    }

    /// The rows of the object-to-world matrix (world = M * (p, 1)).
    pub fn rows(&self) -> [[f32; 4]; 3] {
        let m = self.transform.matrix3;
        let t = self.transform.translation;
        [
            [m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x],
            [m.x_axis.y, m.y_axis.y, m.z_axis.y, t.y],
            [m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z],
        ]
    }

    /// What the GPU's instance buffer holds for it (`custom`: the engine's value).
    pub fn gpu(&self, custom: u32) -> KdInstance {
        KdInstance { rows: self.rows(), mesh: self.mesh, mask: self.mask, custom, pad: 0 }
    }

    /// The transform in f64: (3x3, translation), from the same f32 values.
    pub fn transform_f64(&self) -> (DMat3, DVec3) {
        (glam::Mat3::from(self.transform.matrix3).as_dmat3(), Vec3::from(self.transform.translation).as_dvec3())
    }
}

/// Meshes and the instances that place them.
#[derive(Clone, Debug, Default)]
pub struct InstancedScene {
    /// Name used in messages.
    pub name: String,
    /// The meshes (each gets a tree of its own).
    pub meshes: Vec<Mesh>,
    /// The instances.
    pub instances: Vec<Instance>,
    /// Per mesh, per triangle: a linear RGB base colour (empty: the default shading's colour).
    pub colors: Vec<Vec<[f32; 3]>>,
}

impl InstancedScene {
    /// Checks what a build relies on: every mesh valid (`Mesh::validate`), at least one instance,
    /// every instance's mesh in range and its transform finite and invertible. Errors name the
    /// offending mesh or instance.
    pub fn validate(&self) -> Result<()> {
        let n = &self.name;
        if self.meshes.is_empty() {
            return Err(Error::Scene(format!("{n}: the scene has no meshes")));
        }
        if self.instances.is_empty() {
            return Err(Error::Scene(format!("{n}: the scene has no instances")));
        }
        if self.instances.len() > (crate::gpu_types::TLAS_LEAF - 1) as usize {
            return Err(Error::TooLarge(format!("{n}: {} instances exceed 2^31 - 1", self.instances.len())));
        }
        for m in &self.meshes {
            m.validate()?;
        }
        self.validate_instances()?;
        if !self.colors.is_empty() {
            if self.colors.len() != self.meshes.len() {
                return Err(Error::Scene(format!(
                    "{n}: colours for {} of {} meshes",
                    self.colors.len(),
                    self.meshes.len()
                )));
            }
            for (k, (c, m)) in self.colors.iter().zip(&self.meshes).enumerate() {
                if !c.is_empty() && c.len() != m.triangle_count() {
                    return Err(Error::Scene(format!(
                        "{n}: mesh {k} has {} triangles but {} colours",
                        m.triangle_count(),
                        c.len()
                    )));
                }
            }
        }
        Ok(())
    }

    /// The instances' part of `validate` (mesh ids in range, transforms finite and invertible),
    /// without the meshes': what a frame that only moved instances needs checked.
    pub fn validate_instances(&self) -> Result<()> {
        let n = &self.name;
        for (i, inst) in self.instances.iter().enumerate() {
            if inst.mesh as usize >= self.meshes.len() {
                return Err(Error::Scene(format!(
                    "{n}: instance {i} uses mesh {} but there are only {} meshes",
                    inst.mesh,
                    self.meshes.len()
                )));
            }
            let rows = inst.rows();
            if !rows.iter().flatten().all(|c| c.is_finite()) {
                return Err(Error::Scene(format!("{n}: instance {i} has a non-finite transform {rows:?}")));
            }
            let det = inst.transform.matrix3.determinant();
            let inv = inst.transform.inverse();
            if det == 0.0 || !det.is_finite() || !inv.is_finite() {
                return Err(Error::Scene(format!(
                    "{n}: instance {i} has a singular transform (determinant {det:e}): it cannot be inverted"
                )));
            }
        }
        Ok(())
    }

    /// Triangles over all instances (what a flattened scene would hold).
    pub fn instanced_triangles(&self) -> u64 {
        self.instances.iter().map(|i| self.meshes.get(i.mesh as usize).map_or(0, |m| m.triangle_count() as u64)).sum()
    }

    /// World bounds of every instance's mesh (the transformed mesh bounds' box).
    pub fn bounds(&self) -> Aabb {
        let mesh_bounds: Vec<Aabb> = self.meshes.iter().map(|m| m.bounds()).collect();
        let mut b = Aabb::EMPTY;
        for inst in &self.instances {
            let Some(mb) = mesh_bounds.get(inst.mesh as usize) else { continue };
            if !mb.is_valid() {
                continue;
            }
            for k in 0..8 {
                let c = Vec3::new(
                    if k & 1 == 0 { mb.min.x } else { mb.max.x },
                    if k & 2 == 0 { mb.min.y } else { mb.max.y },
                    if k & 4 == 0 { mb.min.z } else { mb.max.z },
                );
                b.grow(inst.transform.transform_point3(c));
            }
        }
        b
    }

    /// One mesh of every instance's triangles in world space (for comparisons with a one-level build).
    pub fn flatten(&self) -> Mesh {
        let mut out = Mesh { name: format!("{} (flattened)", self.name), ..Default::default() };
        for inst in &self.instances {
            let Some(m) = self.meshes.get(inst.mesh as usize) else { continue };
            let base = out.positions.len() as u32;
            out.positions
                .extend(m.positions.iter().map(|p| inst.transform.transform_point3(Vec3::from(*p)).to_array()));
            out.indices.extend(m.indices.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
        }
        out
    }
}

/// A scene of `count` instances of `meshes` generated meshes (spheres, boxes and tori of several
/// tessellations), scattered with rotations, non-uniform scales and a few mirrorings on a jittered
/// grid from a fixed seed: for the CLI's `instances:N[:M]` and the tests.
pub fn scatter(count: usize, meshes: usize) -> InstancedScene {
    let meshes = meshes.max(1);
    let shapes: Vec<Mesh> = (0..meshes)
        .map(|k| match k % 3 {
            0 => shapes::sphere(6 + 2 * (k / 3) as u32, 10 + 3 * (k / 3) as u32),
            1 => shapes::boxes(1 + (k / 3) as u32),
            _ => shapes::torus(10 + 4 * (k / 3) as u32, 6 + (k / 3) as u32, 0.35),
        })
        .collect();
    let picks: Vec<u32> = (0..meshes as u32).collect();
    let seed = 0x9E37_79B9_7F4A_7C15 ^ (count as u64) << 20 ^ meshes as u64;
    let mut sc = scatter_meshes(count, shapes, &picks, seed);
    sc.name = format!("instances:{count}:{meshes}");
    sc
}

/// A scene of `count` instances of the given meshes (an engine's or the shared scenes), placed as
/// `scatter` places its shapes, each mesh first moved and scaled into [-1, 1]^3 so meshes of any
/// size sit side by side. Each instance takes its mesh from `picks` (indices into `meshes`; an
/// index listed twice is picked twice as often) at random from `seed`.
pub fn scatter_meshes(count: usize, meshes: Vec<Mesh>, picks: &[u32], seed: u64) -> InstancedScene {
    let mut rng = Lcg(seed);
    // per mesh: object to the unit cube (the largest extent to 2, centred); a flat mesh of zero
    // extent keeps its size
    let unit: Vec<Affine3A> = meshes
        .iter()
        .map(|m| {
            let b = m.bounds();
            let e = b.extent().max_element();
            let s = if e > 0.0 && e.is_finite() { 2.0 / e } else { 1.0 };
            Affine3A::from_scale(Vec3::splat(s)) * Affine3A::from_translation(-(b.min + b.max) * 0.5)
        })
        .collect();
    let picks: Vec<u32> = if picks.is_empty() { (0..meshes.len() as u32).collect() } else { picks.to_vec() };
    let side = (count as f64).cbrt().ceil().max(1.0) as usize;
    let instances = (0..count)
        .map(|i| {
            let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
            let jitter = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5) * 0.8;
            let pos = Vec3::new(x as f32, y as f32, z as f32) * 3.0 + jitter;
            let axis = Vec3::new(rng.f32() - 0.5, rng.f32() - 0.5, rng.f32() - 0.5).normalize_or(Vec3::Y);
            let rot = glam::Quat::from_axis_angle(axis, rng.f32() * std::f32::consts::TAU);
            let mut scale = Vec3::new(0.6 + rng.f32(), 0.6 + rng.f32(), 0.6 + rng.f32());
            if i % 7 == 3 {
                scale.x = -scale.x; // a mirroring: the winding flips in world space
            }
            let mesh = picks[(rng.next() % picks.len() as u64) as usize];
            let place = Affine3A::from_scale_rotation_translation(scale, rot, pos);
            Instance::new(mesh, place * unit.get(mesh as usize).copied().unwrap_or(Affine3A::IDENTITY))
        })
        .collect();
    let name = format!("instances:{count} of {} meshes", meshes.len());
    InstancedScene { name, meshes, instances, colors: Vec::new() }
}

/// A deterministic generator (Knuth's MMIX LCG): scenes must be the same on every machine.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn f32(&mut self) -> f32 {
        (self.next() & 0xFF_FFFF) as f32 / 16_777_216.0
    }
}

/// Meshes for generated scenes, each within [-1, 1]^3 and closed.
pub mod shapes {
    use crate::scene::Mesh;
    use std::f32::consts::PI;

    /// A UV sphere of radius 1 (`rings` x `segments` quads, poles fanned).
    pub fn sphere(rings: u32, segments: u32) -> Mesh {
        let mut m = Mesh { name: format!("sphere {rings}x{segments}"), ..Default::default() };
        m.positions.push([0.0, 1.0, 0.0]);
        for r in 1..rings {
            let th = PI * r as f32 / rings as f32;
            for s in 0..segments {
                let ph = 2.0 * PI * s as f32 / segments as f32;
                m.positions.push([th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()]);
            }
        }
        m.positions.push([0.0, -1.0, 0.0]);
        let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
        let last = m.positions.len() as u32 - 1;
        for s in 0..segments {
            m.indices.push([0, ring(1, s + 1), ring(1, s)]);
            m.indices.push([last, ring(rings - 1, s), ring(rings - 1, s + 1)]);
        }
        for r in 1..rings - 1 {
            for s in 0..segments {
                let (a, b, c, d) = (ring(r, s), ring(r, s + 1), ring(r + 1, s), ring(r + 1, s + 1));
                m.indices.push([a, b, d]);
                m.indices.push([a, d, c]);
            }
        }
        m
    }

    /// A cube of side 2 with each face split into `n` x `n` quads (shared vertices along every edge).
    pub fn boxes(n: u32) -> Mesh {
        let mut m = Mesh { name: format!("box {n}x{n}"), ..Default::default() };
        let mut idx = std::collections::HashMap::new();
        let mut vert = |m: &mut Mesh, p: [i32; 3]| -> u32 {
            *idx.entry(p).or_insert_with(|| {
                m.positions.push([p[0] as f32 / n as f32, p[1] as f32 / n as f32, p[2] as f32 / n as f32]);
                m.positions.len() as u32 - 1
            })
        };
        let n = n as i32;
        for axis in 0..3 {
            for side in [-n, n] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                for i in -n..n {
                    for j in -n..n {
                        let corner = |di: i32, dj: i32| {
                            let mut p = [0; 3];
                            p[axis] = side;
                            p[u] = i + di;
                            p[v] = j + dj;
                            p
                        };
                        let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                        let q = q.map(|p| vert(&mut m, p));
                        // outward winding: counter-clockwise seen from outside
                        if side > 0 {
                            m.indices.push([q[0], q[1], q[2]]);
                            m.indices.push([q[0], q[2], q[3]]);
                        } else {
                            m.indices.push([q[0], q[2], q[1]]);
                            m.indices.push([q[0], q[3], q[2]]);
                        }
                    }
                }
            }
        }
        m
    }

    /// A torus about y of outer radius 1 and tube radius `tube` (`major` x `minor` quads).
    pub fn torus(major: u32, minor: u32, tube: f32) -> Mesh {
        let mut m = Mesh { name: format!("torus {major}x{minor}"), ..Default::default() };
        let rc = 1.0 - tube;
        for i in 0..major {
            let a = 2.0 * PI * i as f32 / major as f32;
            for j in 0..minor {
                let b = 2.0 * PI * j as f32 / minor as f32;
                let r = rc + tube * b.cos();
                m.positions.push([r * a.cos(), tube * b.sin(), r * a.sin()]);
            }
        }
        let at = |i: u32, j: u32| (i % major) * minor + j % minor;
        for i in 0..major {
            for j in 0..minor {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
                m.indices.push([a, c, d]);
                m.indices.push([a, d, b]);
            }
        }
        m
    }
}
