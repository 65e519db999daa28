//! The driver's own ray tracing, as an anchor for benchmarks: a bottom-level acceleration structure
//! over one triangle mesh under a top-level one with a single instance (`RtScene`), or a BLAS per
//! mesh under a TLAS over many instances, rebuilt as an engine rebuilds it every frame
//! (`RtInstances`), and a ray-tracing pipeline (raygen / closest-hit / miss from glsl/rt_*.r*,
//! compiled by build.rs) that casts the same rays as trace.comp or trace_instances.comp and writes
//! the same `Hit` or `InstanceHit` records. Only on devices with VK_KHR_acceleration_structure +
//! VK_KHR_ray_tracing_pipeline (not lavapipe).
use super::{vk_err, Buffer, BufferUsage, Cmd, Context, Device, QueryPool, Timestamps};
use crate::gpu_types::{GpuHit, TracePush, TRACE_MODE_BUFFER};
use crate::{Error, Result};
use ash::vk;
use std::sync::Arc;

/// Ray-tracing entry points and properties of a device.
pub struct RtDevice {
    pub(crate) accel: ash::khr::acceleration_structure::Device,
    pub(crate) pipe: ash::khr::ray_tracing_pipeline::Device,
    pub(crate) handle_size: u32,
    pub(crate) handle_align: u32,
    pub(crate) base_align: u32,
    pub(crate) scratch_align: u32,
}

impl RtDevice {
    pub(crate) fn new(instance: &ash::Instance, device: &ash::Device, physical: vk::PhysicalDevice) -> RtDevice {
        let mut rp = vk::PhysicalDeviceRayTracingPipelinePropertiesKHR::default();
        let mut ap = vk::PhysicalDeviceAccelerationStructurePropertiesKHR::default();
        let mut p2 = vk::PhysicalDeviceProperties2::default().push_next(&mut rp).push_next(&mut ap);
        unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
        RtDevice {
            accel: ash::khr::acceleration_structure::Device::new(instance, device),
            pipe: ash::khr::ray_tracing_pipeline::Device::new(instance, device),
            handle_size: rp.shader_group_handle_size,
            handle_align: rp.shader_group_handle_alignment,
            base_align: rp.shader_group_base_alignment,
            scratch_align: ap.min_acceleration_structure_scratch_offset_alignment,
        }
    }
}

fn rt(ctx: &Context) -> Result<&RtDevice> {
    ctx.dev.rt.as_ref().ok_or_else(|| {
        Error::NoDevice(format!("{} has no ray-tracing pipelines / acceleration structures", ctx.device_name()))
    })
}

/// An acceleration structure and the buffer that holds it.
pub struct AccelStruct {
    raw: vk::AccelerationStructureKHR,
    _buf: Buffer,
    /// Bytes it holds.
    pub bytes: u64,
    dev: Arc<Device>,
}

impl Drop for AccelStruct {
    fn drop(&mut self) {
        let raw = self.raw;
        self.dev.retire(Box::new(move |d| {
            if let Some(r) = &d.rt {
                unsafe { r.accel.destroy_acceleration_structure(raw, None) };
            }
        }));
    }
}

fn accel_barrier(ctx: &Context, cmd: Cmd, dst_stage: vk::PipelineStageFlags) {
    let mb = [vk::MemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::ACCELERATION_STRUCTURE_WRITE_KHR)
        .dst_access_mask(vk::AccessFlags::ACCELERATION_STRUCTURE_READ_KHR | vk::AccessFlags::SHADER_READ)];
    unsafe {
        ctx.dev.raw.cmd_pipeline_barrier(
            cmd.0,
            vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
            dst_stage,
            vk::DependencyFlags::empty(),
            &mb,
            &[],
            &[],
        )
    };
}

/// The two-level structure over one mesh, with the GPU time of its build.
pub struct RtScene {
    /// The bottom-level structure over the triangles.
    pub blas: AccelStruct,
    /// The top-level structure (one instance): what a trace takes.
    pub tlas: AccelStruct,
    _instances: Buffer,
    /// Build time in ms (GPU timestamps for the GPU builder, wall time for the CPU builder).
    pub build_ms: f64,
    /// Scratch bytes the two builds took (freed after them): with `blas` and `tlas`, the build's
    /// peak GPU memory.
    pub scratch_bytes: u64,
}

