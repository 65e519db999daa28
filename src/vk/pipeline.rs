//! Compute pipelines. Each `Kernel` has one descriptor set of N storage buffers, bound with push
//! descriptors (no pools to manage), and one push-constant block. `dispatch_1d` spreads a 1-D grid
//! over x and y so that no dimension exceeds maxComputeWorkGroupCount; shaders rebuild the linear id
//! as `x + y * gl_NumWorkGroups.x * local_size_x` and guard `if (i >= n) return;`.
use super::{vk_err, Buffer, Cmd, Context, Device};
use crate::{Error, Result};
use ash::vk;
use std::sync::Arc;

/// A pipeline's compiler statistics: (name, value) as the driver reports them.
pub type Statistics = Vec<(String, String)>;

/// The statistics of every executable of `pipeline` (a compute pipeline has one), as text.
fn statistics(x: &ash::khr::pipeline_executable_properties::Device, pipeline: vk::Pipeline) -> Statistics {
    let info = vk::PipelineInfoKHR::default().pipeline(pipeline);
    let Ok(execs) = (unsafe { x.get_pipeline_executable_properties(&info) }) else { return Vec::new() };
    let mut out = Vec::new();
    for i in 0..execs.len() as u32 {
        let ei = vk::PipelineExecutableInfoKHR::default().pipeline(pipeline).executable_index(i);
        let Ok(st) = (unsafe { x.get_pipeline_executable_statistics(&ei) }) else { continue };
        for s in &st {
            let name = s.name_as_c_str().map(|c| c.to_string_lossy().into_owned()).unwrap_or_default();
            let v = unsafe {
                match s.format {
                    vk::PipelineExecutableStatisticFormatKHR::BOOL32 => (s.value.b32 != 0).to_string(),
                    vk::PipelineExecutableStatisticFormatKHR::INT64 => s.value.i64.to_string(),
                    vk::PipelineExecutableStatisticFormatKHR::UINT64 => s.value.u64.to_string(),
                    _ => s.value.f64.to_string(),
                }
            };
            out.push((name, v));
        }
    }
    out
}

/// A compute pipeline with its push-descriptor set layout and push constants.
pub struct Kernel {
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    set_layout: vk::DescriptorSetLayout,
    bindings: u32,
    push_size: u32,
    /// Name used in messages.
    pub name: &'static str,
    /// The shader's local_size_x.
    pub local_size: u32,
    /// The compiler's statistics of the pipeline (name, value), where the device reports them
    /// (VK_KHR_pipeline_executable_properties, enabled with KDTREE_PIPELINE_STATS); else empty.
    pub stats: Statistics,
    dev: Arc<Device>,
}

impl Drop for Kernel {
    fn drop(&mut self) {
        let (p, l, s) = (self.pipeline, self.layout, self.set_layout);
        self.dev.retire(Box::new(move |d| unsafe {
            d.raw.destroy_pipeline(p, None);
            d.raw.destroy_pipeline_layout(l, None);
            d.raw.destroy_descriptor_set_layout(s, None);
        }));
    }
}

/// What one kernel needs of the device: an entry of a kernel table (`kernels::TABLE`, the builder's
/// `TABLE`), from which the pipeline is made and against which the limits are checked, every entry
/// before any pipeline (`check_table`).
pub struct KernelSpec {
    /// Name used in messages (the SPIR-V module's).
    pub name: &'static str,
    /// The module.
    pub spv: &'static [u8],
    /// Its variant with the large arrays reached through buffer device addresses (build kernels).
    pub bda: Option<&'static [u8]>,
    /// Storage buffers 0..bindings, all push descriptors.
    pub bindings: u32,
    /// Bytes of push constants.
    pub push: u32,
    /// Threads a workgroup: the shader's local_size_x, or (`sized`) the sizes it can be made with
    /// through specialization constant 0, ascending (a build takes the largest that fits).
    pub sizes: &'static [u32],
    /// Whether the workgroup size is specialization constant 0.
    pub sized: bool,
}

