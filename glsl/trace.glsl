// trace.glsl: one ray per invocation through the kd-tree; closest hit, or any hit for shadow rays.
// Rays come from the camera in push constants (TRACE_MODE_CAMERA) or from the ray buffer. trace.comp
// is the shipped kernel; build.rs compiles the benchmark's ablations from this file too:
//   KD_NO_REFINE   the f32 hit distance, without the float-float refinement
//   KD_HW_DIV      the hardware's f32 division for the shear constants (not correctly rounded)
//   KD_F64         the f64 arithmetic of the builds before issue 16 (shear quotients and the hit
//                  distance's refinement in double precision; needs shaderFloat64, trace_f64 only)
//   KD_IF_IF       one node an iteration instead of down to a leaf first (kdtree_trace.glsl: the
//                  loop's shape)
//   KD_STACK_RECORD both children's records loaded where a ray visits both, the far one's on the
//                  stack, so a pop loads nothing (the eighteenth session's loop; kdtree_trace.glsl)
//   KD_TRACE_WG    threads a workgroup (64 by default; trace_wg128, trace_wg256)
//   KD_LEAF_PREFETCH with KD_LEAF_TRIS, the next triangle of a leaf loaded before this one is
//                  tested (kdtree_trace.glsl; trace_prefetch, trace_f64_prefetch)
//   KD_LEAF_TRIS   the leaf-ordered triangles at binding 6 (trace_leaf: what ships where the tree
//                  has them; trace.comp reads refs -> indices -> vertices)
//   KD_WIDE        with KD_LEAF_TRIS, each node's record with its children's at binding 7
//                  (wide_nodes.comp; kdtree_trace.glsl: a record loaded every second level;
//                  trace_wide, trace_f64_wide, trace_wide_count)
//   KD_LEAF_BOXES  with KD_LEAF_TRIS, each leaf's box of its triangles at binding 7
//                  (leaf_boxes.comp; kdtree_trace.glsl: a ray missing it skips the leaf's tests;
//                  trace_boxes, trace_f64_boxes, trace_boxes_count)
//   KD_COUNT       per-ray traversal counters into the binding after the last of those (6, 7 or
//                  8: interior steps, leaves, triangle tests, deepest stack | records loaded << 8),
//                  for the benchmark's profile
#ifndef KD_NO_REFINE
#define KD_REFINE_T
#endif
#define KD_LEAF_TRIS_BINDING 6
#define KD_WIDE_BINDING 7
#define KD_BOXES_BINDING 7
#if (defined(KD_WIDE) || defined(KD_LEAF_BOXES)) && !defined(KD_LEAF_TRIS)
#error "KD_WIDE and KD_LEAF_BOXES bind after the leaf triangles"
#endif
#ifndef KD_TRACE_WG
#define KD_TRACE_WG 64
#endif
#include "kdtree_trace.glsl"

layout(local_size_x = KD_TRACE_WG) in;
layout(std430, binding = 4) readonly buffer RayBuf { Ray rays[]; };
layout(std430, binding = 5) writeonly buffer HitBuf { Hit hits[]; };
layout(push_constant) uniform Push { TracePush pc; };
#ifdef KD_COUNT
#if defined(KD_WIDE) || defined(KD_LEAF_BOXES)
layout(std430, binding = 8) writeonly buffer CountBuf { uvec4 counts[]; };
#elif defined(KD_LEAF_TRIS)
layout(std430, binding = 7) writeonly buffer CountBuf { uvec4 counts[]; };
#else
layout(std430, binding = 6) writeonly buffer CountBuf { uvec4 counts[]; };
#endif
#endif

void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    vec3 o, d;
    float tmin, tmax;
    if (pc.mode == TRACE_MODE_CAMERA) {
        // a workgroup an 8x8 tile of pixels (coherent warps; `record_trace` launches whole tiles),
        // the hits row-major
        uint tiles_x = (pc.width + 7u) / 8u;
        uint tile = i / 64u, k = i % 64u;
        uint x = (tile % tiles_x) * 8u + k % 8u, y = (tile / tiles_x) * 8u + k / 8u;
        if (x >= pc.width || y >= pc.height) return;
        i = y * pc.width + x;
        o = pc.eye.xyz;
        d = normalize(pc.lower_left.xyz + (float(x) + 0.5) * pc.du.xyz + (float(y) + 0.5) * pc.dv.xyz);
        tmin = 0.0;
        tmax = 3.0e38;
    } else {
        if (i >= pc.ray_count) return;
        Ray r = rays[i];
        o = r.org_tmin.xyz; tmin = r.org_tmin.w;
        d = r.dir_tmax.xyz; tmax = r.dir_tmax.w;
    }
    Hit h;
    h.u = 0.0; h.v = 0.0;
    if (!(tmax >= tmin)) {
        h.t = -1.0; h.prim = KD_SKIPPED;
    } else {
        float t; vec2 uv;
        uint prim = kd_trace_view(kd_root_view(), o, d, tmin, tmax, pc.flags, t, uv);
        h.t = t; h.prim = prim; h.u = uv.x; h.v = uv.y;
    }
    hits[i] = h;
#ifdef KD_COUNT
    counts[i] = kd_count;
#endif
}
