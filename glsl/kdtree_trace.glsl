// kdtree_trace.glsl: kd-tree traversal and watertight ray/triangle intersection, for the built-in ray cast
// and for an engine's own shaders.
//
// Bindings (override the set and first binding with KD_SET / KD_BINDING before including):
//   KD_BINDING + 0: tree     { KdHeader header; KdNode nodes[]; }
//   KD_BINDING + 1: leaf refs{ uint refs[]; }              triangle ids referenced by leaves
//   KD_BINDING + 2: vertices { float verts[]; }            xyz per vertex, tightly packed
//   KD_BINDING + 3: indices  { uint idx[]; }               three per triangle
//   with KD_LEAF_TRIS, KD_LEAF_TRIS_BINDING (default KD_BINDING + 4): leaf triangles { uvec4 [] }
//                   three cells per leaf reference (leaf_tris.comp), read by the leaves instead of
//                   refs -> indices -> vertices (13 scattered loads a test, against 3 contiguous)
//   with KD_LEAF_BOXES (and KD_LEAF_TRIS), KD_BOXES_BINDING (default KD_BINDING + 5): leaf boxes
//                   { uvec4 [] }, two cells a node (leaf_boxes.comp), each leaf's box of its
//                   triangles, tested before them
//
// Robustness (why the code looks the way it does):
// * intersection is Woop, Benthin and Wald (2013), with `precise` so fused multiply-adds cannot make the
//   two triangles on a shared edge disagree;
// * a split plane parallel to the ray (d == +-0) is decided by comparisons, never by 0 * inf;
// * the t-intervals of the two children overlap by a few ulps, and triangles are tested against the
//   whole ray interval, so rounding in a plane distance can only add work, never lose a hit;
// * loops are bounded (stack size, KD_MAX_STEPS, index checks), so a corrupt tree cannot hang the GPU;
// * the shear constants are correctly rounded quotients computed from the bits in integer arithmetic
//   (`kd_div_rn`): approximate f32 division would tilt rays through edges, and f64 is missing on many
//   devices (the include needs no optional feature);
// * with KD_REFINE_T defined, the closest hit's distance is recomputed in float-float (`kd_refine_t`):
//   f32 t has an absolute error of about eps * |vertex - origin|, which is large relative to t when
//   the origin is close to the triangle's plane.
#ifndef KD_TRACE_GLSL
#define KD_TRACE_GLSL
#include "common.glsl"

#ifndef KD_SET
#define KD_SET 0
#endif
#ifndef KD_BINDING
#define KD_BINDING 0
#endif

layout(std430, set = KD_SET, binding = KD_BINDING + 0) readonly buffer KdTreeBuf {
    KdHeader kd_header;
    KdNode kd_nodes[];
};
layout(std430, set = KD_SET, binding = KD_BINDING + 1) readonly buffer KdRefBuf { uint kd_refs[]; };
layout(std430, set = KD_SET, binding = KD_BINDING + 2) readonly buffer KdVertBuf { float kd_verts[]; };
layout(std430, set = KD_SET, binding = KD_BINDING + 3) readonly buffer KdIndexBuf { uint kd_indices[]; };
#ifdef KD_LEAF_TRIS
// the leaf-ordered triangles (leaf_tris.comp): reference j's vertices at 3j .. 3j + 2 (float bits),
// its triangle id in the first cell's w; leaves read them instead of refs -> indices -> vertices
#ifndef KD_LEAF_TRIS_BINDING
#define KD_LEAF_TRIS_BINDING (KD_BINDING + 4)
#endif
layout(std430, set = KD_SET, binding = KD_LEAF_TRIS_BINDING) readonly buffer KdLeafTriBuf { uvec4 kd_leaf_tris[]; };
#endif
#ifdef KD_WIDE
// (the benchmark's ablation `trace=wide`, one-mesh trees only) each node's record with its two
// children's, 32 bytes a node (wide_nodes.comp): a ray moving to a child of the node it loaded
// last finds the child's record in registers, so a descent loads a record every second level
#ifndef KD_WIDE_BINDING
#define KD_WIDE_BINDING (KD_BINDING + 5)
#endif
#ifdef KD_STACK_RECORD
#error "KD_WIDE and KD_STACK_RECORD are two answers to one question: one at a time"
#endif
layout(std430, set = KD_SET, binding = KD_WIDE_BINDING) readonly buffer KdWideBuf { uvec4 kd_wide[]; };
#endif

#ifdef KD_LEAF_BOXES
// (what the built-in trace ships on GPUs, `Tuning::leaf_boxes`; one-mesh trees) each leaf's box,
// the bounds of its triangles, 32 bytes a node (leaf_boxes.comp): a ray whose stretch through the
// leaf's cell (and before its closest hit) misses the box skips the leaf's tests
#ifndef KD_BOXES_BINDING
#define KD_BOXES_BINDING (KD_BINDING + 5)
#endif
#ifdef KD_WIDE
#error "KD_LEAF_BOXES and KD_WIDE bind the same slot: one at a time"
#endif
layout(std430, set = KD_SET, binding = KD_BOXES_BINDING) readonly buffer KdBoxBuf { uvec4 kd_boxes[]; };
#endif


