//! Test hooks (feature `test-hooks`): single builder passes on given inputs, so each can be checked
//! against its CPU twin (tests/build_kernels.rs). `LevelInput::run` records one level with the
//! build's own level recorder (`record::Level`), one submission per pass, and reads back what each
//! pass wrote. They allocate small buffers and are not for production use.
use super::capacity::{Buffers, Capacities};
use super::params::{BuildParams, Plan};
use super::pipelines::{BuildKernels, BINDINGS};
use super::record::{initial_state, BuildInput, Level, Pass};
use super::tuning::{SubtreePass, Tuning};
use crate::gpu_types::*;
use crate::kernels::build_twin::TWIN_COSTS;
use crate::scene::Mesh;
use crate::vk::{Buffer, BufferUsage, Cmd, Context, Kernel};
use crate::Result;

/// Single passes and one level of the builder (see the module notes).
pub mod passes {
    use super::*;

    /// One level's input for `LevelInput::run`: the active nodes and their references (tri, node).
    pub struct LevelInput<'a> {
        /// The mesh.
        pub mesh: &'a Mesh,
        /// Nodes.
        pub nodes: &'a [BuildNode],
        /// Leaf references.
        pub refs: &'a [(u32, u32)],
        /// index the level's first child gets in the output tree
        pub total_nodes: u32,
        /// Maximum depth.
        pub max_depth: u32,
        /// override of maxComputeWorkGroupCount.x for the indirect dispatches (forces 2-D grids)
        pub max_groups_x: Option<u32>,
        /// `Tuning::tiny_refs` (0: every node the workgroup split kernel takes)
        pub tiny_refs: u32,
        /// `Tuning::lookback_nodes`: the node scan by look-back, and `Tuning::one_pass_refs`
        pub lookback: bool,
        /// `Tuning::bucket_sweep`: the group and mid kernels' bucketed sweep
        pub bucket: bool,
    }

    fn one_shot<R>(ctx: &Context, f: impl FnOnce(Cmd) -> R) -> Result<R> {
        ctx.submit("build test pass", |cmd| Ok(f(cmd)))
    }

    fn dummy(ctx: &Context) -> Result<Buffer> {
        Buffer::new(ctx, "unused", 16, BufferUsage::Storage)
    }

    fn base_push(ctx: &Context, n: u32) -> BuildPush {
        BuildPush {
            tri_count: n,
            max_depth: 32,
            max_groups_x: ctx.max_workgroup_count_x(),
            cap_refs: u32::MAX,
            cap_level_nodes: u32::MAX,
            cap_nodes: u32::MAX,
            cap_leaf_refs: u32::MAX,
            cap_large: u32::MAX,
            max_leaf_refs: 1,
            cost_traversal: TWIN_COSTS.traversal as f32,
            cost_intersect: TWIN_COSTS.intersect as f32,
            empty_bonus: TWIN_COSTS.empty_bonus as f32,
            ..Default::default()
        }
    }

    /// `kd_div_rn` (glsl/kdtree_trace.glsl) on the GPU for each pair (x, y): the quotients' bits.
    /// `skew`: the fast path's estimate pushed up to 4 ulps off (KD_DIV_TEST_SKEW).
    pub fn div_rn(ctx: &Context, pairs: &[(f32, f32)], skew: bool) -> Result<Vec<u32>> {
        let spv: &[u8] = if skew {
            include_bytes!(concat!(env!("OUT_DIR"), "/exact_probe_skew.spv"))
        } else {
            include_bytes!(concat!(env!("OUT_DIR"), "/exact_probe.spv"))
        };
        let k = Kernel::new(ctx, "exact_probe", spv, 6, 4, 64)?;
        let flat: Vec<u32> = pairs.iter().flat_map(|&(x, y)| [x.to_bits(), y.to_bits()]).collect();
        let input = Buffer::from_slice(ctx, "probe in", &flat)?;
        let out = Buffer::new(ctx, "probe out", pairs.len() as u64 * 4, BufferUsage::Storage)?;
        let d = dummy(ctx)?;
        let n = pairs.len() as u32;
        one_shot(ctx, |cmd| {
            ctx.cmd_fill(cmd, &out, SENTINEL);
            ctx.transfer_to_compute(cmd);
            k.bind(cmd, &[&d, &d, &d, &d, &input, &out], &n);
            k.dispatch_1d(cmd, n as u64);
            ctx.compute_to_transfer(cmd);
        })?;
        ctx.read(&out, pairs.len())
    }

    /// Runs `build_prep`: returns (per-triangle bounds [min, max], valid flags, root min, root max).
    #[allow(clippy::type_complexity)]
    pub fn prep(
        ctx: &Context,
        k: &BuildKernels,
        mesh: &Mesh,
    ) -> Result<(Vec<[[f32; 4]; 2]>, Vec<u32>, [f32; 3], [f32; 3], u32)> {
        let n = mesh.triangle_count() as u32;
        let verts = Buffer::from_slice(ctx, "v", mesh.flat_positions())?;
        let idx = Buffer::from_slice(ctx, "i", mesh.flat_indices())?;
        let tb = Buffer::new(ctx, "tb", n as u64 * 32, BufferUsage::Storage)?;
        let state = Buffer::new(ctx, "st", std::mem::size_of::<BuildState>() as u64, BufferUsage::Storage)?;
        let scan = Buffer::new(ctx, "scan", (n as u64 + 1) * 8, BufferUsage::Storage)?;
        let d = dummy(ctx)?;
        let mut push = base_push(ctx, n);
        push.vertex_count = mesh.positions.len() as u32;
        one_shot(ctx, |cmd| {
            ctx.cmd_update(cmd, &state, bytemuck::bytes_of(&initial_state()));
            ctx.cmd_fill(cmd, &tb, SENTINEL);
            ctx.cmd_fill(cmd, &scan, SENTINEL);
            ctx.transfer_to_compute(cmd);
            k.prep.bind(
                cmd,
                &[&verts, &idx, &tb, &state, &d, &d, &d, &d, &d, &d, &d, &scan, &d, &d, &d, &d, &d, &d, &d],
                &push,
            );
            k.prep.dispatch_1d(cmd, n as u64);
            ctx.compute_to_transfer(cmd);
        })?;
        let bounds: Vec<[[f32; 4]; 2]> = ctx.read(&tb, n as usize)?;
        let flags: Vec<[u32; 2]> = ctx.read(&scan, n as usize)?;
        let st: BuildState = ctx.read(&state, 1)?[0];
        let o2f = |u: u32| f32::from_bits(if u & 0x8000_0000 != 0 { u & 0x7FFF_FFFF } else { !u });
        Ok((
            bounds,
            flags.iter().map(|f| f[0]).collect(),
            [o2f(st.root_min[0]), o2f(st.root_min[1]), o2f(st.root_min[2])],
            [o2f(st.root_max[0]), o2f(st.root_max[1]), o2f(st.root_max[2])],
            st.overflow,
        ))
    }

    /// Runs the 3-pass exclusive scan over `data` (uvec2 elements); returns n + 1 values (the last is
    /// the total).
    pub fn scan2(ctx: &Context, k: &BuildKernels, data: &[[u32; 2]]) -> Result<Vec<[u32; 2]>> {
        scan(ctx, &[&k.scan2[0], &k.scan2[1], &k.scan2[2]], 11, data, false)
    }

    /// Same for uvec4 elements.
    pub fn scan4(ctx: &Context, k: &BuildKernels, data: &[[u32; 4]]) -> Result<Vec<[u32; 4]>> {
        scan(ctx, &[&k.scan4[0], &k.scan4[1], &k.scan4[2]], 12, data, false)
    }

    /// `scan2` in two passes (pass 1, then pass 3 adding up the block sums itself: SCAN_SHORT), for
    /// at most `BUILD_SCAN_SHORT_MAX` elements.
    pub fn scan2_short(ctx: &Context, k: &BuildKernels, data: &[[u32; 2]]) -> Result<Vec<[u32; 2]>> {
        scan(ctx, &[&k.scan2[0], &k.scan2_short], 11, data, false)
    }

    /// `scan4` in two passes.
    pub fn scan4_short(ctx: &Context, k: &BuildKernels, data: &[[u32; 4]]) -> Result<Vec<[u32; 4]>> {
        scan(ctx, &[&k.scan4[0], &k.scan4_short], 12, data, false)
    }

    /// `scan2` in two passes at any length: pass 1 with pass 2 fused in (`BUILD_FLAG_SCAN_FUSED`:
    /// its last workgroup scans the block sums), then pass 3.
    pub fn scan2_fused(ctx: &Context, k: &BuildKernels, data: &[[u32; 2]]) -> Result<Vec<[u32; 2]>> {
        scan(ctx, &[&k.scan2[0], &k.scan2[2]], 11, data, true)
    }

    /// `scan4` in two passes at any length.
    pub fn scan4_fused(ctx: &Context, k: &BuildKernels, data: &[[u32; 4]]) -> Result<Vec<[u32; 4]>> {
        scan(ctx, &[&k.scan4[0], &k.scan4[2]], 12, data, true)
    }

    /// Runs `passes` (pass 1, [pass 2,] pass 3) over `data`; pass 2 runs as one workgroup. `fused`:
    /// pass 1 with `BUILD_FLAG_SCAN_FUSED`.
    fn scan<T: bytemuck::Pod>(
        ctx: &Context,
        passes: &[&Kernel],
        binding: usize,
        data: &[T],
        fused: bool,
    ) -> Result<Vec<T>> {
        let n = data.len() as u32;
        let mut bytes: Vec<u8> = bytemuck::cast_slice(data).to_vec();
        bytes.extend(std::iter::repeat_n(0xEF, std::mem::size_of::<T>())); // the total's slot, poisoned
        let buf = Buffer::from_slice(ctx, "scan", &bytes)?;
        let blocks = Buffer::new(ctx, "blocks", (n as u64 / BUILD_SCAN_BLOCK as u64 + 2) * 16, BufferUsage::Storage)?;
        let state = Buffer::new(ctx, "st", std::mem::size_of::<BuildState>() as u64, BufferUsage::Storage)?;
        let d = dummy(ctx)?;
        let push = BuildPush { n_source: 2, ..base_push(ctx, n) };
        let push = BuildPush { flags: if fused { BUILD_FLAG_SCAN_FUSED } else { 0 }, ..push };
        let mut set = [&d; BINDINGS as usize];
        set[3] = &state;
        set[binding] = &buf;
        set[13] = &blocks;
        one_shot(ctx, |cmd| {
            ctx.cmd_update(cmd, &state, bytemuck::bytes_of(&initial_state()));
            // (pass 1's last-workgroup count lives in the last cell)
            ctx.cmd_fill(cmd, &blocks, 0);
            ctx.transfer_to_compute(cmd);
            for (i, kern) in passes.iter().enumerate() {
                kern.bind(cmd, &set, &push);
                let pass2 = passes.len() == 3 && i == 1;
                kern.dispatch_1d(cmd, if pass2 { 256 } else { (n as u64).div_ceil(BUILD_SCAN_BLOCK as u64) * 256 });
                ctx.compute_to_compute(cmd);
            }
            ctx.compute_to_transfer(cmd);
        })?;
        ctx.read(&buf, n as usize + 1)
    }
}

