//! CPU twin of `kd_trace` in glsl/kdtree_trace.glsl: the same traversal and watertight test in f32,
//! step for step, so a tree can be tested without a GPU and a GPU result can be explained.
use super::KdTree;
use crate::scene::Mesh;
use glam::Vec3;

const SLACK: f32 = 1.0 / 1_048_576.0;

#[derive(Clone, Copy, Debug, PartialEq)]
/// Outcome of a CPU traversal.
pub enum TraceResult {
    /// No hit.
    Miss,
    /// The closest hit: triangle and distance.
    Hit {
        /// triangle index
        prim: u32,
        /// hit distance
        t: f32,
    },
    /// The traversal gave up (corrupt tree or stack overflow).
    Fault,
}

struct Pre {
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

fn pre(d: Vec3) -> Pre {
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
    Pre { kx, ky, kz, sx: d[kx] / d[kz], sy: d[ky] / d[kz], sz: 1.0 / d[kz] }
}

fn intersect(o: Vec3, p: &Pre, v: [Vec3; 3], tmin: f32, tmax: f32) -> Option<f32> {
    let (a, b, c) = (v[0] - o, v[1] - o, v[2] - o);
    let ax = a[p.kx] - p.sx * a[p.kz];
    let ay = a[p.ky] - p.sy * a[p.kz];
    let bx = b[p.kx] - p.sx * b[p.kz];
    let by = b[p.ky] - p.sy * b[p.kz];
    let cx = c[p.kx] - p.sx * c[p.kz];
    let cy = c[p.ky] - p.sy * c[p.kz];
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
    let (az, bz, cz) = (p.sz * a[p.kz], p.sz * b[p.kz], p.sz * c[p.kz]);
    let t = (u * az + vv * bz + w * cz) / det;
    (t > tmin && t < tmax).then_some(t)
}

/// Float-float arithmetic of `kd_refine_t`, operation for operation (Rust never fuses or flushes).
mod ff {
    pub type Ff = (f32, f32);
    pub fn two_sum(a: f32, b: f32) -> Ff {
        let s = a + b;
        let v = s - a;
        (s, (a - (s - v)) + (b - v))
    }
    fn quick(a: f32, b: f32) -> Ff {
        let s = a + b;
        (s, b - (s - a))
    }
    fn two_prod(a: f32, b: f32) -> Ff {
        let p = a * b;
        let ca = 4097.0 * a;
        let ah = ca - (ca - a);
        let al = a - ah;
        let cb = 4097.0 * b;
        let bh = cb - (cb - b);
        let bl = b - bh;
        (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
    }
    pub fn add(a: Ff, b: Ff) -> Ff {
        let s = two_sum(a.0, b.0);
        quick(s.0, s.1 + (a.1 + b.1))
    }
    pub fn mul(a: Ff, b: Ff) -> Ff {
        let p = two_prod(a.0, b.0);
        quick(p.0, p.1 + (a.0 * b.1 + a.1 * b.0))
    }
    pub fn neg(a: Ff) -> Ff {
        (-a.0, -a.1)
    }
}

/// The closest hit's distance recomputed in float-float from the triangle's plane (KD_REFINE_T).
fn refine_t(mesh: &Mesh, prim: u32, o: Vec3, d: Vec3, t: f32) -> f32 {
    let [a, b, c] = mesh.tri(prim as usize);
    let m = a.abs().max(b.abs()).max(c.abs().max(o.abs().max(d.abs())));
    if !(m.max_element() < 1_099_511_627_776.0) {
        return t;
    }
    let e1: [ff::Ff; 3] = std::array::from_fn(|k| ff::two_sum(b[k], -a[k]));
    let e2: [ff::Ff; 3] = std::array::from_fn(|k| ff::two_sum(c[k], -a[k]));
    let w: [ff::Ff; 3] = std::array::from_fn(|k| ff::two_sum(a[k], -o[k]));
    let (mut num, mut den) = ((0.0, 0.0), (0.0, 0.0));
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let n = ff::add(ff::mul(e1[i], e2[j]), ff::neg(ff::mul(e1[j], e2[i])));
        num = ff::add(num, ff::mul(n, w[k]));
        den = ff::add(den, ff::mul(n, (d[k], 0.0)));
    }
    if den.0 == 0.0 {
        return t;
    }
    let q1 = num.0 / den.0;
    let r = ff::add(num, ff::neg(ff::mul(den, (q1, 0.0))));
    let tr = q1 + r.0 / den.0;
    if (tr - t).abs() <= 0.5 * t.abs() {
        tr
    } else {
        t
    }
}

/// Closest hit (or any hit) of the ray in (tmin, tmax).
pub fn trace(tree: &KdTree, mesh: &Mesh, o: Vec3, d: Vec3, tmin: f32, tmax: f32, any_hit: bool) -> TraceResult {
    let Some(root) = tree.bounds else { return TraceResult::Miss };
    let (mut t0, mut t1) = (tmin, tmax);
    let mut inv = Vec3::ZERO;
    for k in 0..3 {
        let (lo, hi) = (root.min[k], root.max[k]);
        if d[k] == 0.0 {
            if o[k] < lo || o[k] > hi {
                return TraceResult::Miss;
            }
        } else {
            inv[k] = 1.0 / d[k];
            let mut ta = (lo - o[k]) * inv[k];
            let mut tb = (hi - o[k]) * inv[k];
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta - ta.abs() * SLACK);
            t1 = t1.min(tb + tb.abs() * SLACK);
        }
    }
    if !(t0 <= t1) {
        return TraceResult::Miss;
    }
    let p = pre(d);
    let mut stack: Vec<(u32, f32, f32)> = Vec::with_capacity(64);
    let (mut node, mut tn, mut tf) = (0u32, t0, t1);
    let mut closest = tmax;
    let mut hit: Option<u32> = None;
    for _ in 0..(1u32 << 22) {
        let Some(&nd) = tree.nodes.get(node as usize) else { return TraceResult::Fault };
        let mut next = None;
        if !nd.is_leaf() {
            let axis = nd.axis();
            let below = nd.below_child();
            let split = nd.split();
            let (oa, da) = (o[axis], d[axis]);
            let below_first = oa < split || (oa == split && da <= 0.0);
            let (near, far) = if below_first { (below, below + 1) } else { (below + 1, below) };
            let (mut near_t1, mut far_t0) = (tf, tn);
            let (go_near, go_far);
            if da == 0.0 {
                go_near = true;
                go_far = oa == split;
            } else {
                let tp = (split - oa) * inv[axis];
                let s = tp.abs() * SLACK;
                if tp <= 0.0 {
                    go_near = true;
                    go_far = false;
                } else {
                    near_t1 = tf.min(tp + s);
                    far_t0 = tn.max(tp - s);
                    go_near = near_t1 >= tn;
                    go_far = far_t0 <= tf;
                }
            }
            if go_near && go_far {
                if stack.len() >= 64 {
                    return TraceResult::Fault;
                }
                stack.push((far, far_t0, tf));
                next = Some((near, tn, near_t1));
            } else if go_near {
                next = Some((near, tn, near_t1));
            } else if go_far {
                next = Some((far, far_t0, tf));
            }
        } else {
            let (f, c) = (nd.first_ref() as usize, nd.ref_count() as usize);
            if f > tree.refs.len() || c > tree.refs.len() - f {
                return TraceResult::Fault;
            }
            for &prim in &tree.refs[f..f + c] {
                if prim as usize >= mesh.triangle_count() {
                    return TraceResult::Fault;
                }
                if let Some(t) = intersect(o, &p, mesh.tri(prim as usize), tmin, closest) {
                    closest = t;
                    hit = Some(prim);
                    if any_hit {
                        return TraceResult::Hit { prim, t };
                    }
                }
            }
        }
        if let Some((n, a, b)) = next {
            node = n;
            tn = a;
            tf = b;
            continue;
        }
        loop {
            match stack.pop() {
                Some((n, a, b)) if a <= closest => {
                    node = n;
                    tn = a;
                    tf = b;
                    break;
                }
                Some(_) => continue,
                None => {
                    return match hit {
                        Some(prim) => TraceResult::Hit { prim, t: refine_t(mesh, prim, o, d, closest) },
                        None => TraceResult::Miss,
                    }
                }
            }
        }
    }
    TraceResult::Fault
}