// relative slack added to plane distances (about 8 ulp)
#define KD_T_SLACK (1.0 / 1048576.0)

// One tree of the bound buffers: the whole of them (kd_root_view), or one mesh of a mesh set
// (kdtree_instances.glsl), whose node, reference, triangle and vertex ids are offsets from its bases.
struct KdView {
    vec3 bmin;
    uint node_base;
    vec3 bmax;
    uint node_count;
    uint ref_base;
    uint ref_count;
    uint tri_base;
    uint tri_count;
    uint vert_base;
};

KdView kd_root_view() {
    return KdView(kd_header.bmin.xyz, 0u, kd_header.bmax.xyz, kd_header.node_count, 0u, kd_header.ref_count, 0u,
                  kd_header.tri_count, 0u);
}

vec3 kd_vertex(uint i) {
    return vec3(kd_verts[3u * i], kd_verts[3u * i + 1u], kd_verts[3u * i + 2u]);
}

void kd_triangle_in(KdView v, uint prim, out vec3 a, out vec3 b, out vec3 c) {
    uint t = 3u * (v.tri_base + prim);
    a = kd_vertex(v.vert_base + kd_indices[t]);
    b = kd_vertex(v.vert_base + kd_indices[t + 1u]);
    c = kd_vertex(v.vert_base + kd_indices[t + 2u]);
}

void kd_triangle(uint prim, out vec3 a, out vec3 b, out vec3 c) {
    a = kd_vertex(kd_indices[3u * prim]);
    b = kd_vertex(kd_indices[3u * prim + 1u]);
    c = kd_vertex(kd_indices[3u * prim + 2u]);
}

// x / y rounded to nearest even, as IEEE division (denormal results included), from the bits: f32
// division may be approximate (2.5 ulp in Vulkan, and it is on NVIDIA) and flush denormals. For finite
// x and finite nonzero y; anything else is left to the hardware division.
//
// Normal operands with a normal quotient (every ray direction but the most extreme) take the fast
// path: the hardware quotient of the two significands as an estimate m, corrected with the exact
// integer remainder N - m * my until it lies in [0, my), then rounded from it. Everything else, and
// an estimate more than 8 ulps off, takes restoring division over all 24 bits.
float kd_div_rn(float x, float y) {
    uint ux = floatBitsToUint(x), uy = floatBitsToUint(y);
    uint sign = (ux ^ uy) & 0x80000000u;
    uint ax = ux & 0x7FFFFFFFu, ay = uy & 0x7FFFFFFFu;
    if (ax >= 0x7F800000u || ay >= 0x7F800000u || ay == 0u) return x / y;
    if (ax == 0u) return uintBitsToFloat(sign);
    // significands normalized to [2^23, 2^24): value = m * 2^(e - 150)
    int ex = int(ax >> 23), ey = int(ay >> 23);
    uint mx = ax & 0x7FFFFFu, my = ay & 0x7FFFFFu;
    if (ex != 0 && ey != 0) {
        mx |= 0x800000u;
        my |= 0x800000u;
        int be = ex - ey + 127;  // biased exponent of the result, for mx2 / my in [1, 2)
        uint mx2 = mx;
        if (mx < my) { mx2 <<= 1; be -= 1; }
        if (be >= 1 && be <= 254) {
            // the quotient's significand: (mx2 * 2^23) / my in [2^23, 2^24), estimated in f32 (both
            // significands are exact floats); the remainder R = mx2 * 2^23 - m * my is exact in the low
            // 32 bits while |R| < 2^31 (the estimate within 128 ulps)
            float qf = float(mx2) / float(my);
            uint m = uint(qf * 8388608.0);
#ifdef KD_DIV_TEST_SKEW
            m += (mx ^ my) % 9u - 4u;  // tests: an estimate up to 4 ulps off either way
#endif
            int R = int((mx2 << 23) - m * my);
            for (int k = 0; k < 8 && R < 0; ++k) { m -= 1u; R += int(my); }
            for (int k = 0; k < 8 && R >= int(my); ++k) { m += 1u; R -= int(my); }
            if (R >= 0 && R < int(my)) {
                uint r2 = uint(R) << 1;
                // m carrying into 2^24 moves into the exponent field: the encoding rounds correctly
                m += (r2 > my || (r2 == my && (m & 1u) != 0u)) ? 1u : 0u;
                return uintBitsToFloat(sign | ((uint(be - 1) << 23) + m));
            }
        }
        mx &= 0x7FFFFFu;
        my &= 0x7FFFFFu;
    }
    if (ex == 0) { int sh = 23 - findMSB(mx); mx <<= uint(sh); ex = 1 - sh; } else { mx |= 0x800000u; }
    if (ey == 0) { int sh = 23 - findMSB(my); my <<= uint(sh); ey = 1 - sh; } else { my |= 0x800000u; }
    int eq = ex - ey;  // quotient = (mx / my) * 2^eq, mx / my in [1/2, 2)
    if (mx < my) { mx <<= 1; eq -= 1; }
    // 24 quotient bits; after the loop r = 2 * remainder, so r vs my compares the rest with a half ulp
    uint q = 0u, r = mx;
    for (int i = 0; i < 24; ++i) {
        q <<= 1;
        if (r >= my) { r -= my; q |= 1u; }
        r <<= 1;
    }
    int be = eq + 127;  // biased exponent of the result
    if (be >= 255) return uintBitsToFloat(sign | 0x7F800000u);
    if (be >= 1) {
        // q carrying into 2^24 moves into the exponent field: the encoding rounds correctly
        q += (r > my || (r == my && (q & 1u) != 0u)) ? 1u : 0u;
        return uintBitsToFloat(sign | ((uint(be - 1) << 23) + q));
    }
    // a denormal result: q * 2^(be - 1) in units of 2^-149, rounded to an integer
    uint k = uint(1 - be);
    if (k > 24u) return uintBitsToFloat(sign);
    uint kept = q >> k;
    bool half_bit = ((q >> (k - 1u)) & 1u) != 0u;
    bool sticky = (q & ((1u << (k - 1u)) - 1u)) != 0u || r != 0u;
    kept += (half_bit && (sticky || (kept & 1u) != 0u)) ? 1u : 0u;
    return uintBitsToFloat(sign | kept);
}

