//! Test geometry: closed spheres and subdivided cubes (shared vertices, so the surface is watertight),
//! fans, grids, staircases, nested boxes, needles; and ray sets aimed at them.
#![allow(dead_code)]
use glam::{DVec3, Vec3};
use kdtree_vk::gpu_types::GpuRay;
use kdtree_vk::scene::Mesh;
use std::collections::HashMap;

pub fn ray(o: Vec3, d: Vec3) -> GpuRay {
    GpuRay { org_tmin: o.extend(0.0).into(), dir_tmax: d.extend(f32::MAX).into() }
}

/// UV sphere with shared poles and seam, in f64 then rounded once, so neighbours share vertices.
pub fn sphere(c: DVec3, r: f64, nu: u32, nv: u32) -> Mesh {
    let mut m = Mesh { name: format!("sphere r={r:e} c={:e}", c.x), ..Default::default() };
    let p = |v: DVec3| -> [f32; 3] { (c + v * r).as_vec3().into() };
    m.positions.push(p(DVec3::Y));
    m.positions.push(p(-DVec3::Y));
    for j in 1..nv {
        let th = std::f64::consts::PI * j as f64 / nv as f64;
        for i in 0..nu {
            let ph = std::f64::consts::TAU * i as f64 / nu as f64;
            m.positions.push(p(DVec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())));
        }
    }
    let idx = |i: u32, j: u32| 2 + (j - 1) * nu + (i % nu);
    for i in 0..nu {
        m.indices.push([0, idx(i + 1, 1), idx(i, 1)]);
        m.indices.push([1, idx(i, nv - 1), idx(i + 1, nv - 1)]);
    }
    for j in 1..nv - 1 {
        for i in 0..nu {
            m.indices.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            m.indices.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    m
}

/// A cube [-s, s]^3 + c with each face an n x n grid; vertices on shared edges are shared.
pub fn cube(c: DVec3, s: f64, n: i32) -> Mesh {
    let mut m = Mesh { name: format!("cube s={s:e} c={:e}", c.x), ..Default::default() };
    let mut map: HashMap<[i32; 3], u32> = HashMap::new();
    let mut vert = |m: &mut Mesh, g: [i32; 3]| -> u32 {
        *map.entry(g).or_insert_with(|| {
            let v = DVec3::new(g[0] as f64, g[1] as f64, g[2] as f64) / n as f64 * s;
            m.positions.push((c + v).as_vec3().into());
            m.positions.len() as u32 - 1
        })
    };
    for axis in 0..3 {
        for side in [-n, n] {
            for i in -n..n {
                for j in -n..n {
                    let g = |a: i32, b: i32| {
                        let mut g = [0; 3];
                        g[axis] = side;
                        g[(axis + 1) % 3] = a;
                        g[(axis + 2) % 3] = b;
                        g
                    };
                    let q = [
                        vert(&mut m, g(i, j)),
                        vert(&mut m, g(i + 1, j)),
                        vert(&mut m, g(i + 1, j + 1)),
                        vert(&mut m, g(i, j + 1)),
                    ];
                    m.indices.push([q[0], q[1], q[2]]);
                    m.indices.push([q[0], q[2], q[3]]);
                }
            }
        }
    }
    m
}

/// `k` triangles around the centre vertex (0,0,0) in the z = 0 plane.
pub fn fan(k: u32) -> Mesh {
    let mut m = Mesh { name: format!("fan of {k}"), positions: vec![[0.0; 3]], ..Default::default() };
    for i in 0..k {
        let a = std::f64::consts::TAU * i as f64 / k as f64;
        m.positions.push([a.cos() as f32, a.sin() as f32, 0.0]);
    }
    for i in 0..k {
        m.indices.push([0, 1 + i, 1 + (i + 1) % k]);
    }
    m
}

/// An n x n grid of unit quads in the plane z = z0 with integer vertex coordinates.
pub fn quad_grid(n: u32, z0: f32) -> Mesh {
    let mut m = Mesh { name: format!("{n}x{n} quad grid"), ..Default::default() };
    for j in 0..=n {
        for i in 0..=n {
            m.positions.push([i as f32, j as f32, z0]);
        }
    }
    let r = n + 1;
    for j in 0..n {
        for i in 0..n {
            let a = j * r + i;
            m.indices.push([a, a + 1, a + r + 1]);
            m.indices.push([a, a + r + 1, a + r]);
        }
    }
    m
}

/// An axis-aligned box (12 triangles).
pub fn add_box(m: &mut Mesh, lo: Vec3, hi: Vec3) {
    let b = m.positions.len() as u32;
    for k in 0..8 {
        m.positions.push([
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        ]);
    }
    for f in [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]] {
        m.indices.push([b + f[0], b + f[1], b + f[2]]);
        m.indices.push([b + f[0], b + f[2], b + f[3]]);
    }
}

/// Integer-height voxel terrain: unit columns of integer height, all faces axis-aligned on integer
/// planes (the worst case for split planes).
pub fn voxel_terrain(n: u32) -> Mesh {
    let mut m = Mesh { name: format!("{n}x{n} integer voxel terrain"), ..Default::default() };
    for j in 0..n {
        for i in 0..n {
            let h = ((i * 7 + j * 13) % 5 + 1) as f32;
            add_box(&mut m, Vec3::new(i as f32, j as f32, 0.0), Vec3::new(i as f32 + 1.0, j as f32 + 1.0, h));
        }
    }
    m
}

