//! Ray-cast passes: trace (closest or any hit), shade (spawn shadow rays), composite (pixels).
//! Bindings 0-3 are the scene (tree, refs, vertices, indices: see glsl/kdtree_trace.glsl); the trace
//! also binds the scene's leaf-ordered triangles where it has them (`SceneRefs::leaf_tris`), and the
//! `trace=wide` ablation the wide node records after them (`wide_nodes`), or the leaf boxes there
//! where the scene has them (`SceneRefs::boxes`: what ships on GPUs, `Tuning::leaf_boxes`).
//! Entry: the scene buffers and the pass inputs are visible to compute reads. Exit: the pass output
//! is written; the caller puts `compute_to_compute` (or `compute_to_transfer`) before reading it.
use super::Kernels;
use crate::gpu_types::{ShadePush, TracePush};
use crate::vk::{Buffer, Cmd, Kernel};

/// The four buffers every ray-cast pass reads.
pub struct SceneBuffers {
    /// Tree buffer: header + nodes.
    pub tree: Buffer,
    /// Leaf references.
    pub refs: Buffer,
    /// Vertex positions (xyz f32).
    pub verts: Buffer,
    /// Triangle indices.
    pub indices: Buffer,
    /// The leaf-ordered triangles (`KdTree::leaf_triangles`), where they fit one storage buffer.
    pub leaf_tris: Option<Buffer>,
    /// The leaf boxes (`KdTree::leaf_boxes`), where the device's tuning has them
    /// (`Tuning::leaf_boxes`) and the tree has leaf triangles.
    pub leaf_boxes: Option<Buffer>,
}

/// The same, borrowed (e.g. from an engine build's outputs).
#[derive(Clone, Copy)]
pub struct SceneRefs<'a> {
    /// Tree buffer: header + nodes.
    pub tree: &'a Buffer,
    /// Leaf references.
    pub refs: &'a Buffer,
    /// Vertex positions (xyz f32).
    pub verts: &'a Buffer,
    /// Triangle indices.
    pub indices: &'a Buffer,
    /// The leaf-ordered triangles, where the tree has them (the trace then reads them instead of
    /// refs -> indices -> vertices).
    pub leaf_tris: Option<&'a Buffer>,
    /// Each node's record with its children's (`wide_nodes`), for the `Wide` trace variants alone.
    pub wide: Option<&'a Buffer>,
    /// Each leaf's box of its triangles (`GpuTree::leaf_boxes`, `KdTree::leaf_boxes`, or the
    /// `leaf_boxes` pass): the shipped trace tests them where they are set (with leaf triangles),
    /// as do the `Boxes` variants.
    pub boxes: Option<&'a Buffer>,
}

impl SceneBuffers {
    /// All four, borrowed.
    pub fn refs(&self) -> SceneRefs<'_> {
        SceneRefs {
            tree: &self.tree,
            refs: &self.refs,
            verts: &self.verts,
            indices: &self.indices,
            leaf_tris: self.leaf_tris.as_ref(),
            wide: None,
            boxes: self.leaf_boxes.as_ref(),
        }
    }
}

/// Bytes of the leaf-ordered triangles of a tree with `refs` leaf references (three 16-byte cells
/// each), if they fit one storage buffer of `ctx`'s device; None where they do not (the trace then
/// reads through the refs) or there are no references.
pub fn leaf_tris_bytes(ctx: &crate::vk::Context, refs: u64) -> Option<u64> {
    let bytes = refs * 48;
    (refs > 0 && bytes <= ctx.max_storage_buffer_range()).then_some(bytes)
}

/// Bytes of the leaf boxes of a tree of `nodes` nodes (two 16-byte cells a node, leaf_boxes.comp),
/// if they fit one storage buffer of `ctx`'s device; None where they do not (the trace then tests
/// no boxes).
pub fn leaf_boxes_bytes(ctx: &crate::vk::Context, nodes: u64) -> Option<u64> {
    node_cells_bytes(ctx, nodes)
}

