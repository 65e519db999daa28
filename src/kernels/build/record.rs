//! Records a whole build into one command buffer: no CPU wait between levels.
//!
//! OVERVIEW - one level, in order (`Pass`; each barrier is compute -> compute + indirect):
//!
//! 1. `Bin`: per reference of a large node, its bin counts (shared-memory atomics). Barrier.
//! 2. `Split`: split_tiny (a few lanes a node), split (a workgroup a node), split_mid (a smaller
//!    workgroup): disjoint sets of nodes, so one barrier after all three.
//! 3. `Classify`: pass 1 of the reference scan with the classification (left / right / both)
//!    fused in; beside it (no barrier between) the node scan by look-back, which needs only the
//!    split decisions (produce_counts.glsl). Barrier.
//! 4. `Scan`: passes 2 and 3 of the reference scan (pass 3 alone with two-pass scans: SCAN_SHORT
//!    where the level's capacity is at most `BUILD_SCAN_SHORT_MAX`, else after pass 1's last
//!    workgroup scanned the block sums; none with `Tuning::one_pass_refs`, whose classify pass
//!    leaves prefixes within blocks for the readers to add their block's offset to); without the
//!    look-back, the node scan in three (two) passes. A barrier after each.
//! 5. `Emit`: emit (tree nodes, next level's records) and scatter (references), which write
//!    disjoint buffers, in one dispatch (build_emit_scatter). Its last workgroup to finish ends
//!    the level (build_level_end.glsl: counters, capacity checks, the next level's indirect
//!    arguments), so that takes no dispatch and barrier of its own. Barrier.
//!
//! A ranked level (`Tuning::split_ranks`: where no level can hold more than
//! `BUILD_RANKED_NODES_MAX` nodes, from the first level the last tree had no bin-pass node on)
//! records no `Classify` or
//! `Scan`: its split kernels' `_ranked` variants rank each node's references as they decide it,
//! and `build_emit_scatter_ranked` scans the level's nodes in every workgroup.
//!
//! Before the levels: prep (bounds, zero-area test), a scan of the valid triangles (with
//! `Tuning::prep_scan` one dispatch for both), compact and level_init (one barrier after both); in
//! a submission that continues a paused build (a level's end found its children on a level not
//! recorded, or large nodes on one recorded without its bin pass), level_init's resume instead (the
//! paused level's dispatches). After them, with the subtree pass: subtree count (beside it, with
//! `Tuning::subtree_big`, the big roots' count), a scan of the roots, subtree_end, the kept
//! subtrees' copy (build_subtree_kept) beside the write pass of those not kept (and the big roots'
//! write pass; no workgroups where every subtree was kept); with `Tuning::treelets` the treelet
//! order (build_treelet.glsl: init, a scan of the clusters, write, copy); then finish (the header).
//! With `Tuning::phase_timestamps` a timestamp follows each level pass.
//!
//! The level test harness (test-hooks, `harness.rs`) records the same passes through `Level`, one
//! submission per pass, reading back what each wrote.
use super::capacity::{Buffers, Capacities};
use super::params::Plan;
use super::pipelines::{BuildKernels, Chosen, BINDINGS};
use super::timing::{subtree_marks, timestamp_count, TS_PER_LEVEL};
use crate::gpu_types::*;
use crate::vk::{Buffer, Cmd, Context, Kernel, Timestamps};
use crate::Result;

/// Input geometry on the GPU: xyz f32 vertices and u32 triangle indices.
pub struct BuildInput<'a> {
    /// Vertex positions (xyz f32).
    pub verts: &'a Buffer,
    /// Triangle indices.
    pub indices: &'a Buffer,
    /// Number of vertices.
    pub vertex_count: u32,
    /// Triangles in the index buffer.
    pub tri_count: u32,
}

/// The state a build starts from (root bounds at their identities).
pub(crate) fn initial_state() -> BuildState {
    let mut s: BuildState = bytemuck::Zeroable::zeroed();
    s.root_min = [u32::MAX; 4];
    s
}

