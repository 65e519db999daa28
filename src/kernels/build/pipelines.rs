//! The builder's pipelines: one per kernel, per shader variant (bins per axis: build.rs's variant
//! table) and, for the kernels whose workgroup size is a specialization constant, per size (made on
//! first use), all made from one table of what each kernel needs (`TABLE`), checked against the
//! device's limits before any pipeline is made. An unknown variant is an error, never a silent
//! default.
use super::params::Plan;
use crate::gpu_types::*;
use crate::vk::{check_table, find_spec, Context, Kernel, KernelSpec};
use crate::{Error, Result};
use std::sync::OnceLock;

/// Storage buffers every build kernel binds (build_common.glsl).
pub(crate) const BINDINGS: u32 = 19;

macro_rules! spv {
    ($n:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $n, ".spv"))
    };
}

const PUSH: u32 = std::mem::size_of::<BuildPush>() as u32;

macro_rules! spv_bda {
    ($n:literal) => {
        Some(include_bytes!(concat!(env!("OUT_DIR"), "/", $n, "_bda.spv")))
    };
}
/// A table entry for a build kernel: `fixed!(name, local_size)` or `sized!(name, sizes)`.
macro_rules! entry {
    ($name:literal, $sizes:expr, $sized:expr) => {
        KernelSpec {
            name: $name,
            spv: spv!($name),
            bda: spv_bda!($name),
            bindings: BINDINGS,
            push: PUSH,
            sizes: $sizes,
            sized: $sized,
        }
    };
}
macro_rules! fixed {
    ($name:literal, $local:expr) => {
        entry!($name, &[$local], false)
    };
}
macro_rules! sized {
    ($name:literal, $sizes:expr) => {
        entry!($name, &$sizes, true)
    };
}

/// What every builder kernel needs (bindings, push constants, workgroup sizes; shared memory is read
/// from the SPIR-V): the pipelines are made from these entries, and all of them are checked against
/// the device's limits first (`check_table`).
pub const TABLE: &[KernelSpec] = &[
    KernelSpec {
        name: "build_gather",
        spv: spv!("build_gather"),
        bda: None,
        bindings: 4,
        push: 32,
        sizes: &[256],
        sized: false,
    },
    // after the build: the leaf-ordered triangles the trace reads
    KernelSpec {
        name: "leaf_tris",
        spv: spv!("leaf_tris"),
        bda: None,
        bindings: 5,
        push: 4,
        sizes: &[256],
        sized: false,
    },
    // and each leaf's box of its triangles (`Tuning::leaf_boxes`)
    KernelSpec {
        name: "leaf_boxes",
        spv: spv!("leaf_boxes"),
        bda: None,
        bindings: 5,
        push: 0,
        sizes: &[256],
        sized: false,
    },
    fixed!("build_prep", 256),
    fixed!("scan2_p1_prep", 256),
    fixed!("build_compact", 256),
    fixed!("build_level_init", 1),
    fixed!("build_bin_b16", 256),
    fixed!("build_bin_b64", 256),
    fixed!("build_bin_b128", 256),
    sized!("build_split_b16", BUILD_SPLIT_WGS),
    sized!("build_split_b64", BUILD_SPLIT_WGS),
    sized!("build_split_b128", BUILD_SPLIT_WGS),
    sized!("build_split_tiny", BUILD_TINY_WGS),
    sized!("build_split_mid", BUILD_MID_WGS),
    sized!("build_split_b16_shared", BUILD_SPLIT_WGS),
    sized!("build_split_b64_shared", BUILD_SPLIT_WGS),
    sized!("build_split_b128_shared", BUILD_SPLIT_WGS),
    sized!("build_split_mid_shared", BUILD_MID_WGS),
    sized!("build_split_mid_count", BUILD_MID_WGS),
    sized!("build_split_b16_bucket", BUILD_SPLIT_WGS),
    sized!("build_split_b64_bucket", BUILD_SPLIT_WGS),
    sized!("build_split_b128_bucket", BUILD_SPLIT_WGS),
    sized!("build_split_mid_bucket", BUILD_MID_WGS),
    sized!("build_split_b16_bucket_ranked", BUILD_SPLIT_WGS),
    sized!("build_split_b64_bucket_ranked", BUILD_SPLIT_WGS),
    sized!("build_split_b128_bucket_ranked", BUILD_SPLIT_WGS),
    sized!("build_split_mid_bucket_ranked", BUILD_MID_WGS),
    sized!("build_split_tiny_ranked", BUILD_TINY_WGS),
    fixed!("scan2_p1_classify", 256),
    fixed!("scan2_p1_classify_in_block", 256),
    fixed!("scan4_p1_counts", 256),
    fixed!("scan4_lb_counts", 256),
    fixed!("build_emit_scatter", 256),
    fixed!("build_emit_scatter_ranked", 256),
    sized!("build_subtree_count", BUILD_SUBTREE_WGS),
    sized!("build_subtree_count_fold", BUILD_SUBTREE_WGS),
    sized!("build_subtree_count_fold_clock", BUILD_SUBTREE_WGS),
    fixed!("build_subtree_end", 1),
    fixed!("build_subtree_kept", 256),
    sized!("build_subtree_copy", BUILD_SUBTREE_WGS),
    sized!("build_subtree_big_count", BUILD_SUBTREE_WGS),
    sized!("build_subtree_big_copy", BUILD_SUBTREE_WGS),
    fixed!("build_finish", 1),
    fixed!("build_treelet_init", 1),
    fixed!("scan2_p1_treelet", 256),
    fixed!("build_treelet_write", 256),
    fixed!("build_treelet_copy", 256),
    fixed!("scan2_p1", 256),
    fixed!("scan2_p2", 256),
    fixed!("scan2_p3", 256),
    fixed!("scan4_p1", 256),
    fixed!("scan4_p2", 256),
    fixed!("scan4_p3", 256),
    fixed!("scan2_p3_short", 256),
    fixed!("scan4_p3_short", 256),
];

