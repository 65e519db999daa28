// tlas.glsl: the top level of a two-level scene, built on the GPU from the instance buffer every frame
// as a linear BVH (Karras 2012, "Maximizing Parallelism in the Construction of BVHs, Octrees, and k-d
// Trees"): prepare the instances (inverse transforms, world bounds), 30-bit Morton codes of their
// centres, a bitonic sort of (code, instance), the hierarchy from the sorted codes, then the bounds.
// One source, one pass per TLAS_PASS (build.rs compiles each):
//   1 prep       per instance: validate, world-to-object rows, world bounds, centroid bounds (atomics)
//   2 morton     per sort slot: (code, instance), padded to a power of two with (~0, ~0)
//   3 sort_local per block of TLAS_SORT_BLOCK keys in shared memory: pc.j == 0 sorts each block
//                whole (stages up to the block size); else the steps below the block of stage pc.k
//   4 sort_step  one step (pc.k, pc.j) of the network across blocks, a thread a pair
//   5 hierarchy  per internal node: its children, their parent links, and the range of sorted
//                leaves it covers
//   6 leaves     per sorted leaf: its bounds into its parent's slot and into the bottom of a segment
//                tree over the sorted leaves' bounds (heap order: node k over 2k and 2k + 1)
//   7 segments   one level of that segment tree (pc.j: its first node), a dispatch a level
//   8 nodes      per internal node: its leaf range's bounds from the segment tree (at most two
//                segments a level), into its parent's slot
// No pass waits on another invocation: the bounds go up the tree by dispatches, not by atomics
// between invocations (an atomic-counter refit, the usual way, lost its root on lavapipe).
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Meshes { KdMeshInfo meshes[]; };
layout(std430, binding = 1) readonly buffer Instances { KdInstance instances[]; };
layout(std430, binding = 2) buffer Prepared { KdInstanceGpu prepared[]; };
layout(std430, binding = 3) buffer Tlas {
    TlasHeader tlas;
    TlasNode nodes[];
};
layout(std430, binding = 4) buffer Keys { uvec2 keys[]; };
// [0, n - 1): each internal node's parent link, [n - 1, 2n - 1): each sorted leaf's, [2n - 1, 4n - 3):
// each internal node's first and last sorted leaf. A link is (parent << 1) | side (0 left, 1 right),
// TLAS_NONE for the root.
layout(std430, binding = 5) buffer Links { uint links[]; };
// the segment tree: node k's bounds at 2k (min) and 2k + 1 (max), nodes 1 .. 2 * n_pow2 - 1
layout(std430, binding = 6) buffer Segments { vec4 seg[]; };
layout(push_constant) uniform Push { TlasPush pc; };

#if TLAS_PASS == 3
layout(local_size_x = 256) in;
#else
layout(local_size_x = 64) in;
#endif

uint linear_id() {
    return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}

// order-preserving uint encoding of floats (atomicMin / atomicMax over them order the floats)
uint tlas_ord(float f) {
    uint b = floatBitsToUint(f);
    return (b & 0x80000000u) != 0u ? ~b : (b | 0x80000000u);
}
float tlas_unord(uint u) {
    return uintBitsToFloat((u & 0x80000000u) != 0u ? (u & 0x7FFFFFFFu) : ~u);
}

bool finite3(vec3 v) {
    return all(lessThanEqual(abs(v), vec3(3.4028234e38)));
}

