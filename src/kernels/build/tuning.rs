//! Hardware tuning: the choices that change how fast a build runs but never the tree, in one table
//! chosen per device. BENCHMARKS.md records the measurements behind each row; a device with no row
//! of its own gets the H100's, clamped to what it allows (`SizedKernel::get` falls back to the
//! largest workgroup that fits).
use crate::gpu_types::*;
use crate::vk::Context;

/// When the subtree pass runs (one workgroup builds each small node's whole subtree after the
/// levels, instead of the levels going on down to the leaves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SubtreePass {
    /// For every scene.
    Always,
    /// Never.
    Never,
}

impl SubtreePass {
    pub(crate) fn runs(self) -> bool {
        self == SubtreePass::Always
    }
}

/// How a build uses the device.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tuning {
    /// Threads per workgroup of the group split kernel (nodes above `mid_refs` references and the
    /// binned ones): one of `BUILD_SPLIT_WGS`.
    pub split_wg: u32,
    /// Threads per workgroup of the mid split kernel: one of `BUILD_MID_WGS`.
    pub mid_wg: u32,
    /// Threads per workgroup of the subtree pass: one of `BUILD_SUBTREE_WGS`.
    pub subtree_wg: u32,
    /// Threads per workgroup of the subtree pass in a scene of at most `SUBTREE_SMALL_SCENE`
    /// triangles (0: `subtree_wg`; knob `swg-small=N`): where few subtrees share the GPU, the
    /// pass waits on one workgroup's latency (the slowest subtree's), which more threads a
    /// subtree shorten; where many do, on throughput. The same tree.
    pub subtree_wg_small: u32,
    /// Nodes of at most this many references are split by the tiny kernel (<= `BUILD_TINY_MAX`).
    pub tiny_refs: u32,
    /// Threads per workgroup of the tiny split kernel: one of `BUILD_TINY_WGS`, 64 nodes a
    /// workgroup, so size / 64 lanes share each node's sweep.
    pub tiny_wg: u32,
    /// Nodes above `tiny_refs` and of at most this many references take the mid kernel (6 KiB of
    /// shared memory) instead of the group kernel (28 KiB) (<= `BUILD_MID_MAX`).
    pub mid_refs: u32,
    /// The level's node scan in one dispatch by decoupled look-back instead of three passes (a
    /// scan that waits too long is flagged and the build re-runs with the three passes).
    pub lookback_nodes: bool,
    /// When the subtree pass runs.
    pub subtrees: SubtreePass,
    /// Every scan in two passes instead of three (one dispatch and one barrier fewer for each):
    /// scans the host knows to be short (capacity at most `BUILD_SCAN_SHORT_MAX` elements: every
    /// level of a scene of up to ~36k triangles) with each pass-3 workgroup adding up the block
    /// sums before its own, longer ones with pass 1's last workgroup scanning the block sums.
    pub two_pass_scans: bool,
    /// With `lookback_nodes`, the node scan runs beside the reference scan's first pass (it needs
    /// only the split decisions), one barrier after both; off (`node-scan-after`): after the
    /// reference scan, with a barrier between, as before the seventeenth session.
    pub node_scan_beside: bool,
    /// The level's reference scan in one dispatch (with `two_pass_scans` and `lookback_nodes`,
    /// which keeps the block sums free until the level's end): the classify pass stores each
    /// reference's prefix within its block of 1024 and its last workgroup scans the blocks' sums;
    /// the node scan and emit/scatter add the block's offset where they read a prefix, so pass 3
    /// (a dispatch and a barrier a level) goes. The same sums, so the same tree.
    pub one_pass_refs: bool,
    /// The split kernels' bitonic sort runs its strides below the subgroup size in registers,
    /// across lanes (fewer barriers); off: every stride through shared memory. The same sorted
    /// keys, so the same tree.
    pub register_sort: bool,
    /// The mid kernel counts each candidate over the node's references (6 m^2 compares, no
    /// barrier) instead of sorting its bounds and searching them; the same counts, so the same
    /// tree.
    pub mid_count: bool,
    /// The group and mid kernels' sweep without the sort (`bucket`): each axis's keys in bins of
    /// the cell, a counting sort, a candidate counted against the keys of its own bin; the bins
    /// whose lower bound of their candidates' costs is above another's upper bound skipped. The
    /// sort's counts, so the same tree. Off (`sort`): the bitonic sort (`register_sort`). With
    /// `mid_count` the mid kernel counts instead.
    pub bucket_sweep: bool,
    /// The subtree pass builds each subtree a level at a time, the candidates of a level's nodes
    /// shared by the workgroup (a few barriers a level); off (`st-deep`): a node at a time,
    /// depth-first (a few barriers a node). The same decisions, so the same tree (numbered
    /// breadth-first or depth-first within each subtree).
    pub subtree_wide: bool,
    /// A timestamp after each of a level's five passes (the per-phase and per-level times);
    /// off (`coarse-ts`): the build's start and end only. `bench` and `stats` turn it on for a
    /// build of their own where a row has it off (`phase-ts`: on for every build).
    pub phase_timestamps: bool,
    /// After the levels (and the subtree pass), the levels' nodes in treelet order: each sibling
    /// pair on a level 1 mod 3 with its descendant pairs two levels down next to each other (at
    /// most 14 nodes, 112 bytes), so that a ray's next nodes tend to lie in the line it loaded;
    /// off (`level-order`): a level's nodes in a row. The same tree up to numbering.
    pub treelets: bool,
    /// Compute -> compute barriers wherever the next dispatch reads no indirect arguments written
    /// since the last compute -> indirect one: every pass of a level dispatches from arguments
    /// the previous level's end wrote, behind the barrier after its emit pass, which stays
    /// compute -> indirect, as do those after level_init, the subtree counting pass (which counts
    /// into the state the roots' scan dispatches from), subtree_end and the treelet pass's; the
    /// passes before the levels, the roots' scan, the kept copy and the header's are light too
    /// (thirty-third session). Off (`indirect-barriers`): every barrier compute -> indirect.
    /// The same passes in the same order, so the same tree.
    pub light_barriers: bool,
    /// The subtree pass takes nodes of up to `BUILD_SUBTREE_BIG_MAX` references, those of more
    /// than `BUILD_SUBTREE_MAX` in build_subtree_big.glsl (a node at a time, each candidate
    /// counted over the node's references), so the levels stop there; off (`small-subtree`): at
    /// `BUILD_SUBTREE_MAX`. The same decisions, so the same tree (numbered otherwise).
    pub subtree_big: bool,
    /// Levels (and bin passes) a rebuild records beyond those the last tree used
    /// (`Capacities::levels`; knob `margin=N`): room for a deforming mesh's tree to deepen
    /// without its build pausing (the driver continues a paused build in a second submission, an
    /// engine with `record_continuation`), against each empty level's dispatches and barriers.
    pub level_margin: u32,
    /// No margin on a rebuild whose last two trees used the same levels (and levels with bin
    /// passes), the margin back at the first change (knobs `settle` / `no-settle`): a static or
    /// steady mesh records no empty levels, a deforming one keeps its room.
    pub settle_margin: bool,
    /// A first build (`Capacities::for_build`) with the subtree pass records the levels its tree
    /// is expected to use (`Capacities::first_levels`) instead of every level to the depth cap,
    /// and continues where its tree goes deeper (knobs `first-guess` / `first-all`): the empty
    /// levels' dispatches and barriers against the chance of a continuation's host wait.
    pub guess_first_levels: bool,
    /// Large nodes of at most this many references (0: none; at most `BUILD_BIN_INLINE_MAX`, and
    /// at most a third of the scene's triangles, `Plan::bin_inline_max`) are binned by their own
    /// split workgroup (the bin pass's counts, so the same tree), so a level
    /// whose large nodes are all that small runs no bin pass (knobs `bin-inline=N`, `bin-pass`
    /// for 0): the lower levels lose a dispatch and a barrier each, for a longer split of their
    /// large nodes (one workgroup's loop over the node's references).
    pub bin_inline_max: u32,
    /// A build whose level capacity holds at most this many references (0: none) dispatches its
    /// level passes directly, each with the workgroups its capacities allow, instead of from the
    /// arguments the previous level's end wrote (knobs `direct=N`, `indirect-levels` for 0): the
    /// levels then need no compute -> indirect barrier (about 3 us each on the H100) but the last,
    /// for workgroups that find no work and leave. The same passes, so the same tree.
    pub direct_levels_max: u32,
    /// A rebuild whose levels are dispatched directly dispatches each level pass for the widest
    /// level the last tree had, with room to grow (`Capacities::bounds`), instead of for what the
    /// capacities allow (knobs `bounds` / `no-bounds`): fewer workgroups that find no work; a
    /// level that outgrows them re-runs the build without. The same passes, so the same tree.
    /// Off in every row until measured on the H100.
    pub direct_bounds: bool,
    /// After a build, each leaf's box of its triangles beside the leaf-ordered triangles
    /// (leaf_boxes.comp, `GpuTree::leaf_boxes`; knobs `leaf-boxes` / `no-leaf-boxes`): the trace
    /// skips the tests of a leaf whose box the ray's stretch through its cell misses.
    pub leaf_boxes: bool,
    /// Where the subtree list holds at most `BUILD_SUBTREE_FOLD_MAX` roots (and no big roots'
    /// kernel runs beside the counting pass), the counting pass's last workgroup scans the
    /// roots' counts and places the subtrees (knobs `fold` / `no-fold`): the roots' scan and
    /// subtree_end, two to three dispatches and their barriers, go. The same sums, so the same
    /// tree.
    pub subtree_fold: bool,
    /// Ranked levels (knobs `split-ranks` / `no-split-ranks`): where every level has at most
    /// `BUILD_RANKED_NODES_MAX` nodes (the capacity, or the direct levels' bounds), the levels
    /// without a bin pass run no classify pass: the split kernels rank each node's references
    /// left and right as they decide it (build_common.glsl, "Ranked levels"), and each
    /// emit/scatter workgroup scans the level's nodes itself, so such a level is split, a
    /// barrier, emit/scatter, in variants of their own (the rank pass's registers would cost the
    /// other levels' split kernels their occupancy: they keep the plain ones). With the bucketed sweep only
    /// (`bucket_sweep`, no `mid_count`): the other sweeps have no ranked variants. The same sums,
    /// so the same tree.
    pub split_ranks: bool,
    /// In a build whose levels are dispatched directly, the levels past those the last tree used
    /// (`Capacities::used`: the margin, `level_margin`) from the arguments the level before wrote,
    /// so that an empty one launches no workgroup (knobs `margin-indirect` / `margin-direct`):
    /// one compute -> indirect barrier more (after the last used level) and each margin level's
    /// own, against its dispatches' idle workgroups. The same passes, so the same tree.
    pub indirect_margin: bool,
    /// The preparation (bounds, the zero-area test, the root cell) fused into the valid
    /// triangles' scan, which stores prefixes within blocks and scans the block sums in its last
    /// workgroup (knobs `prep-scan` / `prep-passes`): one dispatch before compaction where
    /// build_prep, the scan's pass 1 and its pass 3 took three. The same sums, so the same tree.
    pub prep_scan: bool,
    /// In a ranked level (`split_ranks`), emit puts the children that are subtree roots on the
    /// subtree list and scatter their references where the subtree pass reads them, instead of
    /// into the next level (knobs `early-roots` / `late-roots`): a level of roots alone, every
    /// scene's last, is not run (its split and emit/scatter dispatches and barriers). The roots in
    /// the same order with the same references, so the same tree. (Not with `treelets`.)
    pub early_roots: bool,
    /// Ranked levels (`split_ranks`) from the root of a rebuild on, the levels whose nodes the bin
    /// pass bins too (knobs `rank-binned` / `rank-unbinned`): their classify pass goes, and the
    /// ranked split kernel ranks such a node's references itself (one workgroup's loop over
    /// thousands of them). The same sums, so the same tree.
    pub rank_binned: bool,
    /// A measurement, off in every row (knob `st-clock`): the subtree counting pass (its fold
    /// variant: at most `BUILD_SUBTREE_FOLD_MAX` roots) stamps its stages with the SM's cycle
    /// counter into `BuildState::subtree_clock` (`GpuBuildInfo::subtree_clock`, `kdtree-vk
    /// stats`). Needs a context with `shader_clock()` (KDTREE_SHADER_CLOCK=1). The same tree.
    pub subtree_clock: bool,
}