/// Records the compacted size of `a` into query `i` of `q` (after a barrier from its build).
fn write_compacted_size(r: &RtDevice, cmd: Cmd, q: &QueryPool, a: &AccelStruct, i: u32) {
    unsafe {
        r.accel.cmd_write_acceleration_structures_properties(
            cmd.0,
            &[a.raw],
            vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR,
            q.pool,
            i,
        )
    };
}

/// The triangle mesh a scene is built over: xyz f32 vertices and u32 x 3 indices.
#[derive(Clone, Copy)]
pub struct RtMesh<'a> {
    /// Vertex positions (xyz f32).
    pub verts: &'a Buffer,
    /// Number of vertices.
    pub vertex_count: u32,
    /// Triangle indices.
    pub indices: &'a Buffer,
    /// Number of triangles.
    pub tri_count: u32,
}

fn build_one<'a>(
    ctx: &Context,
    geoms: &'a [vk::AccelerationStructureGeometryKHR<'a>],
    ty: vk::AccelerationStructureTypeKHR,
    flags: vk::BuildAccelerationStructureFlagsKHR,
    count: u32,
) -> Result<(AccelStruct, Buffer, vk::AccelerationStructureBuildGeometryInfoKHR<'a>)> {
    let r = rt(ctx)?;
    let mut info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
        .ty(ty)
        .flags(flags)
        .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
        .geometries(geoms);
    let mut sizes = vk::AccelerationStructureBuildSizesInfoKHR::default();
    unsafe {
        r.accel.get_acceleration_structure_build_sizes(
            vk::AccelerationStructureBuildTypeKHR::DEVICE,
            &info,
            &[count],
            &mut sizes,
        )
    };
    let buf = Buffer::new(ctx, "accel struct", sizes.acceleration_structure_size, BufferUsage::Storage)?;
    let ci = vk::AccelerationStructureCreateInfoKHR::default()
        .buffer(buf.raw)
        .size(sizes.acceleration_structure_size)
        .ty(ty);
    let raw = unsafe { r.accel.create_acceleration_structure(&ci, None) }
        .map_err(vk_err("vkCreateAccelerationStructureKHR"))?;
    let scratch =
        Buffer::new(ctx, "accel scratch", sizes.build_scratch_size + r.scratch_align as u64, BufferUsage::Storage)?;
    let addr = scratch.device_address().next_multiple_of(r.scratch_align.max(1) as u64);
    info = info.dst_acceleration_structure(raw).scratch_data(vk::DeviceOrHostAddressKHR { device_address: addr });
    Ok((AccelStruct { raw, _buf: buf, bytes: sizes.acceleration_structure_size, dev: ctx.dev.clone() }, scratch, info))
}

impl RtScene {
    /// Builds BLAS + TLAS over `m` with the given preference.
    pub fn build(ctx: &Context, m: RtMesh, fast_trace: bool) -> Result<RtScene> {
        Ok(Self::build_with(ctx, m, fast_trace, false)?.0)
    }

    /// The bytes BLAS + TLAS take once compacted (`vkCmdCopyAccelerationStructureKHR` with
    /// COMPACT would give structures of this size): a separate build with ALLOW_COMPACTION, so
    /// that `build`'s timed one is the one a renderer that does not compact runs.
    pub fn compacted_bytes(ctx: &Context, m: RtMesh, fast_trace: bool) -> Result<u64> {
        let sizes = Self::build_with(ctx, m, fast_trace, true)?.1;
        Ok(sizes[0] + sizes[1])
    }