/// Bytes of 32 bytes a node of a tree of `nodes` nodes (leaf boxes, wide node records), if they
/// fit one storage buffer of `ctx`'s device.
fn node_cells_bytes(ctx: &crate::vk::Context, nodes: u64) -> Option<u64> {
    let bytes = nodes.max(1) * 32;
    (bytes <= ctx.max_storage_buffer_range()).then_some(bytes)
}

/// The trace kernel as shipped, or one of the benchmark's ablations (glsl/trace.glsl).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TraceVariant {
    /// What ships: over the leaf-ordered triangles where the scene has them, else through the refs.
    #[default]
    Shipped,
    /// Through refs -> indices -> vertices even where the scene has leaf triangles.
    Refs,
    /// Without the float-float refinement of the hit distance (needs leaf triangles).
    NoRefine,
    /// The hardware's f32 division for the shear constants (needs leaf triangles).
    HwDiv,
    /// The f64 arithmetic of the builds before issue 16: shear quotients and the hit distance's
    /// refinement in double precision (needs leaf triangles and a device created with
    /// shaderFloat64: KDTREE_F64=1, or a device whose shipped kernel it is, `Context::f64_trace`).
    F64,
    /// The f64-free kernel (needs leaf triangles): what ships on every device but those of
    /// `Context::f64_trace`, where this measures what the f64 one saves.
    FloatFloat,
    /// The f64-free kernel at 128 threads a workgroup (needs leaf triangles; 64 ship).
    Wg128,
    /// The same at 256.
    Wg256,
    /// The f64-free kernel with the leaf loop loading the next triangle before it tests this one
    /// (needs leaf triangles; against `FloatFloat`).
    Prefetch,
    /// The same with the f64 arithmetic (needs shaderFloat64, as `F64`; against `F64`).
    F64Prefetch,
    /// The f64-free kernel reading each node's record together with its children's (needs leaf
    /// triangles and `SceneRefs::wide`, from `wide_nodes`; against `FloatFloat`): a ray moving to a
    /// child of the node it loaded last loads nothing, so a descent loads every second level.
    Wide,
    /// The same with the f64 arithmetic (needs shaderFloat64, as `F64`; against `F64`).
    F64Wide,
    /// The f64-free kernel skipping a leaf's tests where the ray's stretch through its cell misses
    /// the box of its triangles (needs leaf triangles and `SceneRefs::boxes`, from `leaf_boxes`;
    /// against `FloatFloat`).
    Boxes,
    /// The same with the f64 arithmetic (needs shaderFloat64, as `F64`; against `F64`).
    F64Boxes,
    /// The shipped kernel over copies of the tree and its leaf triangles without the triangles
    /// that cannot touch their leaf's cell (`culled_leaves`; the caller passes the copies in
    /// `SceneRefs`; against `Shipped`).
    Culled,
    /// The "if-if" loop: one node an iteration (needs leaf triangles; the shipped loop descends to a
    /// leaf before testing it).
    IfIf,
    /// Both children's records loaded where a ray visits both and the far one's stacked, so a pop
    /// loads nothing: the eighteenth session's loop (needs leaf triangles; the shipped loop stacks
    /// the far child's index and loads its record at the pop).
    Stacked,
}

/// Which of a scene's optional buffers a trace kernel binds (after the tree, the references, the
/// vertices, the indices, the rays and the hits, in this order).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraceBinds {
    /// The leaf-ordered triangles (`SceneRefs::leaf_tris`).
    pub leaf_tris: bool,
    /// The wide node records (`SceneRefs::wide`), after the leaf triangles.
    pub wide: bool,
    /// The leaf boxes (`SceneRefs::boxes`), after the leaf triangles (never with `wide`).
    pub boxes: bool,
}

