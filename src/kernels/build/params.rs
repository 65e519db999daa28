//! The builder's configuration in three tiers:
//!
//! 1. `BuildParams` (public): what changes the tree - a quality preset (bins per axis of large
//!    nodes), the SAH costs, the leaf size and the depth limit.
//! 2. `expert::Tuning` (per device, `Tuning::for_device`): workgroup sizes, the size thresholds
//!    between the split kernels, which scan runs by look-back, when the subtree pass runs. None of
//!    it changes the tree (the tests check node for node); it is reachable for measurement through
//!    `expert` (what `bench --config` uses), not as fields of `BuildParams`.
//! 3. `expert::Ablation`: one switch per shortcut, to measure what it buys (`bench`, `stats`).
//!
//! `Plan` is the three resolved for one build: what `record` reads.
use crate::gpu_types::*;
use crate::kdtree::{default_max_depth, SahCosts, DEFAULT_MAX_LEAF_REFS};
use crate::{Error, Result};
use std::str::FromStr;

use super::tuning::Tuning;

/// How hard the builder looks for good splits of large nodes (bins per axis of the binned SAH).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Quality {
    /// 16 bins: the fastest build.
    Fast,
    /// 64 bins: within 5% of the CPU reference's SAH on every shared scene (32 left the full
    /// dragon 13% above it).
    #[default]
    Balanced,
    /// 128 bins.
    High,
}

impl Quality {
    /// Every preset, in order.
    pub const ALL: [Quality; 3] = [Quality::Fast, Quality::Balanced, Quality::High];
    /// Bins per axis.
    pub fn bins(self) -> u32 {
        match self {
            Quality::Fast => 16,
            Quality::Balanced => 64,
            Quality::High => 128,
        }
    }
    /// The name `FromStr` takes.
    pub fn name(self) -> &'static str {
        match self {
            Quality::Fast => "fast",
            Quality::Balanced => "balanced",
            Quality::High => "high",
        }
    }
}

impl FromStr for Quality {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "fast" => Ok(Quality::Fast),
            "balanced" => Ok(Quality::Balanced),
            // (the old name of the preset)
            "high" | "quality" => Ok(Quality::High),
            _ => Err(format!("unknown quality '{s}' (one of fast, balanced, high)")),
        }
    }
}

/// What changes the tree. The default is the `Balanced` preset with pbrt's costs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildParams {
    /// The quality preset.
    pub quality: Quality,
    /// SAH cost constants (traversal, intersection, empty bonus).
    pub costs: SahCosts,
    /// Nodes of at most this many references become leaves (1..=64; `DEFAULT_MAX_LEAF_REFS` in
    /// every preset).
    pub max_leaf_refs: u32,
    /// Maximum depth (None: pbrt's 8 + 1.3 log2 n).
    pub max_depth: Option<u32>,
}

impl Default for BuildParams {
    fn default() -> Self {
        BuildParams::preset(Quality::Balanced)
    }
}

impl BuildParams {
    /// The parameters of a preset.
    pub fn preset(quality: Quality) -> BuildParams {
        BuildParams { quality, costs: SahCosts::default(), max_leaf_refs: DEFAULT_MAX_LEAF_REFS, max_depth: None }
    }

    /// `Error::Invalid` for parameters the builder cannot honour.
    pub fn validate(&self) -> Result<()> {
        if !(1..=64).contains(&self.max_leaf_refs) {
            return Err(Error::Invalid(format!("max_leaf_refs {} is not in 1..=64", self.max_leaf_refs)));
        }
        let c = &self.costs;
        if !(c.traversal.is_finite() && c.intersect.is_finite() && c.empty_bonus.is_finite())
            || c.traversal <= 0.0
            || c.intersect <= 0.0
        {
            return Err(Error::Invalid(format!("SAH costs {c:?} must be finite and positive")));
        }
        Ok(())
    }
}

/// A switch that turns one shortcut of the builder or the ray cast off, to measure what it buys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Ablation {
    /// Every node a workgroup: no per-thread split of tiny nodes, no subtree pass.
    NoSmallPath,
    /// The bin pass runs on levels without large nodes too.
    NoZeroSkip,
    /// No empty-space cut candidates (changes the tree).
    NoEmptyCut,
    /// No leaf for lack of a split that pays: split down to the depth cap (changes the tree).
    NoTermination,
    /// A shadow ray for every primary hit, the light behind the surface or not.
    NoShadowSkip,
    /// Shadow rays find the closest hit instead of stopping at the first.
    NoAnyHit,
}