/// The push constants of a build of `n` triangles over `vertex_count` vertices with the depth cap
/// `levels - 1`, whose submission records the levels before `levels_end`.
pub(crate) fn push_constants(
    ctx: &Context,
    plan: &Plan,
    cap: &Capacities,
    n: u32,
    vertex_count: u32,
    levels: u32,
    levels_end: u32,
) -> BuildPush {
    let c = &plan.params.costs;
    // the direct levels' bounds; none (u32 max): nothing past the capacities, which the level's
    // end checks anyway. The lists 16 bits each: `Capacities::bounds_of` gives none where one
    // needs more; a caller's larger value is cut, and the level's end checks the same cut value
    let [dir_refs, dir_nodes, dir_lists] = match cap.bounds {
        None => [u32::MAX; 3],
        Some(b) => [b.refs, b.nodes, b.groups.min(0xFFFF) | b.mids.min(0xFFFF) << 16],
    };
    BuildPush {
        tri_count: n,
        max_depth: levels - 1,
        n_source: 0,
        max_groups_x: ctx.max_workgroup_count_x(),
        cap_refs: cap.refs,
        cap_level_nodes: cap.level_nodes,
        cap_nodes: cap.nodes,
        cap_leaf_refs: cap.leaf_refs,
        cap_large: cap.large(),
        max_leaf_refs: plan.params.max_leaf_refs,
        cost_traversal: c.traversal as f32,
        cost_intersect: c.intersect as f32,
        empty_bonus: c.empty_bonus as f32,
        flags: plan.flags(),
        vertex_count,
        tiny_refs: plan.tiny_refs(),
        cap_subtrees: cap.subtrees,
        mid_refs: plan.mid_refs(),
        // (level 0's wherever the root may need it: the end of each level checks the levels
        // after it, nothing checks the root's)
        bin_levels: if plan.no_zero_skip { levels } else { cap.bin_levels.clamp(u32::from(n > BUILD_SMALL), levels) },
        levels_end,
        bin_inline_max: plan.bin_inline_max(n),
        dir_refs,
        dir_nodes,
        dir_lists,
    }
}

/// Levels each submission that continues a paused build records at least
/// (`GpuTree::continuations`): a deforming mesh's tree deepens by a level or two between
/// rebuilds; each submission more costs a wait on the host, each level more its dispatches and
/// barriers.
pub const CONTINUE_LEVELS: u32 = 4;

/// How the rest of a paused build is recorded (`record` from level `from`).
pub(crate) struct Rest {
    pub(crate) from: u32,
    /// the levels it records up to (its `levels`), each with its bin pass
    pub(crate) levels: u32,
    pub(crate) cap: Capacities,
    /// the build's plan, its timestamps the start and end alone (those of the levels before
    /// `from` are not written)
    pub(crate) plan: Plan,
}

/// The rest of a build of `recorded` levels (of at most `full`, the depth cap + 1) with `cap` and
/// `plan`, whose state is `st`: None where it did not pause (build_level_end.glsl: its only flag
/// BUILD_OVF_LEVELS, nodes left for a level before the depth cap). It goes on to the levels first
/// recorded or CONTINUE_LEVELS more.
pub(crate) fn paused_rest(st: &BuildState, plan: &Plan, cap: &Capacities, recorded: u32, full: u32) -> Option<Rest> {
    if st.overflow != BUILD_OVF_LEVELS || st.paused_nodes == 0 || st.depth >= full {
        return None;
    }
    let levels = (st.depth + CONTINUE_LEVELS).max(recorded).min(full);
    let mut plan = *plan;
    plan.tuning.phase_timestamps = false;
    Some(Rest { from: st.depth, levels, cap: Capacities { levels, bin_levels: levels, ..*cap }, plan })
}

/// The passes of one level, in order (see the OVERVIEW).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Pass {
    Bin,
    Split,
    Classify,
    Scan,
    Emit,
}

impl Pass {
    pub(crate) const LEVEL: [Pass; 5] = [Pass::Bin, Pass::Split, Pass::Classify, Pass::Scan, Pass::Emit];
}

/// How a pass is dispatched: from the indirect arguments at this offset of the state, or direct
/// for this many threads.
#[derive(Clone, Copy)]
enum Groups {
    Indirect(u64),
    Threads(u64),
}

/// How a scan runs (`Tuning::two_pass_scans`, scan.glsl): passes 1, 2 and 3; pass 1 and SCAN_SHORT's
/// pass 3 (capacity at most `BUILD_SCAN_SHORT_MAX`); pass 1 with pass 2 in its last workgroup, and
/// pass 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ScanMode {
    ThreePass,
    Short,
    Fused,
}