/// The kernel that traces `s` as variant `v` (`counted`: the counting kernel of the same path),
/// and which of the scene's optional buffers it binds.
pub fn trace_kernel<'k>(
    k: &'k Kernels,
    ctx: &crate::vk::Context,
    v: TraceVariant,
    s: &SceneRefs,
    counted: bool,
) -> crate::Result<(&'k Kernel, TraceBinds)> {
    let leaf = s.leaf_tris.is_some() && v != TraceVariant::Refs;
    let wide = matches!(v, TraceVariant::Wide | TraceVariant::F64Wide);
    if wide && s.wide.is_none() {
        return Err(crate::Error::Invalid(format!("trace variant {v:?} needs the wide node records (wide_nodes)")));
    }
    let boxes = matches!(v, TraceVariant::Boxes | TraceVariant::F64Boxes);
    if boxes && s.boxes.is_none() {
        return Err(crate::Error::Invalid(format!("trace variant {v:?} needs the leaf boxes (leaf_boxes)")));
    }
    let shipped_path = matches!(v, TraceVariant::Shipped | TraceVariant::Culled);
    if shipped_path && !counted {
        return Ok(shipped(k, s));
    }
    // (the counting kernel of what ships: `shipped`'s rule)
    let shipped_boxes = shipped_path && shipped(k, s).1.boxes;
    let boxes = boxes || shipped_boxes;
    let name = match (v, leaf, counted) {
        (TraceVariant::Wide | TraceVariant::F64Wide, true, true) => "trace_wide_count",
        (TraceVariant::Boxes | TraceVariant::F64Boxes, true, true) => "trace_boxes_count",
        (TraceVariant::Shipped | TraceVariant::Culled, true, true) if shipped_boxes => "trace_boxes_count",
        (_, true, true) => "trace_leaf_count",
        (_, false, true) => "trace_count",
        // (every ablation but `Refs` is a variant of the leaf-triangle kernel)
        (TraceVariant::Shipped | TraceVariant::Refs, false, false) => "trace",
        (_, false, false) => {
            return Err(crate::Error::Invalid(format!("trace variant {v:?} needs the scene's leaf triangles")))
        }
        (TraceVariant::NoRefine, true, false) => "trace_norefine",
        (TraceVariant::HwDiv, true, false) => "trace_hwdiv",
        (TraceVariant::IfIf, true, false) => "trace_ifif",
        (TraceVariant::F64, true, false) => "trace_f64",
        (TraceVariant::Stacked, true, false) => "trace_stacked",
        (TraceVariant::FloatFloat, true, false) => "trace_ff",
        (TraceVariant::Wg128, true, false) => "trace_wg128",
        (TraceVariant::Wg256, true, false) => "trace_wg256",
        (TraceVariant::Prefetch, true, false) => "trace_prefetch",
        (TraceVariant::F64Prefetch, true, false) => "trace_f64_prefetch",
        (TraceVariant::Wide, true, false) => "trace_wide",
        (TraceVariant::Boxes, true, false) => "trace_boxes",
        (TraceVariant::F64Boxes, true, false) => "trace_f64_boxes",
        (TraceVariant::F64Wide, true, false) => "trace_f64_wide",
        (_, true, false) => "trace_leaf",
    };
    Ok((k.trace_named(ctx, name)?, TraceBinds { leaf_tris: leaf, wide: wide && leaf, boxes: boxes && leaf }))
}

/// Records the trace pass with the shipped kernel for `s`: over its leaf triangles where it has
/// them, testing its leaf boxes too where it has those.
pub fn record_trace(k: &Kernels, cmd: Cmd, s: SceneRefs, rays: &Buffer, hits: &Buffer, push: &TracePush) {
    let (kernel, binds) = shipped(k, &s);
    record_trace_with(kernel, binds, cmd, s, rays, hits, None, push);
}