impl Ablation {
    /// Every ablation, in the order `FromStr`'s error lists them.
    pub const ALL: [Ablation; 6] = [
        Ablation::NoSmallPath,
        Ablation::NoZeroSkip,
        Ablation::NoEmptyCut,
        Ablation::NoTermination,
        Ablation::NoShadowSkip,
        Ablation::NoAnyHit,
    ];
    /// The name `FromStr` takes.
    pub fn name(self) -> &'static str {
        match self {
            Ablation::NoSmallPath => "no-small-path",
            Ablation::NoZeroSkip => "no-zero-skip",
            Ablation::NoEmptyCut => "no-empty-cut",
            Ablation::NoTermination => "no-termination",
            Ablation::NoShadowSkip => "no-shadow-skip",
            Ablation::NoAnyHit => "no-any-hit",
        }
    }
    /// Whether it is a switch of the ray cast (the rest are the builder's).
    pub fn is_render(self) -> bool {
        matches!(self, Ablation::NoShadowSkip | Ablation::NoAnyHit)
    }
}

impl FromStr for Ablation {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Ablation::ALL.into_iter().find(|a| a.name() == s).ok_or_else(|| {
            let names: Vec<_> = Ablation::ALL.iter().map(|a| a.name()).collect();
            format!("unknown ablation '{s}' (one of {})", names.join(", "))
        })
    }
}

/// Test-only switches of the shipped code's fallbacks (the `test-hooks` feature compiles the
/// shader branches they need; without it there is nothing to switch).
#[cfg(feature = "test-hooks")]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TestFlags {
    /// Every look-back wait gives up after a few reads, as on a device without forward progress
    /// between workgroups: the build must flag it and re-run with the 3-pass scans.
    pub scan_stall: bool,
    /// The subtree pass keeps only every other subtree, so the write pass both copies and builds.
    pub subtree_rebuild: bool,
    /// The subtree pass's wide order gives up on every other subtree once its frontier exceeds
    /// 2 nodes, so those take the deep order's fallback (after writing part of the subtree).
    pub subtree_narrow: bool,
    /// The subtree kernels flag every subtree as cut short (as lavapipe's loop limit would), so the
    /// build must re-run without the big roots' kernel, then without the subtree pass.
    pub subtree_cut: bool,
}

/// One build's configuration, resolved: the parameters, the tuning and the ablations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// What changes the tree.
    pub params: BuildParams,
    /// The device's tuning (or an expert's).
    pub tuning: Tuning,
    /// Builder ablations.
    pub no_small_path: bool,
    /// (see `Ablation::NoZeroSkip`)
    pub no_zero_skip: bool,
    /// (see `Ablation::NoEmptyCut`)
    pub no_empty_cut: bool,
    /// (see `Ablation::NoTermination`)
    pub no_termination: bool,
    /// Test-only switches.
    #[cfg(feature = "test-hooks")]
    pub test: TestFlags,
    /// bins per axis; the presets' unless a test asks for the CPU twin's 32
    pub(crate) bins: u32,
}

impl Plan {
    /// `params` with `tuning` and the builder's ablations among `ablations`.
    pub fn new(params: &BuildParams, tuning: &Tuning, ablations: &[Ablation]) -> Plan {
        let has = |a| ablations.contains(&a);
        Plan {
            params: *params,
            tuning: *tuning,
            no_small_path: has(Ablation::NoSmallPath),
            no_zero_skip: has(Ablation::NoZeroSkip),
            no_empty_cut: has(Ablation::NoEmptyCut),
            no_termination: has(Ablation::NoTermination),
            #[cfg(feature = "test-hooks")]
            test: TestFlags::default(),
            bins: params.quality.bins(),
        }
    }

    /// `params` with the device's tuning row (`Tuning::for_device`) and no ablations: what the
    /// builder runs unless a caller asks for measurement's knobs.
    pub fn for_device(params: &BuildParams, ctx: &crate::vk::Context) -> Plan {
        Plan::new(params, &Tuning::for_device(ctx), &[])
    }

    /// A plan with the CPU twin's 32 bins (tests of single passes against the twin).
    #[cfg(feature = "test-hooks")]
    pub fn with_twin_bins(mut self) -> Plan {
        self.bins = BUILD_TWIN_BINS;
        self
    }

    /// Levels a build of `n` triangles runs: the depth cap (pbrt's 8 + 1.3 log2 n unless set) + 1.
    pub(crate) fn levels(&self, n: u32) -> u32 {
        self.params.max_depth.unwrap_or_else(|| default_max_depth(n as usize)).min(crate::kdtree::MAX_DEPTH_LIMIT) + 1
    }