pub fn staircase(steps: u32) -> Mesh {
    let mut m = Mesh { name: format!("staircase of {steps}"), ..Default::default() };
    for k in 0..steps {
        let k = k as f32;
        add_box(&mut m, Vec3::new(k, 0.0, 0.0), Vec3::new(k + 1.0, 4.0, k + 1.0));
    }
    m
}

pub fn nested_boxes(levels: u32) -> Mesh {
    let mut m = Mesh { name: format!("{levels} nested boxes"), ..Default::default() };
    for k in 0..levels {
        let s = 1.0 + k as f32;
        add_box(&mut m, Vec3::splat(-s), Vec3::splat(s));
    }
    m
}

/// Uniformly random unit vector from a simple LCG-free source.
pub fn unit(rng: &mut impl rand::Rng) -> Vec3 {
    loop {
        let v = Vec3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let l = v.length_squared();
        if l > 1e-4 && l <= 1.0 {
            return v / l.sqrt();
        }
    }
}

/// `n` random triangles of size ~1 in a 20^3 box, two of them degenerate (a repeated vertex,
/// collinear).
pub fn random_soup(rng: &mut impl rand::Rng, n: usize) -> Mesh {
    let mut m = Mesh { name: "random".into(), ..Default::default() };
    for i in 0..n {
        let c = [rng.gen_range(-10.0..10.0f32), rng.gen_range(-10.0..10.0f32), rng.gen_range(-10.0..10.0f32)];
        for _ in 0..3 {
            m.positions.push([
                c[0] + rng.gen_range(-1.0..1.0f32),
                c[1] + rng.gen_range(-1.0..1.0f32),
                c[2] + rng.gen_range(-1.0..1.0f32),
            ]);
        }
        let b = 3 * i as u32;
        m.indices.push([b, b + 1, b + 2]);
    }
    // some degenerate ones: repeated vertex, collinear
    if n > 10 {
        m.indices[3] = [0, 0, 1];
        let b = m.positions.len() as u32;
        m.positions.extend([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]);
        m.indices[7] = [b, b + 1, b + 2];
    }
    m
}

/// Triangles whose collinearity is known by construction, over the whole f32 range: integer points
/// A, A + k D, A + l D (collinear; or with C's first coordinate moved by one, not, since D has two
/// or more nonzero components), each axis scaled by its own power of two from 2^-149 (denormals)
/// to 2^104, so that every coordinate is exact. Returns the mesh and, per triangle, whether it is
/// collinear. Some triangles repeat a vertex (collinear), some are tame ([2^-40, 2^51): the GPU's
/// f32 filter), most are not.
#[allow(dead_code)]
pub fn collinearity_cases(rng: &mut impl rand::Rng, n: usize) -> (Mesh, Vec<bool>) {
    let mut m = Mesh { name: "collinearity cases".into(), ..Default::default() };
    let mut truth = Vec::new();
    for i in 0..n {
        let wide = i % 4 != 0;
        let scale: [i32; 3] =
            std::array::from_fn(|_| if wide { rng.gen_range(-149..=104) } else { rng.gen_range(-40..=20) });
        let small = |rng: &mut dyn rand::RngCore, r: i64| rand::Rng::gen_range(rng, -r..=r);
        let a: [i64; 3] = std::array::from_fn(|_| small(rng, 1 << 21));
        let mut d: [i64; 3] = std::array::from_fn(|_| small(rng, 1 << 9));
        if d.iter().filter(|&&x| x != 0).count() < 2 {
            d = [1, 1, d[2]];
        }
        let (k, l) = (rng.gen_range(-64..=64i64), rng.gen_range(-64..=64i64));
        let mut pts = [a, std::array::from_fn(|j| a[j] + k * d[j]), std::array::from_fn(|j| a[j] + l * d[j])];
        let collinear = match i % 5 {
            // C moved off the line (D has another nonzero component): collinear only if A == B
            0 => {
                pts[2][0] += 1;
                k == 0
            }
            1 => {
                pts[1] = pts[0];
                true
            }
            _ => true,
        };
        let base = m.positions.len() as u32;
        if i % 5 >= 3 {
            // points t D on a line through the origin with t of very different exponents: the edges
            // (tb - ta) D are not f32 numbers, so the two products of a cross-product component
            // round differently although the component is zero (or, moved by one, is not)
            let span = if wide { 50 } else { 20 };
            let t: [f64; 3] =
                std::array::from_fn(|_| rng.gen_range(1..1024i64) as f64 * 2f64.powi(rng.gen_range(-span..=span)));
            let dd: [f64; 3] = std::array::from_fn(|j| d[j] as f64 * 2f64.powi(scale[j] / 3));
            let moved = i % 5 == 4;
            for (n, ti) in t.iter().enumerate() {
                m.positions.push(std::array::from_fn(|j| {
                    let x = (ti * dd[j]) as f32;
                    if moved && n == 2 && j == 0 {
                        f32::from_bits(x.to_bits() + 1)
                    } else {
                        x
                    }
                }));
            }
            m.indices.push([base, base + 1, base + 2]);
            truth.push(!moved || t[0] == t[1]);
            continue;
        }
        for p in pts {
            m.positions.push(std::array::from_fn(|j| (p[j] as f64 * 2f64.powi(scale[j])) as f32));
        }
        m.indices.push([base, base + 1, base + 2]);
        truth.push(collinear);
    }
    (m, truth)
}
