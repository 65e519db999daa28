//! The f64 brute-force reference for ray hits, independent of any tree: every ray is tested against
//! every non-degenerate triangle with the watertight test (Woop et al.) in f64. For speed, rays are
//! taken in groups (e.g. 8x8 pixel tiles); when a group shares one origin, triangles whose bounding
//! sphere lies outside the group's cone of directions (plus a margin far above f64 rounding) are
//! skipped - a conservative cull, exact for every ray in the group.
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
    let ad = d.abs();
    let kz = if ad.x >= ad.y { if ad.x >= ad.z { 0 } else { 2 } } else if ad.y >= ad.z { 1 } else { 2 };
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
    (t > tmin && t < tmax).then_some(t)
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
                    for t in &cand {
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

/// Triangles whose bounding sphere can meet a ray of the group (all rays share one origin).
fn cull<'a>(tris: &'a [Tri], rays: &[GpuRay]) -> Vec<&'a Tri> {
    let o = DVec3::new(rays[0].org_tmin[0] as f64, rays[0].org_tmin[1] as f64, rays[0].org_tmin[2] as f64);
    let dirs: Vec<DVec3> = rays
        .iter()
        .map(|r| DVec3::new(r.dir_tmax[0] as f64, r.dir_tmax[1] as f64, r.dir_tmax[2] as f64).normalize_or_zero())
        .collect();
    let axis = dirs.iter().fold(DVec3::ZERO, |a, d| a + *d).normalize_or_zero();
    if axis == DVec3::ZERO || dirs.iter().any(|d| *d == DVec3::ZERO) {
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