// A vector's component by an axis known only at run time (a node's split axis, a ray's shear
// axes), picked by selects: `v[k]` with a run-time k needs the vector in an addressable variable,
// which drivers may place in local memory (a load an access, on each interior step's chain); the
// selects keep every vector in registers and move no bits (BENCHMARKS.md, forty-first session).
float kd_pick(vec3 v, uint k) { return k == 0u ? v.x : (k == 1u ? v.y : v.z); }
// (the f64 kernel indexes, `v[k]`: there the selects measured slower, BENCHMARKS.md forty-second
// session, and its SPIR-V stays the one measured before)
#ifdef KD_F64
#define KD_PICK(v, k) (v)[k]
#else
#define KD_PICK(v, k) kd_pick(v, k)
#endif

// Per-ray constants of the watertight test.
struct KdRayPre {
    uint kx, ky, kz;
    float sx, sy, sz;
};

KdRayPre kd_ray_pre(vec3 d) {
    KdRayPre p;
    vec3 ad = abs(d);
    p.kz = (ad.x >= ad.y) ? ((ad.x >= ad.z) ? 0u : 2u) : ((ad.y >= ad.z) ? 1u : 2u);
    p.kx = (p.kz + 1u) % 3u;
    p.ky = (p.kx + 1u) % 3u;
    if (KD_PICK(d, p.kz) < 0.0) { uint t = p.kx; p.kx = p.ky; p.ky = t; }
    // correctly rounded on every driver, so a ray through an edge is sheared identically everywhere
    // (the CPU twin and the reference use IEEE division)
#if defined(KD_HW_DIV)
    // (benchmark ablation: what the exact division costs)
    p.sx = KD_PICK(d, p.kx) / KD_PICK(d, p.kz);
    p.sy = KD_PICK(d, p.ky) / KD_PICK(d, p.kz);
    p.sz = 1.0 / KD_PICK(d, p.kz);
#elif defined(KD_F64)
    // (benchmark ablation, needs shaderFloat64: an f64 quotient rounded once to f32 is the correctly
    // rounded f32 quotient, the same bits as kd_div_rn)
    double dz = double(KD_PICK(d, p.kz));
    p.sx = float(double(KD_PICK(d, p.kx)) / dz);
    p.sy = float(double(KD_PICK(d, p.ky)) / dz);
    p.sz = float(1.0lf / dz);
#else
    p.sx = kd_div_rn(KD_PICK(d, p.kx), KD_PICK(d, p.kz));
    p.sy = kd_div_rn(KD_PICK(d, p.ky), KD_PICK(d, p.kz));
    p.sz = kd_div_rn(1.0, KD_PICK(d, p.kz));
#endif
    return p;
}