#if TLAS_PASS == 1
void main() {
    uint i = linear_id();
    if (i >= pc.instance_count) return;
    KdInstance ins = instances[i];
    vec3 r0 = ins.row0.xyz, r1 = ins.row1.xyz, r2 = ins.row2.xyz;
    vec3 tr = vec3(ins.row0.w, ins.row1.w, ins.row2.w);
    bool ok = ins.mesh < pc.mesh_count && finite3(r0) && finite3(r1) && finite3(r2) && finite3(tr);
    // the inverse by cofactors: its rows are the cross products of the others' columns
    vec3 c0 = cross(r1, r2), c1 = cross(r2, r0), c2 = cross(r0, r1);
    float det = dot(r0, c0);
    ok = ok && det != 0.0 && abs(det) <= 3.4028234e38;
    vec3 w0 = vec3(c0.x, c1.x, c2.x) / det, w1 = vec3(c0.y, c1.y, c2.y) / det, w2 = vec3(c0.z, c1.z, c2.z) / det;
    vec3 wt = -vec3(dot(w0, tr), dot(w1, tr), dot(w2, tr));
    ok = ok && finite3(w0) && finite3(w1) && finite3(w2) && finite3(wt);
    KdInstanceGpu g;
    g.mesh = ins.mesh;
    g.mask = ins.mask;
    g.custom = ins.custom;
    g.valid = ok ? 1u : 0u;
    g.w2o0 = vec4(w0, wt.x);
    g.w2o1 = vec4(w1, wt.y);
    g.w2o2 = vec4(w2, wt.z);
    g.o2w0 = ins.row0;
    g.o2w1 = ins.row1;
    g.o2w2 = ins.row2;
    g.bmin = vec4(uintBitsToFloat(0x7F800000u));
    g.bmax = vec4(-uintBitsToFloat(0x7F800000u));
    if (ok) {
        KdMeshInfo m = meshes[ins.mesh];
        if (m.bmin.x <= m.bmax.x) {
            // Arvo's box transform: centre through M, half extent through |M|; then rounded outward by
            // far more than the few ulps the products and sums can be off
            vec3 c = 0.5 * (m.bmin.xyz + m.bmax.xyz), e = 0.5 * (m.bmax.xyz - m.bmin.xyz);
            vec3 wc = vec3(dot(r0, c), dot(r1, c), dot(r2, c)) + tr;
            vec3 we = vec3(dot(abs(r0), e), dot(abs(r1), e), dot(abs(r2), e));
            vec3 pad = (abs(wc) + we) * (1.0 / 131072.0) + 1e-30;
            g.bmin = vec4(wc - we - pad, 0.0);
            g.bmax = vec4(wc + we + pad, 0.0);
            vec3 cc = wc;
            if (finite3(cc)) {
                for (uint k = 0u; k < 3u; ++k) {
                    atomicMin(tlas.cmin[k], tlas_ord(cc[k]));
                    atomicMax(tlas.cmax[k], tlas_ord(cc[k]));
                }
            }
        }
    } else {
        atomicAdd(tlas.bad_instances, 1u);
    }
    prepared[i] = g;
}
#endif

#if TLAS_PASS == 2
// 10 bits of x spread to every third bit
uint spread10(uint x) {
    x &= 0x3FFu;
    x = (x | (x << 16)) & 0x030000FFu;
    x = (x | (x << 8)) & 0x0300F00Fu;
    x = (x | (x << 4)) & 0x030C30C3u;
    x = (x | (x << 2)) & 0x09249249u;
    return x;
}

void main() {
    uint i = linear_id();
    if (i >= pc.n_pow2) return;
    if (i >= pc.instance_count) {
        keys[i] = uvec2(0xFFFFFFFFu);
        return;
    }
    KdInstanceGpu g = prepared[i];
    uint code = 0xFFFFFFFFu;
    if (g.bmin.x <= g.bmax.x) {
        vec3 lo = vec3(tlas_unord(tlas.cmin.x), tlas_unord(tlas.cmin.y), tlas_unord(tlas.cmin.z));
        vec3 hi = vec3(tlas_unord(tlas.cmax.x), tlas_unord(tlas.cmax.y), tlas_unord(tlas.cmax.z));
        vec3 c = 0.5 * g.bmin.xyz + 0.5 * g.bmax.xyz;
        vec3 ext = hi - lo;
        vec3 u = vec3(0.0);
        for (uint k = 0u; k < 3u; ++k) {
            float q = ext[k] > 0.0 ? (c[k] - lo[k]) / ext[k] : 0.0;
            u[k] = clamp(q, 0.0, 1.0);   // a NaN (an infinite centre) clamps to an end
        }
        uvec3 q = uvec3(min(u * 1024.0, vec3(1023.0)));
        code = (spread10(q.x) << 2) | (spread10(q.y) << 1) | spread10(q.z);
    }
    keys[i] = uvec2(code, i);
}
#endif