/// What one level's passes record with: the chosen pipelines, the plan, the state buffer that
/// holds the indirect arguments, and the push constants.
pub(crate) struct Level<'a> {
    pub(crate) ctx: &'a Context,
    pub(crate) k: &'a BuildKernels,
    pub(crate) chosen: &'a Chosen<'a>,
    pub(crate) plan: &'a Plan,
    pub(crate) state: &'a Buffer,
    pub(crate) push: BuildPush,
    /// Set while `record` records passes whose barriers may be compute -> compute
    /// (`Tuning::light_barriers`): the pass after each reads no indirect arguments they wrote.
    pub(crate) light: std::cell::Cell<bool>,
    /// Set by `record` while it records the level passes of a build that dispatches them directly,
    /// with the workgroups their capacities allow (`Plan::direct_levels`), instead of from the
    /// arguments the previous level's end wrote: then no level but the last needs a compute ->
    /// indirect barrier. (Only the level passes: the subtree and treelet passes, which share some
    /// of the levels' argument slots, stay indirect.)
    pub(crate) direct: std::cell::Cell<bool>,
    /// Set by `record` while it records the last level (whose end writes the subtree pass's
    /// arguments: its emit pass's barrier stays compute -> indirect).
    pub(crate) last: std::cell::Cell<bool>,
    /// Set by `record` while it records a ranked level (`Tuning::split_ranks`): no classify or
    /// scan pass.
    pub(crate) ranked: std::cell::Cell<bool>,
}

