//! How much a build holds: element capacities sized ahead from the triangle count (grown and re-run
//! on overflow), the buffers they give, and the device-limit check made before anything is
//! allocated.
use super::params::Plan;
use crate::gpu_types::*;
use crate::vk::{Buffer, BufferUsage, Context};
use crate::{Error, Result};

/// Capacities of one build's buffers, in elements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capacities {
    /// References a level holds (the level's reference records).
    pub refs: u32,
    /// Active nodes of the current level.
    pub level_nodes: u32,
    /// Nodes.
    pub nodes: u32,
    /// Leaf references.
    pub leaf_refs: u32,
    /// Subtree roots (nodes the subtree pass finishes).
    pub subtrees: u32,
    /// Levels recorded: at first the depth cap + 1 (`Plan::levels`, the most a tree can use). The
    /// capacities a build returns (`GpuTree::capacities`) hold the levels its tree used plus
    /// `Tuning::level_margin`, so that a caller rebuilding the same scene records no empty levels (each
    /// costs its dispatches and barriers); a tree that needs more pauses on the GPU before the
    /// first level not recorded, and the build driver continues it in another submission
    /// (`GpuTree::continuations`; an embedded build reports `BuildStatus::levels_short`). Never
    /// more than the depth cap + 1, never fewer than 1.
    pub levels: u32,
    /// Levels recorded with a bin pass (the first ones; at least 1): at first all of them; in the
    /// capacities a build returns, those up to the last level its tree had large (binned) nodes
    /// on, plus `Tuning::level_margin`. A large node on a later level pauses the build before that level,
    /// as for `levels`.
    pub bin_levels: u32,
    /// The levels and the levels with bin passes the last tree used, where these capacities were
    /// fitted to one (`GpuTree::capacities`; 0 before any): with `Tuning::settle_margin` a tree
    /// that uses the same again gets no margin.
    pub used: [u32; 2],
    /// Where the levels are dispatched directly (`Plan::direct_levels`): the references, nodes,
    /// group-list and mid-list nodes the widest level may hold, which its dispatches cover
    /// instead of what the capacities allow (`Tuning::direct_bounds`); a level that needs more
    /// stops the build (BUILD_OVF_BOUNDS), which re-runs without them. None for a first build.
    /// Fitted to the last tree (`fitted`) with room to grow.
    pub bounds: Option<LevelBounds>,
}

/// What the widest level of a directly dispatched build may hold (`Capacities::bounds`), each
/// count from the level where it peaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LevelBounds {
    /// References.
    pub refs: u32,
    /// Nodes.
    pub nodes: u32,
    /// Group-list nodes, its large nodes included (at most 0xFFFF: `BuildPush::dir_lists`).
    pub groups: u32,
    /// Mid-list nodes (at most 0xFFFF).
    pub mids: u32,
}

/// Levels kept beyond those the last build used (`Capacities::levels`), the default of
/// `Tuning::level_margin`: room for a deforming mesh's tree to grow by this much before a rebuild
/// pauses (the driver then continues it in a second submission, an embedded build reports
/// `levels_short`).
pub const LEVEL_MARGIN: u32 = 2;

impl Capacities {
    /// The sibling pairs the treelet pass can order (`Tuning::treelets`; build_treelet_init.comp
    /// computes the same from the push constants): its scan's length, at least 4 a level node's
    /// room (a tree's levels hold about 2 to 8 times their widest level's nodes).
    pub(crate) fn treelet_pairs(&self) -> u32 {
        self.refs.max(self.level_nodes.saturating_mul(4))
    }

