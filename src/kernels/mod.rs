//! GPU passes. Each pass is a `Kernel` built from SPIR-V that build.rs compiled ahead of time; the
//! functions here only *record* into a command buffer they are given (binding, push constants,
//! dispatches) and say which barrier they expect before and leave after.
pub mod build;
pub mod build_twin;
pub mod trace;

use crate::gpu_types::{ShadePush, TracePush};
use crate::vk::{Context, Kernel};
use crate::Result;

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

/// Every pipeline the crate uses, created once per context.
pub struct Kernels {
    /// Traces rays (closest or any hit).
    pub trace: Kernel,
    /// Spawns shadow rays from primary hits.
    pub shade: Kernel,
    /// Pixel colours from primary and shadow hits.
    pub composite: Kernel,
    /// Writes every shared struct for the layout test.
    pub layout_probe: Kernel,
    build: build::BuildKernels,
}

impl Kernels {
    /// The GPU builder's pipelines.
    pub fn build(&self) -> &build::BuildKernels {
        &self.build
    }
}

impl Kernels {
    /// Creates every pipeline on `ctx`.
    pub fn new(ctx: &Context) -> Result<Kernels> {
        let tp = std::mem::size_of::<TracePush>() as u32;
        let sp = std::mem::size_of::<ShadePush>() as u32;
        Ok(Kernels {
            trace: Kernel::new(ctx, "trace", spirv!("trace"), 6, tp, 64)?,
            shade: Kernel::new(ctx, "shade", spirv!("shade"), 6, sp, 64)?,
            composite: Kernel::new(ctx, "composite", spirv!("composite"), 8, sp, 64)?,
            layout_probe: Kernel::new(ctx, "layout_probe", spirv!("layout_probe"), 1, 0, 1)?,
            build: build::BuildKernels::new(ctx)?,
        })
    }
}
