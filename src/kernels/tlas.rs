//! Two-level scenes on the GPU: a `MeshSet` (every mesh's kd-tree and geometry in one set of
//! buffers, built once) and a `TopLevel` (a BVH over instances, rebuilt from the instance buffer by
//! `record_build` every frame, glsl/tlas.glsl), traced by trace_instances.comp.
//!
//! `record_build` entry: the instance buffer's writes (an upload, or the engine's own compute
//! writes) are visible to compute reads, and earlier uses of the top level were compute reads or
//! transfers (it starts with a barrier against both). Exit: the top level is written and visible
//! to compute reads.
use super::Kernels;
use crate::gpu_types::*;
use crate::kdtree::KdTree;
use crate::scene::Mesh;
use crate::vk::{find_spec, Buffer, BufferUsage, Cmd, Context, Kernel};
use crate::{Error, Result};

/// The trace and the top level's build passes.
pub struct TlasKernels {
    /// Traces rays through a two-level scene.
    pub trace: Kernel,
    /// Spawns shadow rays from a two-level scene's primary hits.
    pub shade: Kernel,
    /// Pixel colours from a two-level scene's hits.
    pub composite: Kernel,
    prep: Kernel,
    morton: Kernel,
    sort_local: Kernel,
    sort_step: Kernel,
    hierarchy: Kernel,
    leaves: Kernel,
    segments: Kernel,
    nodes: Kernel,
}

impl TlasKernels {
    pub(crate) fn new(ctx: &Context) -> Result<TlasKernels> {
        let make = |n: &str| -> Result<Kernel> {
            let s = find_spec(super::TABLE, n)?;
            s.make(ctx, s.sizes[0], false)
        };
        Ok(TlasKernels {
            trace: make("trace_instances")?,
            shade: make("shade_instances")?,
            composite: make("composite_instances")?,
            prep: make("tlas_prep")?,
            morton: make("tlas_morton")?,
            sort_local: make("tlas_sort_local")?,
            sort_step: make("tlas_sort_step")?,
            hierarchy: make("tlas_hierarchy")?,
            leaves: make("tlas_leaves")?,
            segments: make("tlas_segments")?,
            nodes: make("tlas_nodes")?,
        })
    }
}

/// Every mesh's tree and geometry, concatenated: what the trace binds at 0-3 (tree, leaf refs,
/// vertices, indices), 6 (leaf triangles) and 7 (the mesh table).
pub struct MeshSet {
    /// A header (of the whole set) followed by every mesh's nodes.
    pub tree: Buffer,
    /// Every mesh's leaf references (each mesh's own triangle ids).
    pub refs: Buffer,
    /// Every mesh's vertices (xyz f32).
    pub verts: Buffer,
    /// Every mesh's indices (each mesh's own vertex ids).
    pub indices: Buffer,
    /// Every mesh's leaf triangles.
    pub leaf_tris: Buffer,
    /// The mesh table (`KdMeshInfo` per mesh).
    pub meshes: Buffer,
    /// The mesh table on the host.
    pub infos: Vec<KdMeshInfo>,
}