    fn build_with(ctx: &Context, m: RtMesh, fast_trace: bool, compacted: bool) -> Result<(RtScene, [u64; 2])> {
        let tri_count = m.tri_count;
        let r = rt(ctx)?;
        let mut flags = build_flags(fast_trace);
        if compacted {
            flags |= vk::BuildAccelerationStructureFlagsKHR::ALLOW_COMPACTION;
        }
        let query = match compacted {
            true => Some(QueryPool::new(
                ctx,
                vk::QueryType::ACCELERATION_STRUCTURE_COMPACTED_SIZE_KHR,
                2,
                "compacted acceleration-structure sizes",
            )?),
            false => None,
        };
        let geom = triangle_geometry(&m);
        let geoms = [geom];
        let (blas, blas_scratch, blas_info) =
            build_one(ctx, &geoms, vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL, flags, tri_count)?;
        let blas_addr = device_address(r, &blas);
        let identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]];
        let instances = upload_instances(ctx, &[instance_record(identity, 0, blas_addr)])?;
        let igs = [instance_geometry(&instances)];
        let (tlas, tlas_scratch, tlas_info) =
            build_one(ctx, &igs, vk::AccelerationStructureTypeKHR::TOP_LEVEL, flags, 1)?;
        let ts = Timestamps::new(ctx, 3)?;
        ctx.submit("driver BVH build", |cmd| {
            ts.reset(cmd);
            if let Some(q) = &query {
                q.reset(cmd);
            }
            ts.write(cmd, 0);
            let range = [vk::AccelerationStructureBuildRangeInfoKHR {
                primitive_count: tri_count,
                primitive_offset: 0,
                first_vertex: 0,
                transform_offset: 0,
            }];
            unsafe { r.accel.cmd_build_acceleration_structures(cmd.0, &[blas_info], &[&range[..]]) };
            accel_barrier(ctx, cmd, vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR);
            if let Some(q) = &query {
                write_compacted_size(r, cmd, q, &blas, 0);
            }
            ts.write(cmd, 1);
            let range = [vk::AccelerationStructureBuildRangeInfoKHR {
                primitive_count: 1,
                primitive_offset: 0,
                first_vertex: 0,
                transform_offset: 0,
            }];
            unsafe { r.accel.cmd_build_acceleration_structures(cmd.0, &[tlas_info], &[&range[..]]) };
            accel_barrier(ctx, cmd, vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR);
            ts.write(cmd, 2);
            if let Some(q) = &query {
                // (after the timestamp: the timed part is the same as `build`'s)
                accel_barrier(ctx, cmd, vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR);
                write_compacted_size(r, cmd, q, &tlas, 1);
            }
            Ok(())
        })?;
        let t = ts.read_ms(3)?;
        let sizes = match &query {
            Some(q) => {
                let v = q.read(2)?;
                [v[0], v[1]]
            }
            None => [0; 2],
        };
        let scratch_bytes = blas_scratch.size + tlas_scratch.size;
        drop((blas_scratch, tlas_scratch));
        Ok((RtScene { blas, tlas, _instances: instances, build_ms: t[2], scratch_bytes }, sizes))
    }
}

/// The driver's instance record: object-to-world rows, the instance's index as its custom index,
/// every mask bit (the kd-tree's rays carry them all), no facing culling (neither does ours).
fn instance_record(rows: [[f32; 4]; 3], index: u32, blas: vk::DeviceAddress) -> vk::AccelerationStructureInstanceKHR {
    let mut matrix = [0.0; 12];
    for (k, r) in rows.iter().flatten().enumerate() {
        matrix[k] = *r;
    }
    vk::AccelerationStructureInstanceKHR {
        transform: vk::TransformMatrixKHR { matrix },
        instance_custom_index_and_mask: vk::Packed24_8::new(index & 0xFF_FFFF, 0xff),
        instance_shader_binding_table_record_offset_and_flags: vk::Packed24_8::new(
            0,
            vk::GeometryInstanceFlagsKHR::TRIANGLE_FACING_CULL_DISABLE.as_raw() as u8,
        ),
        acceleration_structure_reference: vk::AccelerationStructureReferenceKHR { device_handle: blas },
    }
}

fn upload_instances(ctx: &Context, records: &[vk::AccelerationStructureInstanceKHR]) -> Result<Buffer> {
    // (a repr(C) struct of plain words: its bytes are what the driver reads)
    let bytes: &[u8] =
        unsafe { std::slice::from_raw_parts(records.as_ptr() as *const u8, std::mem::size_of_val(records)) };
    let buf = Buffer::new(ctx, "tlas instances", bytes.len().max(64) as u64, BufferUsage::Storage)?;
    ctx.upload(&buf, bytes)?;
    Ok(buf)
}