    /// Initial capacities for a build of `n` triangles with `p` (the subtree list only when the
    /// subtree pass is on).
    pub fn for_build(n: u32, p: &Plan) -> Capacities {
        let first = if p.tuning.guess_first_levels && p.subtree_pass() { Self::first_levels(n) } else { u32::MAX };
        let levels = first.min(p.levels(n));
        // (every level a bin pass, but none where no node can be large: `Plan::bin_inline_max`)
        let bin_levels = if n > BUILD_SMALL { p.levels(n) } else { 0 };
        let c = Capacities { levels, bin_levels, ..Self::for_triangles(n) };
        if p.subtree_pass() {
            // with the subtree pass the levels keep only the nodes too large for it: the widest
            // level of the dragon held 10.9k nodes, of terrain:1000000 12.0k (refs / 560 and / 585 of
            // these capacities); refs / 64 leaves an 8x margin (an overflow re-runs larger) and
            // saves the most memory of any capacity (the level records are 64 bytes each)
            Capacities { level_nodes: (c.refs / 64).max(4096), ..c }
        } else {
            Capacities { subtrees: 0, ..c }
        }
    }
    /// The levels a first build of `n` triangles with the subtree pass is expected to use
    /// (`Tuning::guess_first_levels`): ceil(log2 n) + 5. The subtree pass takes every node of at
    /// most `BUILD_SUBTREE_MAX` references, so the levels end about log2(n / 64) levels down,
    /// plus those that straddling references and uneven splits add (every shared scene's tree
    /// within it: BENCHMARKS.md, thirtieth session); a deeper tree continues (`CONTINUE_LEVELS`).
    pub fn first_levels(n: u32) -> u32 {
        // (ceil(log2 n) without next_power_of_two, which overflows above 2^31)
        32 - (n.max(2) - 1).leading_zeros() + 5
    }
    /// Initial capacities for `n` triangles (measured on the shared scenes).
    pub fn for_triangles(n: u32) -> Capacities {
        // measured on the shared scenes (BENCHMARKS.md, ninth session): a level holds up to ~6
        // references per triangle; the finished tree up to 13.1 nodes and 13.1 leaf references per
        // triangle (suzanne), 8.9 and 9.7 (sponza), but 2-3 on the large scans (the dragons):
        // small scenes get deeper trees for their size (the depth cap grows with log n). An
        // overflow re-runs the whole build, so the first 128k triangles get 16 of each (memory
        // is small there) and the rest the large scenes' ~8 and ~7.
        let small = n.min(1 << 17);
        let refs = n.saturating_mul(7).saturating_add(4096);
        let per =
            |large: u32| n.saturating_mul(large).saturating_add(small.saturating_mul(16 - large)).saturating_add(8192);
        // a subtree root holds 2 to 64 refs; on the shared scenes there are fewer than refs / 20
        Capacities {
            refs,
            level_nodes: (refs / 6).max(4096),
            nodes: per(10),
            leaf_refs: per(7),
            subtrees: refs / 16 + 1024,
            levels: crate::kdtree::default_max_depth(n as usize).min(crate::kdtree::MAX_DEPTH_LIMIT) + 1,
            bin_levels: crate::kdtree::MAX_DEPTH_LIMIT + 1,
            used: [0, 0],
            bounds: None,
        }
    }
    /// These capacities fitted to the tree a build left in `st` (`levels` and `bin_levels`: what
    /// it used plus `Tuning::level_margin`; with `Tuning::settle_margin`, no margin where the tree
    /// used what the last one fitted to did; `bounds` with `Tuning::direct_bounds`), for builds of
    /// at most `full` levels (the depth cap + 1).
    pub(crate) fn fitted(self, st: &BuildState, full: u32, t: &super::tuning::Tuning) -> Capacities {
        // levels up to the last one with large (binned) nodes
        let binned = st.level_stats.iter().rposition(|l| l[0] > 0 && l[3] > 0).map_or(0, |l| l as u32 + 1);
        let used = [st.depth + 1, binned];
        let m = if t.settle_margin && self.used == used { 0 } else { t.level_margin };
        let bounds = if t.direct_bounds { Self::bounds_of(st) } else { None };
        Capacities { levels: (used[0] + m).min(full), bin_levels: (used[1] + m).min(full), used, bounds, ..self }
    }
    /// The direct levels' bounds for rebuilds of the tree in `st`: its widest level's references
    /// and half again, twice its nodes, group-list and mid-list nodes (each from the widest level
    /// of its own), each with a little more for a small tree: a deforming mesh's levels widen by a
    /// few percent between frames (`animate`), and a level that outgrows them costs a re-run.
    /// None where the level statistics do not cover every level (deeper than 64 levels) or a list
    /// bound exceeds 16 bits (`BuildPush::dir_lists`).
    fn bounds_of(st: &BuildState) -> Option<LevelBounds> {
        let levels = st.depth as usize + 1;
        if levels > st.level_stats.len() {
            return None;
        }
        let (s, l) = (&st.level_stats[..levels], &st.level_lists[..levels]);
        // (the group list's statistic leaves its large nodes out; its dispatch counts them)
        let widest = |f: &dyn Fn(usize) -> u32| (0..levels).map(f).max().unwrap_or(0);
        let refs = widest(&|d| s[d][1]);
        let nodes = widest(&|d| s[d][0]);
        let group = widest(&|d| l[d][0] + s[d][3]);
        let mid = widest(&|d| l[d][1]);
        let b = LevelBounds {
            refs: refs.saturating_add(refs / 2).saturating_add(1024),
            nodes: 2 * nodes + 64,
            groups: 2 * group + 16,
            mids: 2 * mid + 16,
        };
        (b.groups.max(b.mids) <= 0xFFFF).then_some(b)
    }
    pub(crate) fn large(&self) -> u32 {
        self.refs / (BUILD_SMALL + 1) + 2
    }
}