#if TLAS_PASS == 3 || TLAS_PASS == 4
bool key_greater(uvec2 a, uvec2 b) {
    return a.x > b.x || (a.x == b.x && a.y > b.y);
}
#endif

#if TLAS_PASS == 3
shared uvec2 s_keys[TLAS_SORT_BLOCK];

void sort_step(uint base, uint k, uint j) {
    uint t = gl_LocalInvocationID.x;
    uint i = 2u * j * (t / j) + t % j;
    uint l = i + j;
    bool up = ((base + i) & k) == 0u;
    uvec2 a = s_keys[i], b = s_keys[l];
    if (key_greater(a, b) == up) {
        s_keys[i] = b;
        s_keys[l] = a;
    }
}

void main() {
    uint base = (gl_WorkGroupID.x + gl_WorkGroupID.y * gl_NumWorkGroups.x) * TLAS_SORT_BLOCK;
    if (base >= pc.n_pow2) return;   // the whole workgroup (a grid spread over y rounds up)
    uint t = gl_LocalInvocationID.x;
    for (uint r = t; r < TLAS_SORT_BLOCK; r += 256u) {
        s_keys[r] = base + r < pc.n_pow2 ? keys[base + r] : uvec2(0xFFFFFFFFu);
    }
    barrier();
    if (pc.j == 0u) {
        uint top = min(pc.n_pow2, TLAS_SORT_BLOCK);
        for (uint k = 2u; k <= top; k <<= 1) {
            for (uint j = k >> 1; j > 0u; j >>= 1) {
                sort_step(base, k, j);
                barrier();
            }
        }
    } else {
        for (uint j = TLAS_SORT_BLOCK >> 1; j > 0u; j >>= 1) {
            sort_step(base, pc.k, j);
            barrier();
        }
    }
    for (uint r = t; r < TLAS_SORT_BLOCK; r += 256u) {
        if (base + r < pc.n_pow2) keys[base + r] = s_keys[r];
    }
}
#endif

#if TLAS_PASS == 4
void main() {
    uint t = linear_id();
    if (t >= pc.n_pow2 / 2u) return;
    uint j = pc.j, k = pc.k;
    uint i = 2u * j * (t / j) + t % j;
    uint l = i + j;
    bool up = (i & k) == 0u;
    uvec2 a = keys[i], b = keys[l];
    if (key_greater(a, b) == up) {
        keys[i] = b;
        keys[l] = a;
    }
}
#endif

#if TLAS_PASS == 5
// common prefix length of sorted keys a and b (ties broken by position), -1 outside the array
int delta(int a, int b) {
    int n = int(pc.instance_count);
    if (b < 0 || b >= n) return -1;
    uint x = keys[a].x ^ keys[b].x;
    if (x != 0u) return 31 - findMSB(x);
    return 32 + (31 - findMSB(uint(a ^ b)));
}

uint child_ref(int c, bool leaf) {
    return leaf ? (TLAS_LEAF | keys[c].y) : uint(c);
}