fn instance_geometry(instances: &Buffer) -> vk::AccelerationStructureGeometryKHR<'static> {
    vk::AccelerationStructureGeometryKHR::default().geometry_type(vk::GeometryTypeKHR::INSTANCES).geometry(
        vk::AccelerationStructureGeometryDataKHR {
            instances: vk::AccelerationStructureGeometryInstancesDataKHR::default()
                .array_of_pointers(false)
                .data(vk::DeviceOrHostAddressConstKHR { device_address: instances.device_address() }),
        },
    )
}

fn triangle_geometry(m: &RtMesh) -> vk::AccelerationStructureGeometryKHR<'static> {
    let tri = vk::AccelerationStructureGeometryTrianglesDataKHR::default()
        .vertex_format(vk::Format::R32G32B32_SFLOAT)
        .vertex_data(vk::DeviceOrHostAddressConstKHR { device_address: m.verts.device_address() })
        .vertex_stride(12)
        .max_vertex(m.vertex_count.saturating_sub(1))
        .index_type(vk::IndexType::UINT32)
        .index_data(vk::DeviceOrHostAddressConstKHR { device_address: m.indices.device_address() });
    vk::AccelerationStructureGeometryKHR::default()
        .geometry_type(vk::GeometryTypeKHR::TRIANGLES)
        .geometry(vk::AccelerationStructureGeometryDataKHR { triangles: tri })
        .flags(vk::GeometryFlagsKHR::OPAQUE)
}

fn build_flags(fast_trace: bool) -> vk::BuildAccelerationStructureFlagsKHR {
    if fast_trace {
        vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE
    } else {
        vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_BUILD
    }
}

fn device_address(r: &RtDevice, a: &AccelStruct) -> vk::DeviceAddress {
    unsafe {
        r.accel.get_acceleration_structure_device_address(
            &vk::AccelerationStructureDeviceAddressInfoKHR::default().acceleration_structure(a.raw),
        )
    }
}

/// A two-level scene in the driver's structures: a BLAS per mesh, built once, and a TLAS over the
/// instances, rebuilt from its instance buffer by `rebuild_top` as an engine does every frame.
pub struct RtInstances {
    /// One bottom-level structure per mesh.
    pub blas: Vec<AccelStruct>,
    /// The top-level structure over the instances: what a trace takes.
    pub tlas: AccelStruct,
    instances: Buffer,
    tlas_scratch: Buffer,
    scratch_align: u64,
    count: u32,
    flags: vk::BuildAccelerationStructureFlagsKHR,
    /// GPU ms of the bottom-level builds (every mesh, one submission).
    pub blas_ms: f64,
    /// Bytes of the bottom-level builds' scratch (freed after them) and the top level's (kept).
    pub scratch_bytes: u64,
}