impl MeshSet {
    /// Uploads `meshes` with their trees (`trees[k]` built over `meshes[k]`). An error if a
    /// concatenated buffer exceeds the device's maxStorageBufferRange or a count exceeds 32 bits.
    pub fn upload(ctx: &Context, meshes: &[Mesh], trees: &[&KdTree]) -> Result<MeshSet> {
        if meshes.len() != trees.len() || meshes.is_empty() {
            return Err(Error::Invalid(format!("{} meshes with {} trees", meshes.len(), trees.len())));
        }
        let (mut nodes, mut refs, mut verts, mut idx, mut leaf) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut infos = Vec::with_capacity(meshes.len());
        let too_large = |what: &str| Error::TooLarge(format!("the mesh set's {what} exceed 2^32"));
        for (m, t) in meshes.iter().zip(trees) {
            let b = t.bounds.unwrap_or(crate::scene::Aabb::EMPTY);
            let u = |n: usize, what: &str| u32::try_from(n).map_err(|_| too_large(what));
            infos.push(KdMeshInfo {
                bmin: b.min.extend(0.0).into(),
                bmax: b.max.extend(0.0).into(),
                node_base: u(nodes.len(), "nodes")?,
                node_count: t.nodes.len() as u32,
                ref_base: u(refs.len(), "leaf references")?,
                ref_count: t.refs.len() as u32,
                tri_base: u(idx.len(), "triangles")?,
                tri_count: m.triangle_count() as u32,
                vert_base: u(verts.len(), "vertices")?,
                vert_count: m.positions.len() as u32,
            });
            nodes.extend_from_slice(&t.nodes);
            refs.extend_from_slice(&t.refs);
            if !t.refs.is_empty() {
                leaf.extend(t.leaf_triangles(m).ok_or_else(|| {
                    Error::Invalid(format!("{}: the tree references a triangle the mesh does not have", m.name))
                })?);
            }
            verts.extend_from_slice(&m.positions);
            idx.extend_from_slice(&m.indices);
        }
        let (n, r, tr) = (nodes.len(), refs.len(), idx.len());
        for (what, count) in [("nodes", n), ("leaf references", r), ("triangles", tr), ("vertices", verts.len())] {
            u32::try_from(count).map_err(|_| too_large(what))?;
        }
        let header = KdHeader { node_count: n as u32, ref_count: r as u32, tri_count: tr as u32, ..Default::default() };
        let mut tree = bytemuck::bytes_of(&header).to_vec();
        tree.extend_from_slice(bytemuck::cast_slice(&nodes));
        let refs: Vec<u32> = if refs.is_empty() { vec![0] } else { refs };
        let leaf: Vec<[u32; 4]> = if leaf.is_empty() { vec![[0; 4]] } else { leaf };
        Ok(MeshSet {
            tree: Buffer::from_slice(ctx, "mesh set: trees", &tree)?,
            refs: Buffer::from_slice(ctx, "mesh set: leaf refs", &refs)?,
            verts: Buffer::from_slice(ctx, "mesh set: vertices", &verts)?,
            indices: Buffer::from_slice(ctx, "mesh set: indices", &idx)?,
            leaf_tris: Buffer::from_slice(ctx, "mesh set: leaf triangles", &leaf)?,
            meshes: Buffer::from_slice(ctx, "mesh set: table", &infos)?,
            infos,
        })
    }

    /// Meshes in the set.
    pub fn mesh_count(&self) -> u32 {
        self.infos.len() as u32
    }

    /// Bytes of its buffers (trees, leaf references, geometry, leaf triangles, the mesh table).
    pub fn bytes(&self) -> u64 {
        [&self.tree, &self.refs, &self.verts, &self.indices, &self.leaf_tris, &self.meshes].iter().map(|b| b.size).sum()
    }
}

/// What the last top-level build reported (read after its submission).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TlasStatus {
    /// Instances in the top level.
    pub instances: u32,
    /// Instances with a mesh id out of range or a non-finite or singular transform: never hit.
    pub bad_instances: u32,
}

/// A top level for up to `capacity` instances: the instance buffer an engine (or `upload`) writes,
/// and what `record_build` makes of it.
pub struct TopLevel {
    capacity: u32,
    instances: Buffer,
    prepared: Buffer,
    tlas: Buffer,
    keys: Buffer,
    links: Buffer,
    segments: Buffer,
}

/// The sort length for `n` instances: a power of two, at least 2.
fn sort_len(n: u32) -> u32 {
    n.max(2).next_power_of_two()
}

impl TopLevel {
    /// Buffers for up to `capacity` instances (at least one).
    pub fn new(ctx: &Context, capacity: u32) -> Result<TopLevel> {
        let cap = capacity.max(1);
        if cap >= TLAS_LEAF {
            return Err(Error::TooLarge(format!("{cap} instances exceed the top level's 2^31 - 1")));
        }
        let np = sort_len(cap) as u64;
        let sz = |t: usize, n: u64| t as u64 * n;
        Ok(TopLevel {
            capacity: cap,
            instances: Buffer::new(
                ctx,
                "instances",
                sz(std::mem::size_of::<KdInstance>(), cap as u64),
                BufferUsage::Storage,
            )?,
            prepared: Buffer::new(
                ctx,
                "prepared instances",
                sz(std::mem::size_of::<KdInstanceGpu>(), cap as u64),
                BufferUsage::Storage,
            )?,
            tlas: Buffer::new(
                ctx,
                "top level",
                std::mem::size_of::<TlasHeader>() as u64 + sz(std::mem::size_of::<TlasNode>(), cap as u64),
                BufferUsage::Storage,
            )?,
            keys: Buffer::new(ctx, "top-level keys", sz(8, np), BufferUsage::Storage)?,
            links: Buffer::new(ctx, "top-level links", sz(4, 4 * cap as u64), BufferUsage::Storage)?,
            segments: Buffer::new(ctx, "top-level segment tree", sz(32, 2 * np), BufferUsage::Storage)?,
        })
    }