/// The table: measured on the H100 (BENCHMARKS.md, fourth and fifth sessions): group split 512
/// threads, mid split 256 (twenty-first session; 128 before), tiny nodes up to 16 references,
/// the mid kernel up to 256, the node scan by look-back, the subtree pass for every scene
/// (twenty-first session: with leaves of up to 8 references it pays on every scene; with leaves
/// of one it ran only for large scenes and those that are one subtree); the sort all through
/// shared memory (thirteenth session). Eight
/// lanes a tiny node (`twg=512`), the reference scan in one pass, the node scan beside it, the
/// subtree pass at 128 threads and no timestamp between a level's passes (nineteenth session,
/// H200: each measured against its alternative in one run); the counting mid kernel off (res2
/// -13% but the dragon +10%, the small scenes +2-8% there). The subtree pass a level at a time
/// (sixteenth session: the same tree in ~10 steps a subtree instead of ~100; `st-deep` is the
/// order before it). Compute -> compute barriers within a level (twenty-third session).
const H100: Tuning = Tuning {
    split_wg: 512,
    // (twenty-first session: with the subtree pass for every scene the mid kernel's nodes are
    // those of 65-256 references, which 256 threads sweep faster)
    mid_wg: 256,
    // (nineteenth session, H200: the subtree pass 4.05 -> 3.14 ms on the dragon, 2.07 -> 1.77 on res2)
    subtree_wg: 128,
    // (thirty-eighth session, H100, one process: 256 threads take the teapot's counting pass 77
    // -> 68 us (its build -1.5 to -2.5%), suzanne -4%, the Cornell boxes -2 to -3.5%; the bunny
    // -0.7%, sponza +1.5%, res2 +2%, the dragon +1.7%: SUBTREE_SMALL_SCENE)
    subtree_wg_small: 256,
    tiny_refs: 16,
    // (nineteenth session, H200: suzanne 1.94 -> 1.36 ms, the teapot 2.28 -> 1.70)
    tiny_wg: 512,
    mid_refs: 256,
    lookback_nodes: true,
    subtrees: SubtreePass::Always,
    two_pass_scans: true,
    node_scan_beside: true,
    // (nineteenth session, H200: 4-6% faster builds on every scene)
    one_pass_refs: true,
    // (the thirteenth session: dragon_vrip_res2 6% slower with the register sort, sponza 1%)
    register_sort: false,
    mid_count: false,
    // (twenty-seventh session, H200: the dragon 6.04 -> 5.49 ms, res2 -12%, the bunny, the teapot
    // -10%, suzanne -14%; sponza +2 to +4% (its bins of many equal keys); the same trees.
    // lavapipe too: the bunny 3774 -> 2369 ms, the teapot 254 -> 171)
    bucket_sweep: true,
    subtree_wide: true,
    // (nineteenth session, H200: a timestamp after each pass cost 2-6% of every build; `bench`
    // and `stats` take the phase times from a build of their own)
    phase_timestamps: false,
    // (twenty-first session: the traces no faster than in the levels' order, the build slower)
    treelets: false,
    // (twenty-third session, H100: builds -4% (the dragon) to -12% (suzanne, the Cornell sphere),
    // the same trees)
    light_barriers: true,
    // (twenty-third session, H100: builds +10% (res2) to +70% (sponza): the counting costs more
    // than the levels it saves)
    subtree_big: false,
    // (the thirtieth session: a deeper tree used to re-run the whole build; it now continues)
    level_margin: super::capacity::LEVEL_MARGIN,
    // (thirty-second session, H200: a static scene's rebuilds -0.2 to -4%; but a deforming mesh's
    // frame whose tree deepens after a steady stretch pauses, 8-13 of 100 frames in `animate` on
    // the H100, and an engine's command buffer then holds a paused build: off)
    settle_margin: false,
    // (thirty-first session, H200: first builds of the teapot -17%, suzanne -17 to -21%, res2 and
    // sponza -1 to -4%, the dragon within 1%; the same trees, no continuation on a shared scene)
    guess_first_levels: true,
    // (thirty-second session, H200, one process: at 4096 the dragon -1.7%, res2 -1.9%, sponza
    // -1.1%, the teapot +1.3% (its top levels' nodes of 3000+ references are slower binned by one
    // workgroup than by the bin pass); 2048 and 8192 less, 16384 slower everywhere)
    bin_inline_max: 4096,
    // (thirty-third session, H100: a compute -> indirect barrier 4.6 us against 1.5 for a
    // compute -> compute one, with a zero-workgroup dispatch each; the teapot, suzanne and the
    // Cornell sphere 9-10% faster direct, the bunny 11%, sponza 8%, res2 42% slower at 16M:
    // their capacity-sized dispatches' idle workgroups)
    direct_levels_max: 65536,
    // (thirty-fifth session, H200, alternating processes: the teapot's rebuild -1.8%, suzanne and
    // the Cornell sphere -0.5%; no re-run in `bench`, no frame redone in `animate`)
    direct_bounds: true,
    // (thirty-fifth session, H200, as `trace=f64boxes` in two processes: the dragon's shadow and
    // diffuse rays -4.5% / -6.5%, res2's -3%, sponza's -9 to -10%, primary rays -0.5 to -9%)
    leaf_boxes: true,
    // (thirty-third session, H100: the small scenes 2-8% faster)
    subtree_fold: true,
    // (thirty-sixth session, H100, one process: the teapot's rebuild 0.575-0.585 -> 0.502-0.514
    // ms, suzanne -14%, the Cornell sphere -9%; the same trees)
    split_ranks: true,
    // (thirty-sixth session, H100: no change beyond the noise on the small scenes)
    indirect_margin: true,
    // (thirty-sixth session, H100, one process: the teapot -0.6 to -1.4%, suzanne -1%, the
    // dragon unchanged; the same trees)
    prep_scan: true,
    // (thirty-eighth session, H100, one process: the teapot's rebuild 0.501-0.510 against
    // late-roots' 0.509-0.513 ms, the Cornell sphere -1.5%, suzanne within the noise; the same
    // trees)
    early_roots: true,
    // (thirty-eighth session, H100: the teapot's rebuild +2.6% (its two top levels' nodes of 3,000
    // to 6,320 references ranked by one workgroup each), the Cornell sphere -3%, the rest within
    // the noise)
    rank_binned: false,
    subtree_clock: false,
};