impl RtInstances {
    /// Builds a BLAS over each of `meshes` and a TLAS over `instances` (object-to-world rows and
    /// the mesh each places); `fast_trace` picks PREFER_FAST_TRACE over PREFER_FAST_BUILD for both.
    pub fn build(
        ctx: &Context,
        meshes: &[RtMesh],
        instances: &[([[f32; 4]; 3], u32)],
        fast_trace: bool,
    ) -> Result<RtInstances> {
        let r = rt(ctx)?;
        let flags = build_flags(fast_trace);
        if let Some((i, (_, m))) = instances.iter().enumerate().find(|(_, (_, m))| *m as usize >= meshes.len()) {
            return Err(Error::Invalid(format!("instance {i} uses mesh {m} of {}", meshes.len())));
        }
        let geoms: Vec<[vk::AccelerationStructureGeometryKHR; 1]> =
            meshes.iter().map(|m| [triangle_geometry(m)]).collect();
        let mut blas = Vec::with_capacity(meshes.len());
        let mut scratch = Vec::with_capacity(meshes.len());
        let mut infos = Vec::with_capacity(meshes.len());
        for (g, m) in geoms.iter().zip(meshes) {
            let (a, s, info) = build_one(ctx, g, vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL, flags, m.tri_count)?;
            blas.push(a);
            scratch.push(s);
            infos.push(info);
        }
        let ranges: Vec<[vk::AccelerationStructureBuildRangeInfoKHR; 1]> = meshes
            .iter()
            .map(|m| {
                [vk::AccelerationStructureBuildRangeInfoKHR { primitive_count: m.tri_count, ..Default::default() }]
            })
            .collect();
        let range_refs: Vec<&[vk::AccelerationStructureBuildRangeInfoKHR]> = ranges.iter().map(|r| &r[..]).collect();
        let ts = Timestamps::new(ctx, 2)?;
        ctx.submit("driver BLAS builds", |cmd| {
            ts.reset(cmd);
            ts.write(cmd, 0);
            unsafe { r.accel.cmd_build_acceleration_structures(cmd.0, &infos, &range_refs) };
            accel_barrier(ctx, cmd, vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR);
            ts.write(cmd, 1);
            Ok(())
        })?;
        let t = ts.read_ms(2)?;
        let blas_scratch: u64 = scratch.iter().map(|s| s.size).sum();
        drop(scratch);
        let addrs: Vec<vk::DeviceAddress> = blas.iter().map(|a| device_address(r, a)).collect();
        let records: Vec<vk::AccelerationStructureInstanceKHR> = instances
            .iter()
            .enumerate()
            .map(|(i, (rows, m))| instance_record(*rows, i as u32, addrs[*m as usize]))
            .collect();
        let buf = upload_instances(ctx, &records)?;
        let igs = [instance_geometry(&buf)];
        let count = instances.len() as u32;
        let (tlas, tlas_scratch, _) = build_one(ctx, &igs, vk::AccelerationStructureTypeKHR::TOP_LEVEL, flags, count)?;
        let s = RtInstances {
            blas,
            tlas,
            instances: buf,
            scratch_bytes: blas_scratch + tlas_scratch.size,
            tlas_scratch,
            scratch_align: r.scratch_align.max(1) as u64,
            count,
            flags,
            blas_ms: t[1] - t[0],
        };
        s.rebuild_top(ctx)?;
        Ok(s)
    }

    /// Bytes of every BLAS and the TLAS.
    pub fn bytes(&self) -> u64 {
        self.blas.iter().map(|a| a.bytes).sum::<u64>() + self.tlas.bytes
    }

    /// Rebuilds the TLAS from its instance buffer (mode BUILD, the same flags: what an engine whose
    /// instances moved does each frame); returns its GPU ms.
    pub fn rebuild_top(&self, ctx: &Context) -> Result<f64> {
        let r = rt(ctx)?;
        let igs = [instance_geometry(&self.instances)];
        let addr = self.tlas_scratch.device_address().next_multiple_of(self.scratch_align);
        let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(vk::AccelerationStructureTypeKHR::TOP_LEVEL)
            .flags(self.flags)
            .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
            .geometries(&igs)
            .dst_acceleration_structure(self.tlas.raw)
            .scratch_data(vk::DeviceOrHostAddressKHR { device_address: addr });
        let range = [vk::AccelerationStructureBuildRangeInfoKHR { primitive_count: self.count, ..Default::default() }];
        let ts = Timestamps::new(ctx, 2)?;
        ctx.submit("driver TLAS build", |cmd| {
            ts.reset(cmd);
            ts.write(cmd, 0);
            unsafe { r.accel.cmd_build_acceleration_structures(cmd.0, &[info], &[&range[..]]) };
            accel_barrier(ctx, cmd, vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR);
            ts.write(cmd, 1);
            Ok(())
        })?;
        let t = ts.read_ms(2)?;
        Ok(t[1] - t[0])
    }
}

/// Ray-tracing pipeline casting the rays of a buffer, as trace.comp's ray-buffer mode does.
pub struct RtPipeline {
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    set_layout: vk::DescriptorSetLayout,
    pool: vk::DescriptorPool,
    sbt: Buffer,
    stride: u64,
    dev: Arc<Device>,
}