impl Level<'_> {
    fn sync(&self, cmd: Cmd) {
        if self.light.get() {
            self.ctx.compute_to_compute(cmd);
        } else {
            self.ctx.compute_to_indirect(cmd);
        }
    }
    /// With `direct`, the workgroups a level pass dispatched from the arguments at `offset` can
    /// need at most, from the capacities (each kernel finds its own count in the state and lets
    /// the workgroups past it go); None for the passes that stay indirect (the subtree pass's).
    fn direct_groups(&self, offset: u64) -> Option<u64> {
        if !self.direct.get() {
            return None;
        }
        let p = &self.push;
        let refs = p.cap_refs.min(p.dir_refs) as u64;
        let nodes = p.cap_level_nodes.min(p.dir_nodes) as u64;
        // a list's nodes have more than `above` references each, in disjoint ranges of the level's
        // (and no more than the bounds fitted to the last tree, where there are some)
        let bounded = p.dir_lists != u32::MAX;
        let lists = [p.dir_lists & 0xFFFF, p.dir_lists >> 16].map(|b| if bounded { b as u64 } else { u64::MAX });
        let list = |above: u32, i: usize| nodes.min(refs / (above as u64 + 1) + 1).min(lists[i]);
        Some(match offset {
            BuildState::DISP_BIN => refs.div_ceil(256),
            BuildState::DISP_NODES => nodes.div_ceil(64),
            BuildState::DISP_SPLIT_WG => list(p.mid_refs.max(p.tiny_refs), 0),
            BuildState::DISP_SPLIT_MID => {
                list(if self.plan.subtree_pass() { self.plan.subtree_max() } else { p.tiny_refs }, 1)
            }
            BuildState::DISP_REFS_SCAN => refs.div_ceil(BUILD_SCAN_BLOCK as u64),
            BuildState::DISP_NODES_SCAN => nodes.div_ceil(BUILD_SCAN_BLOCK as u64),
            BuildState::DISP_END => nodes.div_ceil(256) + refs.div_ceil(256),
            _ => return None,
        })
    }
    fn indirect(
        &self,
        cmd: Cmd,
        kern: &Kernel,
        set: &[&Buffer; BINDINGS as usize],
        p: &BuildPush,
        offset: u64,
        barrier: bool,
    ) {
        kern.bind(cmd, set, p);
        match self.direct_groups(offset) {
            Some(groups) => kern.dispatch_groups(cmd, groups),
            None => kern.dispatch_indirect(cmd, self.state, offset),
        }
        if barrier {
            self.sync(cmd);
        }
    }
    fn direct(
        &self,
        cmd: Cmd,
        kern: &Kernel,
        set: &[&Buffer; BINDINGS as usize],
        p: &BuildPush,
        threads: u64,
        barrier: bool,
    ) {
        kern.bind(cmd, set, p);
        kern.dispatch_1d(cmd, threads);
        if barrier {
            self.sync(cmd);
        }
    }
    /// How a scan of at most `cap` elements runs: the one rule for both its push constants
    /// (`scan_push`) and its passes (`scan_rest`).
    fn scan_mode(&self, cap: u32) -> ScanMode {
        match (self.plan.tuning.two_pass_scans, cap <= BUILD_SCAN_SHORT_MAX) {
            (false, _) => ScanMode::ThreePass,
            (true, true) => ScanMode::Short,
            (true, false) => ScanMode::Fused,
        }
    }
    /// `p` for every pass of a scan of at most `cap` elements (`BUILD_FLAG_SCAN_FUSED` where its
    /// pass 2 runs in pass 1).
    fn scan_push(&self, p: BuildPush, cap: u32) -> BuildPush {
        let fused = self.scan_mode(cap) == ScanMode::Fused;
        BuildPush { flags: p.flags | if fused { BUILD_FLAG_SCAN_FUSED } else { 0 }, ..p }
    }

    /// Passes 2 and 3 of a scan of at most `cap` elements (pass 1 recorded with `scan_push`'s
    /// constants, `p`), pass 3 dispatched as `groups`. With two-pass scans pass 3 alone: SCAN_SHORT
    /// where the host knows the scan to be short, else after pass 1's fused pass 2.
    fn scan_rest(
        &self,
        cmd: Cmd,
        kern: (&[Kernel; 3], &Kernel),
        set: &[&Buffer; BINDINGS as usize],
        p: &BuildPush,
        cap: u32,
        groups: Groups,
    ) {
        let last = match self.scan_mode(cap) {
            ScanMode::ThreePass => {
                self.direct(cmd, &kern.0[1], set, p, 256, true);
                &kern.0[2]
            }
            ScanMode::Short => kern.1,
            ScanMode::Fused => &kern.0[2],
        };
        match groups {
            Groups::Indirect(offset) => self.indirect(cmd, last, set, p, offset, true),
            Groups::Threads(threads) => self.direct(cmd, last, set, p, threads, true),
        }
    }

    /// Records pass `pass` of a level whose bindings are `set`, with its barrier(s).
    pub(crate) fn record(&self, cmd: Cmd, pass: Pass, set: &[&Buffer; BINDINGS as usize]) {
        if self.ranked.get() && matches!(pass, Pass::Classify | Pass::Scan) {
            // (the split kernels ranked the references, emit/scatter scans the nodes)
            return;
        }
        let (k, push) = (self.k, &self.push);
        let p_refs = self.scan_push(BuildPush { n_source: 0, ..*push }, push.cap_refs);
        let p_nodes = self.scan_push(BuildPush { n_source: 1, ..*push }, push.cap_level_nodes);
        // (the emit pass's last workgroup writes the next level's indirect arguments; dispatched
        // directly, the levels read none of them: `record` makes the last level's barrier full)
        self.light
            .set(self.plan.tuning.light_barriers && (pass != Pass::Emit || (self.direct.get() && !self.last.get())));
        match pass {
            Pass::Bin => self.indirect(cmd, self.chosen.bin, set, push, BuildState::DISP_BIN, true),
            Pass::Split => {
                // the split kernels decide disjoint sets of nodes (see needs_group / is_mid); each
                // writes only the decision fields (axis, split, bad refines) of its own nodes, which
                // the others load only with a node they skip (the choice of kernel reads none of
                // them), so they run concurrently: one barrier after the last. With the subtree
                // pass taking every node the mid kernel would, its list is empty: not recorded.
                // (a ranked level: their variants that also rank the nodes' references)
                let c = self.chosen;
                let [tiny, split, mid] = match c.ranked.filter(|_| self.ranked.get()) {
                    Some(r) => r,
                    None => [c.split_tiny, c.split, c.split_mid],
                };
                self.indirect(cmd, tiny, set, push, BuildState::DISP_NODES, false);
                self.indirect(cmd, split, set, push, BuildState::DISP_SPLIT_WG, false);
                if self.plan.mid_kernel_runs() {
                    self.indirect(cmd, mid, set, push, BuildState::DISP_SPLIT_MID, false);
                }
                self.sync(cmd);
            }
            Pass::Classify => {
                // the node scan needs only the split decisions (produce_counts.glsl): by look-back
                // it runs beside the reference scan's pass 1, one barrier after both (the 3-pass
                // node scan shares the block sums with the reference scan: after it, in `Scan`;
                // `node_scan_beside` off: the look-back scan there too)
                let beside = self.plan.tuning.lookback_nodes && self.plan.tuning.node_scan_beside;
                if self.plan.one_pass_refs() {
                    // the whole reference scan: prefixes within blocks, pass 2 in the last workgroup
                    let p = BuildPush { flags: p_refs.flags | BUILD_FLAG_SCAN_FUSED, ..p_refs };
                    self.indirect(cmd, &k.classify_in_block, set, &p, BuildState::DISP_REFS_SCAN, !beside);
                } else {
                    self.indirect(cmd, &k.classify, set, &p_refs, BuildState::DISP_REFS_SCAN, !beside);
                }
                if beside {
                    self.indirect(cmd, self.chosen.node_counts_lb, set, &p_nodes, BuildState::DISP_NODES_SCAN, true);
                }
            }
            Pass::Scan => {
                let (refs, nodes) = ((&k.scan2, &k.scan2_short), (&k.scan4, &k.scan4_short));
                if !self.plan.one_pass_refs() {
                    let groups = Groups::Indirect(BuildState::DISP_REFS_SCAN);
                    self.scan_rest(cmd, refs, set, &p_refs, push.cap_refs, groups);
                }
                if self.plan.tuning.lookback_nodes && !self.plan.tuning.node_scan_beside {
                    self.indirect(cmd, self.chosen.node_counts_lb, set, &p_nodes, BuildState::DISP_NODES_SCAN, true);
                } else if !self.plan.tuning.lookback_nodes {
                    self.indirect(cmd, &k.node_counts, set, &p_nodes, BuildState::DISP_NODES_SCAN, true);
                    self.scan_rest(
                        cmd,
                        nodes,
                        set,
                        &p_nodes,
                        push.cap_level_nodes,
                        Groups::Indirect(BuildState::DISP_NODES_SCAN),
                    );
                }
            }
            Pass::Emit => {
                // (its last workgroup ends the level)
                let kern = if self.ranked.get() { &k.emit_scatter_ranked } else { &k.emit_scatter };
                self.indirect(cmd, kern, set, push, BuildState::DISP_END, true)
            }
        }
        self.light.set(false);
    }
}

