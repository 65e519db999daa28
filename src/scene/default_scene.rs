//! The embedded default scene, generated in code: a room (floor, ceiling and three walls, finely
//! tessellated) holding a sphere, a torus, a twisted column, an icosphere on a plinth and a staircase
//! of boxes. About 60k triangles, with the features kd-trees must handle: large flat axis-aligned
//! walls on common planes, curved closed surfaces, many small boxes, and empty space.
use super::{Camera, Mesh};
use glam::Vec3;
use std::f32::consts::TAU;

struct Builder {
    m: Mesh,
}

impl Builder {
    fn vert(&mut self, p: Vec3) -> u32 {
        self.m.positions.push(p.into());
        (self.m.positions.len() - 1) as u32
    }
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.m.indices.push([a, b, c]);
        self.m.indices.push([a, c, d]);
    }
    /// A grid of nu x nv quads spanning origin + [0,1]u + [0,1]v.
    fn grid(&mut self, origin: Vec3, u: Vec3, v: Vec3, nu: u32, nv: u32) {
        let base = self.m.positions.len() as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                self.vert(origin + u * (i as f32 / nu as f32) + v * (j as f32 / nv as f32));
            }
        }
        let row = nu + 1;
        for j in 0..nv {
            for i in 0..nu {
                let a = base + j * row + i;
                self.quad(a, a + 1, a + row + 1, a + row);
            }
        }
    }
    /// A closed parametric surface, periodic in both parameters (u, v in [0, 1)).
    fn torus_like(&mut self, nu: u32, nv: u32, f: impl Fn(f32, f32) -> Vec3) {
        let base = self.m.positions.len() as u32;
        for j in 0..nv {
            for i in 0..nu {
                self.vert(f(i as f32 / nu as f32, j as f32 / nv as f32));
            }
        }
        for j in 0..nv {
            for i in 0..nu {
                let idx = |i: u32, j: u32| base + (j % nv) * nu + (i % nu);
                self.quad(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            }
        }
    }
    /// A closed sphere with shared poles.
    fn sphere(&mut self, c: Vec3, r: f32, nu: u32, nv: u32) {
        let top = self.vert(c + Vec3::Y * r);
        let bot = self.vert(c - Vec3::Y * r);
        let base = self.m.positions.len() as u32;
        for j in 1..nv {
            let th = std::f32::consts::PI * j as f32 / nv as f32;
            for i in 0..nu {
                let ph = TAU * i as f32 / nu as f32;
                self.vert(c + r * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()));
            }
        }
        let idx = |i: u32, j: u32| base + (j - 1) * nu + (i % nu);
        for i in 0..nu {
            self.m.indices.push([top, idx(i + 1, 1), idx(i, 1)]);
            self.m.indices.push([bot, idx(i, nv - 1), idx(i + 1, nv - 1)]);
        }
        for j in 1..nv - 1 {
            for i in 0..nu {
                self.quad(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            }
        }
    }
    fn boxed(&mut self, lo: Vec3, hi: Vec3) {
        let e = hi - lo;
        self.grid(lo, Vec3::new(e.x, 0.0, 0.0), Vec3::new(0.0, 0.0, e.z), 1, 1);
        self.grid(Vec3::new(lo.x, hi.y, lo.z), Vec3::new(0.0, 0.0, e.z), Vec3::new(e.x, 0.0, 0.0), 1, 1);
        self.grid(lo, Vec3::new(0.0, e.y, 0.0), Vec3::new(e.x, 0.0, 0.0), 1, 1);
        self.grid(Vec3::new(lo.x, lo.y, hi.z), Vec3::new(e.x, 0.0, 0.0), Vec3::new(0.0, e.y, 0.0), 1, 1);
        self.grid(lo, Vec3::new(0.0, 0.0, e.z), Vec3::new(0.0, e.y, 0.0), 1, 1);
        self.grid(Vec3::new(hi.x, lo.y, lo.z), Vec3::new(0.0, e.y, 0.0), Vec3::new(0.0, 0.0, e.z), 1, 1);
    }
    fn icosphere(&mut self, c: Vec3, r: f32, levels: u32) {
        let t = (1.0 + 5f32.sqrt()) / 2.0;
        let mut v: Vec<Vec3> = [
            (-1.0, t, 0.0),
            (1.0, t, 0.0),
            (-1.0, -t, 0.0),
            (1.0, -t, 0.0),
            (0.0, -1.0, t),
            (0.0, 1.0, t),
            (0.0, -1.0, -t),
            (0.0, 1.0, -t),
            (t, 0.0, -1.0),
            (t, 0.0, 1.0),
            (-t, 0.0, -1.0),
            (-t, 0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
        .collect();
        let mut f: Vec<[usize; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..levels {
            let mut cache = std::collections::HashMap::new();
            let mut mid = |a: usize, b: usize, v: &mut Vec<Vec3>| {
                *cache.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    v.push(((v[a] + v[b]) * 0.5).normalize());
                    v.len() - 1
                })
            };
            let mut nf = Vec::with_capacity(f.len() * 4);
            for &[a, b, cc] in &f {
                let ab = mid(a, b, &mut v);
                let bc = mid(b, cc, &mut v);
                let ca = mid(cc, a, &mut v);
                nf.extend([[a, ab, ca], [b, bc, ab], [cc, ca, bc], [ab, bc, ca]]);
            }
            f = nf;
        }
        let base = self.m.positions.len() as u32;
        for p in v {
            self.vert(c + p * r);
        }
        for t in f {
            self.m.indices.push([base + t[0] as u32, base + t[1] as u32, base + t[2] as u32]);
        }
    }
}

/// The default scene mesh.
pub fn mesh() -> Mesh {
    let mut b = Builder { m: Mesh { name: "default scene (embedded)".into(), ..Default::default() } };
    let (w, h, d) = (10.0f32, 6.0f32, 10.0f32);
    let n = 50;
    // room: floor, ceiling, back, left, right (the front is open to the camera)
    b.grid(Vec3::new(-w / 2.0, 0.0, -d / 2.0), Vec3::new(0.0, 0.0, d), Vec3::new(w, 0.0, 0.0), n, n);
    b.grid(Vec3::new(-w / 2.0, h, -d / 2.0), Vec3::new(w, 0.0, 0.0), Vec3::new(0.0, 0.0, d), n, n);
    b.grid(Vec3::new(-w / 2.0, 0.0, -d / 2.0), Vec3::new(w, 0.0, 0.0), Vec3::new(0.0, h, 0.0), n, n / 2);
    b.grid(Vec3::new(-w / 2.0, 0.0, -d / 2.0), Vec3::new(0.0, h, 0.0), Vec3::new(0.0, 0.0, d), n / 2, n);
    b.grid(Vec3::new(w / 2.0, 0.0, -d / 2.0), Vec3::new(0.0, 0.0, d), Vec3::new(0.0, h, 0.0), n, n / 2);
    // a sphere resting on the floor
    b.sphere(Vec3::new(-2.4, 1.3, -1.0), 1.3, 96, 48);
    // a torus standing upright
    b.torus_like(96, 48, |u, v| {
        let (a, bb) = (u * TAU, v * TAU);
        let (rr, r) = (1.1, 0.38);
        Vec3::new(1.8 + (rr + r * bb.cos()) * a.cos(), 1.5 + (rr + r * bb.cos()) * a.sin(), -1.8 + r * bb.sin())
    });
    // a twisted square column at the back right
    let (segs, rings) = (64u32, 96u32);
    let base = b.m.positions.len() as u32;
    for j in 0..=rings {
        let y = h * j as f32 / rings as f32;
        let tw = 2.0 * y / h * std::f32::consts::PI;
        for i in 0..segs {
            let a = TAU * i as f32 / segs as f32;
            let s = 0.45 / a.cos().abs().max(a.sin().abs()).max(1e-3) * 0.9;
            let (x, z) = (s * (a + tw).cos(), s * (a + tw).sin());
            b.vert(Vec3::new(3.6 + x, y, -3.6 + z));
        }
    }
    for j in 0..rings {
        for i in 0..segs {
            let i1 = (i + 1) % segs;
            b.quad(base + j * segs + i, base + j * segs + i1, base + (j + 1) * segs + i1, base + (j + 1) * segs + i);
        }
    }
    // an icosphere on a plinth, front centre
    b.boxed(Vec3::new(-0.6, 0.0, 1.2), Vec3::new(0.6, 0.9, 2.4));
    b.icosphere(Vec3::new(0.0, 1.6, 1.8), 0.7, 4);
    // a staircase of boxes along the left wall
    for k in 0..16 {
        let k = k as f32;
        b.boxed(Vec3::new(-4.9, 0.0, 4.0 - k * 0.5), Vec3::new(-3.9, 0.25 + k * 0.25, 4.5 - k * 0.5));
    }
    // a cluster of small boxes on the floor
    for k in 0..64u32 {
        let (i, j) = ((k % 8) as f32, (k / 8) as f32);
        let s = 0.08 + 0.04 * ((k * 7 % 5) as f32);
        let p = Vec3::new(0.8 + i * 0.35, 0.0, 1.0 + j * 0.35);
        b.boxed(p, p + Vec3::new(s, s * 2.0, s));
    }
    b.m
}

/// The camera the default scene is rendered with.
pub fn camera() -> Camera {
    Camera { eye: Vec3::new(0.0, 3.2, 11.5), target: Vec3::new(0.0, 2.0, 0.0), up: Vec3::Y, fov_deg: 50.0 }
}