impl Drop for RtPipeline {
    fn drop(&mut self) {
        let (p, l, pool, s) = (self.pipeline, self.layout, self.pool, self.set_layout);
        self.dev.retire(Box::new(move |d| unsafe {
            d.raw.destroy_pipeline(p, None);
            d.raw.destroy_pipeline_layout(l, None);
            d.raw.destroy_descriptor_pool(pool, None);
            d.raw.destroy_descriptor_set_layout(s, None);
        }));
    }
}

fn module(ctx: &Context, spirv: &[u8]) -> Result<vk::ShaderModule> {
    let code =
        ash::util::read_spv(&mut std::io::Cursor::new(spirv)).map_err(|e| Error::Gpu(format!("bad SPIR-V: {e}")))?;
    unsafe { ctx.dev.raw.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None) }
        .map_err(vk_err("vkCreateShaderModule"))
}

impl RtPipeline {
    /// Creates the pipeline and its shader binding table.
    pub fn new(ctx: &Context, rgen: &[u8], rmiss: &[u8], rchit: &[u8]) -> Result<RtPipeline> {
        let r = rt(ctx)?;
        let d = &ctx.dev.raw;
        let st =
            vk::ShaderStageFlags::RAYGEN_KHR | vk::ShaderStageFlags::CLOSEST_HIT_KHR | vk::ShaderStageFlags::MISS_KHR;
        let b = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                .descriptor_count(1)
                .stage_flags(st),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(st),
            vk::DescriptorSetLayoutBinding::default()
                .binding(2)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(st),
        ];
        let set_layout =
            unsafe { d.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&b), None) }
                .map_err(vk_err("vkCreateDescriptorSetLayout"))?;
        let ranges =
            [vk::PushConstantRange { stage_flags: st, offset: 0, size: std::mem::size_of::<TracePush>() as u32 }];
        let sls = [set_layout];
        let layout = unsafe {
            d.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default().set_layouts(&sls).push_constant_ranges(&ranges),
                None,
            )
        }
        .map_err(vk_err("vkCreatePipelineLayout"))?;
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::ACCELERATION_STRUCTURE_KHR, descriptor_count: 8 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 16 },
        ];
        let pool = unsafe {
            d.create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(8)
                    .pool_sizes(&sizes)
                    .flags(vk::DescriptorPoolCreateFlags::FREE_DESCRIPTOR_SET),
                None,
            )
        }
        .map_err(vk_err("vkCreateDescriptorPool"))?;
        let mods = [module(ctx, rgen)?, module(ctx, rmiss)?, module(ctx, rchit)?];
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::RAYGEN_KHR)
                .module(mods[0])
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::MISS_KHR)
                .module(mods[1])
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::CLOSEST_HIT_KHR)
                .module(mods[2])
                .name(c"main"),
        ];
        let general = |i: u32| {
            vk::RayTracingShaderGroupCreateInfoKHR::default()
                .ty(vk::RayTracingShaderGroupTypeKHR::GENERAL)
                .general_shader(i)
                .closest_hit_shader(vk::SHADER_UNUSED_KHR)
                .any_hit_shader(vk::SHADER_UNUSED_KHR)
                .intersection_shader(vk::SHADER_UNUSED_KHR)
        };
        let groups = [
            general(0),
            general(1),
            vk::RayTracingShaderGroupCreateInfoKHR::default()
                .ty(vk::RayTracingShaderGroupTypeKHR::TRIANGLES_HIT_GROUP)
                .general_shader(vk::SHADER_UNUSED_KHR)
                .closest_hit_shader(2)
                .any_hit_shader(vk::SHADER_UNUSED_KHR)
                .intersection_shader(vk::SHADER_UNUSED_KHR),
        ];
        let ci = [vk::RayTracingPipelineCreateInfoKHR::default()
            .stages(&stages)
            .groups(&groups)
            .max_pipeline_ray_recursion_depth(1)
            .layout(layout)];
        let p = unsafe {
            r.pipe.create_ray_tracing_pipelines(vk::DeferredOperationKHR::null(), vk::PipelineCache::null(), &ci, None)
        };
        for m in mods {
            unsafe { d.destroy_shader_module(m, None) };
        }
        let pipeline = p.map_err(|(_, e)| vk_err("vkCreateRayTracingPipelinesKHR")(e))?[0];
        // shader binding table: one record per group, each region base-aligned
        let hs = r.handle_size as u64;
        let stride = hs.next_multiple_of(r.handle_align.max(1) as u64).next_multiple_of(r.base_align.max(1) as u64);
        let handles = unsafe { r.pipe.get_ray_tracing_shader_group_handles(pipeline, 0, 3, (3 * hs) as usize) }
            .map_err(vk_err("vkGetRayTracingShaderGroupHandlesKHR"))?;
        let mut table = vec![0u8; (3 * stride) as usize + r.base_align as usize];
        let sbt = Buffer::new(ctx, "shader binding table", table.len() as u64, BufferUsage::Storage)?;
        let pad = (sbt.device_address().next_multiple_of(r.base_align.max(1) as u64) - sbt.device_address()) as usize;
        for g in 0..3usize {
            table[pad + g * stride as usize..pad + g * stride as usize + hs as usize]
                .copy_from_slice(&handles[g * hs as usize..(g + 1) * hs as usize]);
        }
        ctx.upload(&sbt, &table)?;
        Ok(RtPipeline { pipeline, layout, set_layout, pool, sbt, stride, dev: ctx.dev.clone() })
    }

    /// Casts the first `push.ray_count` rays of `rays` (`TracePush::for_buffer`; launched as
    /// `buffer_launch` shapes it) through `tlas` (an `RtScene`'s or an `RtInstances`'), closest or
    /// any hit by `push.flags`, into `hits` (records of the pipeline's shaders); returns the GPU
    /// time in ms.
    pub fn trace(
        &self,
        ctx: &Context,
        tlas: &AccelStruct,
        push: &TracePush,
        rays: &Buffer,
        hits: &Buffer,
    ) -> Result<f64> {
        let push = &buffer_launch(push, launch_width());
        let r = rt(ctx)?;
        let d = &ctx.dev.raw;
        let sls = [self.set_layout];
        let set = unsafe {
            d.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.pool).set_layouts(&sls),
            )
        }
        .map_err(vk_err("vkAllocateDescriptorSets"))?[0];
        let accels = [tlas.raw];
        let mut aw = vk::WriteDescriptorSetAccelerationStructureKHR::default().acceleration_structures(&accels);
        let b1 = [vk::DescriptorBufferInfo { buffer: rays.raw, offset: 0, range: vk::WHOLE_SIZE }];
        let b2 = [vk::DescriptorBufferInfo { buffer: hits.raw, offset: 0, range: vk::WHOLE_SIZE }];
        let mut w0 = vk::WriteDescriptorSet::default()
            .dst_set(set)
            .dst_binding(0)
            .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
            .push_next(&mut aw);
        w0.descriptor_count = 1;
        let writes = [
            w0,
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&b1),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(2)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&b2),
        ];
        unsafe { d.update_descriptor_sets(&writes, &[]) };
        let base = self.sbt.device_address().next_multiple_of(r.base_align.max(1) as u64);
        let region = |i: u64| vk::StridedDeviceAddressRegionKHR {
            device_address: base + i * self.stride,
            stride: self.stride,
            size: self.stride,
        };
        let empty = vk::StridedDeviceAddressRegionKHR::default();
        let ts = Timestamps::new(ctx, 2)?;
        let res = ctx.submit("driver ray trace", |cmd| {
            ts.reset(cmd);
            unsafe {
                d.cmd_bind_pipeline(cmd.0, vk::PipelineBindPoint::RAY_TRACING_KHR, self.pipeline);
                d.cmd_bind_descriptor_sets(cmd.0, vk::PipelineBindPoint::RAY_TRACING_KHR, self.layout, 0, &[set], &[]);
                d.cmd_push_constants(
                    cmd.0,
                    self.layout,
                    vk::ShaderStageFlags::RAYGEN_KHR
                        | vk::ShaderStageFlags::CLOSEST_HIT_KHR
                        | vk::ShaderStageFlags::MISS_KHR,
                    0,
                    bytemuck::bytes_of(push),
                );
            }
            ts.write(cmd, 0);
            unsafe {
                r.pipe.cmd_trace_rays(cmd.0, &region(0), &region(1), &region(2), &empty, push.width, push.height, 1)
            };
            ts.write(cmd, 1);
            Ok(())
        });
        unsafe { d.free_descriptor_sets(self.pool, &[set]) }.map_err(vk_err("vkFreeDescriptorSets"))?;
        res?;
        let t = ts.read_ms(2)?;
        Ok(t[1] - t[0])
    }
}

