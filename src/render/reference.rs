//! The f64 brute-force reference for ray hits, independent of any tree: every ray is tested against
//! every non-degenerate triangle with the watertight test (Woop et al.) in f64. For speed, rays are
//! taken in groups (e.g. 8x8 pixel tiles); when a group shares one origin, triangles whose bounding
//! sphere lies outside the group's cone of directions (plus a margin far above f64 rounding) are
//! skipped - a conservative cull, exact for every ray in the group.
//!
//! `reference_image` renders what the GPU pipeline renders (primary ray, one shadow ray to the point
//! light, the composite pass's shading) from these f64 hits, for the image error of `bench`.
use crate::gpu_types::GpuRay;
use crate::scene::Mesh;
use glam::DVec3;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq)]
/// A hit of the f64 reference.
pub struct RefHit {
    /// Hit distance in f64.
    pub t: f64,
    /// Triangle index.
    pub prim: u32,
}

struct Tri {
    v: [DVec3; 3],
    c: DVec3,
    r: f64,
    id: u32,
}

/// f64 watertight ray/triangle test on the open interval (tmin, tmax).
pub fn intersect_f64(o: DVec3, d: DVec3, v: &[DVec3; 3], tmin: f64, tmax: f64) -> Option<f64> {
    intersect_f64_facing(o, d, v, tmin, tmax).map(|h| h.0)
}

