//! Memory barriers named by intent (Fuchsia radix-sort style). Global memory barriers suffice: every
//! resource here is a buffer and every queue is the same.
use super::{Cmd, Context};
use ash::vk;

impl Context {
    fn barrier(
        &self,
        cmd: Cmd,
        src_stage: vk::PipelineStageFlags,
        src: vk::AccessFlags,
        dst_stage: vk::PipelineStageFlags,
        dst: vk::AccessFlags,
    ) {
        let mb = [vk::MemoryBarrier::default().src_access_mask(src).dst_access_mask(dst)];
        unsafe {
            self.dev.raw.cmd_pipeline_barrier(cmd.0, src_stage, dst_stage, vk::DependencyFlags::empty(), &mb, &[], &[])
        };
    }
    /// A compute pass wrote what the next compute pass reads (or writes again).
    pub fn compute_to_compute(&self, cmd: Cmd) {
        self.barrier(
            cmd,
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::SHADER_WRITE,
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE,
        );
    }
    /// A compute pass wrote what an indirect dispatch reads its group counts from, or a shader reads.
    pub fn compute_to_indirect(&self, cmd: Cmd) {
        self.barrier(
            cmd,
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::SHADER_WRITE,
            vk::PipelineStageFlags::DRAW_INDIRECT | vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::INDIRECT_COMMAND_READ | vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE,
        );
    }
    /// A copy or fill wrote what a compute pass reads or writes.
    pub fn transfer_to_compute(&self, cmd: Cmd) {
        self.barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_WRITE,
            vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::DRAW_INDIRECT,
            vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::INDIRECT_COMMAND_READ,
        );
    }
    /// Before work that overwrites buffers earlier compute passes or copies used (an engine's frame).
    pub fn compute_and_transfer_to_compute_and_transfer(&self, cmd: Cmd) {
        self.barrier(
            cmd,
            vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE,
            vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::SHADER_READ
                | vk::AccessFlags::SHADER_WRITE
                | vk::AccessFlags::TRANSFER_READ
                | vk::AccessFlags::TRANSFER_WRITE,
        );
    }
    /// A copy wrote what the host reads after the fence.
    pub fn transfer_to_host(&self, cmd: Cmd) {
        self.barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_WRITE,
            vk::PipelineStageFlags::HOST,
            vk::AccessFlags::HOST_READ,
        );
    }
    /// A compute pass wrote what a copy reads (readbacks).
    pub fn compute_to_transfer(&self, cmd: Cmd) {
        self.barrier(
            cmd,
            vk::PipelineStageFlags::COMPUTE_SHADER,
            vk::AccessFlags::SHADER_WRITE,
            vk::PipelineStageFlags::TRANSFER,
            vk::AccessFlags::TRANSFER_READ | vk::AccessFlags::TRANSFER_WRITE,
        );
    }
}