/// The test-only variants (feature `test-hooks`).
#[cfg(feature = "test-hooks")]
pub const TEST_TABLE: &[KernelSpec] = &[
    fixed!("build_bin_b32", 256),
    sized!("build_split_b32", BUILD_SPLIT_WGS),
    sized!("build_split_b32_shared", BUILD_SPLIT_WGS),
    sized!("build_split_b32_bucket", BUILD_SPLIT_WGS),
    sized!("build_split_b32_bucket_ranked", BUILD_SPLIT_WGS),
    sized!("build_subtree_count_test", BUILD_SUBTREE_WGS),
    sized!("build_subtree_copy_test", BUILD_SUBTREE_WGS),
    sized!("build_subtree_count_fold_test", BUILD_SUBTREE_WGS),
    sized!("build_subtree_big_count_test", BUILD_SUBTREE_WGS),
    sized!("build_subtree_big_copy_test", BUILD_SUBTREE_WGS),
    fixed!("scan4_lb_counts_test", 256),
];
/// The test-only variants (none without `test-hooks`).
#[cfg(not(feature = "test-hooks"))]
pub const TEST_TABLE: &[KernelSpec] = &[];

fn spec(name: &str) -> Result<&'static KernelSpec> {
    find_spec(TABLE, name).or_else(|_| find_spec(TEST_TABLE, name))
}

/// A kernel whose workgroup size is specialization constant 0 (`local_size_x_id = 0`), one
/// pipeline per size of its table entry, each made on first use.
pub(crate) struct SizedKernel {
    spec: &'static KernelSpec,
    bda: bool,
    made: [OnceLock<Kernel>; 3],
    /// each size's unmet limits, computed once (shared memory read from the SPIR-V)
    unmet: [OnceLock<Vec<String>>; 3],
}

impl SizedKernel {
    fn new(name: &str, bda: bool) -> Result<SizedKernel> {
        let spec = spec(name)?;
        if !spec.sized || spec.sizes.len() != 3 {
            return Err(Error::Gpu(format!("{name}: not a kernel of three workgroup sizes")));
        }
        Ok(SizedKernel { spec, bda, made: Default::default(), unmet: Default::default() })
    }
    /// The pipeline of `wg` threads (`what` names the knob in the error for a size not in
    /// `sizes`); where the device cannot take it (threads, or shared memory that grows with the
    /// size), the largest smaller size that fits; none fitting is an error naming every limit.
    /// The tree does not depend on the size.
    fn get(&self, ctx: &Context, wg: u32, what: &str) -> Result<&Kernel> {
        let sizes = self.spec.sizes;
        let Some(i) = sizes.iter().position(|&w| w == wg) else {
            return Err(Error::Invalid(format!("{what} {wg} is not one of {sizes:?}")));
        };
        let fits = |i: usize| self.unmet[i].get_or_init(|| self.spec.unmet_at(ctx, sizes[i])).is_empty();
        let Some(i) = (0..=i).rev().find(|&i| fits(i)) else {
            return Err(Error::Limits(self.spec.unmet_at(ctx, sizes[0]).join("; ")));
        };
        let cell = &self.made[i];
        if cell.get().is_none() {
            let _ = cell.set(self.spec.make(ctx, sizes[i], self.bda)?);
        }
        Ok(cell.get().expect("set above"))
    }
}

