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
    let t = (u * p.sz * a[p.kz] + vv * p.sz * b[p.kz] + w * p.sz * c[p.kz]) / det;
    (t > tmin && t < tmax).then_some(t)
}

/// The closest hit's distance recomputed in f64 from the triangle's plane (KD_REFINE_T_F64).
fn refine_t(mesh: &Mesh, prim: u32, o: Vec3, d: Vec3, t: f32) -> f32 {
    let [a, b, c] = mesh.tri_f64(prim as usize);
    let n = (b - a).cross(c - a);
    let den = n.dot(d.as_dvec3());
    if den != 0.0 {
        (n.dot(a - o.as_dvec3()) / den) as f32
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