/// Every buffer of one build.
pub(crate) struct Buffers {
    pub(crate) tri_bounds: Buffer,
    pub(crate) state: Buffer,
    pub(crate) ref_tri: [Buffer; 2],
    pub(crate) ref_node: [Buffer; 2],
    pub(crate) level: [Buffer; 2],
    pub(crate) bins: Buffer,
    pub(crate) scan_refs: Buffer,
    pub(crate) scan_nodes: Buffer,
    pub(crate) block_sums: Buffer,
    pub(crate) tree: Buffer,
    pub(crate) leaf_refs: Buffer,
    pub(crate) group_list: Buffer,
    pub(crate) subtree_roots: Buffer,
    pub(crate) scan_tiles: Buffer,
    /// for a build through buffer device addresses: what is bound instead of each array
    cells: Option<Box<Cells>>,
    pub(crate) bytes: u64,
}

/// A build through buffer device addresses binds, instead of each array, a 16-byte cell holding
/// the array's address (build_common.glsl with BUILD_BDA), so the level ping-pong stays a matter of
/// which buffer goes to which binding.
struct Cells {
    tri_bounds: Buffer,
    ref_tri: [Buffer; 2],
    ref_node: [Buffer; 2],
    level: [Buffer; 2],
    bins: Buffer,
    scan_refs: Buffer,
    scan_nodes: Buffer,
    tree: Buffer,
    leaf_refs: Buffer,
    group_list: Buffer,
    subtree_roots: Buffer,
}

/// Which of `Buffers::sizes` a build through buffer device addresses reaches by address (the rest,
/// small whatever the scene, stay descriptors): all but the state, block sums and scan tiles.
const ADDRESSED: [bool; 17] =
    [true, false, true, true, true, true, true, true, true, true, true, false, true, true, true, true, false];

