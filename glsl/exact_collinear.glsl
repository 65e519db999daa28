// exact_collinear.glsl: the zero-area rule of src/scene/exact.rs (a triangle is dropped iff its three
// vertices are collinear in exact arithmetic), decided without f64 and without trusting denormals or
// fused multiply-adds:
// 1. a filter in f32 for triangles whose coordinates are 0 or of magnitude in [2^-40, 2^51). There every
//    coordinate is a multiple of 2^-63, so every nonzero edge component is a normal f32 >= 2^-63 and
//    every nonzero product of two is a normal f32 >= 2^-126 below 2^104: nothing is flushed and nothing
//    overflows. A cross-product component n = p1 - p2 is then certainly zero when both products are
//    zero (a product is zero only if an edge component is, and that is exact), and certainly nonzero
//    when |n| * 2^21 > |p1| + |p2| (its rounding error is below 3.01 eps (|p1| + |p2|), eps = 2^-24);
// 2. anything else (slivers, far or tiny coordinates, denormals): the orientation determinants
//    ax by - ax cy + bx cy - bx ay + cx ay - cx by of the three coordinate planes summed exactly in
//    integers from the f32 bits (each product is m1 m2 2^(e1 + e2 - 298) with 24-bit significands).
#ifndef KD_EXACT_COLLINEAR_GLSL
#define KD_EXACT_COLLINEAR_GLSL

// 576 bits: the 6 products of one determinant span bits 0 .. 554 (exponents -298 .. 208, 48-bit
// significands), plus carries
#define KD_ACC_WORDS 18u

// x = m * 2^(e - 149) with m < 2^24 (denormals: e = 0)
void kd_decode(float x, out uint m, out uint e) {
    uint u = floatBitsToUint(x) & 0x7FFFFFFFu;
    uint be = u >> 23;
    m = (u & 0x7FFFFFu) | (be != 0u ? 0x800000u : 0u);
    e = be != 0u ? be - 1u : 0u;
}

// ax by - ax cy + bx cy - bx ay + cx ay - cx by == 0, exactly: positive and negative terms are summed
// into two fixed-point accumulators, equal iff the determinant is zero
bool kd_orient_zero_exact(float ax, float ay, float bx, float by, float cx, float cy) {
    float u[6] = float[6](ax, ax, bx, bx, cx, cx);
    float v[6] = float[6](by, cy, cy, ay, ay, by);
    uint acc[2u * KD_ACC_WORDS];
    for (uint k = 0u; k < 2u * KD_ACC_WORDS; ++k) acc[k] = 0u;
    for (uint k = 0u; k < 6u; ++k) {
        uint m1, e1, m2, e2;
        kd_decode(u[k], m1, e1);
        kd_decode(v[k], m2, e2);
        if (m1 == 0u || m2 == 0u) continue;
        uint hi, lo;
        umulExtended(m1, m2, hi, lo);
        bool neg = (((floatBitsToUint(u[k]) ^ floatBitsToUint(v[k])) >> 31) != 0u) != ((k & 1u) != 0u);
        uint base = neg ? KD_ACC_WORDS : 0u;
        uint s = e1 + e2, w = s >> 5, b = s & 31u;
        uint w0 = lo << b;
        uint w1 = b == 0u ? hi : (hi << b) | (lo >> (32u - b));
        uint w2 = b == 0u ? 0u : hi >> (32u - b);
        uint carry = 0u;
        for (uint j = w; j < KD_ACC_WORDS; ++j) {
            uint x = j == w ? w0 : (j == w + 1u ? w1 : (j == w + 2u ? w2 : 0u));
            if (j > w + 2u && carry == 0u) break;
            uint c1, c2;
            uint t = uaddCarry(acc[base + j], x, c1);
            acc[base + j] = uaddCarry(t, carry, c2);
            carry = c1 + c2;
        }
    }
    for (uint k = 0u; k < KD_ACC_WORDS; ++k) {
        if (acc[k] != acc[KD_ACC_WORDS + k]) return false;
    }
    return true;
}

// every coordinate 0 or of magnitude in [2^-40, 2^51) (biased exponents 87 .. 177)
bool kd_tame(vec3 v) {
    uvec3 u = floatBitsToUint(v) & 0x7FFFFFFFu;
    uvec3 e = u >> 23;
    return all(bvec3(u.x == 0u || (e.x >= 87u && e.x <= 177u), u.y == 0u || (e.y >= 87u && e.y <= 177u),
                     u.z == 0u || (e.z >= 87u && e.z <= 177u)));
}

// 0: the component p1 - p2 is zero, 1: it is nonzero, 2: undecided (for tame vertices only)
uint kd_cross_filter(float p1, float p2) {
    if (p1 == 0.0 && p2 == 0.0) return 0u;
    precise float n = p1 - p2;
    precise float s = abs(p1) + abs(p2);
    precise float n21 = abs(n) * 2097152.0;
    return n21 > s ? 1u : 2u;
}

bool kd_collinear(vec3 a, vec3 b, vec3 c) {
    if (kd_tame(a) && kd_tame(b) && kd_tame(c)) {
        precise vec3 e1 = b - a;
        precise vec3 e2 = c - a;
        precise float xa = e1.y * e2.z, xb = e1.z * e2.y;
        precise float ya = e1.z * e2.x, yb = e1.x * e2.z;
        precise float za = e1.x * e2.y, zb = e1.y * e2.x;
        uvec3 f = uvec3(kd_cross_filter(xa, xb), kd_cross_filter(ya, yb), kd_cross_filter(za, zb));
        if (any(equal(f, uvec3(1u)))) return false;
        if (all(equal(f, uvec3(0u)))) return true;
    }
    return kd_orient_zero_exact(a.y, a.z, b.y, b.z, c.y, c.z) && kd_orient_zero_exact(a.z, a.x, b.z, b.x, c.z, c.x)
        && kd_orient_zero_exact(a.x, a.y, b.x, b.y, c.x, c.y);
}

#endif