void main() {
    uint ui = linear_id();
    uint n = pc.instance_count;
    if (n == 1u) {
        if (ui == 0u) {
            tlas.root = TLAS_LEAF | keys[0].y;
            links[0] = TLAS_NONE;   // the one leaf's link
        }
        return;
    }
    if (ui >= n - 1u) return;
    int i = int(ui);
    int d = delta(i, i + 1) - delta(i, i - 1) >= 0 ? 1 : -1;
    int dmin = delta(i, i - d);
    int lmax = 2;
    while (delta(i, i + lmax * d) > dmin) lmax *= 2;
    int l = 0;
    for (int t = lmax / 2; t >= 1; t /= 2) {
        if (delta(i, i + (l + t) * d) > dmin) l += t;
    }
    int j = i + l * d;
    int dnode = delta(i, j);
    int s = 0;
    for (int div = 2;; div *= 2) {
        int t = (l + div - 1) / div;
        if (delta(i, i + (s + t) * d) > dnode) s += t;
        if (t <= 1) break;
    }
    int gamma = i + s * d + min(d, 0);
    bool left_leaf = min(i, j) == gamma, right_leaf = max(i, j) == gamma + 1;
    nodes[i].lmin.w = uintBitsToFloat(child_ref(gamma, left_leaf));
    nodes[i].rmin.w = uintBitsToFloat(child_ref(gamma + 1, right_leaf));
    uint nn = n - 1u;
    links[left_leaf ? nn + uint(gamma) : uint(gamma)] = ui << 1;
    links[right_leaf ? nn + uint(gamma + 1) : uint(gamma + 1)] = (ui << 1) | 1u;
    links[2u * n - 1u + 2u * ui] = uint(min(i, j));
    links[2u * n - 1u + 2u * ui + 1u] = uint(max(i, j));
    if (ui == 0u) {
        links[0] = TLAS_NONE;
        tlas.root = 0u;
    }
}
#endif

#if TLAS_PASS >= 6
void put_slot(uint link, vec3 bmin, vec3 bmax) {
    uint p = link >> 1;
    if ((link & 1u) == 0u) {
        nodes[p].lmin.xyz = bmin;
        nodes[p].lmax.xyz = bmax;
    } else {
        nodes[p].rmin.xyz = bmin;
        nodes[p].rmax.xyz = bmax;
    }
}
#endif

#if TLAS_PASS == 6
void main() {
    uint i = linear_id();
    uint n = pc.instance_count;
    if (i >= pc.n_pow2) return;
    vec3 bmin = vec3(uintBitsToFloat(0x7F800000u)), bmax = -bmin;
    if (i < n) {
        KdInstanceGpu g = prepared[keys[i].y];
        bmin = g.bmin.xyz;
        bmax = g.bmax.xyz;
        uint link = links[n - 1u + i];
        if (link != TLAS_NONE) put_slot(link, bmin, bmax);
    }
    uint k = pc.n_pow2 + i;
    seg[2u * k] = vec4(bmin, 0.0);
    seg[2u * k + 1u] = vec4(bmax, 0.0);
}
#endif

#if TLAS_PASS == 7
void main() {
    uint k = pc.j + linear_id();
    if (k >= 2u * pc.j) return;
    seg[2u * k] = min(seg[4u * k], seg[4u * k + 2u]);
    seg[2u * k + 1u] = max(seg[4u * k + 1u], seg[4u * k + 3u]);
}
#endif

#if TLAS_PASS == 8
void main() {
    uint i = linear_id();
    uint n = pc.instance_count;
    if (n < 2u || i >= n - 1u) return;
    uint link = links[i];
    if (link == TLAS_NONE) return;   // the root: its bounds are its children's
    uint lo = pc.n_pow2 + links[2u * n - 1u + 2u * i], hi = pc.n_pow2 + links[2u * n - 1u + 2u * i + 1u] + 1u;
    vec3 bmin = vec3(uintBitsToFloat(0x7F800000u)), bmax = -bmin;
    // [lo, hi) as at most two aligned segments a level, bottom up
    for (uint level = 0u; level < 32u && lo < hi; ++level) {
        if ((lo & 1u) != 0u) {
            bmin = min(bmin, seg[2u * lo].xyz);
            bmax = max(bmax, seg[2u * lo + 1u].xyz);
            ++lo;
        }
        if ((hi & 1u) != 0u) {
            --hi;
            bmin = min(bmin, seg[2u * hi].xyz);
            bmax = max(bmax, seg[2u * hi + 1u].xyz);
        }
        lo >>= 1;
        hi >>= 1;
    }
    put_slot(link, bmin, bmax);
}
#endif