// Watertight ray/triangle test; on a hit in (tmin, tmax) returns true with t and barycentrics.
// det > 0: the triangle is counter-clockwise seen from the ray's origin (its normal (v1 - v0) x (v2 - v0)
// faces the origin): a front face; `cull_back` skips the others.
bool kd_intersect_cull(vec3 o, KdRayPre p, vec3 v0, vec3 v1, vec3 v2, float tmin, float tmax, bool cull_back,
                       out float t, out vec2 uv) {
    precise vec3 A = v0 - o;
    precise vec3 B = v1 - o;
    precise vec3 C = v2 - o;
    precise float ax = KD_PICK(A, p.kx) - p.sx * KD_PICK(A, p.kz);
    precise float ay = KD_PICK(A, p.ky) - p.sy * KD_PICK(A, p.kz);
    precise float bx = KD_PICK(B, p.kx) - p.sx * KD_PICK(B, p.kz);
    precise float by = KD_PICK(B, p.ky) - p.sy * KD_PICK(B, p.kz);
    precise float cx = KD_PICK(C, p.kx) - p.sx * KD_PICK(C, p.kz);
    precise float cy = KD_PICK(C, p.ky) - p.sy * KD_PICK(C, p.kz);
    precise float U = cx * by - cy * bx;
    precise float V = ax * cy - ay * cx;
    precise float W = bx * ay - by * ax;
    if ((U < 0.0 || V < 0.0 || W < 0.0) && (U > 0.0 || V > 0.0 || W > 0.0)) return false;
    precise float det = U + V + W;
    if (det == 0.0 || (cull_back && det < 0.0)) return false;
    precise float az = p.sz * KD_PICK(A, p.kz);
    precise float bz = p.sz * KD_PICK(B, p.kz);
    precise float cz = p.sz * KD_PICK(C, p.kz);
    precise float T = U * az + V * bz + W * cz;
    t = T / det;
    if (!(t > tmin && t < tmax)) return false;
    uv = vec2(V / det, W / det);
    return true;
}

bool kd_intersect(vec3 o, KdRayPre p, vec3 v0, vec3 v1, vec3 v2, float tmin, float tmax, out float t, out vec2 uv) {
    return kd_intersect_cull(o, p, v0, v1, v2, tmin, tmax, false, t, uv);
}

#ifdef KD_REFINE_T
// Float-float (hi + lo) arithmetic from + - * alone, `precise` so no fused multiply-add changes a
// rounding: Knuth's two-sum, Dekker's two-product with Veltkamp's split (exact without overflow; a
// flushed denormal low part only loses accuracy far below what the refinement needs).
vec2 kd_ff_two_sum(float a, float b) {
    precise float s = a + b;
    precise float v = s - a;
    precise float e = (a - (s - v)) + (b - v);
    return vec2(s, e);
}
vec2 kd_ff_quick(float a, float b) {
    precise float s = a + b;
    precise float e = b - (s - a);
    return vec2(s, e);
}
vec2 kd_ff_two_prod(float a, float b) {
    precise float p = a * b;
    precise float ca = 4097.0 * a;
    precise float ah = ca - (ca - a);
    precise float al = a - ah;
    precise float cb = 4097.0 * b;
    precise float bh = cb - (cb - b);
    precise float bl = b - bh;
    precise float e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    return vec2(p, e);
}
vec2 kd_ff_add(vec2 a, vec2 b) {
    vec2 s = kd_ff_two_sum(a.x, b.x);
    precise float lo = s.y + (a.y + b.y);
    return kd_ff_quick(s.x, lo);
}
vec2 kd_ff_mul(vec2 a, vec2 b) {
    vec2 p = kd_ff_two_prod(a.x, b.x);
    precise float lo = p.y + (a.x * b.y + a.y * b.x);
    return kd_ff_quick(p.x, lo);
}
vec2 kd_ff_neg(vec2 a) { return -a; }

// The refinement's core: n . w / n . d with n = e1 x e2 in float-float, divided with correctly
// rounded quotients (e1, e2: the triangle's edges from its first vertex, w: that vertex minus the
// origin, all float-float); t where it strays by more than half.
float kd_refine_core(vec2 e1[3], vec2 e2[3], vec2 w[3], vec3 d, float t) {
    vec2 num = vec2(0.0), den = vec2(0.0);
    for (uint k = 0u; k < 3u; ++k) {
        uint i = (k + 1u) % 3u, j = (k + 2u) % 3u;
        vec2 n = kd_ff_add(kd_ff_mul(e1[i], e2[j]), kd_ff_neg(kd_ff_mul(e1[j], e2[i])));
        num = kd_ff_add(num, kd_ff_mul(n, w[k]));
        den = kd_ff_add(den, kd_ff_mul(n, vec2(KD_PICK(d, k), 0.0)));
    }
    if (den.x == 0.0) return t;
    float q1 = kd_div_rn(num.x, den.x);
    vec2 r = kd_ff_add(num, kd_ff_neg(kd_ff_mul(den, vec2(q1, 0.0))));
    precise float tr = q1 + kd_div_rn(r.x, den.x);
    return abs(tr - t) <= 0.5 * abs(t) ? tr : t;
}