    /// Bytes of every buffer it holds: the instance buffer, what a trace reads and the build's
    /// scratch (keys, links, segment tree).
    pub fn bytes(&self) -> u64 {
        [&self.instances, &self.prepared, &self.tlas, &self.keys, &self.links, &self.segments]
            .iter()
            .map(|b| b.size)
            .sum()
    }

    /// Instances it holds at most.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// The instance buffer (`KdInstance` each): an engine writes it on the GPU, or `upload` does.
    pub fn instance_buffer(&self) -> &Buffer {
        &self.instances
    }

    /// The top level (header and nodes: the trace's binding 8).
    pub fn tree(&self) -> &Buffer {
        &self.tlas
    }

    /// The prepared instances (the trace's binding 9).
    pub fn prepared(&self) -> &Buffer {
        &self.prepared
    }

    /// Writes `instances` into the instance buffer (and waits).
    pub fn upload(&self, ctx: &Context, instances: &[KdInstance]) -> Result<()> {
        self.check_count(instances.len())?;
        ctx.upload(&self.instances, bytemuck::cast_slice(instances))
    }

    fn check_count(&self, n: usize) -> Result<()> {
        if n > self.capacity as usize {
            return Err(Error::TooLarge(format!("{n} instances in a top level for {}", self.capacity)));
        }
        Ok(())
    }

    /// Records the build over the first `count` instances of the instance buffer against `set`
    /// (the module's note gives the barriers it expects and leaves).
    pub fn record_build(&self, ctx: &Context, k: &Kernels, cmd: Cmd, set: &MeshSet, count: u32) -> Result<()> {
        self.check_count(count as usize)?;
        let t = &k.tlas;
        let header = TlasHeader {
            pad_a: [0.0; 4],
            pad_b: [0.0; 4],
            cmin: [u32::MAX; 4],
            cmax: [0; 4],
            instance_count: count,
            root: TLAS_NONE,
            bad_instances: 0,
            mesh_count: set.mesh_count(),
        };
        ctx.compute_and_transfer_to_compute_and_transfer(cmd);
        ctx.cmd_update(cmd, &self.tlas, bytemuck::bytes_of(&header));
        ctx.transfer_to_compute(cmd);
        if count == 0 {
            return Ok(());
        }
        let np = sort_len(count);
        let mut push =
            TlasPush { instance_count: count, n_pow2: np, mesh_count: set.mesh_count(), ..Default::default() };
        let b = [&set.meshes, &self.instances, &self.prepared, &self.tlas, &self.keys, &self.links, &self.segments];
        t.prep.bind(cmd, &b, &push);
        t.prep.dispatch_1d(cmd, count as u64);
        ctx.compute_to_compute(cmd);
        t.morton.bind(cmd, &b, &push);
        t.morton.dispatch_1d(cmd, np as u64);
        ctx.compute_to_compute(cmd);
        // bitonic: each block whole in shared memory, then per larger stage its steps across blocks
        // one dispatch each and the rest within blocks
        let block = TLAS_SORT_BLOCK;
        let local_threads = np.div_ceil(block) as u64 * 256;
        t.sort_local.bind(cmd, &b, &push);
        t.sort_local.dispatch_1d(cmd, local_threads);
        ctx.compute_to_compute(cmd);
        let mut stage = block * 2;
        while stage <= np {
            let mut j = stage / 2;
            while j >= block {
                push.k = stage;
                push.j = j;
                t.sort_step.bind(cmd, &b, &push);
                t.sort_step.dispatch_1d(cmd, np as u64 / 2);
                ctx.compute_to_compute(cmd);
                j /= 2;
            }
            push.k = stage;
            push.j = block / 2;
            t.sort_local.bind(cmd, &b, &push);
            t.sort_local.dispatch_1d(cmd, local_threads);
            ctx.compute_to_compute(cmd);
            stage *= 2;
        }
        push.k = 0;
        push.j = 0;
        t.hierarchy.bind(cmd, &b, &push);
        t.hierarchy.dispatch_1d(cmd, count.saturating_sub(1).max(1) as u64);
        ctx.compute_to_compute(cmd);
        // the bounds: the leaves' into their parents and the segment tree's bottom, its levels up,
        // then every internal node's from its leaf range
        t.leaves.bind(cmd, &b, &push);
        t.leaves.dispatch_1d(cmd, np as u64);
        ctx.compute_to_compute(cmd);
        let mut first = np / 2;
        while first >= 1 {
            push.j = first;
            t.segments.bind(cmd, &b, &push);
            t.segments.dispatch_1d(cmd, first as u64);
            ctx.compute_to_compute(cmd);
            first /= 2;
        }
        push.j = 0;
        t.nodes.bind(cmd, &b, &push);
        t.nodes.dispatch_1d(cmd, count.saturating_sub(1).max(1) as u64);
        ctx.compute_to_compute(cmd);
        Ok(())
    }