impl KernelSpec {
    fn spec_constants(&self, w: u32) -> Vec<(u32, u32)> {
        if self.sized {
            vec![(0, w)]
        } else {
            Vec::new()
        }
    }
    /// Every limit the kernel misses at `w` threads (shared memory read from the SPIR-V with the
    /// specialization constants of that size).
    pub fn unmet_at(&self, ctx: &Context, w: u32) -> Vec<String> {
        let shared = Kernel::shared_memory(self.spv, &self.spec_constants(w));
        Kernel::unmet_limits(ctx, self.name, shared, self.bindings, self.push, w)
    }
    /// The pipeline at `w` threads (`bda`: of the buffer-device-address variant).
    pub fn make(&self, ctx: &Context, w: u32, bda: bool) -> Result<Kernel> {
        let spv = match (bda, self.bda) {
            (false, _) => self.spv,
            (true, Some(m)) => m,
            (true, None) => return Err(Error::Gpu(format!("{}: no buffer-device-address variant", self.name))),
        };
        Kernel::specialized(ctx, self.name, spv, self.bindings, self.push, w, &self.spec_constants(w))
    }
}

/// Checks every kernel of `tables` against the device's limits before any pipeline is made: a
/// sized kernel fits if its smallest size does (larger ones are only taken where they fit). The
/// error names every unmet limit of every kernel at once, with the device's value and the need.
pub fn check_table(ctx: &Context, tables: &[&[KernelSpec]]) -> Result<()> {
    let unmet: Vec<String> = tables.iter().flat_map(|t| t.iter()).flat_map(|k| k.unmet_at(ctx, k.sizes[0])).collect();
    if unmet.is_empty() {
        Ok(())
    } else {
        Err(Error::Limits(unmet.join("; ")))
    }
}

/// The entry named `name` of `table` (an internal inconsistency is an error, not a panic).
pub fn find_spec<'a>(table: &'a [KernelSpec], name: &str) -> Result<&'a KernelSpec> {
    table.iter().find(|k| k.name == name).ok_or_else(|| Error::Gpu(format!("no kernel {name} in the kernel table")))
}

impl Kernel {
    /// `spirv`: the module's bytes; `bindings`: storage buffers 0..bindings; `push_size`: bytes of the
    /// push-constant block; `local_size`: the shader's local_size_x (for dispatch sizing).
    pub fn new(
        ctx: &Context,
        name: &'static str,
        spirv: &[u8],
        bindings: u32,
        push_size: u32,
        local_size: u32,
    ) -> Result<Kernel> {
        Self::specialized(ctx, name, spirv, bindings, push_size, local_size, &[])
    }