/// CPU drivers (lavapipe): the H100's row but the register sort (the split phase was faster with
/// it on lavapipe: tenth and fourteenth sessions); one lane a tiny node there too (8 lanes were
/// 25-58% slower on lavapipe: they add loads and a reduction and hide no latency where a workgroup
/// is one CPU thread's loop).
/// The reference scan in two passes there (seventeenth session: no difference beyond the noise on
/// lavapipe); the subtree pass at 64 threads, the mid kernel at 128 and a timestamp after each
/// pass, as before the nineteenth and twenty-first sessions (none measured there).
const CPU: Tuning = Tuning {
    register_sort: true,
    // (thirty-third session: the directly dispatched levels' idle workgroups made suzanne's
    // rebuild 6x slower on lavapipe, where each workgroup is a CPU thread's loop)
    direct_levels_max: 0,
    tiny_wg: 64,
    one_pass_refs: false,
    subtree_wg: 64,
    subtree_wg_small: 0,
    mid_wg: 128,
    phase_timestamps: true,
    // (thirty-fifth session, lavapipe: traces 5-16% slower with them; a box test there costs
    // about what a triangle test does)
    leaf_boxes: false,
    ..H100
};

/// Scenes of at most this many triangles take `Tuning::subtree_wg_small` threads a subtree (the
/// thirty-eighth session, H100: 256 faster on every scene of up to 6,320 triangles, -2 to -4%;
/// at 66-69k mixed, sponza +1.5% and the bunny -0.7%; slower from 203k on. What decides is how
/// many subtrees share the GPU, which a scene's size only stands for).
pub const SUBTREE_SMALL_SCENE: u32 = 1 << 15;