/// The binned kernels of one bin count.
struct Binned {
    bins: u32,
    bin: Kernel,
    split: SizedKernel,
    /// the split with the sort all through shared memory (`Tuning::register_sort` off)
    split_shared: SizedKernel,
    /// the split's bucketed sweep, no sort (`Tuning::bucket_sweep`)
    split_bucket: SizedKernel,
    /// the same ranking its nodes' references (ranked levels, `Tuning::split_ranks`)
    split_bucket_ranked: SizedKernel,
}

/// The builder's pipelines.
pub struct BuildKernels {
    pub(crate) gather: Kernel,
    pub(crate) prep: Kernel,
    /// the preparation fused into the valid triangles' scan (`Tuning::prep_scan`)
    pub(crate) prep_scan: Kernel,
    pub(crate) compact: Kernel,
    pub(crate) level_init: Kernel,
    /// per bin count (the presets'; with `test-hooks` also the CPU twin's 32)
    binned: Vec<Binned>,
    /// at each of `BUILD_TINY_WGS` threads
    split_tiny: SizedKernel,
    /// the tiny and the bucketed mid kernels of ranked levels (`Tuning::split_ranks`)
    split_tiny_ranked: SizedKernel,
    split_mid_bucket_ranked: SizedKernel,
    /// at each of `BUILD_MID_WGS` threads
    split_mid: SizedKernel,
    /// the same with the sort all through shared memory (`Tuning::register_sort` off)
    split_mid_shared: SizedKernel,
    /// the same counting each candidate over the node's references, no sort (`Tuning::mid_count`)
    split_mid_count: SizedKernel,
    /// the same by the bucketed sweep, no sort (`Tuning::bucket_sweep`)
    split_mid_bucket: SizedKernel,
    /// classification fused into pass 1 of the reference scan
    pub(crate) classify: Kernel,
    /// the same storing prefixes within blocks: the whole reference scan with pass 2 fused in
    /// (`Tuning::one_pass_refs`)
    pub(crate) classify_in_block: Kernel,
    /// node counts fused into pass 1 of the node scan
    pub(crate) node_counts: Kernel,
    /// the whole node scan (node counts fused) in one look-back pass
    pub(crate) node_counts_lb: Kernel,
    /// emit and scatter in one dispatch, its last workgroup ending the level
    pub(crate) emit_scatter: Kernel,
    /// emit/scatter of a ranked level (`Tuning::split_ranks`), with its own node scan
    pub(crate) emit_scatter_ranked: Kernel,
    /// the subtree pass: count (and keep), then copy (or build again), at each of
    /// `BUILD_SUBTREE_WGS` threads
    subtree_count: SizedKernel,
    /// the counting pass that scans the roots' counts and places the subtrees too
    /// (`Tuning::subtree_fold`)
    subtree_count_fold: SizedKernel,
    subtree_count_fold_clock: SizedKernel,
    pub(crate) subtree_end: Kernel,
    /// the copy of the subtrees the counting pass kept (the write pass builds only the others)
    pub(crate) subtree_kept: Kernel,
    subtree_copy: SizedKernel,
    /// its roots of more than `BUILD_SUBTREE_MAX` references (`Tuning::subtree_big`)
    subtree_big_count: SizedKernel,
    subtree_big_copy: SizedKernel,
    pub(crate) finish: Kernel,
    /// the treelet order (`Tuning::treelets`): its extent, the clusters' scan (pass 1), the write
    /// and the copy back
    pub(crate) treelet: [Kernel; 4],
    /// the leaf-ordered triangles, after the build
    pub(crate) leaf_tris: Kernel,
    /// each leaf's box of its triangles, beside them (`Tuning::leaf_boxes`)
    pub(crate) leaf_boxes: Kernel,
    pub(crate) scan2: [Kernel; 3],
    pub(crate) scan4: [Kernel; 3],
    /// pass 3 of each, without pass 2 (scans of at most BUILD_SCAN_SHORT_MAX elements)
    pub(crate) scan2_short: Kernel,
    pub(crate) scan4_short: Kernel,
    /// test-hooks: the variants whose test branches are compiled in
    #[cfg(feature = "test-hooks")]
    test_subtree_count: SizedKernel,
    #[cfg(feature = "test-hooks")]
    test_subtree_count_fold: SizedKernel,
    #[cfg(feature = "test-hooks")]
    test_subtree_copy: SizedKernel,
    #[cfg(feature = "test-hooks")]
    test_subtree_big_count: SizedKernel,
    #[cfg(feature = "test-hooks")]
    test_subtree_big_copy: SizedKernel,
    #[cfg(feature = "test-hooks")]
    test_node_counts_lb: Kernel,
    /// whether these are the `_bda` variants (arrays through buffer device addresses)
    pub(crate) bda: bool,
    /// the `_bda` variants, made on the first build that needs them
    addressed: OnceLock<Box<BuildKernels>>,
}

