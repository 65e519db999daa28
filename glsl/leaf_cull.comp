#version 460
// leaf_cull.comp: the `trace=culled` ablation's second pass, on copies of a finished tree and its
// leaf-ordered triangles: each leaf's cell from its ancestors' planes (leaf_parents.comp), and its
// triangles that cannot touch the cell (the builders classify by bounds, so a triangle can reach
// a cell its bounds overlap but it does not: 7-26% of the CPU reference's leaf references)
// dropped, the rest moved to the front of the leaf's range in their order and the leaf's count
// cut to them. What the trace then misses cannot be a hit: a triangle's hit point lies in the cell
// of the leaf the ray finds it in, and that leaf keeps it.
//
// The test is the separating-axis test (Akenine-Moeller's 13 axes) with every doubt resolved
// towards touching: the box axes compare the f32 coordinates exactly; the other ten project onto
// the axis computed in f32 (any axis that separates the projections separates the sets, so the
// axis's own rounding cannot matter) about a centre c, with half-extents rounded outward so the
// box about c holds the cell, and a triangle is dropped only where its projection clears the
// box's by 1e-5 of the magnitudes involved (the projections' rounding is a few ulps of them).
#include "common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer Tree {
    KdHeader header;
    KdNode nodes[];
};
layout(std430, binding = 1) buffer LeafTris { uvec4 tris[]; };
layout(std430, binding = 2) readonly buffer Parents { uint parents[]; };

// Whether the axis `l` separates the triangle (v0, v1, v2, about the centre) from the box of
// half-extents h: by a margin, so only ever "no" where the arithmetic cannot be why.
bool separates(vec3 l, vec3 v0, vec3 v1, vec3 v2, vec3 h) {
    float p0 = dot(l, v0), p1 = dot(l, v1), p2 = dot(l, v2);
    vec3 al = abs(l);
    float r = dot(h, al);
    vec3 vm = max(abs(v0), max(abs(v1), abs(v2)));
    float m = 1e-5 * (dot(al, vm) + r);
    return min(p0, min(p1, p2)) > r + m || max(p0, max(p1, p2)) < -r - m;
}

bool touches(vec3 a, vec3 b, vec3 c, vec3 lo, vec3 hi) {
    vec3 tmin = min(a, min(b, c)), tmax = max(a, max(b, c));
    if (any(greaterThan(tmin, hi)) || any(lessThan(tmax, lo))) return false;
    vec3 ctr = 0.5 * lo + 0.5 * hi;
    vec3 h = max(hi - ctr, ctr - lo) * (1.0 + 1e-6);
    vec3 v0 = a - ctr, v1 = b - ctr, v2 = c - ctr;
    vec3 e[3] = vec3[3](v1 - v0, v2 - v1, v0 - v2);
    if (separates(cross(e[0], e[1]), v0, v1, v2, h)) return false;
    for (uint i = 0u; i < 3u; ++i) {
        vec3 f = e[i];
        if (separates(vec3(0.0, -f.z, f.y), v0, v1, v2, h)) return false;
        if (separates(vec3(f.z, 0.0, -f.x), v0, v1, v2, h)) return false;
        if (separates(vec3(-f.y, f.x, 0.0), v0, v1, v2, h)) return false;
    }
    return true;
}

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    uint n = header.node_count;
    if (i >= n) return;
    KdNode nd = nodes[i];
    uint first = nd.a, count = nd.b >> 2;
    if ((nd.b & 3u) != KD_LEAF || count == 0u) return;
    // (a range past the references: left for the trace to report)
    if (first > header.ref_count || count > header.ref_count - first) return;
    vec3 lo = header.bmin.xyz, hi = header.bmax.xyz;
    uint c = i, p = parents[i];
    for (uint s = 0u; s < 256u && p != 0xFFFFFFFFu; ++s) {
        if (p >= n) return;
        KdNode a = nodes[p];
        uint axis = a.b & 3u;
        float split = uintBitsToFloat(a.a);
        if (c == (a.b >> 2)) hi[axis] = min(hi[axis], split); else lo[axis] = max(lo[axis], split);
        c = p;
        p = parents[p];
    }
    // (a chain longer than any tree's, or not ending at the root: the leaf as it is)
    if (p != 0xFFFFFFFFu || c != 0u) return;
    uint kept = 0u;
    for (uint j = 0u; j < count; ++j) {
        uint at = 3u * (first + j);
        uvec4 c0 = tris[at], c1 = tris[at + 1u], c2 = tris[at + 2u];
        if (!touches(uintBitsToFloat(c0.xyz), uintBitsToFloat(c1.xyz), uintBitsToFloat(c2.xyz), lo, hi)) continue;
        if (kept != j) {
            uint to = 3u * (first + kept);
            tris[to] = c0;
            tris[to + 1u] = c1;
            tris[to + 2u] = c2;
        }
        ++kept;
    }
    nodes[i].b = (kept << 2) | KD_LEAF;
}