/// Records the build into `cmd`: levels `from` to `levels - 1`, then the subtree pass and the
/// header. `from` 0 is a whole build; a later `from` continues one that paused before level
/// `from` (BUILD_OVF_LEVELS with nodes left: build_level_end.glsl) from the state and buffers it
/// left. `ts` gets `timestamp_count(levels, ..)` timestamps (a continuation's phase timestamps
/// of the levels before `from` are not written: record it without them). Returns the workgroup
/// sizes it recorded with (group split, mid split, subtree pass (0: none), tiny split), the
/// names of the group and mid split kernels and how many ranked levels it recorded.
#[allow(clippy::too_many_arguments)]
pub(crate) fn record(
    ctx: &Context,
    k: &BuildKernels,
    cmd: Cmd,
    input: &BuildInput,
    b: &Buffers,
    cap: &Capacities,
    plan: &Plan,
    levels: u32,
    from: u32,
    ts: &Timestamps,
) -> Result<([u32; 4], [&'static str; 2], u32)> {
    let n = input.tri_count;
    let plan = &plan.for_triangles(n)?;
    let chosen = k.choose(ctx, plan)?;
    // the depth cap is the plan's, however many levels are recorded (Capacities::levels)
    let push = push_constants(ctx, plan, cap, n, input.vertex_count, plan.levels(n), levels);
    let direct = plan.direct_levels(cap, n);
    // ranked levels: where no level can have more nodes than emit/scatter's own node scan holds
    // (the level's end stops a build at a level past the capacity, or past the bounds of directly
    // dispatched levels), those from `rank_from` (below) on
    let most_nodes = if direct { cap.level_nodes.min(push.dir_nodes) } else { cap.level_nodes };
    let ranks = chosen.ranked.is_some() && most_nodes <= BUILD_RANKED_NODES_MAX;
    let flags = push.flags | if direct { BUILD_FLAG_DIRECT_LEVELS } else { 0 };
    // from the first level the last tree had no node on that the bin pass binned (its margin of
    // bin passes ranked too: the ranked split kernels rank such a node's references as well, one
    // workgroup's loop; with `Tuning::rank_binned` from the root), or for capacities fitted to no
    // tree the first without a bin pass
    let rank_from = match (cap.used[0] > 0, plan.tuning.rank_binned) {
        (true, true) => 0,
        (true, false) => cap.used[1].min(push.bin_levels),
        (false, _) => push.bin_levels,
    };
    let push = BuildPush { flags, ..push };
    let (cells, state) = (Default::default, &b.state);
    let level = Level {
        ctx,
        k,
        chosen: &chosen,
        plan,
        state,
        push,
        light: cells(),
        direct: cells(),
        last: cells(),
        ranked: cells(),
    };
    let mut ranked_levels = 0;
    let s0 = b.set(input.verts, input.indices, 0);
    if from == 0 {
        ctx.cmd_update(cmd, &b.state, bytemuck::bytes_of(&initial_state()));
        ctx.cmd_fill(cmd, &b.bins, 0);
        // (also without the look-back: the level's end reads the ticket and stall flag kept there;
        // the block sums' last cell is scan pass 1's last-workgroup count)
        ctx.cmd_fill(cmd, &b.scan_tiles, 0);
        ctx.cmd_fill(cmd, &b.block_sums, 0);
        ctx.transfer_to_compute(cmd);
    }
    ts.reset(cmd);
    ts.write(cmd, 0);
    // Outside the level passes too, a barrier is compute -> indirect only where an indirect
    // dispatch after it reads the state buffer, which a pass wrote since the last such barrier
    // (the validation layers' synchronization checks see the whole buffer as written): after
    // level_init (level 0's arguments), each level's emit pass (the next level's and the
    // subtree pass's: `Level::record`), the subtree counting pass (which counts into the state),
    // subtree_end (the kept copy's and the write pass's arguments) and the treelet pass's; the
    // others compute -> compute (`Tuning::light_barriers`).
    let light = plan.tuning.light_barriers;
    if from == 0 {
        // before the levels: bounds and the zero-area test, a scan of the valid triangles, compaction
        let t = n as u64;
        let p_tri = level.scan_push(BuildPush { n_source: 2, ..push }, n);
        level.light.set(light);
        let tri_scan_threads = t.div_ceil(BUILD_SCAN_BLOCK as u64) * 256;
        if plan.tuning.prep_scan {
            // (prefixes within blocks, the block sums scanned by the last workgroup: compact and
            // level_init add a block's offset, BUILD_FLAG_PREP_SCAN)
            let p = BuildPush { flags: p_tri.flags | BUILD_FLAG_SCAN_FUSED, ..p_tri };
            level.direct(cmd, &k.prep_scan, &s0, &p, tri_scan_threads, true);
        } else {
            level.direct(cmd, &k.prep, &s0, &push, t, true);
            level.direct(cmd, &k.scan2[0], &s0, &p_tri, tri_scan_threads, true);
            level.scan_rest(cmd, (&k.scan2, &k.scan2_short), &s0, &p_tri, n, Groups::Threads(tri_scan_threads));
        }
        level.light.set(false);
        // compact and level_init both read the scan and write disjoint buffers (level_init reads no
        // reference): one barrier after both
        level.direct(cmd, &k.compact, &s0, &push, t, false);
        level.direct(cmd, &k.level_init, &s0, &push, 1, true);
    } else {
        // the paused level's dispatches, which its end left empty (and the pause flag cleared)
        let resume = BuildPush { flags: push.flags | BUILD_FLAG_RESUME, ..push };
        level.direct(cmd, &k.level_init, &s0, &resume, 1, true);
    }
    let phases = plan.tuning.phase_timestamps;
    let mark = |i: u32| {
        if phases {
            ts.write(cmd, i)
        }
    };
    mark(1);
    // (with `Tuning::indirect_margin` the levels past those the last tree used, `Capacities::used`,
    // indirect: an empty one launches no workgroup; the last direct level's end then writes
    // arguments that the next level reads, so its barrier is compute -> indirect, as the last
    // level's is)
    let direct_until = match (direct, plan.tuning.indirect_margin && cap.used[0] > 0) {
        (false, _) => 0,
        (true, true) => cap.used[0],
        (true, false) => levels,
    };
    for l in from..levels {
        let set = b.set(input.verts, input.indices, (l % 2) as usize);
        level.direct.set(l < direct_until);
        level.last.set(l + 1 == levels || l + 1 == direct_until);
        // (a ranked level's kernels are its `_ranked` variants: the GPU follows this choice)
        level.ranked.set(ranks && l >= rank_from);
        ranked_levels += u32::from(level.ranked.get());
        for (i, pass) in Pass::LEVEL.into_iter().enumerate() {
            // past the last level the previous tree had large nodes on, no bin pass (its dispatch
            // would be empty, its barrier not): the level's end flags a large node there
            if pass != Pass::Bin || l < push.bin_levels {
                level.record(cmd, pass, &set);
            }
            mark(2 + TS_PER_LEVEL * l + i as u32);
        }
    }
    level.direct.set(false);
    level.ranked.set(false);
    let [counted, placed] = subtree_marks(levels);
    if let Some((count, copy)) = chosen.subtree {
        // the subtree pass: count (and keep), place (a scan over the roots), copy
        let p_roots = level.scan_push(BuildPush { n_source: 3, ..push }, cap.subtrees);
        // (with `Tuning::subtree_big` the roots of more than BUILD_SUBTREE_MAX references are the
        // big kernels': disjoint roots, so each pair runs side by side, one barrier after both)
        // (its dispatches' arguments are the last level's end's, behind that level's barrier)
        let big = chosen.subtree_big;
        let fold = chosen.subtree_fold.filter(|_| cap.subtrees <= BUILD_SUBTREE_FOLD_MAX);
        if let Some(fold) = fold {
            // the counting pass's last workgroup scans the roots' counts and places the subtrees
            // (build_subtree.glsl's fold_place): its barrier is subtree_end's
            level.indirect(cmd, fold, &s0, &push, BuildState::DISP_SUBTREE, true);
            mark(counted);
            mark(placed);
        } else {
            // (the counting pass writes the state, which the scan's indirect dispatch reads: a
            // barrier that covers indirect arguments; the scan's passes write none of it)
            level.indirect(cmd, count, &s0, &push, BuildState::DISP_SUBTREE, big.is_none());
            if let Some((big_count, _)) = big {
                level.indirect(cmd, big_count, &s0, &push, BuildState::DISP_SUBTREE, true);
            }
            mark(counted);
            level.light.set(light);
            level.indirect(cmd, &k.scan2[0], &s0, &p_roots, BuildState::DISP_SUBTREE_SCAN, true);
            let roots = (&k.scan2, &k.scan2_short);
            level.scan_rest(cmd, roots, &s0, &p_roots, cap.subtrees, Groups::Indirect(BuildState::DISP_SUBTREE_SCAN));
            level.light.set(false);
            level.direct(cmd, &k.subtree_end, &s0, &push, 1, true);
            mark(placed);
        }
        // the kept subtrees' copy, and beside it (disjoint roots) the build again of those not kept
        // (no workgroups where the counting pass kept every one)
        level.light.set(light);
        level.indirect(cmd, &k.subtree_kept, &s0, &push, BuildState::DISP_SUBTREE_KEPT, false);
        level.indirect(cmd, copy, &s0, &push, BuildState::DISP_SUBTREE_REBUILD, big.is_none());
        if let Some((_, big_copy)) = big {
            level.indirect(cmd, big_copy, &s0, &push, BuildState::DISP_SUBTREE_REBUILD, true);
        }
        level.light.set(false);
    } else {
        // (no subtree pass: both marks at the levels' end, its times zero)
        mark(counted);
        mark(placed);
    }
    if plan.tuning.treelets {
        // the treelet order: its extent (none after an overflow, or where the scratch is short),
        // a scan of the top pairs' cluster sizes, write, copy back
        let pair_cap = cap.treelet_pairs();
        let p_pairs = level.scan_push(BuildPush { n_source: 4, ..push }, pair_cap);
        let [init, scan, write, copy] = &k.treelet;
        level.direct(cmd, init, &s0, &push, 1, true);
        level.indirect(cmd, scan, &s0, &p_pairs, BuildState::DISP_REFS_SCAN, true);
        let pairs = Groups::Indirect(BuildState::DISP_REFS_SCAN);
        level.scan_rest(cmd, (&k.scan2, &k.scan2_short), &s0, &p_pairs, pair_cap, pairs);
        level.indirect(cmd, write, &s0, &push, BuildState::DISP_REFS, true);
        level.indirect(cmd, copy, &s0, &push, BuildState::DISP_REFS, true);
    }
    // (the tree is read by compute shaders, and the state by the host after the submission)
    level.light.set(light);
    level.direct(cmd, &k.finish, &s0, &push, 1, true);
    level.light.set(false);
    ts.write(cmd, timestamp_count(levels, phases) - 1);
    Ok((chosen.sizes(), [chosen.split.name, chosen.split_mid.name], ranked_levels))
}