    /// Whether a build runs the subtree pass.
    pub fn subtree_pass(&self) -> bool {
        !self.no_small_path && self.tuning.subtrees.runs()
    }

    /// Nodes of at most this many references are split by one thread each.
    pub(crate) fn tiny_refs(&self) -> u32 {
        if self.no_small_path {
            0
        } else {
            self.tuning.tiny_refs.min(BUILD_TINY_MAX)
        }
    }

    pub(crate) fn mid_refs(&self) -> u32 {
        self.tuning.mid_refs.min(BUILD_MID_MAX)
    }

    /// Whether the subtree pass takes roots of up to `BUILD_SUBTREE_BIG_MAX` references
    /// (`Tuning::subtree_big`; build_subtree_big.glsl those of more than `BUILD_SUBTREE_MAX`).
    pub fn subtree_big(&self) -> bool {
        self.subtree_pass() && self.tuning.subtree_big
    }

    /// The largest subtree root: `BUILD_SUBTREE_BIG_MAX` with `subtree_big`, else
    /// `BUILD_SUBTREE_MAX`.
    pub(crate) fn subtree_max(&self) -> u32 {
        if self.subtree_big() {
            BUILD_SUBTREE_BIG_MAX
        } else {
            BUILD_SUBTREE_MAX
        }
    }

    /// Whether a build of `n` triangles with capacities `cap` dispatches its level passes
    /// directly (`Tuning::direct_levels_max`, record.rs's `Level::direct_groups`): not a scene
    /// the subtree pass takes whole (one level with nodes: the idle workgroups of its empty
    /// margin levels cost more than the barriers they save, the Cornell box +11% on the H100).
    /// The references are the bounds' where `cap` has some (`Capacities::bounds`).
    pub(crate) fn direct_levels(&self, cap: &super::Capacities, n: u32) -> bool {
        let whole = self.subtree_pass() && n <= self.subtree_max();
        let refs = cap.bounds.map_or(cap.refs, |b| b.refs.min(cap.refs));
        !whole && refs <= self.tuning.direct_levels_max.min(BUILD_DIRECT_LEVELS_MAX)
    }

    /// Whether the mid split kernel can have nodes: not when the subtree pass takes every node it
    /// would (its nodes are subtree roots then).
    pub(crate) fn mid_kernel_runs(&self) -> bool {
        !self.subtree_pass() || self.mid_refs() > self.subtree_max()
    }

    /// Whether the level's reference scan runs in one dispatch (`Tuning::one_pass_refs`): only
    /// with pass 2 fused into pass 1 and the node scan by look-back (the three-pass node scan
    /// would reuse the block sums that the reference scan's readers still need).
    pub(crate) fn one_pass_refs(&self) -> bool {
        self.tuning.one_pass_refs && self.tuning.two_pass_scans && self.tuning.lookback_nodes
    }

    /// This plan for a build of `n` triangles: the subtree pass's workgroup size for the scene's
    /// size (`Tuning::subtree_wg_small`). Both sizes are checked whichever the scene takes, so a
    /// bad one is refused on every scene.
    pub(crate) fn for_triangles(&self, n: u32) -> Result<Plan> {
        let mut p = *self;
        let (wg, small) = (p.tuning.subtree_wg, p.tuning.subtree_wg_small);
        for (v, what, zero_ok) in [(wg, "subtree_wg", false), (small, "subtree_wg_small", true)] {
            if !(BUILD_SUBTREE_WGS.contains(&v) || zero_ok && v == 0) {
                return Err(Error::Invalid(format!("{what} {v} is not one of {BUILD_SUBTREE_WGS:?}")));
            }
        }
        if small != 0 && n <= super::tuning::SUBTREE_SMALL_SCENE {
            p.tuning.subtree_wg = small;
        }
        Ok(p)
    }

    /// The largest node a build of `n` triangles bins inline: `Tuning::bin_inline_max` (at most
    /// `BUILD_BIN_INLINE_MAX`), and no node of more than a third of the scene's triangles: those
    /// are the top levels', a few nodes a level, where one workgroup's loop over each is the
    /// level's critical path and the bin pass spreads them over many (the teapot's nodes of
    /// 3,000+ references: BENCHMARKS.md, thirty-second session). So a root of more than
    /// `BUILD_SMALL` references always takes the bin pass, and a scene of at most that many
    /// (no node holds more references than its scene has triangles) needs none.
    pub(crate) fn bin_inline_max(&self, n: u32) -> u32 {
        self.tuning.bin_inline_max.min(BUILD_BIN_INLINE_MAX).min(n / 3)
    }

