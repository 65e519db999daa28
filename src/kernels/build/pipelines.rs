//! The builder's pipelines: one per kernel, per shader variant (bins per axis: build.rs's variant
//! table) and, for the kernels whose workgroup size is a specialization constant, per size (made on
//! first use). An unknown variant is an error, never a silent default.
use super::params::Plan;
use crate::gpu_types::*;
use crate::vk::{Context, Kernel};
use crate::{Error, Result};
use std::sync::OnceLock;

/// Storage buffers every build kernel binds (build_common.glsl).
pub(crate) const BINDINGS: u32 = 19;

macro_rules! spv {
    ($n:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $n, ".spv"))
    };
}

/// A kernel whose workgroup size is specialization constant 0 (`local_size_x_id = 0`), one
/// pipeline per size in `sizes`, each made on first use.
pub(crate) struct SizedKernel {
    name: &'static str,
    spv: &'static [u8],
    sizes: &'static [u32; 3],
    made: [OnceLock<Kernel>; 3],
    /// each size's shared memory, read from the SPIR-V once
    shared: [OnceLock<Option<u64>>; 3],
}

impl SizedKernel {
    fn new(name: &'static str, spv: &'static [u8], sizes: &'static [u32; 3]) -> SizedKernel {
        SizedKernel { name, spv, sizes, made: Default::default(), shared: Default::default() }
    }
    /// The pipeline of `wg` threads (`what` names the knob in the error for a size not in
    /// `sizes`); where the device cannot take it (threads, or shared memory that grows with the
    /// size), the largest smaller size that fits; none fitting is an error naming every limit.
    /// The tree does not depend on the size.
    fn get(&self, ctx: &Context, wg: u32, what: &str) -> Result<&Kernel> {
        let Some(i) = self.sizes.iter().position(|&w| w == wg) else {
            return Err(Error::Invalid(format!("{what} {wg} is not one of {:?}", self.sizes)));
        };
        let push = std::mem::size_of::<BuildPush>() as u32;
        let fits = |i: usize| {
            let w = self.sizes[i];
            let shared = *self.shared[i].get_or_init(|| Kernel::shared_memory(self.spv, &[(0, w)]));
            Kernel::unmet_limits(ctx, self.name, shared, BINDINGS, push, w)
        };
        let Some(i) = (0..=i).rev().find(|&i| fits(i).is_empty()) else {
            return Err(Error::Limits(fits(0).join("; ")));
        };
        let cell = &self.made[i];
        if cell.get().is_none() {
            let wg = self.sizes[i];
            let push = std::mem::size_of::<BuildPush>() as u32;
            let k = Kernel::specialized(ctx, self.name, self.spv, BINDINGS, push, wg, &[(0, wg)])?;
            let _ = cell.set(k);
        }
        Ok(cell.get().expect("set above"))
    }
}

/// The binned kernels of one bin count.
struct Binned {
    bins: u32,
    bin: Kernel,
    split: SizedKernel,
}

/// The builder's pipelines.
pub struct BuildKernels {
    pub(crate) gather: Kernel,
    pub(crate) prep: Kernel,
    pub(crate) compact: Kernel,
    pub(crate) level_init: Kernel,
    /// per bin count (the presets'; with `test-hooks` also the CPU twin's 32)
    binned: Vec<Binned>,
    pub(crate) split_tiny: Kernel,
    /// at each of `BUILD_MID_WGS` threads
    split_mid: SizedKernel,
    /// classification fused into pass 1 of the reference scan
    pub(crate) classify: Kernel,
    /// node counts fused into pass 1 of the node scan
    pub(crate) node_counts: Kernel,
    /// the whole node scan (node counts fused) in one look-back pass
    pub(crate) node_counts_lb: Kernel,
    pub(crate) emit: Kernel,
    pub(crate) scatter: Kernel,
    pub(crate) level_end: Kernel,
    /// the subtree pass: count (and keep), then copy (or build again), at each of
    /// `BUILD_SUBTREE_WGS` threads
    subtree_count: SizedKernel,
    pub(crate) subtree_end: Kernel,
    subtree_copy: SizedKernel,
    pub(crate) finish: Kernel,
    pub(crate) scan2: [Kernel; 3],
    pub(crate) scan4: [Kernel; 3],
    /// test-hooks: the variants whose test branches are compiled in
    #[cfg(feature = "test-hooks")]
    test_subtree_count: SizedKernel,
    #[cfg(feature = "test-hooks")]
    test_node_counts_lb: Kernel,
}