/// The outputs of one level, pass by pass (see `passes::run_level`).
#[derive(Clone, Debug, Default)]
pub struct LevelOutputs {
    /// Bins buffer after the bin pass.
    pub bins: Vec<u32>,
    /// Level nodes after the split pass.
    pub decided: Vec<BuildNode>,
    /// Flag bits.
    pub flags: Vec<[u32; 2]>,
    /// Level nodes after emit.
    pub emitted: Vec<BuildNode>,
    /// The reference scan after the level: exclusive prefix sums of the flags, total last.
    pub ref_scan: Vec<[u32; 2]>,
    /// The node scan after the level: exclusive prefix sums of the node counts, total last.
    pub node_scan: Vec<[u32; 4]>,
    /// Next level's node records.
    pub next_level: Vec<BuildNode>,
    /// Next level's references (triangle, node).
    pub next_refs: Vec<(u32, u32)>,
    /// Leaf references.
    pub leaf_refs: Vec<u32>,
    /// Output tree nodes.
    pub tree_nodes: Vec<KdNode>,
    /// Build state after the level.
    pub state: Option<BuildState>,
}

impl passes::LevelInput<'_> {
    /// The level's reference scan as whole prefixes (`r` references, the total last): with
    /// `Tuning::one_pass_refs` the buffer holds prefixes within blocks, each block's offset in
    /// the block sums (`ref_prefix` in build_common.glsl).
    fn ref_scan(ctx: &Context, b: &Buffers, plan: &Plan, r: u32) -> Result<Vec<[u32; 2]>> {
        let mut v: Vec<[u32; 2]> = ctx.read(&b.scan_refs, r as usize + 1)?;
        if plan.one_pass_refs() {
            let sums: Vec<[u32; 4]> = ctx.read(&b.block_sums, (r / BUILD_SCAN_BLOCK) as usize + 1)?;
            for (i, p) in v.iter_mut().enumerate() {
                let o = sums[i / BUILD_SCAN_BLOCK as usize];
                *p = [p[0] + o[0], p[1] + o[1]];
            }
        }
        Ok(v)
    }

    /// Each reference's flags (left, right) from the whole prefixes: one scan pass reads them
    /// back the same in both modes.
    fn ref_flags(scan: &[[u32; 2]]) -> Vec<[u32; 2]> {
        scan.windows(2).map(|w| [w[1][0] - w[0][0], w[1][1] - w[0][1]]).collect()
    }

    fn host_dispatch(groups: u32, max_x: u32) -> [u32; 4] {
        if groups == 0 {
            return [0, 1, 1, 0];
        }
        let x = groups.min(max_x);
        [x, groups.div_ceil(x), 1, 0]
    }

    /// Runs one level of the builder on these nodes and references, one pass per submission, and
    /// reads back what each pass wrote.
    pub fn run(&self, ctx: &Context, k: &BuildKernels) -> Result<LevelOutputs> {
        let mesh = self.mesh;
        let n = mesh.triangle_count() as u32;
        let l = self.nodes.len() as u32;
        let r = self.refs.len() as u32;
        let cap = Capacities {
            refs: (r * 4).max(64),
            level_nodes: (l * 2).max(64),
            nodes: self.total_nodes + 2 * l + 64,
            leaf_refs: (r * 4).max(64),
            subtrees: l.max(64),
            // (one level runs, and the next may have large nodes: no bin pass counts as missing)
            levels: 1,
            bin_levels: u32::MAX,
            used: [0, 0],
            bounds: None,
        };
        // the level's own split kernels decide every node (the subtree pass is checked by whole
        // builds, tests/gpu_build.rs); the CPU twin's 32 bins
        let tuning = Tuning {
            tiny_refs: self.tiny_refs,
            lookback_nodes: self.lookback,
            // (and with it the reference scan in one pass, which needs the look-back)
            one_pass_refs: self.lookback,
            bucket_sweep: self.bucket,
            subtrees: SubtreePass::Never,
            ..Tuning::default()
        };
        // leaves of one reference and the twin's costs, as `base_push` and the twin's `decide` (so
        // that the split kernels are tested on nodes of 2-8 references too, which the presets make
        // leaves, and with the empty-side bonus, which they leave out)
        let params = BuildParams { max_leaf_refs: 1, costs: TWIN_COSTS, ..BuildParams::default() };
        let plan = Plan::new(&params, &tuning, &[]).with_twin_bins();
        let b = Buffers::new(ctx, n, &cap, plan.bins, false)?;
        let verts = Buffer::from_slice(ctx, "v", mesh.flat_positions())?;
        let idx = Buffer::from_slice(ctx, "i", mesh.flat_indices())?;
        let input =
            BuildInput { verts: &verts, indices: &idx, vertex_count: mesh.positions.len() as u32, tri_count: n };
        let maxx = self.max_groups_x.unwrap_or(ctx.max_workgroup_count_x());
        let mut push = super::record::push_constants(
            ctx,
            &plan,
            &cap,
            n,
            input.vertex_count,
            self.max_depth + 1,
            self.max_depth + 1,
        );
        push.max_groups_x = maxx;
        let mut st = initial_state();
        st.level_nodes = l;
        st.level_refs = r;
        st.total_nodes = self.total_nodes;
        st.disp_refs = Self::host_dispatch(r.div_ceil(256), maxx);
        st.disp_bin = st.disp_refs;
        st.disp_refs_scan = Self::host_dispatch(r.div_ceil(BUILD_SCAN_BLOCK), maxx);
        st.disp_nodes = Self::host_dispatch(l.div_ceil(64), maxx);
        st.disp_nodes_scan = Self::host_dispatch(l.div_ceil(BUILD_SCAN_BLOCK), maxx);
        st.disp_end = Self::host_dispatch(l.div_ceil(256) + r.div_ceil(256), maxx);
        // every node on the group list: the workgroup kernel takes the ones needs_group picks, and
        // build_split_tiny the rest
        st.group_nodes = l;
        st.disp_split_wg = Self::host_dispatch(l, maxx);
        st.mid_nodes = l;
        st.disp_split_mid = st.disp_split_wg;
        let mut all: Vec<u32> = (0..l).collect();
        all.resize(cap.level_nodes as usize, 0);
        all.extend(0..l);
        ctx.upload(&b.group_list, bytemuck::cast_slice(&all))?;
        let tris: Vec<u32> = self.refs.iter().map(|x| x.0).collect();
        let nodes: Vec<u32> = self.refs.iter().map(|x| x.1).collect();
        ctx.upload(&b.ref_tri[0], bytemuck::cast_slice(&tris))?;
        ctx.upload(&b.ref_node[0], bytemuck::cast_slice(&nodes))?;
        ctx.upload(&b.level[0], bytemuck::cast_slice(self.nodes))?;
        let set = b.set(input.verts, input.indices, 0);
        // prep for the triangle bounds (its state changes are overwritten next), then the level's
        // starting state
        ctx.submit("level harness: prep", |cmd| {
            ctx.cmd_fill(cmd, &b.bins, 0);
            ctx.cmd_fill(cmd, &b.scan_refs, SENTINEL);
            ctx.cmd_fill(cmd, &b.ref_tri[1], SENTINEL);
            ctx.cmd_fill(cmd, &b.level[1], SENTINEL);
            ctx.cmd_fill(cmd, &b.leaf_refs, SENTINEL);
            ctx.cmd_fill(cmd, &b.tree, SENTINEL);
            ctx.cmd_fill(cmd, &b.scan_tiles, 0);
            ctx.cmd_fill(cmd, &b.block_sums, 0);
            ctx.transfer_to_compute(cmd);
            k.prep.bind(cmd, &set, &push);
            k.prep.dispatch_1d(cmd, n as u64);
            ctx.compute_to_transfer(cmd);
            ctx.cmd_update(cmd, &b.state, bytemuck::bytes_of(&st));
            ctx.transfer_to_compute(cmd);
            Ok(())
        })?;
        let chosen = k.choose(ctx, &plan)?;
        let level = Level {
            ctx,
            k,
            chosen: &chosen,
            plan: &plan,
            state: &b.state,
            push,
            light: Default::default(),
            direct: Default::default(),
            last: Default::default(),
            ranked: Default::default(),
        };
        let mut out = LevelOutputs::default();
        // the build's passes, one submission each, reading back what each wrote
        for pass in Pass::LEVEL {
            ctx.submit("level harness: pass", |cmd| {
                // the previous submission's writes, before this one's reads
                ctx.compute_to_indirect(cmd);
                level.record(cmd, pass, &set);
                ctx.compute_to_transfer(cmd);
                Ok(())
            })?;
            match pass {
                Pass::Bin => out.bins = ctx.read(&b.bins, (cap.large() * BUILD_BIN_STRIDE) as usize)?,
                Pass::Split => out.decided = ctx.read(&b.level[0], l as usize)?,
                Pass::Classify if plan.one_pass_refs() => {
                    out.flags = Self::ref_flags(&Self::ref_scan(ctx, &b, &plan, r)?)
                }
                Pass::Classify => out.flags = ctx.read(&b.scan_refs, r as usize)?,
                Pass::Scan => {}
                Pass::Emit => {}
            }
        }
        let s: BuildState = ctx.read(&b.state, 1)?[0];
        out.emitted = ctx.read(&b.level[0], l as usize)?;
        out.ref_scan = Self::ref_scan(ctx, &b, &plan, r)?;
        out.node_scan = ctx.read(&b.scan_nodes, l as usize + 1)?;
        out.next_level = ctx.read(&b.level[1], s.level_nodes as usize)?;
        let nt: Vec<u32> = ctx.read(&b.ref_tri[1], s.level_refs as usize)?;
        let nn: Vec<u32> = ctx.read(&b.ref_node[1], s.level_refs as usize)?;
        out.next_refs = nt.into_iter().zip(nn).collect();
        out.leaf_refs = ctx.read(&b.leaf_refs, s.leaf_refs as usize)?;
        let tb = ctx.read_bytes(&b.tree, 48 + s.total_nodes as u64 * 8)?;
        out.tree_nodes = bytemuck::pod_collect_to_vec(&tb[48..]);
        out.state = Some(s);
        Ok(out)
    }
}