    pub(crate) fn flags(&self) -> u32 {
        let mut f = 0;
        f |= if self.one_pass_refs() { BUILD_FLAG_REFS_ONE_PASS } else { 0 };
        f |= if self.tuning.prep_scan { BUILD_FLAG_PREP_SCAN } else { 0 };
        // (not with the treelet order, which finds each level's nodes from the level statistics'
        // counts: a level's early roots are numbered among the next level's nodes but not counted
        // in them)
        f |= if self.tuning.early_roots && !self.tuning.treelets { BUILD_FLAG_EARLY_ROOTS } else { 0 };
        f |= if self.no_empty_cut { BUILD_FLAG_NO_EMPTY_CUT } else { 0 };
        f |= if self.no_termination { BUILD_FLAG_NO_TERMINATION } else { 0 };
        f |= if self.no_zero_skip { BUILD_FLAG_NO_ZERO_SKIP } else { 0 };
        f |= if self.subtree_pass() { 0 } else { BUILD_FLAG_NO_SUBTREE };
        f |= if self.tuning.subtree_wide { 0 } else { BUILD_FLAG_SUBTREE_DEEP };
        f |= if self.subtree_big() { BUILD_FLAG_SUBTREE_BIG } else { 0 };
        #[cfg(feature = "test-hooks")]
        {
            f |= if self.test.scan_stall { BUILD_FLAG_TEST_STALL } else { 0 };
            f |= if self.test.subtree_rebuild { BUILD_FLAG_TEST_REBUILD } else { 0 };
            f |= if self.test.subtree_cut { BUILD_FLAG_TEST_CUT } else { 0 };
            f |= if self.test.subtree_narrow { BUILD_FLAG_TEST_NARROW } else { 0 };
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(max: u32) -> Plan {
        Plan::new(&BuildParams::default(), &Tuning { bin_inline_max: max, ..Tuning::default() }, &[])
    }

    #[test]
    fn small_scenes_take_the_small_scenes_subtree_workgroups() {
        use super::super::tuning::SUBTREE_SMALL_SCENE;
        let t = Tuning { subtree_wg: 128, subtree_wg_small: 256, ..Tuning::default() };
        let p = Plan::new(&BuildParams::default(), &t, &[]);
        assert_eq!(p.for_triangles(SUBTREE_SMALL_SCENE).unwrap().tuning.subtree_wg, 256);
        assert_eq!(p.for_triangles(SUBTREE_SMALL_SCENE + 1).unwrap().tuning.subtree_wg, 128);
        let none = Plan::new(&BuildParams::default(), &Tuning { subtree_wg_small: 0, ..t }, &[]);
        assert_eq!(none.for_triangles(34).unwrap().tuning.subtree_wg, 128);
        // the knob `swg=N` takes every scene to N
        let mut k = t;
        assert_eq!(k.apply_knob("swg=64"), Ok(true));
        assert_eq!(Plan::new(&BuildParams::default(), &k, &[]).for_triangles(34).unwrap().tuning.subtree_wg, 64);
    }

    #[test]
    fn inline_bins_take_no_node_of_more_than_a_third_of_the_scene() {
        assert_eq!(plan(4096).bin_inline_max(871_414), 4096);
        assert_eq!(plan(4096).bin_inline_max(6320), 2106);
        assert_eq!(plan(0).bin_inline_max(6320), 0);
        assert_eq!(plan(u32::MAX).bin_inline_max(10_000_000), BUILD_BIN_INLINE_MAX);
        // a root of more than BUILD_SMALL references always has a slot (the recorded level 0 bin
        // pass); only a scene no node of which can be large records none
        use super::super::capacity::Capacities;
        assert!(plan(u32::MAX).bin_inline_max(1025) < 1025);
        assert_eq!(Capacities::for_build(968, &plan(4096)).bin_levels, 0);
        assert!(Capacities::for_build(1025, &plan(4096)).bin_levels > 0);
        assert!(Capacities::for_build(6320, &plan(4096)).bin_levels > 0);
        let mut t = Tuning::default();
        assert_eq!(t.apply_knob("bin-inline=2048"), Ok(true));
        assert_eq!(t.bin_inline_max, 2048);
        assert!(t.apply_knob("bin-inline=70000").is_err());
        assert_eq!(t.apply_knob("bin-pass"), Ok(true));
        assert_eq!(t.bin_inline_max, 0);
    }
}