impl BuildKernels {
    /// Creates the builder's pipelines (those whose workgroup size a build chooses on first use).
    pub fn new(ctx: &Context) -> Result<BuildKernels> {
        let p = std::mem::size_of::<BuildPush>() as u32;
        let k = |name: &'static str, spv: &[u8], local: u32| Kernel::new(ctx, name, spv, BINDINGS, p, local);
        let binned = |bins, bin_name, bin_spv: &'static [u8], split_name, split_spv| -> Result<Binned> {
            Ok(Binned {
                bins,
                bin: k(bin_name, bin_spv, 256)?,
                split: SizedKernel::new(split_name, split_spv, &BUILD_SPLIT_WGS),
            })
        };
        #[allow(unused_mut)]
        let mut all_binned = vec![
            binned(16, "build_bin_b16", spv!("build_bin_b16"), "build_split_b16", spv!("build_split_b16"))?,
            binned(64, "build_bin_b64", spv!("build_bin_b64"), "build_split_b64", spv!("build_split_b64"))?,
            binned(128, "build_bin_b128", spv!("build_bin_b128"), "build_split_b128", spv!("build_split_b128"))?,
        ];
        #[cfg(feature = "test-hooks")]
        all_binned.push(binned(
            32,
            "build_bin_b32",
            spv!("build_bin_b32"),
            "build_split_b32",
            spv!("build_split_b32"),
        )?);
        Ok(BuildKernels {
            gather: Kernel::new(ctx, "build_gather", spv!("build_gather"), 4, 32, 256)?,
            prep: k("build_prep", spv!("build_prep"), 256)?,
            compact: k("build_compact", spv!("build_compact"), 256)?,
            level_init: k("build_level_init", spv!("build_level_init"), 1)?,
            binned: all_binned,
            split_tiny: k("build_split_tiny", spv!("build_split_tiny"), 64)?,
            split_mid: SizedKernel::new("build_split_mid", spv!("build_split_mid"), &BUILD_MID_WGS),
            classify: k("scan2_p1_classify", spv!("scan2_p1_classify"), 256)?,
            node_counts: k("scan4_p1_counts", spv!("scan4_p1_counts"), 256)?,
            node_counts_lb: k("scan4_lb_counts", spv!("scan4_lb_counts"), 256)?,
            emit: k("build_emit", spv!("build_emit"), 64)?,
            scatter: k("build_scatter", spv!("build_scatter"), 256)?,
            level_end: k("build_level_end", spv!("build_level_end"), 1)?,
            subtree_count: SizedKernel::new("build_subtree_count", spv!("build_subtree_count"), &BUILD_SUBTREE_WGS),
            subtree_end: k("build_subtree_end", spv!("build_subtree_end"), 1)?,
            subtree_copy: SizedKernel::new("build_subtree_copy", spv!("build_subtree_copy"), &BUILD_SUBTREE_WGS),
            finish: k("build_finish", spv!("build_finish"), 1)?,
            scan2: [
                k("scan2_p1", spv!("scan2_p1"), 256)?,
                k("scan2_p2", spv!("scan2_p2"), 256)?,
                k("scan2_p3", spv!("scan2_p3"), 256)?,
            ],
            scan4: [
                k("scan4_p1", spv!("scan4_p1"), 256)?,
                k("scan4_p2", spv!("scan4_p2"), 256)?,
                k("scan4_p3", spv!("scan4_p3"), 256)?,
            ],
            #[cfg(feature = "test-hooks")]
            test_subtree_count: SizedKernel::new(
                "build_subtree_count_test",
                spv!("build_subtree_count_test"),
                &BUILD_SUBTREE_WGS,
            ),
            #[cfg(feature = "test-hooks")]
            test_node_counts_lb: k("scan4_lb_counts_test", spv!("scan4_lb_counts_test"), 256)?,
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
    pub(crate) split: &'a Kernel,
    pub(crate) split_mid: &'a Kernel,
    pub(crate) node_counts_lb: &'a Kernel,
    /// the subtree pass's count and write passes (None: a build without the pass)
    pub(crate) subtree: Option<(&'a Kernel, &'a Kernel)>,
}

impl Chosen<'_> {
    /// The workgroup sizes a build runs with: group split, mid split, subtree pass (0: none).
    pub(crate) fn sizes(&self) -> [u32; 3] {
        [self.split.local_size, self.split_mid.local_size, self.subtree.map_or(0, |(c, _)| c.local_size)]
    }
}

impl BuildKernels {
    /// The pipelines `plan` chooses for a build of `n` triangles.
    pub(crate) fn choose(&self, ctx: &Context, plan: &Plan, n: u32) -> Result<Chosen<'_>> {
        let t = &plan.tuning;
        let b = self.binned(plan.bins)?;
        #[allow(unused_mut)]
        let (mut count, mut node_counts_lb) = (&self.subtree_count, &self.node_counts_lb);
        #[cfg(feature = "test-hooks")]
        {
            if plan.test.subtree_rebuild {
                count = &self.test_subtree_count;
            }
            if plan.test.scan_stall {
                node_counts_lb = &self.test_node_counts_lb;
            }
        }
        let subtree = if plan.subtree_pass(n) {
            Some((count.get(ctx, t.subtree_wg, "subtree_wg")?, self.subtree_copy.get(ctx, t.subtree_wg, "subtree_wg")?))
        } else {
            None
        };
        Ok(Chosen {
            bin: &b.bin,
            split: b.split.get(ctx, t.split_wg, "split_wg")?,
            split_mid: self.split_mid.get(ctx, t.mid_wg, "mid_wg")?,
            node_counts_lb,
            subtree,
        })
    }
}