// The closest hit's distance from the triangle's plane, n . (a - o) / n . d with n = (b - a) x (c - a),
// in float-float, divided with correctly rounded quotients: the same bits as the CPU twin. Coordinates
// of 2^40 or more keep the f32 t (the float-float products could overflow), as does a result that
// strays from it by more than half (no such hit exists: a guard, not a rule).
float kd_refine_t(KdView view, vec3 o, vec3 d, uint prim, float t) {
    vec3 a, b, c;
    kd_triangle_in(view, prim, a, b, c);
#ifdef KD_F64
    // (benchmark ablation, needs shaderFloat64: the refinement of the f64 builds before issue 16, in
    // double precision; not bit-equal to the float-float one)
    precise dvec3 de1 = dvec3(b) - dvec3(a);
    precise dvec3 de2 = dvec3(c) - dvec3(a);
    precise dvec3 dn = cross(de1, de2);
    precise double dnum = dot(dn, dvec3(a) - dvec3(o));
    precise double dden = dot(dn, dvec3(d));
    return dden != 0.0lf ? float(dnum / dden) : t;
#else
    vec3 m = max(max(abs(a), abs(b)), max(abs(c), max(abs(o), abs(d))));
    if (!(max(m.x, max(m.y, m.z)) < 1099511627776.0)) return t;
    vec2 e1[3], e2[3], w[3];
    for (uint k = 0u; k < 3u; ++k) {
        e1[k] = kd_ff_two_sum(KD_PICK(b, k), -KD_PICK(a, k));
        e2[k] = kd_ff_two_sum(KD_PICK(c, k), -KD_PICK(a, k));
        w[k] = kd_ff_two_sum(KD_PICK(a, k), -KD_PICK(o, k));
    }
    return kd_refine_core(e1, e2, w, d, t);
#endif
}

// The same for a triangle given in float-float coordinates (a two-level scene's triangle moved to
// world space in float-float, kdtree_instances.glsl), against the world ray (o, d).
float kd_refine_t_ff(vec3 o, vec3 d, vec2 a[3], vec2 b[3], vec2 c[3], float t) {
    vec3 od = max(abs(o), abs(d));
    float m = max(max(od.x, od.y), od.z);
    for (uint k = 0u; k < 3u; ++k) m = max(m, max(abs(a[k].x), max(abs(b[k].x), abs(c[k].x))));
    if (!(m < 1099511627776.0)) return t;
    vec2 e1[3], e2[3], w[3];
    for (uint k = 0u; k < 3u; ++k) {
        e1[k] = kd_ff_add(b[k], kd_ff_neg(a[k]));
        e2[k] = kd_ff_add(c[k], kd_ff_neg(a[k]));
        w[k] = kd_ff_add(a[k], vec2(-KD_PICK(o, k), 0.0));
    }
    return kd_refine_core(e1, e2, w, d, t);
}
#endif

#ifdef KD_COUNT
// the benchmark's profile: interior steps, leaves visited, triangle tests, and in w the deepest
// stack (low 8 bits) and the node records loaded (above them) of the last kd_trace call
uvec4 kd_count = uvec4(0u);
#define KD_COUNT_ADD(c, n) kd_count.c += (n)
#define KD_COUNT_STACK(n) kd_count.w = max(kd_count.w & 255u, (n)) | (kd_count.w & ~255u)
#define KD_COUNT_LOAD kd_count.w += 256u
#else
#define KD_COUNT_ADD(c, n)
#define KD_COUNT_STACK(n)
#define KD_COUNT_LOAD
#endif

// A node's record by its index in the view: from kd_nodes, or with KD_WIDE from the registers
// where it is a child of the node loaded last (`wc_below`, `wc`: that node's children's records),
// else from kd_wide, keeping the loaded node's children's records for the next move.
#ifdef KD_WIDE
KdNode kd_fetch_wide(KdView view, uint idx, inout uint wc_below, inout uvec4 wc) {
    if (idx == wc_below) return KdNode(wc.x, wc.y);
    if (idx == wc_below + 1u) return KdNode(wc.z, wc.w);
    uint c = 2u * (view.node_base + idx);
    uvec4 w0 = kd_wide[c], w1 = kd_wide[c + 1u];
    KD_COUNT_LOAD;
    KdNode nd = KdNode(w0.x, w0.y);
    if ((nd.b & 3u) != KD_LEAF) {
        wc_below = nd.b >> 2;
        wc = uvec4(w0.zw, w1.xy);
    }
    return nd;
}
#define KD_FETCH(idx) kd_fetch_wide(view, (idx), wc_below, wc)
#elif defined(KD_LEAF_BOXES)
// (the index of the node loaded last kept: its box is the leaf's)
KdNode kd_fetch_at(KdView view, uint idx, out uint at) {
    KD_COUNT_LOAD;
    at = idx;
    return kd_nodes[view.node_base + idx];
}
#define KD_FETCH(idx) kd_fetch_at(view, (idx), cur_node)
#else
KdNode kd_fetch(KdView view, uint idx) {
    KD_COUNT_LOAD;
    return kd_nodes[view.node_base + idx];
}
#define KD_FETCH(idx) kd_fetch(view, (idx))
#endif