impl BuildKernels {
    /// Creates the builder's pipelines (those whose workgroup size a build chooses on first use),
    /// after checking every kernel of the table against the device's limits.
    pub fn new(ctx: &Context) -> Result<BuildKernels> {
        check_table(ctx, &[TABLE, TEST_TABLE])?;
        Self::checked(ctx)
    }

    /// The same, for a caller that has checked the builder's table already (`Kernels::new` checks
    /// every table at once).
    pub(crate) fn checked(ctx: &Context) -> Result<BuildKernels> {
        Self::variant(ctx, false)
    }

    /// The kernels for a build whose arrays exceed maxStorageBufferRange: the `_bda` variants
    /// (made once, on first use), where the device has buffer device addresses.
    pub(crate) fn addressed(&self, ctx: &Context) -> Result<&BuildKernels> {
        if self.bda {
            return Ok(self);
        }
        if self.addressed.get().is_none() {
            let _ = self.addressed.set(Box::new(Self::variant(ctx, true)?));
        }
        Ok(self.addressed.get().expect("set above"))
    }

    fn variant(ctx: &Context, bda: bool) -> Result<BuildKernels> {
        let k = |name: &str| -> Result<Kernel> {
            let s = spec(name)?;
            // build_gather (the engine's geometry into the crate's buffers) has no arrays to address
            s.make(ctx, s.sizes[0], bda && s.bda.is_some())
        };
        let sized = |name: &str| SizedKernel::new(name, bda);
        let binned = |bins: u32| -> Result<Binned> {
            Ok(Binned {
                bins,
                bin: k(&format!("build_bin_b{bins}"))?,
                split: sized(&format!("build_split_b{bins}"))?,
                split_shared: sized(&format!("build_split_b{bins}_shared"))?,
                split_bucket: sized(&format!("build_split_b{bins}_bucket"))?,
                split_bucket_ranked: sized(&format!("build_split_b{bins}_bucket_ranked"))?,
            })
        };
        #[allow(unused_mut)]
        let mut all_binned = vec![binned(16)?, binned(64)?, binned(128)?];
        #[cfg(feature = "test-hooks")]
        all_binned.push(binned(32)?);
        Ok(BuildKernels {
            gather: k("build_gather")?,
            prep: k("build_prep")?,
            prep_scan: k("scan2_p1_prep")?,
            compact: k("build_compact")?,
            level_init: k("build_level_init")?,
            binned: all_binned,
            split_tiny: sized("build_split_tiny")?,
            split_tiny_ranked: sized("build_split_tiny_ranked")?,
            split_mid_bucket_ranked: sized("build_split_mid_bucket_ranked")?,
            split_mid: sized("build_split_mid")?,
            split_mid_shared: sized("build_split_mid_shared")?,
            split_mid_count: sized("build_split_mid_count")?,
            split_mid_bucket: sized("build_split_mid_bucket")?,
            classify: k("scan2_p1_classify")?,
            classify_in_block: k("scan2_p1_classify_in_block")?,
            node_counts: k("scan4_p1_counts")?,
            node_counts_lb: k("scan4_lb_counts")?,
            emit_scatter: k("build_emit_scatter")?,
            emit_scatter_ranked: k("build_emit_scatter_ranked")?,
            subtree_count: sized("build_subtree_count")?,
            subtree_count_fold: sized("build_subtree_count_fold")?,
            subtree_count_fold_clock: sized("build_subtree_count_fold_clock")?,
            subtree_end: k("build_subtree_end")?,
            subtree_kept: k("build_subtree_kept")?,
            subtree_copy: sized("build_subtree_copy")?,
            subtree_big_count: sized("build_subtree_big_count")?,
            subtree_big_copy: sized("build_subtree_big_copy")?,
            finish: k("build_finish")?,
            treelet: [
                k("build_treelet_init")?,
                k("scan2_p1_treelet")?,
                k("build_treelet_write")?,
                k("build_treelet_copy")?,
            ],
            leaf_tris: k("leaf_tris")?,
            leaf_boxes: k("leaf_boxes")?,
            scan2: [k("scan2_p1")?, k("scan2_p2")?, k("scan2_p3")?],
            scan4: [k("scan4_p1")?, k("scan4_p2")?, k("scan4_p3")?],
            scan2_short: k("scan2_p3_short")?,
            scan4_short: k("scan4_p3_short")?,
            #[cfg(feature = "test-hooks")]
            test_subtree_count: sized("build_subtree_count_test")?,
            #[cfg(feature = "test-hooks")]
            test_subtree_count_fold: sized("build_subtree_count_fold_test")?,
            #[cfg(feature = "test-hooks")]
            test_subtree_copy: sized("build_subtree_copy_test")?,
            #[cfg(feature = "test-hooks")]
            test_subtree_big_count: sized("build_subtree_big_count_test")?,
            #[cfg(feature = "test-hooks")]
            test_subtree_big_copy: sized("build_subtree_big_copy_test")?,
            #[cfg(feature = "test-hooks")]
            test_node_counts_lb: k("scan4_lb_counts_test")?,
            bda,
            addressed: OnceLock::new(),
        })
    }