impl Buffers {
    /// Name and bytes of every buffer a build of `n` triangles with capacities `cap` allocates, in
    /// the order `new` creates them (`KdBuilder::memory_requirements` reports the same list).
    pub(crate) fn sizes(n: u32, cap: &Capacities, bins: u32) -> [(&'static str, u64); 17] {
        // (with room for the treelet pass's scan, whether or not the build runs it)
        let scan_len = cap.treelet_pairs().max(n) as u64 + 1;
        // (+ 3: the block of position n, which a one-pass reference scan writes, and the last cell
        // or tile, which holds the counters of the kernels that run side by side, build_common.glsl)
        let blocks = scan_len.max(cap.level_nodes as u64 + 1) / BUILD_SCAN_BLOCK as u64 + 3;
        let (refs, nodes) = (cap.refs as u64, cap.level_nodes as u64);
        [
            ("build tri bounds", n as u64 * 32),
            ("build state", std::mem::size_of::<BuildState>() as u64),
            ("build refs tri A", refs * 4),
            ("build refs tri B", refs * 4),
            ("build refs node A", refs * 4),
            ("build refs node B", refs * 4),
            ("build level A", nodes * std::mem::size_of::<BuildNode>() as u64),
            ("build level B", nodes * std::mem::size_of::<BuildNode>() as u64),
            ("build bins", cap.large() as u64 * bin_stride(bins) as u64 * 4),
            ("build scan refs", scan_len * 8),
            ("build scan nodes", (nodes + 1) * 16),
            ("build block sums", blocks * 16),
            ("kd tree (gpu)", 48 + cap.nodes as u64 * 8),
            ("kd leaf refs (gpu)", cap.leaf_refs as u64 * 4),
            ("build group and mid lists", nodes * 8),
            ("build subtree roots", cap.subtrees.max(1) as u64 * std::mem::size_of::<BuildNode>() as u64),
            // look-back scan tiles (48 bytes each, glsl ScanTile): one per 1024 refs or nodes
            ("build scan tiles", blocks * 48),
        ]
    }

    /// The bytes of all of them.
    pub(crate) fn total_bytes(n: u32, cap: &Capacities, bins: u32) -> u64 {
        Self::sizes(n, cap, bins).iter().map(|b| b.1).sum()
    }

    /// Allocates every buffer; `addressed` (`check_limits` says when): the arrays through buffer
    /// device addresses, so they may exceed maxStorageBufferRange.
    pub(crate) fn new(ctx: &Context, n: u32, cap: &Capacities, bins: u32, addressed: bool) -> Result<Buffers> {
        let sizes = Self::sizes(n, cap, bins);
        let mut bytes = 0u64;
        let mut mk = |i: usize| -> Result<Buffer> {
            let usage = if addressed && ADDRESSED[i] { BufferUsage::Addressed } else { BufferUsage::Storage };
            let b = Buffer::new(ctx, sizes[i].0, sizes[i].1, usage)?;
            bytes += b.size;
            Ok(b)
        };
        let mut b = Buffers {
            tri_bounds: mk(0)?,
            state: mk(1)?,
            ref_tri: [mk(2)?, mk(3)?],
            ref_node: [mk(4)?, mk(5)?],
            level: [mk(6)?, mk(7)?],
            bins: mk(8)?,
            scan_refs: mk(9)?,
            scan_nodes: mk(10)?,
            block_sums: mk(11)?,
            tree: mk(12)?,
            leaf_refs: mk(13)?,
            group_list: mk(14)?,
            subtree_roots: mk(15)?,
            scan_tiles: mk(16)?,
            cells: None,
            bytes,
        };
        if addressed {
            let cell = |x: &Buffer| -> Result<Buffer> {
                let a = x.device_address();
                Buffer::from_slice(ctx, "build array address", &[a as u32, (a >> 32) as u32, 0, 0])
            };
            let c = Cells {
                tri_bounds: cell(&b.tri_bounds)?,
                ref_tri: [cell(&b.ref_tri[0])?, cell(&b.ref_tri[1])?],
                ref_node: [cell(&b.ref_node[0])?, cell(&b.ref_node[1])?],
                level: [cell(&b.level[0])?, cell(&b.level[1])?],
                bins: cell(&b.bins)?,
                scan_refs: cell(&b.scan_refs)?,
                scan_nodes: cell(&b.scan_nodes)?,
                tree: cell(&b.tree)?,
                leaf_refs: cell(&b.leaf_refs)?,
                group_list: cell(&b.group_list)?,
                subtree_roots: cell(&b.subtree_roots)?,
            };
            b.bytes += 15 * 16;
            b.cells = Some(Box::new(c));
        }
        Ok(b)
    }
}

/// Checks what the device can hold before any dispatch: whether the build's arrays must be reached
/// through buffer device addresses (some exceed maxStorageBufferRange), or an error naming what
/// does not fit where the device cannot.
pub(crate) fn check_limits(ctx: &Context, n: u32, cap: &Capacities, bins: u32) -> Result<bool> {
    let range = ctx.max_storage_buffer_range();
    let sizes = Buffers::sizes(n, cap, bins);
    let over: Vec<usize> = (0..sizes.len()).filter(|&i| sizes[i].1 > range).collect();
    if over.is_empty() {
        return Ok(false);
    }
    let stuck: Vec<usize> = over.iter().copied().filter(|&i| !ADDRESSED[i] || !ctx.buffer_device_address()).collect();
    if stuck.is_empty() {
        return Ok(true);
    }
    let what: Vec<String> = stuck.iter().map(|&i| format!("'{}' needs {} bytes", sizes[i].0, sizes[i].1)).collect();
    Err(Error::TooLarge(format!(
        "{n} triangles: the GPU build's buffers {}, above the device's maxStorageBufferRange of {range} bytes{}",
        what.join(", "),
        if ctx.buffer_device_address() { "" } else { " (and the device has no buffer device addresses)" }
    )))
}

impl Buffers {
    /// The 19 bindings every build kernel takes (build_common.glsl), with level `cur`'s
    /// references and nodes as the current ones and the other pair as the next level's.
    pub(crate) fn set<'a>(
        &'a self,
        verts: &'a Buffer,
        indices: &'a Buffer,
        cur: usize,
    ) -> [&'a Buffer; super::pipelines::BINDINGS as usize] {
        let nx = 1 - cur;
        // each array, or its address cell in a build through buffer device addresses
        let c = self.cells.as_deref();
        let pick = |own: &'a Buffer, cell: Option<&'a Buffer>| cell.unwrap_or(own);
        [
            verts,
            indices,
            pick(&self.tri_bounds, c.map(|c| &c.tri_bounds)),
            &self.state,
            pick(&self.ref_tri[cur], c.map(|c| &c.ref_tri[cur])),
            pick(&self.ref_node[cur], c.map(|c| &c.ref_node[cur])),
            pick(&self.ref_tri[nx], c.map(|c| &c.ref_tri[nx])),
            pick(&self.ref_node[nx], c.map(|c| &c.ref_node[nx])),
            pick(&self.level[cur], c.map(|c| &c.level[cur])),
            pick(&self.level[nx], c.map(|c| &c.level[nx])),
            pick(&self.bins, c.map(|c| &c.bins)),
            pick(&self.scan_refs, c.map(|c| &c.scan_refs)),
            pick(&self.scan_nodes, c.map(|c| &c.scan_nodes)),
            &self.block_sums,
            pick(&self.tree, c.map(|c| &c.tree)),
            pick(&self.leaf_refs, c.map(|c| &c.leaf_refs)),
            pick(&self.group_list, c.map(|c| &c.group_list)),
            pick(&self.subtree_roots, c.map(|c| &c.subtree_roots)),
            &self.scan_tiles,
        ]
    }
}