/// The shipped kernel for `s` and what it binds: the one rule for `record_trace` and
/// `trace_kernel`'s `Shipped` (and `Culled`, the same kernel over culled copies).
fn shipped<'k>(k: &'k Kernels, s: &SceneRefs) -> (&'k Kernel, TraceBinds) {
    let leaf_tris = s.leaf_tris.is_some();
    let boxes = leaf_tris && s.boxes.is_some();
    let kernel = match (leaf_tris, boxes) {
        (_, true) => &k.trace_leaf_boxes,
        (true, false) => &k.trace_leaf,
        (false, _) => &k.trace,
    };
    (kernel, TraceBinds { leaf_tris, wide: false, boxes })
}

/// Records the trace pass with the kernel `k` and the bindings `binds` from `trace_kernel`
/// (`counts`: the counting kernel's per-ray (interior steps, leaves, triangle tests, deepest
/// stack | records loaded << 8), 16 bytes a ray).
#[allow(clippy::too_many_arguments)]
pub fn record_trace_with(
    k: &Kernel,
    binds: TraceBinds,
    cmd: Cmd,
    s: SceneRefs,
    rays: &Buffer,
    hits: &Buffer,
    counts: Option<&Buffer>,
    push: &TracePush,
) {
    let mut b = vec![s.tree, s.refs, s.verts, s.indices, rays, hits];
    b.extend(s.leaf_tris.filter(|_| binds.leaf_tris));
    // (trace_kernel made sure the records are there for a wide kernel)
    b.extend(s.wide.filter(|_| binds.wide));
    b.extend(s.boxes.filter(|_| binds.boxes));
    b.extend(counts);
    k.bind(cmd, &b, push);
    k.dispatch_1d(cmd, trace_threads(push));
}

/// Threads a trace launches: one a ray, or for camera rays whole 8x8 tiles of pixels (trace.glsl).
pub(crate) fn trace_threads(push: &TracePush) -> u64 {
    if push.mode == crate::gpu_types::TRACE_MODE_CAMERA {
        push.width.div_ceil(8) as u64 * push.height.div_ceil(8) as u64 * 64
    } else {
        push.ray_count as u64
    }
}

/// Records the shadow-ray setup pass.
pub fn record_shade(
    k: &Kernels,
    cmd: Cmd,
    s: SceneRefs,
    primary_hits: &Buffer,
    shadow_rays: &Buffer,
    push: &ShadePush,
) {
    k.shade.bind(cmd, &[s.tree, s.refs, s.verts, s.indices, primary_hits, shadow_rays], push);
    k.shade.dispatch_1d(cmd, push.ray_count as u64);
}

/// Records the composite pass; it also adds (primary hits, shadow rays, faults) into `stats`
/// (four u32, zeroed by the caller).
#[allow(clippy::too_many_arguments)]
pub fn record_composite(
    k: &Kernels,
    cmd: Cmd,
    s: SceneRefs,
    primary_hits: &Buffer,
    shadow_hits: &Buffer,
    pixels: &Buffer,
    stats: &Buffer,
    push: &ShadePush,
) {
    k.composite.bind(cmd, &[s.tree, s.refs, s.verts, s.indices, primary_hits, shadow_hits, pixels, stats], push);
    k.composite.dispatch_1d(cmd, push.ray_count as u64);
}

/// Each node's record with its two children's, 32 bytes a node (glsl/wide_nodes.comp), for the
/// `Wide` trace variants: made from the finished tree `tree` of `node_count` nodes (one tree, not a
/// mesh set's) in one submission.
pub fn wide_nodes(ctx: &crate::vk::Context, k: &Kernels, tree: &Buffer, node_count: u32) -> crate::Result<Buffer> {
    let Some(bytes) = node_cells_bytes(ctx, node_count as u64) else {
        return Err(crate::Error::Invalid(format!(
            "the wide node records of {node_count} nodes exceed the device's storage buffer range"
        )));
    };
    let kernel = k.trace_named(ctx, "wide_nodes")?;
    node_pass(ctx, kernel, "wide node records", bytes, &[tree, tree, tree, tree], node_count)
}