/// Launch width of the driver's ray-buffer trace: one row for every buffer of up to 2^22 rays, so
/// the driver's warps take consecutive rays of the buffer as trace.comp's do (the buffers are in
/// 8x8-tile order: 32 consecutive rays are an 8x4 block of pixels). In rows of 4096, a driver that
/// packs a 2D launch's warps from several rows (as NVIDIA's is thought to: not yet measured, see
/// BENCHMARKS.md) gives each warp rays a whole row apart: strips of different tiles. 2^22 is
/// within every device's minimum launch width
/// (`maxComputeWorkGroupCount[0] x maxComputeWorkGroupSize[0]` >= 65535 x 128).
pub const BUFFER_LAUNCH_WIDTH: u32 = 1 << 22;

/// `BUFFER_LAUNCH_WIDTH`, or the bench ablation `KDTREE_RT_LAUNCH_WIDTH` (rows of that many rays,
/// 1 to 2^22: 4096 was the launch before the fifteenth session).
fn launch_width() -> u32 {
    static W: std::sync::OnceLock<u32> = std::sync::OnceLock::new();
    *W.get_or_init(|| {
        std::env::var("KDTREE_RT_LAUNCH_WIDTH")
            .ok()
            .and_then(|v| v.parse().ok())
            .filter(|w| (1..=BUFFER_LAUNCH_WIDTH).contains(w))
            .unwrap_or(BUFFER_LAUNCH_WIDTH)
    })
}