/// The same, with whether the triangle is a front face: counter-clockwise seen from the ray's
/// origin, its normal (v1 - v0) x (v2 - v0) facing the origin (det > 0, as kdtree_trace.glsl has it).
pub fn intersect_f64_facing(o: DVec3, d: DVec3, v: &[DVec3; 3], tmin: f64, tmax: f64) -> Option<(f64, bool)> {
    let ad = d.abs();
    let kz = if ad.x >= ad.y {
        if ad.x >= ad.z {
            0
        } else {
            2
        }
    } else if ad.y >= ad.z {
        1
    } else {
        2
    };
    let mut kx = (kz + 1) % 3;
    let mut ky = (kx + 1) % 3;
    if d[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let (sx, sy, sz) = (d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
    let (a, b, c) = (v[0] - o, v[1] - o, v[2] - o);
    let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
    let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
    let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
    let u = cx * by - cy * bx;
    let vv = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    if (u < 0.0 || vv < 0.0 || w < 0.0) && (u > 0.0 || vv > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + vv + w;
    if det == 0.0 {
        return None;
    }
    let t = (u * sz * a[kz] + vv * sz * b[kz] + w * sz * c[kz]) / det;
    (t > tmin && t < tmax).then_some((t, det > 0.0))
}

/// A hit of the f64 reference in a two-level scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefInstHit {
    /// Hit distance in f64 (the world ray's parameter).
    pub t: f64,
    /// The mesh's triangle.
    pub prim: u32,
    /// The instance.
    pub instance: u32,
}

/// Closest (or with TRACE_FLAG_ANY_HIT, any) hit of each ray over every instance whose mask shares a
/// bit with `mask`, each ray moved into each instance's object space in f64 (the inverse of the
/// f64 transform), every non-degenerate triangle tested with the f64 watertight test;
/// TRACE_FLAG_CULL_BACK skips back faces (in object space). Instances and triangles whose bounding
/// sphere the ray's line misses are skipped, with margins far above f64 rounding.
pub fn closest_hits_instanced(
    scene: &crate::scene::InstancedScene,
    rays: &[GpuRay],
    flags: u32,
    mask: u32,
) -> Vec<Option<RefInstHit>> {
    use crate::gpu_types::{TRACE_FLAG_ANY_HIT, TRACE_FLAG_CULL_BACK};
    let any = flags & TRACE_FLAG_ANY_HIT != 0;
    let cull = flags & TRACE_FLAG_CULL_BACK != 0;
    struct MeshRef {
        tris: Vec<Tri>,
        c: DVec3,
        r: f64,
    }
    let meshes: Vec<MeshRef> = scene
        .meshes
        .iter()
        .map(|m| {
            let tris: Vec<Tri> = (0..m.triangle_count())
                .filter(|&i| !m.is_degenerate(i))
                .map(|i| {
                    let v = m.tri_f64(i);
                    let c = (v[0] + v[1] + v[2]) / 3.0;
                    let r = v.iter().map(|p| (*p - c).length()).fold(0.0, f64::max) * (1.0 + 1e-9) + 1e-300;
                    Tri { v, c, r, id: i as u32 }
                })
                .collect();
            let b = m.bounds();
            let c = (b.min.as_dvec3() + b.max.as_dvec3()) * 0.5;
            let r = tris.iter().map(|t| (t.c - c).length() + t.r).fold(0.0, f64::max) * (1.0 + 1e-9);
            MeshRef { tris, c, r }
        })
        .collect();
    // per instance: world-to-object in f64 and the world bounding sphere (the radius scaled by the
    // Frobenius norm, an upper bound of the largest stretch)
    struct InstRef {
        inv: glam::DMat3,
        t: DVec3,
        c: DVec3,
        r: f64,
        mesh: usize,
        mask: u32,
    }
    let insts: Vec<InstRef> = scene
        .instances
        .iter()
        .map(|inst| {
            let (a, t) = inst.transform_f64();
            let m = &meshes[inst.mesh as usize];
            let fro = (a.x_axis.length_squared() + a.y_axis.length_squared() + a.z_axis.length_squared()).sqrt();
            InstRef {
                inv: a.inverse(),
                t,
                c: a * m.c + t,
                r: m.r * fro * (1.0 + 1e-9) + 1e-300,
                mesh: inst.mesh as usize,
                mask: inst.mask,
            }
        })
        .collect();
    rays.par_iter()
        .map(|r| {
            let o = DVec3::new(r.org_tmin[0] as f64, r.org_tmin[1] as f64, r.org_tmin[2] as f64);
            let d = DVec3::new(r.dir_tmax[0] as f64, r.dir_tmax[1] as f64, r.dir_tmax[2] as f64);
            let tmin = r.org_tmin[3] as f64;
            let mut best = r.dir_tmax[3] as f64;
            if !(best >= tmin) {
                return None;
            }
            let du = d.normalize_or_zero();
            let mut hit = None;
            for (ii, inst) in insts.iter().enumerate() {
                if inst.mask & mask == 0 {
                    continue;
                }
                let probe = Tri { v: [DVec3::ZERO; 3], c: inst.c, r: inst.r, id: 0 };
                if du != DVec3::ZERO && !line_meets_sphere(o, du, &probe) {
                    continue;
                }
                let oo = inst.inv * (o - inst.t);
                let dd = inst.inv * d;
                let ddu = dd.normalize_or_zero();
                for t in &meshes[inst.mesh].tris {
                    if ddu != DVec3::ZERO && !line_meets_sphere(oo, ddu, t) {
                        continue;
                    }
                    if let Some((th, front)) = intersect_f64_facing(oo, dd, &t.v, tmin, best) {
                        if cull && !front {
                            continue;
                        }
                        best = th;
                        hit = Some(RefInstHit { t: th, prim: t.id, instance: ii as u32 });
                        if any {
                            return hit;
                        }
                    }
                }
            }
            hit
        })
        .collect()
}

/// Closest hit of each ray (tmin, tmax from the ray). `group`: rays per culling group.
pub fn closest_hits(mesh: &Mesh, rays: &[GpuRay], group: usize) -> Vec<Option<RefHit>> {
    let tris: Vec<Tri> = (0..mesh.triangle_count())
        .filter(|&i| !mesh.is_degenerate(i))
        .map(|i| {
            let v = mesh.tri_f64(i);
            let c = (v[0] + v[1] + v[2]) / 3.0;
            let r = v.iter().map(|p| (*p - c).length()).fold(0.0, f64::max) * (1.0 + 1e-9) + 1e-300;
            Tri { v, c, r, id: i as u32 }
        })
        .collect();
    let group = group.max(1);
    rays.par_chunks(group)
        .flat_map_iter(|chunk| {
            let o0 = chunk[0].org_tmin;
            let shared = chunk.iter().all(|r| r.org_tmin[..3] == o0[..3]);
            let cand: Vec<&Tri> = if shared { cull(&tris, chunk) } else { tris.iter().collect() };
            chunk
                .iter()
                .map(|r| {
                    let o = DVec3::new(r.org_tmin[0] as f64, r.org_tmin[1] as f64, r.org_tmin[2] as f64);
                    let d = DVec3::new(r.dir_tmax[0] as f64, r.dir_tmax[1] as f64, r.dir_tmax[2] as f64);
                    let tmin = r.org_tmin[3] as f64;
                    let mut best = r.dir_tmax[3] as f64;
                    let mut hit = None;
                    if !(best >= tmin) {
                        return None;
                    }
                    // rays of their own origins (secondary rays) skip triangles whose bounding
                    // sphere the ray's line misses, with margins far above f64 rounding
                    let du = d.normalize_or_zero();
                    for t in &cand {
                        if !shared && du != DVec3::ZERO && !line_meets_sphere(o, du, t) {
                            continue;
                        }
                        if let Some(th) = intersect_f64(o, d, &t.v, tmin, best) {
                            best = th;
                            hit = Some(RefHit { t: th, prim: t.id });
                        }
                    }
                    hit
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Whether the line through `o` along the unit vector `du` comes within the triangle's bounding
/// sphere (conservatively: the margins cover the rounding of the squared distance).
fn line_meets_sphere(o: DVec3, du: DVec3, t: &Tri) -> bool {
    let oc = t.c - o;
    let along = oc.dot(du);
    let oc2 = oc.length_squared();
    let d2 = oc2 - along * along;
    d2 <= t.r * t.r * (1.0 + 1e-6) + 1e-12 * oc2
}

/// Triangles whose bounding sphere can meet a ray of the group (all rays share one origin).
fn cull<'a>(tris: &'a [Tri], rays: &[GpuRay]) -> Vec<&'a Tri> {
    let o = DVec3::new(rays[0].org_tmin[0] as f64, rays[0].org_tmin[1] as f64, rays[0].org_tmin[2] as f64);
    let dirs: Vec<DVec3> = rays
        .iter()
        .map(|r| DVec3::new(r.dir_tmax[0] as f64, r.dir_tmax[1] as f64, r.dir_tmax[2] as f64).normalize_or_zero())
        .collect();
    let axis = dirs.iter().fold(DVec3::ZERO, |a, d| a + *d).normalize_or_zero();
    if axis == DVec3::ZERO || dirs.contains(&DVec3::ZERO) {
        return tris.iter().collect();
    }
    let half = dirs.iter().map(|d| d.dot(axis).clamp(-1.0, 1.0).acos()).fold(0.0, f64::max) + 1e-6;
    if half >= std::f64::consts::FRAC_PI_2 {
        return tris.iter().collect();
    }
    tris.iter()
        .filter(|t| {
            let v = t.c - o;
            let dist = v.length();
            if dist <= t.r {
                return true;
            }
            let ang = (v.dot(axis) / dist).clamp(-1.0, 1.0).acos();
            let asr = (t.r / dist).min(1.0).asin();
            ang - asr <= half
        })
        .collect()
}

/// The image the GPU pipeline (trace, shade, shadow rays, composite.comp) should produce, computed
/// from f64 brute-force hits: primary hits as `closest_hits`, shadow rays cast from the light toward
/// each lit hit point (so they share one origin and the cone cull applies), stopping short of the
/// surface by 1e-5 of the distance (the GPU starts its shadow ray a few ulps off the surface, ends
/// it 1e-4 short of the light). RGBA8, row-major, the same shading and gamma as composite.comp.
pub fn reference_image(mesh: &Mesh, cam: &crate::scene::Camera, light: glam::Vec3, width: u32, height: u32) -> Vec<u8> {
    let (rays, pix) = crate::render::camera_rays(cam, width, height);
    let prim = closest_hits(mesh, &rays, 64);
    shade_reference(mesh, cam, light, width, height, &rays, &pix, &prim)
}

/// `reference_image` from primary hits already computed: `rays` and `pix` from
/// `render::camera_rays(cam, width, height)`, `prim` their `closest_hits`.
#[allow(clippy::too_many_arguments)]
pub fn shade_reference(
    mesh: &Mesh,
    cam: &crate::scene::Camera,
    light: glam::Vec3,
    width: u32,
    height: u32,
    rays: &[GpuRay],
    pix: &[u32],
    prim: &[Option<RefHit>],
) -> Vec<u8> {
    let eye = cam.eye.as_dvec3();
    let lp = light.as_dvec3();
    // per ray: hit point, facing normal, and whether the light is in front of it
    struct Surf {
        p: DVec3,
        n: DVec3,
        faces_light: bool,
    }
    let surf: Vec<Option<Surf>> = rays
        .iter()
        .zip(prim)
        .map(|(r, h)| {
            let h = (*h)?;
            let o = DVec3::new(r.org_tmin[0] as f64, r.org_tmin[1] as f64, r.org_tmin[2] as f64);
            let d = DVec3::new(r.dir_tmax[0] as f64, r.dir_tmax[1] as f64, r.dir_tmax[2] as f64);
            let p = o + d * h.t;
            let v = mesh.tri_f64(h.prim as usize);
            let mut n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            if n.dot(p - eye) > 0.0 {
                n = -n;
            }
            let to_l = lp - p;
            Some(Surf { p, n, faces_light: to_l.dot(n) > 0.0 && to_l.length() > 0.0 })
        })
        .collect();
    let lit_idx: Vec<usize> = (0..rays.len()).filter(|&i| surf[i].as_ref().is_some_and(|s| s.faces_light)).collect();
    let shadow_rays: Vec<GpuRay> = lit_idx
        .iter()
        .map(|&i| {
            let s = surf[i].as_ref().unwrap();
            let dist = (s.p - lp).length();
            let d = (s.p - lp) / dist;
            GpuRay {
                org_tmin: [light.x, light.y, light.z, (1e-4 * dist) as f32],
                dir_tmax: [d.x as f32, d.y as f32, d.z as f32, (dist * (1.0 - 1e-5)) as f32],
            }
        })
        .collect();
    let blocked = closest_hits(mesh, &shadow_rays, 64);
    let mut unshadowed = vec![false; rays.len()];
    for (k, &i) in lit_idx.iter().enumerate() {
        unshadowed[i] = blocked[k].is_none();
    }
    let pack = |c: DVec3| -> [u8; 4] {
        let q = |x: f64| (x.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
        [q(c.x), q(c.y), q(c.z), 255]
    };
    let mut out = vec![0u8; (width * height * 4) as usize];
    for (i, &px) in pix.iter().enumerate() {
        let c = match &surf[i] {
            None => {
                let y = (px / width) as f64 / height.max(1) as f64;
                DVec3::new(0.35, 0.45, 0.6).lerp(DVec3::new(0.08, 0.1, 0.16), y)
            }
            Some(s) => {
                let to_eye = (eye - s.p).normalize();
                let albedo = DVec3::new(0.78, 0.74, 0.68).lerp(s.n.abs(), 0.2);
                let head = 0.35 * s.n.dot(to_eye).max(0.0);
                let lit = if unshadowed[i] {
                    crate::render::LIGHT_INTENSITY as f64 * s.n.dot((lp - s.p).normalize()).max(0.0)
                } else {
                    0.0
                };
                albedo * (0.08 + head + lit)
            }
        };
        out[px as usize * 4..px as usize * 4 + 4].copy_from_slice(&pack(c));
    }
    out
}

/// Root-mean-square difference of two RGBA8 images over their RGB channels, in units of full scale
/// (0: identical, 1: black against white everywhere).
pub fn image_rmse(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    let (mut sum, mut n) = (0.0f64, 0u64);
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for c in 0..3 {
            let d = (pa[c] as f64 - pb[c] as f64) / 255.0;
            sum += d * d;
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
}