    fn binned(&self, bins: u32) -> Result<&Binned> {
        self.binned.iter().find(|b| b.bins == bins).ok_or_else(|| {
            let have: Vec<u32> = self.binned.iter().map(|b| b.bins).collect();
            Error::Invalid(format!("no kernels for {bins} bins per axis (built: {have:?})"))
        })
    }
}

/// The pipelines one build's plan chooses: the bin count's, the workgroup sizes', and the test
/// variants where a test flag asks for them.
pub(crate) struct Chosen<'a> {
    pub(crate) bin: &'a Kernel,
    pub(crate) split_tiny: &'a Kernel,
    pub(crate) split: &'a Kernel,
    pub(crate) split_mid: &'a Kernel,
    pub(crate) node_counts_lb: &'a Kernel,
    /// the subtree pass's count and write passes (None: a build without the pass)
    pub(crate) subtree: Option<(&'a Kernel, &'a Kernel)>,
    /// those of its roots of more than `BUILD_SUBTREE_MAX` references (`Tuning::subtree_big`)
    pub(crate) subtree_big: Option<(&'a Kernel, &'a Kernel)>,
    /// the counting pass that also places the subtrees (`Tuning::subtree_fold`; `record` takes it
    /// where the subtree list holds at most `BUILD_SUBTREE_FOLD_MAX` roots; None without the
    /// subtree pass or with `subtree_big`)
    pub(crate) subtree_fold: Option<&'a Kernel>,
    /// the tiny, group and mid split kernels of ranked levels (`Tuning::split_ranks`): None where
    /// the sweep has no ranked variant (only the bucketed sweep, `Tuning::bucket_sweep` without
    /// `mid_count`, has), and then no level is ranked
    pub(crate) ranked: Option<[&'a Kernel; 3]>,
}

impl Chosen<'_> {
    /// The workgroup sizes a build runs with: group split, mid split, subtree pass (0: none), tiny
    /// split.
    pub(crate) fn sizes(&self) -> [u32; 4] {
        [
            self.split.local_size,
            self.split_mid.local_size,
            self.subtree.map_or(0, |(c, _)| c.local_size),
            self.split_tiny.local_size,
        ]
    }
}