// The loop's shape. By default a ray descends interior nodes down to a leaf before testing it (Aila
// and Laine's "while-while"), so a warp tests its leaves together; with KD_IF_IF one node an
// iteration ("if-if": a warp's rays at interior nodes and those in leaves take both branches in
// turn; the benchmark's ablation). Both visit the same nodes in the same order: the same hits, bit
// for bit. (BENCHMARKS.md, eighth session: while-while 29-37% faster on lavapipe.)
// A node's record is loaded where the ray moves to it (KD_NEXT: on with `nd` set); where a ray
// visits both children the far child's index goes on the stack and the pop loads its record.
// With KD_STACK_RECORD (the benchmark's ablation `trace=stacked`) both children's records are
// loaded at once and the far one's goes on the stack, so a pop loads nothing: a shorter chain of
// dependent loads, but a fourth stack array (256 bytes more private memory an invocation) and a
// load the near-only path does not need; slower on the H200 (BENCHMARKS.md, nineteenth session).
#ifndef KD_IF_IF
#define KD_DESCEND while
#define KD_NEXT                                    \
    ++step;                                        \
    if (step >= KD_MAX_STEPS) return KD_FAULT;     \
    kind = nd.b & 3u;                              \
    continue
#define KD_NO_CHILD break
#else
#define KD_DESCEND if
#define KD_NEXT continue
#define KD_NO_CHILD
#endif

// One axis of the clip to the root cell: false where the ray misses the slab; a zero direction
// component is decided by comparison (its reciprocal 0), never by 0 * inf.
bool kd_clip_axis(float o, float d, float lo, float hi, inout float t0, inout float t1, out float inv) {
    if (d == 0.0) {
        inv = 0.0;
        return !(o < lo || o > hi);
    }
    inv = 1.0 / d;
    float ta = (lo - o) * inv;
    float tb = (hi - o) * inv;
    if (ta > tb) { float s = ta; ta = tb; tb = s; }
    t0 = max(t0, ta - abs(ta) * KD_T_SLACK);
    t1 = min(t1, tb + abs(tb) * KD_T_SLACK);
    return true;
}

