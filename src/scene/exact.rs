//! The zero-area rule, exact: a triangle is dropped iff its three f32 vertices are collinear in real
//! arithmetic. Every builder, the reference and scene validation use this function; the GPU prep pass
//! (glsl/exact.glsl) decides the same rule with an f32 filter and integer arithmetic instead, so the
//! two are independent implementations of one rule.
//!
//! The vertices are collinear iff the cross product of two edges is zero, i.e. iff each of its three
//! components, the 2D orientation determinant `ax*by - ax*cy + bx*cy - bx*ay + cx*ay - cx*by` of one
//! coordinate plane, is zero. A product of two f32 values is exact in f64 (48 significant bits, and
//! 2^-298 .. 2^256 lies inside f64's normal range, denormal inputs included), and the sum of the six
//! exact products is formed exactly as a nonoverlapping expansion (Shewchuk 1997, Grow-Expansion with
//! two-sum), which is zero iff all its components are zero.

/// Knuth's two-sum: `s + e == a + b` exactly (round to nearest, no overflow).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Whether the six exact products sum to exactly zero.
fn sum_is_zero(terms: [f64; 6]) -> bool {
    let mut h = [0.0f64; 6];
    for (n, &t) in terms.iter().enumerate() {
        let mut q = t;
        for hj in h.iter_mut().take(n) {
            let (s, e) = two_sum(q, *hj);
            *hj = e;
            q = s;
        }
        h[n] = q;
    }
    h.iter().all(|&x| x == 0.0)
}

/// The orientation determinant of (a, b, c) in the plane of coordinates (i, j) is exactly zero.
fn orient_zero(a: [f32; 3], b: [f32; 3], c: [f32; 3], i: usize, j: usize) -> bool {
    let p = |u: f32, v: f32| u as f64 * v as f64;
    sum_is_zero([p(a[i], b[j]), -p(a[i], c[j]), p(b[i], c[j]), -p(b[i], a[j]), p(c[i], a[j]), -p(c[i], b[j])])
}

/// Whether the three vertices (finite f32) are collinear (or coincide) in exact arithmetic.
pub fn collinear(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> bool {
    orient_zero(a, b, c, 0, 1) && orient_zero(a, b, c, 1, 2) && orient_zero(a, b, c, 2, 0)
}

#[cfg(test)]
mod tests {
    use super::collinear;

    #[test]
    fn the_rule_on_hand_made_cases() {
        let t = 1.0e-45f32; // the smallest denormal
        assert!(collinear([0.0; 3], [t, t, 0.0], [2.0 * t, 2.0 * t, 0.0]));
        assert!(!collinear([0.0; 3], [t, t, 0.0], [2.0 * t, 3.0 * t, 0.0]));
        let m = f32::MAX;
        assert!(collinear([-m, -m, -m], [0.0; 3], [m, m, m]));
        assert!(!collinear([-m, -m, -m], [0.0; 3], [m, m, f32::from_bits(m.to_bits() - 1)]));
        assert!(collinear([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [5.0, -7.0, 1.0e30]));
    }
}