/// `push` with the driver's launch of a ray-buffer trace: `width` x `height` invocations in rows
/// of `w` rays (rt_trace_body.glsl takes ray i = y * width + x); other modes as they are.
fn buffer_launch(push: &TracePush, w: u32) -> TracePush {
    if push.mode != TRACE_MODE_BUFFER {
        return *push;
    }
    let n = push.ray_count;
    TracePush { width: w.min(n.max(1)), height: n.div_ceil(w).max(1), ..*push }
}

/// Bytes of a hit buffer for `n` rays.
pub fn hit_bytes(n: u64) -> u64 {
    n * std::mem::size_of::<GpuHit>() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_drivers_buffer_launch_covers_every_ray_in_rows_of_the_launch_width() {
        // rt_trace.rgen takes ray i = y * width + x: every ray below n needs an invocation, and a
        // buffer of at most the launch width is one row (warps of consecutive rays)
        for w in [4096, BUFFER_LAUNCH_WIDTH] {
            for n in [0u32, 1, 63, 64, 4097, 2_073_600, w - 1, w, w + 1, 3 * w + 5, 10_000_000] {
                let p = buffer_launch(&TracePush::for_buffer(n, n % 2 == 1), w);
                assert!(p.width >= 1 && p.width <= w, "n {n}: width {}", p.width);
                assert!(p.width as u64 * p.height as u64 >= n as u64, "n {n}: {} x {}", p.width, p.height);
                assert!((p.width as u64) * (p.height as u64 - 1) < n.max(1) as u64, "n {n}: a row too many");
                assert_eq!(p.height == 1, n <= w, "n {n}: {} rows", p.height);
                assert_eq!((p.ray_count, p.flags == crate::gpu_types::TRACE_FLAG_ANY_HIT), (n, n % 2 == 1));
            }
        }
        // the camera modes keep their own launch
        let cam =
            TracePush { mode: crate::gpu_types::TRACE_MODE_CAMERA, width: 640, height: 480, ..Default::default() };
        assert_eq!(bytemuck::bytes_of(&buffer_launch(&cam, 4096)), bytemuck::bytes_of(&cam));
    }
}