impl BuildKernels {
    /// The compiler's statistics of the pipelines `plan` chooses for a build, each named with its
    /// workgroup size (`kernel-stats`; empty statistics where the device reports none).
    pub(crate) fn statistics(&self, ctx: &Context, plan: &Plan) -> Result<Vec<(String, crate::vk::Statistics)>> {
        let c = self.choose(ctx, plan)?;
        // (the classify and node-scan kernels `record` picks for the plan)
        let classify = if plan.one_pass_refs() { &self.classify_in_block } else { &self.classify };
        let nodes = if plan.tuning.lookback_nodes { c.node_counts_lb } else { &self.node_counts };
        let mut all = vec![c.bin, c.split_tiny, c.split, c.split_mid, classify, nodes, &self.emit_scatter];
        all.extend(c.ranked.into_iter().flatten());
        all.push(&self.emit_scatter_ranked);
        all.extend(c.subtree.into_iter().flat_map(|(a, b)| [a, b]));
        Ok(all.into_iter().map(|k| (format!("{}@{}", k.name, k.local_size), k.stats.clone())).collect())
    }

    /// The pipelines `plan` chooses for a build.
    pub(crate) fn choose(&self, ctx: &Context, plan: &Plan) -> Result<Chosen<'_>> {
        let t = &plan.tuning;
        let b = self.binned(plan.bins)?;
        #[allow(unused_mut)]
        let (mut count, mut copy, mut node_counts_lb) = (&self.subtree_count, &self.subtree_copy, &self.node_counts_lb);
        #[allow(unused_mut)]
        let mut fold = &self.subtree_count_fold;
        if t.subtree_clock {
            if !ctx.shader_clock() {
                return Err(Error::Invalid(
                    "st-clock needs VK_KHR_shader_clock: set KDTREE_SHADER_CLOCK=1 on a device that offers it".into(),
                ));
            }
            fold = &self.subtree_count_fold_clock;
        }
        #[allow(unused_mut)]
        let (mut big_count, mut big_copy) = (&self.subtree_big_count, &self.subtree_big_copy);
        // (the sweep: bucketed, else sorted through registers or shared memory; the mid kernel
        // counts instead where `mid_count` says)
        let split = match (t.bucket_sweep, t.register_sort) {
            (true, _) => &b.split_bucket,
            (false, true) => &b.split,
            (false, false) => &b.split_shared,
        };
        let split_mid = match (t.mid_count, t.bucket_sweep, t.register_sort) {
            (true, _, _) => &self.split_mid_count,
            (false, true, _) => &self.split_mid_bucket,
            (false, false, true) => &self.split_mid,
            (false, false, false) => &self.split_mid_shared,
        };
        #[cfg(feature = "test-hooks")]
        {
            if plan.test.subtree_rebuild || plan.test.subtree_narrow || plan.test.subtree_cut {
                (count, copy) = (&self.test_subtree_count, &self.test_subtree_copy);
                fold = &self.test_subtree_count_fold;
                (big_count, big_copy) = (&self.test_subtree_big_count, &self.test_subtree_big_copy);
            }
            if plan.test.scan_stall {
                node_counts_lb = &self.test_node_counts_lb;
            }
        }
        let subtree = if plan.subtree_pass() {
            Some((count.get(ctx, t.subtree_wg, "subtree_wg")?, copy.get(ctx, t.subtree_wg, "subtree_wg")?))
        } else {
            None
        };
        let subtree_big = if plan.subtree_big() {
            Some((big_count.get(ctx, t.subtree_wg, "subtree_wg")?, big_copy.get(ctx, t.subtree_wg, "subtree_wg")?))
        } else {
            None
        };
        let subtree_fold = if plan.subtree_pass() && !plan.subtree_big() && t.subtree_fold {
            Some(fold.get(ctx, t.subtree_wg, "subtree_wg")?)
        } else {
            None
        };
        let ranked = if t.split_ranks && t.bucket_sweep && !t.mid_count {
            Some([
                self.split_tiny_ranked.get(ctx, t.tiny_wg, "tiny_wg")?,
                b.split_bucket_ranked.get(ctx, t.split_wg, "split_wg")?,
                self.split_mid_bucket_ranked.get(ctx, t.mid_wg, "mid_wg")?,
            ])
        } else {
            None
        };
        Ok(Chosen {
            ranked,
            bin: &b.bin,
            split_tiny: self.split_tiny.get(ctx, t.tiny_wg, "tiny_wg")?,
            split: split.get(ctx, t.split_wg, "split_wg")?,
            split_mid: split_mid.get(ctx, t.mid_wg, "mid_wg")?,
            node_counts_lb,
            subtree,
            subtree_big,
            subtree_fold,
        })
    }
}
