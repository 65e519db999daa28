// common.glsl: every struct and constant shared between Rust and GLSL, defined once here and mirrored
// by `#[repr(C)]` types in src/gpu_types.rs. The test `layout_probe` writes each struct from a shader
// and reads it back through the Rust type, so a drift in either definition fails a test.
#ifndef KD_COMMON_GLSL
#define KD_COMMON_GLSL

// --- kd-tree node: 8 bytes (pbrt-style, but both children explicit and adjacent) -----------------
// b & 3   : 0,1,2 = split axis of an interior node; 3 = leaf
// b >> 2  : interior: index of the below child (the above child is the next node); leaf: ref count
// a       : interior: split position (float bits); leaf: first index into the leaf-reference array
struct KdNode {
    uint a;
    uint b;
};
#define KD_LEAF 3u

// Header at the front of the tree buffer; the nodes follow it.
struct KdHeader {
    vec4 bmin;        // root cell (xyz)
    vec4 bmax;
    uint node_count;
    uint ref_count;   // length of the leaf-reference array
    uint tri_count;   // triangles in the index buffer
    uint max_depth;
};

// A ray: origin, direction and the open interval (tmin, tmax) of accepted hits.
struct Ray {
    vec4 org_tmin;
    vec4 dir_tmax;
};

// Result of a trace. Misses have prim == KD_MISS and t == -1.
struct Hit {
    float t;
    uint prim;
    float u;
    float v;
};
#define KD_MISS 0xFFFFFFFFu
#define KD_FAULT 0xFFFFFFFEu      // traversal gave up: corrupt tree or stack overflow
#define KD_SKIPPED 0xFFFFFFFDu    // inactive ray (tmax < tmin): not traced

#define TRACE_MODE_CAMERA 0u      // rays generated from the camera in push constants
#define TRACE_MODE_BUFFER 1u      // rays read from the ray buffer
#define TRACE_FLAG_ANY_HIT 1u     // stop at the first hit (shadow rays)

struct TracePush {
    vec4 eye;         // xyz camera position
    vec4 lower_left;  // direction through the corner of pixel (0, 0)
    vec4 du;          // step of one pixel along x
    vec4 dv;          // step of one pixel along y (downwards in the image)
    uint width;
    uint height;
    uint ray_count;
    uint mode;
    uint flags;
    uint pad0;
    uint pad1;
    uint pad2;
};

struct ShadePush {
    vec4 light;       // xyz point light position, w = intensity
    vec4 eye;         // xyz, w unused
    uint ray_count;
    uint width;
    uint height;
    uint flags;
};

#define KD_STACK_SIZE 64
#define KD_MAX_STEPS (1u << 22)

#endif