/// Each leaf's box of its triangles, 32 bytes a node (glsl/leaf_boxes.comp, the build's own pass
/// where `Tuning::leaf_boxes` has it make them), for a tree the build made none for (the `Boxes`
/// trace variants on lavapipe, the tests): made from the finished tree `s` of `node_count` nodes
/// (one tree) in one submission.
pub fn leaf_boxes(ctx: &crate::vk::Context, k: &Kernels, s: SceneRefs, node_count: u32) -> crate::Result<Buffer> {
    let Some(bytes) = leaf_boxes_bytes(ctx, node_count as u64) else {
        return Err(crate::Error::Invalid(format!(
            "the leaf boxes of {node_count} nodes exceed the device's storage buffer range"
        )));
    };
    node_pass(ctx, &k.build().leaf_boxes, "leaf boxes", bytes, &[s.tree, s.refs, s.verts, s.indices], node_count)
}

/// Copies of the finished tree `s.tree` (`node_count` nodes) and of its leaf triangles with the
/// triangles that cannot touch their leaf's cell dropped (glsl/leaf_parents.comp, then
/// glsl/leaf_cull.comp), for the `Culled` trace variant (the shipped kernel over them): the same
/// hits, fewer tests. In one submission; None where the tree has no leaf triangles.
pub fn culled_leaves(
    ctx: &crate::vk::Context,
    k: &Kernels,
    s: SceneRefs,
    node_count: u32,
) -> crate::Result<Option<(Buffer, Buffer)>> {
    let Some(lt) = s.leaf_tris else { return Ok(None) };
    let parents_bytes = (node_count.max(1) as u64) * 4;
    let (parents_k, cull_k) = (k.trace_named(ctx, "leaf_parents")?, k.trace_named(ctx, "leaf_cull")?);
    let tree = Buffer::new(ctx, "culled tree", s.tree.size, crate::vk::BufferUsage::Storage)?;
    let tris = Buffer::new(ctx, "culled leaf triangles", lt.size, crate::vk::BufferUsage::Storage)?;
    let parents = Buffer::new(ctx, "node parents", parents_bytes, crate::vk::BufferUsage::Storage)?;
    ctx.submit("culled leaves", |cmd| {
        ctx.compute_to_transfer(cmd);
        ctx.cmd_copy(cmd, s.tree, &tree, s.tree.size);
        ctx.cmd_copy(cmd, lt, &tris, lt.size);
        ctx.cmd_fill(cmd, &parents, u32::MAX);
        ctx.transfer_to_compute(cmd);
        parents_k.bind(cmd, &[s.tree, s.tree, s.tree, s.tree, &parents], &());
        parents_k.dispatch_1d(cmd, node_count as u64);
        ctx.compute_to_compute(cmd);
        cull_k.bind(cmd, &[&tree, &tris, &parents], &());
        cull_k.dispatch_1d(cmd, node_count as u64);
        ctx.compute_to_compute(cmd);
        Ok(())
    })?;
    Ok(Some((tree, tris)))
}

/// A pass `kernel` writing 32 bytes a node of the tree in `scene[0]` (bound with the rest of
/// `scene` at 0-3, its output at 4) into a new buffer of `bytes`, filled with the sentinel first:
/// a cell the pass left out would read as a leaf of 2^30 - 1 references or as NaN bounds.
fn node_pass(
    ctx: &crate::vk::Context,
    kernel: &Kernel,
    what: &str,
    bytes: u64,
    scene: &[&Buffer; 4],
    node_count: u32,
) -> crate::Result<Buffer> {
    let out = Buffer::new(ctx, what, bytes, crate::vk::BufferUsage::Storage)?;
    ctx.submit(what, |cmd| {
        ctx.cmd_fill(cmd, &out, crate::gpu_types::SENTINEL);
        ctx.transfer_to_compute(cmd);
        kernel.bind(cmd, &[scene[0], scene[1], scene[2], scene[3], &out], &());
        kernel.dispatch_1d(cmd, node_count as u64);
        ctx.compute_to_compute(cmd);
        Ok(())
    })?;
    Ok(out)
}