    /// What the last completed build reported.
    pub fn status(&self, ctx: &Context) -> Result<TlasStatus> {
        let h: TlasHeader = ctx.read(&self.tlas, 1)?[0];
        Ok(TlasStatus { instances: h.instance_count, bad_instances: h.bad_instances })
    }

    /// The header and the nodes of the last completed build (tests).
    pub fn read(&self, ctx: &Context) -> Result<(TlasHeader, Vec<TlasNode>, Vec<KdInstanceGpu>)> {
        let h: TlasHeader = ctx.read(&self.tlas, 1)?[0];
        let n = h.instance_count as usize;
        let bytes =
            ctx.read_bytes(&self.tlas, (std::mem::size_of::<TlasHeader>() + n.saturating_sub(1) * 64) as u64)?;
        let nodes = bytemuck::pod_collect_to_vec(&bytes[std::mem::size_of::<TlasHeader>()..]);
        let prepared = ctx.read(&self.prepared, n)?;
        Ok((h, nodes, prepared))
    }
}

/// Records the trace of a two-level scene (bindings: the set's 0-3, rays 4, hits 5, the set's leaf
/// triangles 6 and table 7, the top level 8 and its prepared instances 9).
pub fn record_trace(
    k: &Kernels,
    cmd: Cmd,
    set: &MeshSet,
    top: &TopLevel,
    rays: &Buffer,
    hits: &Buffer,
    push: &TracePush,
) {
    let b = [
        &set.tree,
        &set.refs,
        &set.verts,
        &set.indices,
        rays,
        hits,
        &set.leaf_tris,
        &set.meshes,
        &top.tlas,
        &top.prepared,
    ];
    k.tlas.trace.bind(cmd, &b, push);
    k.tlas.trace.dispatch_1d(cmd, super::trace::trace_threads(push));
}

/// Records the shadow-ray setup from a two-level scene's primary hits (bindings: the set's 0-3,
/// hits 4, rays 5, leaf triangles 8, the set's table 9, the top level 10, its instances 11).
pub fn record_shade(
    k: &Kernels,
    cmd: Cmd,
    set: &MeshSet,
    top: &TopLevel,
    primary_hits: &Buffer,
    shadow_rays: &Buffer,
    push: &ShadePush,
) {
    let b = [
        &set.tree,
        &set.refs,
        &set.verts,
        &set.indices,
        primary_hits,
        shadow_rays,
        primary_hits,
        primary_hits,
        &set.leaf_tris,
        &set.meshes,
        &top.tlas,
        &top.prepared,
    ];
    k.tlas.shade.bind(cmd, &b, push);
    k.tlas.shade.dispatch_1d(cmd, push.ray_count as u64);
}

/// Records the composite pass of a two-level scene (bindings as `record_shade`'s, with the shadow
/// hits 5, pixels 6, stats 7 and the per-triangle colours 12); it adds (primary hits, shadow rays,
/// faults) into `stats`.
#[allow(clippy::too_many_arguments)]
pub fn record_composite(
    k: &Kernels,
    cmd: Cmd,
    set: &MeshSet,
    top: &TopLevel,
    colors: &Buffer,
    (primary_hits, shadow_hits): (&Buffer, &Buffer),
    pixels: &Buffer,
    stats: &Buffer,
    push: &ShadePush,
) {
    let b = [
        &set.tree,
        &set.refs,
        &set.verts,
        &set.indices,
        primary_hits,
        shadow_hits,
        pixels,
        stats,
        &set.leaf_tris,
        &set.meshes,
        &top.tlas,
        &top.prepared,
        colors,
    ];
    k.tlas.composite.bind(cmd, &b, push);
    k.tlas.composite.dispatch_1d(cmd, push.ray_count as u64);
}