    /// Bytes of shared memory a module declares with the specialization constants `spec` (None if
    /// the SPIR-V cannot be read: then the driver's own check is all there is).
    pub fn shared_memory(spirv: &[u8], spec: &[(u32, u32)]) -> Option<u64> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv)).ok()?;
        super::spirv::shared_bytes(&words, spec)
    }

    /// Every limit of `ctx`'s device a kernel does not fit, each with the device's value and the
    /// kernel's need (empty: it fits). `shared`: its shared memory (`shared_memory`).
    pub fn unmet_limits(
        ctx: &Context,
        name: &str,
        shared: Option<u64>,
        bindings: u32,
        push_size: u32,
        local_size: u32,
    ) -> Vec<String> {
        let l = &ctx.dev.limits;
        let mut v = Vec::new();
        if let Some(shared) = shared {
            if shared > ctx.max_shared_memory() as u64 {
                v.push(format!(
                    "{name}: {shared} bytes of shared memory (maxComputeSharedMemorySize {})",
                    ctx.max_shared_memory()
                ));
            }
        }
        if local_size > ctx.max_workgroup_invocations() {
            v.push(format!(
                "{name}: {local_size} threads a workgroup (maxComputeWorkGroupInvocations / Size.x {})",
                ctx.max_workgroup_invocations()
            ));
        }
        if bindings > l.max_per_stage_descriptor_storage_buffers {
            v.push(format!(
                "{name}: {bindings} storage buffers (maxPerStageDescriptorStorageBuffers {})",
                l.max_per_stage_descriptor_storage_buffers
            ));
        }
        if bindings > ctx.dev.max_push_descriptors {
            v.push(format!(
                "{name}: {bindings} push descriptors (maxPushDescriptors {})",
                ctx.dev.max_push_descriptors
            ));
        }
        if push_size > l.max_push_constants_size {
            v.push(format!(
                "{name}: {push_size} bytes of push constants (maxPushConstantsSize {})",
                l.max_push_constants_size
            ));
        }
        v
    }

    /// `new` with u32 specialization constants `(constant_id, value)` (a shader with
    /// `local_size_x_id = 0` takes its workgroup size from constant 0: pass `local_size` there).
    pub fn specialized(
        ctx: &Context,
        name: &'static str,
        spirv: &[u8],
        bindings: u32,
        push_size: u32,
        local_size: u32,
        spec: &[(u32, u32)],
    ) -> Result<Kernel> {
        let code: Vec<u32> = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| Error::Gpu(format!("bad SPIR-V for {name}: {e}")))?;
        let shared = super::spirv::shared_bytes(&code, spec);
        let unmet = Self::unmet_limits(ctx, name, shared, bindings, push_size, local_size);
        if !unmet.is_empty() {
            return Err(Error::Limits(unmet.join("; ")));
        }
        let d = &ctx.dev;
        let sm = unsafe { d.raw.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None) }
            .map_err(vk_err("vkCreateShaderModule"))?;
        let b: Vec<_> = (0..bindings)
            .map(|i| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(i)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .descriptor_count(1)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let dsl_ci = vk::DescriptorSetLayoutCreateInfo::default()
            .flags(vk::DescriptorSetLayoutCreateFlags::PUSH_DESCRIPTOR_KHR)
            .bindings(&b);
        let set_layout = unsafe { d.raw.create_descriptor_set_layout(&dsl_ci, None) }
            .map_err(vk_err("vkCreateDescriptorSetLayout"))?;
        let ranges = [vk::PushConstantRange { stage_flags: vk::ShaderStageFlags::COMPUTE, offset: 0, size: push_size }];
        let sls = [set_layout];
        let mut pl_ci = vk::PipelineLayoutCreateInfo::default().set_layouts(&sls);
        if push_size > 0 {
            pl_ci = pl_ci.push_constant_ranges(&ranges);
        }
        let layout = unsafe { d.raw.create_pipeline_layout(&pl_ci, None) }.map_err(vk_err("vkCreatePipelineLayout"))?;
        let entries: Vec<vk::SpecializationMapEntry> = spec
            .iter()
            .enumerate()
            .map(|(i, &(id, _))| vk::SpecializationMapEntry { constant_id: id, offset: 4 * i as u32, size: 4 })
            .collect();
        let data: Vec<u8> = spec.iter().flat_map(|&(_, v)| v.to_ne_bytes()).collect();
        let spec_info = vk::SpecializationInfo::default().map_entries(&entries).data(&data);
        let mut stage =
            vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::COMPUTE).module(sm).name(c"main");
        if !spec.is_empty() {
            stage = stage.specialization_info(&spec_info);
        }
        let flags = if d.exec_props.is_some() {
            vk::PipelineCreateFlags::CAPTURE_STATISTICS_KHR
        } else {
            vk::PipelineCreateFlags::empty()
        };
        let ci = [vk::ComputePipelineCreateInfo::default().flags(flags).stage(stage).layout(layout)];
        let p = unsafe { d.raw.create_compute_pipelines(vk::PipelineCache::null(), &ci, None) };
        unsafe { d.raw.destroy_shader_module(sm, None) };
        let pipeline = p.map_err(|(_, e)| vk_err("vkCreateComputePipelines")(e))?[0];
        ctx.set_name(pipeline, name);
        d.pipelines_made.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let stats = d.exec_props.as_ref().map_or(Vec::new(), |x| statistics(x, pipeline));
        Ok(Kernel { pipeline, layout, set_layout, bindings, push_size, name, local_size, stats, dev: d.clone() })
    }

    /// Binds the pipeline and its buffers and pushes the constants.
    pub fn bind<P: bytemuck::Pod>(&self, cmd: Cmd, buffers: &[&Buffer], push: &P) {
        // a buffer beyond maxStorageBufferRange (reached through its address) is bound with the
        // range the device allows: what a descriptor binding may hold
        let limit = self.dev.limits.max_storage_buffer_range as u64;
        let raw: Vec<(vk::Buffer, u64)> =
            buffers.iter().map(|b| (b.raw, if b.size > limit { limit } else { vk::WHOLE_SIZE })).collect();
        // SAFETY: the crate's own buffers, alive for this call and the command buffer's use
        unsafe { self.bind_ranges(cmd, &raw, push) };
    }

    /// Like `bind`, for buffers that are not the crate's own (an engine's `vk::Buffer`s, whole range).
    ///
    /// # Safety
    /// Each buffer is a valid buffer of this kernel's device with STORAGE_BUFFER usage, and stays
    /// alive until the command buffer has finished executing.
    pub unsafe fn bind_raw<P: bytemuck::Pod>(&self, cmd: Cmd, buffers: &[vk::Buffer], push: &P) {
        let whole: Vec<(vk::Buffer, u64)> = buffers.iter().map(|&b| (b, vk::WHOLE_SIZE)).collect();
        unsafe { self.bind_ranges(cmd, &whole, push) }
    }

    /// `bind_raw` with each buffer's descriptor range (from offset 0). Safety: as `bind_raw`, and
    /// each range fits its buffer and maxStorageBufferRange.
    unsafe fn bind_ranges<P: bytemuck::Pod>(&self, cmd: Cmd, buffers: &[(vk::Buffer, u64)], push: &P) {
        assert_eq!(buffers.len() as u32, self.bindings, "kernel {} takes {} buffers", self.name, self.bindings);
        assert_eq!(std::mem::size_of::<P>() as u32, self.push_size, "kernel {} push size", self.name);
        let d = &self.dev;
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> =
            buffers.iter().map(|&(b, range)| [vk::DescriptorBufferInfo { buffer: b, offset: 0, range }]).collect();
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(i, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_binding(i as u32)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(info)
            })
            .collect();
        unsafe {
            d.raw.cmd_bind_pipeline(cmd.0, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            d.push_desc.cmd_push_descriptor_set(cmd.0, vk::PipelineBindPoint::COMPUTE, self.layout, 0, &writes);
            if self.push_size > 0 {
                d.raw.cmd_push_constants(
                    cmd.0,
                    self.layout,
                    vk::ShaderStageFlags::COMPUTE,
                    0,
                    bytemuck::bytes_of(push),
                );
            }
        }
    }

    /// Dispatches enough groups for `threads` invocations (after `bind`).
    pub fn dispatch_1d(&self, cmd: Cmd, threads: u64) {
        let groups = threads.div_ceil(self.local_size as u64);
        if groups == 0 {
            return;
        }
        let max_x = self.dev.limits.max_compute_work_group_count[0] as u64;
        let (gx, gy) = if groups <= max_x { (groups, 1) } else { (max_x, groups.div_ceil(max_x)) };
        unsafe { self.dev.raw.cmd_dispatch(cmd.0, gx as u32, gy as u32, 1) };
    }

    /// Dispatches `groups` workgroups (after `bind`), a 2-D grid beyond maxComputeWorkGroupCount.x.
    pub fn dispatch_groups(&self, cmd: Cmd, groups: u64) {
        self.dispatch_1d(cmd, groups * self.local_size as u64);
    }

    /// Dispatches with group counts read from `args` at `offset` (a VkDispatchIndirectCommand).
    pub fn dispatch_indirect(&self, cmd: Cmd, args: &Buffer, offset: u64) {
        unsafe { self.dev.raw.cmd_dispatch_indirect(cmd.0, args.raw, offset) };
    }

    /// The largest 1-D thread count `dispatch_1d` can launch.
    pub fn max_threads(&self) -> u64 {
        let l = self.dev.limits.max_compute_work_group_count;
        l[0] as u64 * l[1] as u64 * self.local_size as u64
    }
}