impl Default for Tuning {
    fn default() -> Self {
        H100
    }
}

impl Tuning {
    /// The tuning for `ctx`'s device: CPU drivers (lavapipe) their row; every other device the
    /// H100's, the one GPU measured (the workgroup sizes fall back to what the device allows).
    pub fn for_device(ctx: &Context) -> Tuning {
        if ctx.is_cpu() {
            CPU
        } else {
            H100
        }
    }

    /// Applies one `bench --config` knob; `Ok(false)` if `k` is not a tuning knob.
    pub fn apply_knob(&mut self, k: &str) -> Result<bool, String> {
        let pick = |v: &str, all: [u32; 3], what: &str| {
            v.parse().ok().filter(|n| all.contains(n)).ok_or(format!("{what} must be one of {all:?}"))
        };
        let upto = |v: &str, max: u32, what: &str| {
            v.parse().ok().filter(|&n: &u32| n <= max).ok_or(format!("{what} must be 0..={max}"))
        };
        if let Some(v) = k.strip_prefix("wg=") {
            self.split_wg = pick(v, BUILD_SPLIT_WGS, "wg")?;
        } else if let Some(v) = k.strip_prefix("mwg=") {
            self.mid_wg = pick(v, BUILD_MID_WGS, "mwg")?;
        } else if let Some(v) = k.strip_prefix("twg=") {
            self.tiny_wg = pick(v, BUILD_TINY_WGS, "twg")?;
        } else if let Some(v) = k.strip_prefix("swg=") {
            // (every scene: the small scenes' size too)
            self.subtree_wg = pick(v, BUILD_SUBTREE_WGS, "swg")?;
            self.subtree_wg_small = 0;
        } else if let Some(v) = k.strip_prefix("swg-small=") {
            self.subtree_wg_small = pick(v, BUILD_SUBTREE_WGS, "swg-small")?;
        } else if let Some(v) = k.strip_prefix("tiny=") {
            self.tiny_refs = upto(v, BUILD_TINY_MAX, "tiny")?;
        } else if let Some(v) = k.strip_prefix("mid=") {
            self.mid_refs = upto(v, BUILD_MID_MAX, "mid")?;
        } else if k == "subtree" {
            self.subtrees = SubtreePass::Always;
        } else if k == "no-subtree" {
            self.subtrees = SubtreePass::Never;
        } else if k == "lookback" {
            self.lookback_nodes = true;
        } else if k == "no-lookback" {
            self.lookback_nodes = false;
        } else if k == "three-pass-scans" {
            self.two_pass_scans = false;
        } else if k == "node-scan-beside" {
            self.node_scan_beside = true;
        } else if k == "node-scan-after" {
            self.node_scan_beside = false;
        } else if k == "one-pass-refs" {
            self.one_pass_refs = true;
        } else if k == "two-pass-refs" {
            self.one_pass_refs = false;
        } else if k == "reg-sort" {
            self.register_sort = true;
        } else if k == "shared-sort" {
            self.register_sort = false;
        } else if k == "mid-count" {
            self.mid_count = true;
        } else if k == "mid-sort" {
            self.mid_count = false;
        } else if k == "bucket" {
            self.bucket_sweep = true;
        } else if k == "sort" {
            self.bucket_sweep = false;
        } else if k == "st-wide" {
            self.subtree_wide = true;
        } else if k == "st-deep" {
            self.subtree_wide = false;
        } else if k == "coarse-ts" {
            self.phase_timestamps = false;
        } else if k == "phase-ts" {
            self.phase_timestamps = true;
        } else if k == "treelets" {
            self.treelets = true;
        } else if k == "level-order" {
            self.treelets = false;
        } else if k == "light-barriers" {
            self.light_barriers = true;
        } else if k == "indirect-barriers" {
            self.light_barriers = false;
        } else if let Some(v) = k.strip_prefix("margin=") {
            self.level_margin = upto(v, 4, "margin")?;
        } else if k == "settle" {
            self.settle_margin = true;
        } else if k == "no-settle" {
            self.settle_margin = false;
        } else if k == "first-guess" {
            self.guess_first_levels = true;
        } else if k == "first-all" {
            self.guess_first_levels = false;
        } else if let Some(v) = k.strip_prefix("bin-inline=") {
            self.bin_inline_max = upto(v, BUILD_BIN_INLINE_MAX, "bin-inline")?;
        } else if k == "bin-pass" {
            self.bin_inline_max = 0;
        } else if let Some(v) = k.strip_prefix("direct=") {
            self.direct_levels_max = upto(v, BUILD_DIRECT_LEVELS_MAX, "direct")?;
        } else if k == "indirect-levels" {
            self.direct_levels_max = 0;
        } else if k == "bounds" {
            self.direct_bounds = true;
        } else if k == "no-bounds" {
            self.direct_bounds = false;
        } else if k == "leaf-boxes" {
            self.leaf_boxes = true;
        } else if k == "no-leaf-boxes" {
            self.leaf_boxes = false;
        } else if k == "fold" {
            self.subtree_fold = true;
        } else if k == "no-fold" {
            self.subtree_fold = false;
        } else if k == "split-ranks" {
            self.split_ranks = true;
        } else if k == "no-split-ranks" {
            self.split_ranks = false;
        } else if k == "margin-indirect" {
            self.indirect_margin = true;
        } else if k == "margin-direct" {
            self.indirect_margin = false;
        } else if k == "prep-scan" {
            self.prep_scan = true;
        } else if k == "prep-passes" {
            self.prep_scan = false;
        } else if k == "early-roots" {
            self.early_roots = true;
        } else if k == "late-roots" {
            self.early_roots = false;
        } else if k == "rank-binned" {
            self.rank_binned = true;
        } else if k == "rank-unbinned" {
            self.rank_binned = false;
        } else if k == "st-clock" {
            self.subtree_clock = true;
        } else if k == "big-subtree" {
            self.subtree_big = true;
        } else if k == "small-subtree" {
            self.subtree_big = false;
        } else {
            return Ok(false);
        }
        Ok(true)
    }

    /// The knobs `apply_knob` takes, for messages.
    pub const KNOBS: &'static str =
        "wg=128|256|512, mwg=64|128|256, swg=64|128|256, swg-small=64|128|256, twg=64|256|512, tiny=0..32, \
         mid=0..256, subtree, no-subtree, lookback, no-lookback, three-pass-scans, node-scan-beside, node-scan-after, \
         one-pass-refs, two-pass-refs, reg-sort, \
         shared-sort, mid-count, mid-sort, bucket, sort, st-wide, st-deep, coarse-ts, phase-ts, treelets, level-order, \
         light-barriers, indirect-barriers, big-subtree, small-subtree, margin=0..4, settle, no-settle, \
         first-guess, first-all, bin-inline=0..65536, bin-pass, direct=0..16777216, indirect-levels, bounds, \
         no-bounds, leaf-boxes, no-leaf-boxes, fold, no-fold, split-ranks, no-split-ranks, margin-indirect, \
         margin-direct, prep-scan, prep-passes, early-roots, late-roots, \
         rank-binned, rank-unbinned, st-clock";
}
