//! The build driver: checks limits and memory, allocates, records and submits one build, reads its
//! state, and on overflow grows what overflowed and runs again (after a look-back scan stalled, with
//! the 3-pass scans). The tree stays on the GPU (`GpuTree`); `read_tree` brings it to the host only
//! when something asks.
use super::capacity::{check_limits, Buffers, Capacities};
use super::params::Plan;
use super::pipelines::BuildKernels;
use super::record::{paused_rest, record, BuildInput};
use super::timing::{phase_times, timestamp_count, PhaseTimes};
use crate::gpu_types::*;
use crate::kdtree::KdTree;
use crate::scene::{Aabb, Mesh};
use crate::vk::{Buffer, Context, Timestamps};
use crate::{Error, Result};

/// The result of a GPU build, still on the GPU.
pub struct GpuTree {
    /// header + nodes, the layout the ray cast binds
    pub tree: Buffer,
    /// Leaf references.
    pub leaf_refs: Buffer,
    /// The leaf-ordered triangles the trace reads (leaf_tris.comp; None where they would exceed
    /// maxStorageBufferRange, or the tree has no references).
    pub leaf_tris: Option<Buffer>,
    /// Each leaf's box of its triangles, 32 bytes a node (leaf_boxes.comp, `Tuning::leaf_boxes`;
    /// None without leaf triangles or where they would exceed maxStorageBufferRange): the trace
    /// binds them after the leaf triangles.
    pub leaf_boxes: Option<Buffer>,
    /// Nodes in the tree.
    pub node_count: u32,
    /// Number of references.
    pub ref_count: u32,
    /// Depth of the deepest level.
    pub depth: u32,
    /// Triangles left after dropping zero-area ones.
    pub valid_tris: u32,
    /// Per-phase GPU times.
    pub times: PhaseTimes,
    /// per level with work: nodes, refs, leaves (and subtree roots), large nodes the bin pass bins
    /// (not those binned inline, `Tuning::bin_inline_max`), other nodes split by the group kernel,
    /// nodes split by the mid kernel, subtree roots
    pub level_stats: Vec<[u32; 7]>,
    /// bytes of all buffers the build allocated (its peak GPU memory)
    pub peak_bytes: u64,
    /// how many times the build re-ran after an overflow
    pub retries: u32,
    /// submissions that continued the (last) run after it paused before a level it had not
    /// recorded, or recorded without its bin pass (`Capacities::levels`, `CONTINUE_LEVELS`)
    pub continuations: u32,
    /// the capacities of the run that succeeded
    pub capacities: Capacities,
    /// the mesh the tree was built over, as uploaded for the build (None: the caller's buffers)
    pub mesh: Option<(Buffer, Buffer)>,
    /// tiles the look-back scans ran over all levels (0: the 3-pass scans ran)
    pub lookback_tiles: u32,
    /// the workgroup sizes the build ran with (after any fall-back to the device's limit): group
    /// split, mid split, subtree pass (0: no subtree pass), tiny split
    pub workgroup_sizes: [u32; 4],
    /// the pipelines of the group and mid split kernels the build recorded (their names)
    pub split_kernels: [&'static str; 2],
    /// nodes of the subtrees the counting pass kept for copying (plus any that found the scratch
    /// full); 0 without the subtree pass
    pub subtree_scratch_nodes: u32,
    /// subtrees the counting pass could not keep (more nodes or references than its shared
    /// arrays hold, or the scratch full), which the write pass built again; 0: that pass
    /// dispatched no workgroups
    pub subtree_rebuilds: u32,
    /// whether the build reached its arrays through buffer device addresses (they exceeded
    /// maxStorageBufferRange)
    pub addressed: bool,
    /// levels the (last) run recorded as ranked levels (`Tuning::split_ranks`: no classify pass)
    pub ranked_levels: u32,
    /// `Tuning::subtree_clock`'s stage clock (`BuildState::subtree_clock`; zeros without it)
    pub subtree_clock: [u32; 12],
}

impl GpuTree {
    /// Bytes of the tree's used part: header and nodes.
    pub fn node_bytes(&self) -> u64 {
        (std::mem::size_of::<KdHeader>() + self.node_count as usize * std::mem::size_of::<KdNode>()) as u64
    }
    /// Bytes of what a trace reads of the finished tree: header and nodes, leaf references and
    /// (where written) the leaf-ordered triangles; the buffers themselves are sized for the build.
    pub fn bytes(&self) -> u64 {
        self.node_bytes() + self.ref_count as u64 * 4 + self.after_build_bytes()
    }
    /// Bytes of what the build's last submission adds: the leaf triangles and boxes.
    fn after_build_bytes(&self) -> u64 {
        [&self.leaf_tris, &self.leaf_boxes].iter().map(|b| b.as_ref().map_or(0, |t| t.size)).sum()
    }
}

/// Builds a kd-tree on the GPU from geometry already there. Re-runs with larger buffers on overflow.
pub fn build_on_gpu(ctx: &Context, k: &BuildKernels, input: &BuildInput, plan: &Plan) -> Result<GpuTree> {
    build_with_capacities(ctx, k, input, plan, Capacities::for_build(input.tri_count, plan))
}

/// `build_on_gpu` starting from capacities `cap` (the overflow tests start small, so that every
/// capacity overflows and the build re-runs larger).
pub fn build_with_capacities(
    ctx: &Context,
    k: &BuildKernels,
    input: &BuildInput,
    plan: &Plan,
    cap: Capacities,
) -> Result<GpuTree> {
    let n = input.tri_count;
    if n == 0 {
        return Err(Error::Invalid("cannot build a tree over zero triangles".into()));
    }
    if n as usize > crate::scene::MAX_TRIANGLES {
        return Err(Error::TooLarge(format!("{n} triangles exceed the limit of {}", crate::scene::MAX_TRIANGLES)));
    }
    let full = plan.levels(n);
    let mut cap = cap;
    let mut plan = *plan; // (a stalled look-back scan turns the look-back scan off for the re-run)
    let mut retries = 0;
    let mut rerun_ms = 0.0;
    // the last attempt's buffers and the capacities they were made for
    let mut held: Option<(Capacities, Buffers)> = None;
    loop {
        let levels = cap.levels.clamp(1, full);
        // arrays beyond maxStorageBufferRange: the kernels' `_bda` variants, through addresses
        let addressed = check_limits(ctx, n, &cap, plan.bins)?;
        // a re-run whose buffers keep their sizes (after a bounds overflow, a stalled scan, a cut
        // subtree loop or a pause) builds in the last attempt's: `record` resets what a build
        // reads before writing it, as in fresh ones (the same sizes: the same `addressed`)
        let b = match held.take() {
            Some((c, b)) if Buffers::sizes(n, &c, plan.bins) == Buffers::sizes(n, &cap, plan.bins) => b,
            old => {
                drop(old);
                ctx.check_memory(&format!("the GPU build of {n} triangles"), Buffers::total_bytes(n, &cap, plan.bins))?;
                Buffers::new(ctx, n, &cap, plan.bins, addressed)?
            }
        };
        let kk = if addressed { k.addressed(ctx)? } else { k };
        let nts = timestamp_count(levels, plan.tuning.phase_timestamps);
        let ts = Timestamps::new(ctx, nts)?;
        let (workgroup_sizes, split_kernels, ranked_levels) =
            ctx.submit("GPU build", |cmd| record(ctx, kk, cmd, input, &b, &cap, &plan, levels, 0, &ts))?;
        let mut st: BuildState = ctx.read::<BuildState>(&b.state, 1)?[0];
        let mut continue_ms = 0.0;
        let mut continuations = 0;
        let mut ts_rest = None;
        while let Some(rest) = paused_rest(&st, &plan, &cap, levels, full) {
            // the tree goes deeper than the levels recorded (a deforming mesh's rebuild with the
            // last tree's levels), or has large nodes on a level recorded without its bin pass:
            // the build paused with every buffer intact, and another submission goes on from
            // there, where a re-run would build the levels before it again
            let tr = match ts_rest.take() {
                Some(t) => t,
                None => Timestamps::new(ctx, timestamp_count(rest.levels, false))?,
            };
            ctx.submit("GPU build (continued)", |cmd| {
                record(ctx, kk, cmd, input, &b, &rest.cap, &rest.plan, rest.levels, rest.from, &tr)
            })?;
            st = ctx.read::<BuildState>(&b.state, 1)?[0];
            continue_ms += tr.read_ms(timestamp_count(rest.levels, false))?[1];
            ts_rest = Some(tr);
            continuations += 1;
            if st.overflow == BUILD_OVF_LEVELS && st.depth <= rest.from {
                // (paused again where it was: never seen, but a loop here must end) the re-run
                // below records every level from the start
                break;
            }
        }
        if std::env::var("KDTREE_DEBUG_BUILD").is_ok() {
            eprintln!(
                "build state: overflow {} depth {} subtree depth {} nodes {} leaf refs {} valid {} subtrees {} \
                 built again {} cap {cap:?}",
                st.overflow,
                st.depth,
                st.subtree_depth,
                st.total_nodes,
                st.leaf_refs,
                st.valid_tris,
                st.subtrees,
                st.subtree_rebuilds
            );
            for (d, l) in st.level_stats.iter().enumerate().take_while(|(_, l)| l[0] > 0) {
                eprintln!("  level {d}: nodes {} refs {} leaves {} large {}", l[0], l[1], l[2], l[3]);
            }
        }
        if st.overflow & BUILD_OVF_BAD_INDEX != 0 {
            return Err(Error::Scene(format!("a triangle index is out of range ({} vertices)", input.vertex_count)));
        }
        if st.overflow & BUILD_OVF_BAD_VERTEX != 0 {
            return Err(Error::Scene("a vertex has a non-finite (NaN or infinite) coordinate".into()));
        }
        if st.overflow & BUILD_OVF_SUBTREE_CUT != 0 {
            // a subtree kernel's loops ran past the driver's loop limit (lavapipe ends every loop
            // of an invocation after 65,535 iterations in all): without the big roots' kernel
            // first, then without the subtree pass; the levels build the same tree
            if plan.tuning.subtree_big {
                plan.tuning.subtree_big = false;
            } else {
                plan.tuning.subtrees = super::tuning::SubtreePass::Never;
            }
        }
        if st.overflow & BUILD_OVF_SCAN_STALL != 0 {
            // a look-back scan found a tile that never published (no forward progress between
            // workgroups on this device): the 3-pass scans need none
            plan.tuning.lookback_nodes = false;
        }
        if st.overflow != 0 {
            // what a caller waits for: the GPU time of the attempts that overflowed counts in the
            // build's (`PhaseTimes::rerun_ms`)
            rerun_ms += ts.read_ms(nts)?[nts as usize - 1] + continue_ms;
            let made_for = cap;
            // grow what overflowed and run again
            let grow = |x: u32| x.saturating_mul(2);
            if st.overflow & (BUILD_OVF_REFS | BUILD_OVF_LEAF_REFS) != 0 {
                cap.refs = grow(cap.refs);
                cap.leaf_refs = grow(cap.leaf_refs);
            }
            if st.overflow & BUILD_OVF_LEVEL_NODES != 0 {
                cap.level_nodes = grow(cap.level_nodes);
            }
            if st.overflow & BUILD_OVF_NODES != 0 {
                cap.nodes = grow(cap.nodes);
            }
            if st.overflow & BUILD_OVF_SUBTREES != 0 {
                cap.subtrees = grow(cap.subtrees);
            }
            if st.overflow & BUILD_OVF_LEVELS != 0 {
                cap.levels = full;
                cap.bin_levels = full;
            }
            if st.overflow & BUILD_OVF_BOUNDS != 0 {
                // a level wider than the last tree's by more than the bounds' room: the
                // capacities' dispatches (the bounds fitted again to this tree below)
                cap.bounds = None;
            }
            retries += 1;
            if retries > 8 {
                return Err(Error::TooLarge(format!(
                    "GPU build still overflows after {retries} re-runs (capacities {cap:?})"
                )));
            }
            held = Some((made_for, b));
            continue;
        }
        let mut times = phase_times(&ts.read_ms(nts)?, levels, st.depth, plan.tuning.phase_timestamps);
        times.rerun_ms = rerun_ms;
        times.continue_ms = continue_ms;
        times.total_ms += rerun_ms + continue_ms;
        let boxes = plan.tuning.leaf_boxes.then_some(st.total_nodes);
        let (leaf_tris, leaf_boxes) =
            leaf_triangles(ctx, k, input, (&b.tree, &b.leaf_refs), st.leaf_refs, boxes, &mut times)?;
        let level_stats = st
            .level_stats
            .iter()
            .zip(&st.level_lists)
            .take_while(|(s, _)| s[0] > 0)
            .map(|(s, l)| [s[0], s[1], s[2], s[3], l[0], l[1], l[2]])
            .collect();
        let mut tree = GpuTree {
            tree: b.tree,
            leaf_refs: b.leaf_refs,
            leaf_tris,
            leaf_boxes,
            node_count: st.total_nodes,
            ref_count: st.leaf_refs,
            depth: st.depth.max(st.subtree_depth),
            valid_tris: st.valid_tris,
            times,
            level_stats,
            // (the build's buffers, and what its last submission added)
            peak_bytes: b.bytes,
            retries,
            continuations,
            // the levels this tree used and a margin, for the next build of this scene
            capacities: cap.fitted(&st, full, &plan.tuning),
            lookback_tiles: st.scan_ticket,
            subtree_scratch_nodes: st.scratch_nodes,
            subtree_rebuilds: st.subtree_rebuilds,
            workgroup_sizes,
            split_kernels,
            addressed,
            ranked_levels,
            subtree_clock: st.subtree_clock,
            mesh: None,
        };
        tree.peak_bytes += tree.after_build_bytes();
        return Ok(tree);
    }
}

/// The leaf-ordered triangles of a finished build (leaf_tris.comp over its `refs` references) and,
/// where `boxes` gives its node count, each leaf's box of its triangles (leaf_boxes.comp; none
/// where they would exceed maxStorageBufferRange), in one timed submission whose GPU time joins
/// the build's (`leaf_tris_ms`); no triangles (and no boxes) where they would exceed
/// maxStorageBufferRange (the trace then reads through the refs).
fn leaf_triangles(
    ctx: &Context,
    k: &BuildKernels,
    input: &BuildInput,
    (tree, leaf_refs): (&Buffer, &Buffer),
    refs: u32,
    boxes: Option<u32>,
    times: &mut PhaseTimes,
) -> Result<(Option<Buffer>, Option<Buffer>)> {
    let Some(bytes) = crate::kernels::trace::leaf_tris_bytes(ctx, refs as u64) else { return Ok((None, None)) };
    let out = Buffer::new(ctx, "kd leaf triangles (gpu)", bytes, crate::vk::BufferUsage::Storage)?;
    let box_bytes = boxes.and_then(|n| crate::kernels::trace::leaf_boxes_bytes(ctx, n as u64));
    let box_buf = match box_bytes {
        Some(b) => Some(Buffer::new(ctx, "kd leaf boxes (gpu)", b, crate::vk::BufferUsage::Storage)?),
        None => None,
    };
    let ts = Timestamps::new(ctx, 2)?;
    ctx.submit("leaf triangles", |cmd| {
        ts.reset(cmd);
        ts.write(cmd, 0);
        k.leaf_tris.bind(cmd, &[tree, leaf_refs, input.verts, input.indices, &out], &refs);
        k.leaf_tris.dispatch_1d(cmd, refs as u64);
        // (the boxes read what leaf_tris reads, not what it writes: no barrier between them; every
        // node's 32 bytes are written, an interior node's as zeros)
        if let (Some(n), Some(bb)) = (boxes, &box_buf) {
            k.leaf_boxes.bind(cmd, &[tree, leaf_refs, input.verts, input.indices, bb], &());
            k.leaf_boxes.dispatch_1d(cmd, n as u64);
        }
        ts.write(cmd, 1);
        ctx.compute_to_compute(cmd);
        Ok(())
    })?;
    let t = ts.read_ms(2)?;
    times.phases.leaf_tris_ms = t[1] - t[0];
    times.total_ms += t[1] - t[0];
    Ok((Some(out), box_buf))
}

/// Uploads a host mesh and builds over it; the tree and the mesh stay on the GPU (`GpuTree::mesh`).
pub fn build_mesh_on_gpu(
    ctx: &Context,
    k: &BuildKernels,
    mesh: &Mesh,
    plan: &Plan,
    cap: Capacities,
) -> Result<GpuTree> {
    let n = mesh.triangle_count() as u32;
    let mesh_bytes = mesh.positions.len() as u64 * 12 + n as u64 * 12;
    let build_bytes = Buffers::total_bytes(n, &cap, plan.bins);
    ctx.check_memory(&format!("the GPU build of {n} triangles (mesh and build buffers)"), mesh_bytes + build_bytes)?;
    let verts = Buffer::from_slice(ctx, "vertices", mesh.flat_positions())?;
    let indices = Buffer::from_slice(ctx, "indices", mesh.flat_indices())?;
    let input =
        BuildInput { verts: &verts, indices: &indices, vertex_count: mesh.positions.len() as u32, tri_count: n };
    let mut g = build_with_capacities(ctx, k, &input, plan, cap)?;
    g.mesh = Some((verts, indices));
    Ok(g)
}

/// Builds on the GPU from a host mesh and reads the tree back (for checking, stats, the CLI).
pub fn build_mesh(ctx: &Context, k: &BuildKernels, mesh: &Mesh, plan: &Plan) -> Result<(KdTree, GpuTree)> {
    build_mesh_with_capacities(ctx, k, mesh, plan, Capacities::for_build(mesh.triangle_count() as u32, plan))
}

/// `build_mesh` starting from capacities `cap` (see `build_with_capacities`).
pub fn build_mesh_with_capacities(
    ctx: &Context,
    k: &BuildKernels,
    mesh: &Mesh,
    plan: &Plan,
    cap: Capacities,
) -> Result<(KdTree, GpuTree)> {
    let g = build_mesh_on_gpu(ctx, k, mesh, plan, cap)?;
    Ok((read_tree(ctx, &g)?, g))
}

/// Reads a GPU-built tree back into the host format.
pub fn read_tree(ctx: &Context, g: &GpuTree) -> Result<KdTree> {
    read_tree_buffers(ctx, &g.tree, &g.leaf_refs, g.node_count, g.ref_count, g.valid_tris)
}

/// Reads a tree from its GPU buffers (header + `nodes` nodes, `refs` leaf references).
pub fn read_tree_buffers(
    ctx: &Context,
    tree: &Buffer,
    leaf_refs: &Buffer,
    nodes: u32,
    refs: u32,
    valid_tris: u32,
) -> Result<KdTree> {
    let bytes = ctx.read_bytes(tree, 48 + nodes as u64 * 8)?;
    let header: KdHeader = bytemuck::pod_read_unaligned(&bytes[..48]);
    let nodes: Vec<KdNode> = bytemuck::pod_collect_to_vec(&bytes[48..]);
    let refs: Vec<u32> = if refs > 0 { ctx.read(leaf_refs, refs as usize)? } else { Vec::new() };
    let bounds = (valid_tris > 0).then(|| Aabb {
        min: glam::Vec3::from_slice(&header.bmin[..3]),
        max: glam::Vec3::from_slice(&header.bmax[..3]),
    });
    let tree = KdTree { bounds, nodes, refs, tri_count: header.tri_count, max_depth: header.max_depth };
    crate::kdtree::check::structure(&tree)
        .map_err(|e| Error::Gpu(format!("the GPU build wrote a malformed tree: {e}")))?;
    Ok(tree)
}