// Closest (or any) hit of the ray (o, d) in (tmin, tmax) in the tree `view`. `flags`: TRACE_FLAG_ANY_HIT
// (stop at the first hit found), TRACE_FLAG_CULL_BACK (skip back faces). Returns the primitive id (the
// view's own), KD_MISS or KD_FAULT; on a hit, t and uv describe it.
uint kd_trace_view(KdView view, vec3 o, vec3 d, float tmin, float tmax, uint flags, out float t_hit,
                   out vec2 uv_hit) {
    t_hit = -1.0;
    uv_hit = vec2(0.0);
    bool any_hit = (flags & TRACE_FLAG_ANY_HIT) != 0u;
    bool cull_back = (flags & TRACE_FLAG_CULL_BACK) != 0u;
    // an empty tree (an empty mesh of a set) has an empty root cell
    if (!(view.bmin.x <= view.bmax.x) || view.node_count == 0u) return KD_MISS;
    // clip to the root cell, axis by axis; a zero direction component is decided by comparison
    float t0 = tmin, t1 = tmax;
    vec3 inv_d;
#ifdef KD_F64
    for (uint k = 0u; k < 3u; ++k) {
        float lo = view.bmin[k], hi = view.bmax[k];
        if (d[k] == 0.0) {
            if (o[k] < lo || o[k] > hi) return KD_MISS;
            inv_d[k] = 0.0;
        } else {
            inv_d[k] = 1.0 / d[k];
            float ta = (lo - o[k]) * inv_d[k];
            float tb = (hi - o[k]) * inv_d[k];
            if (ta > tb) { float s = ta; ta = tb; tb = s; }
            t0 = max(t0, ta - abs(ta) * KD_T_SLACK);
            t1 = min(t1, tb + abs(tb) * KD_T_SLACK);
        }
    }
#else
    // (an axis a call, the reciprocal written to its component: no run-time index)
    if (!kd_clip_axis(o.x, d.x, view.bmin.x, view.bmax.x, t0, t1, inv_d.x)) return KD_MISS;
    if (!kd_clip_axis(o.y, d.y, view.bmin.y, view.bmax.y, t0, t1, inv_d.y)) return KD_MISS;
    if (!kd_clip_axis(o.z, d.z, view.bmin.z, view.bmax.z, t0, t1, inv_d.z)) return KD_MISS;
#endif
    if (!(t0 <= t1)) return KD_MISS;

    KdRayPre pre = kd_ray_pre(d);
    // a pending far child: its index (KD_STACK_RECORD: its record) and interval
    uint stack_node[KD_STACK_SIZE];
#ifdef KD_STACK_RECORD
    uint stack_b[KD_STACK_SIZE];
#endif
    float stack_t0[KD_STACK_SIZE];
    float stack_t1[KD_STACK_SIZE];
    int sp = 0;
    float tn = t0, tf = t1;
    float closest = tmax;
    uint prim_hit = KD_MISS;
    uint node_count = view.node_count;
    uint ref_count = view.ref_count;
    uint tri_count = view.tri_count;

#ifdef KD_WIDE
    // (no index is 0xFFFFFFFE or 0xFFFFFFFF: indices have 30 bits)
    uint wc_below = 0xFFFFFFFEu;
    uvec4 wc = uvec4(0u);
#endif
#ifdef KD_LEAF_BOXES
    uint cur_node = 0u;
#endif
    KdNode nd = KD_FETCH(0u);  // the root (node_count > 0)
    for (uint step = 0u; step < KD_MAX_STEPS; ++step) {
        uint kind = nd.b & 3u;
        KD_DESCEND (kind != KD_LEAF) {
            KD_COUNT_ADD(x, 1u);
            uint axis = kind;
            uint below = nd.b >> 2;
            float split = uintBitsToFloat(nd.a);
            float oa = KD_PICK(o, axis), da = KD_PICK(d, axis);
            bool below_first = (oa < split) || (oa == split && da <= 0.0);
            uint near_c = below_first ? below : below + 1u;
            uint far_c = below_first ? below + 1u : below;
            bool go_near, go_far;
            float near_t1 = tf, far_t0 = tn;
            if (da == 0.0) {
                // parallel to the plane: only the side holding the origin, or both if it lies in it
                go_near = true;
                go_far = (oa == split);
            } else {
                float tp = (split - oa) * KD_PICK(inv_d, axis);
                float slack = abs(tp) * KD_T_SLACK;
                if (tp <= 0.0) {
                    go_near = true;
                    go_far = false;
                } else {
                    near_t1 = min(tf, tp + slack);
                    far_t0 = max(tn, tp - slack);
                    go_near = near_t1 >= tn;
                    go_far = far_t0 <= tf;
                }
            }
            // (below + 1 cannot wrap: below has 30 bits)
            if (go_near && go_far) {
                if (sp >= KD_STACK_SIZE || below + 1u >= node_count) return KD_FAULT;
#ifdef KD_STACK_RECORD
                KdNode far_nd = KD_FETCH(far_c);
                stack_node[sp] = far_nd.a;
                stack_b[sp] = far_nd.b;
#else
                stack_node[sp] = far_c;
#endif
                stack_t0[sp] = far_t0; stack_t1[sp] = tf; ++sp;
                KD_COUNT_STACK(uint(sp));
                nd = KD_FETCH(near_c); tf = near_t1;
                KD_NEXT;
            } else if (go_near) {
                if (near_c >= node_count) return KD_FAULT;
                nd = KD_FETCH(near_c); tf = near_t1;
                KD_NEXT;
            } else if (go_far) {
                if (far_c >= node_count) return KD_FAULT;
                nd = KD_FETCH(far_c); tn = far_t0;
                KD_NEXT;
            }
            KD_NO_CHILD;
        }
        if (kind == KD_LEAF) {
            uint first = nd.a;
            uint count = nd.b >> 2;
            if (first > ref_count || count > ref_count - first) return KD_FAULT;
            KD_COUNT_ADD(y, 1u);
#ifdef KD_LEAF_BOXES
            if (count > 0u) {
                // the ray's stretch through this cell, up to the closest hit so far, against the
                // box of the leaf's triangles (slack as for the planes: only ever more tests)
                uint bc = 2u * (view.node_base + cur_node);
                vec3 bl = uintBitsToFloat(kd_boxes[bc].xyz), bh = uintBitsToFloat(kd_boxes[bc + 1u].xyz);
                // (selects, not branches: an axis the ray is parallel to, inv_d 0, is decided by
                // comparing the origin with the box instead)
                float b0 = tn, b1 = min(tf, closest);
                bool outside = false;
                for (uint k = 0u; k < 3u; ++k) {
#ifdef KD_F64
                    // (indexed, as before the selects: this kernel's SPIR-V stays the one measured.
                    // One text of KD_PICKs serves both only at a cost: without locals the f64-free
                    // kernel's SPIR-V gains short-circuit branches, with them the f64 one changes)
                    bool par = d[k] == 0.0;
                    float ta = (bl[k] - o[k]) * inv_d[k];
                    float tb = (bh[k] - o[k]) * inv_d[k];
                    float lo = min(ta, tb), hi = max(ta, tb);
                    b0 = par ? b0 : max(b0, lo - abs(lo) * KD_T_SLACK);
                    b1 = par ? b1 : min(b1, hi + abs(hi) * KD_T_SLACK);
                    outside = outside || (par && (o[k] < bl[k] || o[k] > bh[k]));
#else
                    float ok = kd_pick(o, k), ik = kd_pick(inv_d, k), lk = kd_pick(bl, k), hk = kd_pick(bh, k);
                    bool par = kd_pick(d, k) == 0.0;
                    float ta = (lk - ok) * ik;
                    float tb = (hk - ok) * ik;
                    float lo = min(ta, tb), hi = max(ta, tb);
                    b0 = par ? b0 : max(b0, lo - abs(lo) * KD_T_SLACK);
                    b1 = par ? b1 : min(b1, hi + abs(hi) * KD_T_SLACK);
                    outside = outside || (par && (ok < lk || ok > hk));
#endif
                }
                // (a NaN, from an infinite reciprocal, compares false: the tests run)
                if (outside || b0 > b1) count = 0u;
            }
#endif
            KD_COUNT_ADD(z, count);
#if defined(KD_LEAF_TRIS) && defined(KD_LEAF_PREFETCH)
            // the next triangle's three cells are loaded before this one is tested, so a leaf's
            // tests wait on one load's latency instead of one a triangle (the same tests in the same
            // order: the same hits)
            uint next_cell = 3u * (view.ref_base + first);
            uvec4 n0 = uvec4(0u), n1 = uvec4(0u), n2 = uvec4(0u);
            if (count > 0u) {
                n0 = kd_leaf_tris[next_cell];
                n1 = kd_leaf_tris[next_cell + 1u];
                n2 = kd_leaf_tris[next_cell + 2u];
            }
#endif
            for (uint i = 0u; i < count; ++i) {
#if defined(KD_LEAF_TRIS) && defined(KD_LEAF_PREFETCH)
                uvec4 c0 = n0, c1 = n1, c2 = n2;
                if (i + 1u < count) {
                    next_cell += 3u;
                    n0 = kd_leaf_tris[next_cell];
                    n1 = kd_leaf_tris[next_cell + 1u];
                    n2 = kd_leaf_tris[next_cell + 2u];
                }
                uint prim = c0.w;
                if (prim >= tri_count) return KD_FAULT;
                vec3 v0 = uintBitsToFloat(c0.xyz), v1 = uintBitsToFloat(c1.xyz), v2 = uintBitsToFloat(c2.xyz);
#elif defined(KD_LEAF_TRIS)
                uint cell = 3u * (view.ref_base + first + i);
                uvec4 c0 = kd_leaf_tris[cell];
                uvec4 c1 = kd_leaf_tris[cell + 1u];
                uvec4 c2 = kd_leaf_tris[cell + 2u];
                uint prim = c0.w;
                if (prim >= tri_count) return KD_FAULT;
                vec3 v0 = uintBitsToFloat(c0.xyz), v1 = uintBitsToFloat(c1.xyz), v2 = uintBitsToFloat(c2.xyz);
#else
                uint prim = kd_refs[view.ref_base + first + i];
                if (prim >= tri_count) return KD_FAULT;
                vec3 v0, v1, v2;
                kd_triangle_in(view, prim, v0, v1, v2);
#endif
                float t;
                vec2 uv;
                if (kd_intersect_cull(o, pre, v0, v1, v2, tmin, closest, cull_back, t, uv)) {
                    closest = t;
                    prim_hit = prim;
                    t_hit = t;
                    uv_hit = uv;
                    if (any_hit) return prim_hit;
                }
            }
        }
        // pop the next node whose interval can still hold a closer hit. (No early exit on a hit inside
        // this leaf's interval: a node pushed for a ray lying in a split plane, or within the slack,
        // shares part of that interval.)
        bool found = false;
        while (sp > 0) {
            --sp;
            if (stack_t0[sp] <= closest) {
#ifdef KD_STACK_RECORD
                nd = KdNode(stack_node[sp], stack_b[sp]);
#else
                nd = KD_FETCH(stack_node[sp]);
#endif
                tn = stack_t0[sp]; tf = stack_t1[sp];
                found = true;
                break;
            }
        }
        if (!found) {
#ifdef KD_REFINE_T
            if (prim_hit != KD_MISS) t_hit = kd_refine_t(view, o, d, prim_hit, t_hit);
#endif
            return prim_hit;
        }
    }
    return KD_FAULT;
}

// The same over the whole of the bound tree (a one-mesh scene).
uint kd_trace(vec3 o, vec3 d, float tmin, float tmax, bool any_hit, out float t_hit, out vec2 uv_hit) {
    return kd_trace_view(kd_root_view(), o, d, tmin, tmax, any_hit ? TRACE_FLAG_ANY_HIT : 0u, t_hit, uv_hit);
}

#endif
