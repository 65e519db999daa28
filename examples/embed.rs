//! An engine embedding kdtree-vk: it sets up Vulkan itself (instance, device, queue, allocator, its
//! own vertex and index buffers), records the kd-tree build into its own command buffer with
//! `KdBuilder::record_build`, traverses the tree from its own compute shader (examples/embed_trace.comp,
//! which includes the crate's glsl/kdtree_trace.glsl) in the same command buffer, and writes a PNG.
//!
//!   cargo run --release --example embed -- [SCENE.obj[.gz]|default] [OUT.png] [WIDTH HEIGHT] [HITS.bin]
//!   cargo run --release --example embed -- --instances N [OUT.png] [WIDTH HEIGHT] [HITS.bin]
//!
//! HITS.bin (optional) receives the primary hits (t: f32, prim: u32, per pixel, row-major), which the
//! tests compare with `kdtree-vk render --hits-out` of the same scene and camera. With `--instances N`
//! the engine draws a two-level scene instead (`scene::instanced::scatter(N, 6)`): a tree per mesh
//! built once into a `MeshSet`, the instances written by the engine into the top level's instance
//! buffer, `TopLevel::record_build` and the engine's own traversal (examples/embed_trace_instances.comp,
//! through the shipped kdtree_instances.glsl) in one command buffer; HITS.bin then holds (t: f32,
//! prim: u32, instance: u32) per pixel.
use anyhow::{anyhow, Context as _, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc};
use gpu_allocator::MemoryLocation;
use kdtree_vk::embed::{BuildInputs, IndexInput, KdBuilder, VertexInput};
use kdtree_vk::gpu_types::{GpuHit, TracePush};
use kdtree_vk::scene::{self, Camera};
use std::sync::{Arc, Mutex};

struct EngineBuffer {
    raw: vk::Buffer,
    alloc: Option<Allocation>,
}

fn engine_buffer(
    device: &ash::Device,
    alloc: &Arc<Mutex<Allocator>>,
    size: u64,
    location: MemoryLocation,
    name: &str,
) -> Result<EngineBuffer> {
    let ci = vk::BufferCreateInfo::default().size(size.max(16)).usage(
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC,
    );
    let raw = unsafe { device.create_buffer(&ci, None)? };
    let req = unsafe { device.get_buffer_memory_requirements(raw) };
    let a = alloc.lock().unwrap().allocate(&AllocationCreateDesc {
        name,
        requirements: req,
        location,
        linear: true,
        allocation_scheme: AllocationScheme::GpuAllocatorManaged,
    })?;
    unsafe { device.bind_buffer_memory(raw, a.memory(), a.offset())? };
    Ok(EngineBuffer { raw, alloc: Some(a) })
}

/// A scene file, where the crate has its `obj` feature (the engine's own loader otherwise).
#[cfg(feature = "obj")]
fn load(path: &str) -> Result<scene::Mesh> {
    Ok(scene::load(std::path::Path::new(path))?)
}
#[cfg(not(feature = "obj"))]
fn load(path: &str) -> Result<scene::Mesh> {
    Err(anyhow!("{path}: this build has no OBJ loader (the crate's `obj` feature); give `default`"))
}

/// The engine's compute pipeline over `bindings` storage buffers (set 0) and a `TracePush`, with one
/// descriptor set to write.
struct EnginePipeline {
    module: vk::ShaderModule,
    dsl: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    dpool: vk::DescriptorPool,
    set: vk::DescriptorSet,
}

fn engine_pipeline(device: &ash::Device, spv: &[u8], bindings: u32) -> Result<EnginePipeline> {
    let code = ash::util::read_spv(&mut std::io::Cursor::new(spv))?;
    let module = unsafe { device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None)? };
    let b: Vec<_> = (0..bindings)
        .map(|i| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        })
        .collect();
    let dsl = unsafe {
        device.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&b), None)?
    };
    let range = [vk::PushConstantRange {
        stage_flags: vk::ShaderStageFlags::COMPUTE,
        offset: 0,
        size: std::mem::size_of::<TracePush>() as u32,
    }];
    let dsls = [dsl];
    let layout = unsafe {
        device.create_pipeline_layout(
            &vk::PipelineLayoutCreateInfo::default().set_layouts(&dsls).push_constant_ranges(&range),
            None,
        )?
    };
    let stage =
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::COMPUTE).module(module).name(c"main");
    let pipeline = unsafe {
        device.create_compute_pipelines(
            vk::PipelineCache::null(),
            &[vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout)],
            None,
        )
    }
    .map_err(|(_, e)| anyhow!("pipeline: {e}"))?[0];
    let sizes = [vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: bindings }];
    let dpool = unsafe {
        device.create_descriptor_pool(&vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes), None)?
    };
    let set = unsafe {
        device.allocate_descriptor_sets(
            &vk::DescriptorSetAllocateInfo::default().descriptor_pool(dpool).set_layouts(&dsls),
        )?
    }[0];
    Ok(EnginePipeline { module, dsl, layout, pipeline, dpool, set })
}

impl EnginePipeline {
    /// Writes `bufs` (whole) at bindings 0.. of the set.
    fn write(&self, device: &ash::Device, bufs: &[vk::Buffer]) {
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> =
            bufs.iter().map(|&b| [vk::DescriptorBufferInfo { buffer: b, offset: 0, range: vk::WHOLE_SIZE }]).collect();
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(i, inf)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(self.set)
                    .dst_binding(i as u32)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(inf)
            })
            .collect();
        unsafe { device.update_descriptor_sets(&writes, &[]) };
    }

    /// Records the pipeline over `n` rays.
    fn record(&self, device: &ash::Device, cb: vk::CommandBuffer, push: &TracePush, n: u32) {
        unsafe {
            device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            device.cmd_bind_descriptor_sets(cb, vk::PipelineBindPoint::COMPUTE, self.layout, 0, &[self.set], &[]);
            device.cmd_push_constants(cb, self.layout, vk::ShaderStageFlags::COMPUTE, 0, bytemuck::bytes_of(push));
            device.cmd_dispatch(cb, n.div_ceil(64).min(65535), n.div_ceil(64).div_ceil(65535), 1);
        }
    }

    fn destroy(self, device: &ash::Device) {
        unsafe {
            device.destroy_descriptor_pool(self.dpool, None);
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.layout, None);
            device.destroy_descriptor_set_layout(self.dsl, None);
            device.destroy_shader_module(self.module, None);
        }
    }
}

/// A barrier between two stages (`src` access by `src_stage`, then `dst` by `dst_stage`).
fn barrier(
    device: &ash::Device,
    cb: vk::CommandBuffer,
    (src_stage, src): (vk::PipelineStageFlags, vk::AccessFlags),
    (dst_stage, dst): (vk::PipelineStageFlags, vk::AccessFlags),
) {
    let mb = [vk::MemoryBarrier::default().src_access_mask(src).dst_access_mask(dst)];
    unsafe { device.cmd_pipeline_barrier(cb, src_stage, dst_stage, vk::DependencyFlags::empty(), &mb, &[], &[]) };
}

fn main() -> Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let instances: Option<usize> = if args.first().map(String::as_str) == Some("--instances") {
        let n = args.get(1).ok_or_else(|| anyhow!("--instances needs a count"))?.parse()?;
        args.drain(..2);
        args.insert(0, "default".into());
        Some(n)
    } else {
        None
    };
    let scene_arg = args.first().cloned().unwrap_or_else(|| "default".into());
    let out_png = args.get(1).cloned().unwrap_or_else(|| "embed.png".into());
    let width: u32 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(640);
    let height: u32 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(480);
    let hits_out = args.get(4).cloned();
    let (mesh, cam) = if scene_arg == "default" {
        (scene::default_scene::mesh(), scene::default_scene::camera())
    } else {
        let m = load(&scene_arg)?;
        let c = Camera::frame(&m.bounds(), 45.0, width as f32 / height as f32);
        (m, c)
    };

    // --- the engine's own Vulkan setup -----------------------------------------------------------
    let entry = unsafe { ash::Entry::load()? };
    // what kdtree-vk needs, merged into the engine's own device creation
    let req = kdtree_vk::vk::requirements();
    let app = vk::ApplicationInfo::default().api_version(req.api_version);
    let instance = unsafe { entry.create_instance(&vk::InstanceCreateInfo::default().application_info(&app), None)? };
    let pds = unsafe { instance.enumerate_physical_devices()? };
    let physical = *pds
        .iter()
        .max_by_key(|&&pd| {
            unsafe { instance.get_physical_device_properties(pd) }.device_type == vk::PhysicalDeviceType::DISCRETE_GPU
        })
        .ok_or_else(|| anyhow!("no Vulkan device"))?;
    let unmet = unsafe { kdtree_vk::vk::unmet_requirements(&instance, physical) };
    if !unmet.is_empty() {
        return Err(anyhow!("the device cannot run kdtree-vk: {}", unmet.join("; ")));
    }
    let qf = unsafe { instance.get_physical_device_queue_family_properties(physical) }
        .iter()
        .position(|q| q.queue_flags.contains(req.queue_flags))
        .ok_or_else(|| anyhow!("no compute queue"))? as u32;
    let prio = [1.0f32];
    let qci = [vk::DeviceQueueCreateInfo::default().queue_family_index(qf).queue_priorities(&prio)];
    let wanted = unsafe { req.extensions_for(&instance, physical) };
    let exts: Vec<_> = wanted.iter().map(|e| e.as_ptr()).collect();
    let features = req.features;
    let device = unsafe {
        instance.create_device(
            physical,
            &vk::DeviceCreateInfo::default()
                .queue_create_infos(&qci)
                .enabled_extension_names(&exts)
                .enabled_features(&features),
            None,
        )?
    };
    let queue = unsafe { device.get_device_queue(qf, 0) };
    let allocator = Arc::new(Mutex::new(Allocator::new(&AllocatorCreateDesc {
        instance: instance.clone(),
        device: device.clone(),
        physical_device: physical,
        debug_settings: Default::default(),
        buffer_device_address: false,
        allocation_sizes: Default::default(),
    })?));
    let pool =
        unsafe { device.create_command_pool(&vk::CommandPoolCreateInfo::default().queue_family_index(qf), None)? };
    let cb = unsafe {
        device.allocate_command_buffers(
            &vk::CommandBufferAllocateInfo::default().command_pool(pool).command_buffer_count(1),
        )?
    }[0];
    let fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None)? };

    // the engine's geometry, uploaded through host-visible memory
    let vbytes: &[u8] = bytemuck::cast_slice(mesh.flat_positions());
    let ibytes: &[u8] = bytemuck::cast_slice(mesh.flat_indices());
    let mut vb = engine_buffer(&device, &allocator, vbytes.len() as u64, MemoryLocation::CpuToGpu, "engine vertices")?;
    let mut ib = engine_buffer(&device, &allocator, ibytes.len() as u64, MemoryLocation::CpuToGpu, "engine indices")?;
    vb.alloc.as_mut().unwrap().mapped_slice_mut().unwrap()[..vbytes.len()].copy_from_slice(vbytes);
    ib.alloc.as_mut().unwrap().mapped_slice_mut().unwrap()[..ibytes.len()].copy_from_slice(ibytes);
    let n = (width * height) as u64;
    let hits = engine_buffer(&device, &allocator, n * 16, MemoryLocation::GpuToCpu, "engine hits")?;
    let pixels = engine_buffer(&device, &allocator, n * 4, MemoryLocation::GpuToCpu, "engine pixels")?;

    // --- kdtree-vk over the engine's handles: creates only its pipelines and buffers ----------------
    // SAFETY: the handles are this program's, valid until the end of main (dropped after `ctx`);
    // the device has what `requirements()` names; the queue (two-level mode only) is submitted to
    // under the context's lock.
    let ctx = unsafe {
        kdtree_vk::vk::Context::from_raw(kdtree_vk::vk::RawDevice {
            entry: entry.clone(),
            instance: instance.clone(),
            device: device.clone(),
            physical,
            queue_family: qf,
            // the two-level mode uploads its mesh set through the crate, on the engine's queue under
            // the context's lock (the engine's own submissions below take the same lock)
            queue: instances.map(|_| queue),
            queue_lock: None,
            allocator: Some(allocator.clone()),
            enabled_extensions: &wanted,
            enabled_features: req.features,
        })?
    };
    let builder = KdBuilder::new(&ctx)?;
    let params = Default::default();
    let mut out = builder.create_outputs(mesh.triangle_count() as u32, mesh.positions.len() as u32, &params)?;
    let req = builder.memory_requirements(mesh.triangle_count() as u32, mesh.positions.len() as u32, &params);

    if let Some(count) = instances {
        let r =
            run_instances(&device, &ctx, (queue, cb, fence), &allocator, count, &out_png, (width, height), hits_out);
        drop(out);
        drop(builder);
        drop(ctx);
        teardown(&device, &allocator, [vb, ib, hits, pixels], fence, pool)?;
        drop(allocator);
        unsafe {
            device.destroy_device(None);
            instance.destroy_instance(None);
        }
        return r;
    }

    // --- the engine's own traversal pipeline (set 0: tree, refs, verts, indices, hits, pixels) -----
    let pipe = engine_pipeline(&device, include_bytes!(concat!(env!("OUT_DIR"), "/embed_trace.spv")), 6)?;
    let inputs = BuildInputs {
        vertices: VertexInput { buffer: vb.raw, offset: 0, stride: 12, count: mesh.positions.len() as u32 },
        indices: Some(IndexInput { buffer: ib.raw, offset: 0 }),
        triangles: mesh.triangle_count() as u32,
    };
    let push = cam.trace_push(width, height);

    // --- one frame: build + traverse in the engine's command buffer; on overflow grow and redo ----
    let st = loop {
        let bufs =
            [out.tree().raw(), out.leaf_refs().raw(), out.vertices().raw(), out.indices().raw(), hits.raw, pixels.raw];
        pipe.write(&device, &bufs);
        unsafe {
            device.begin_command_buffer(cb, &vk::CommandBufferBeginInfo::default())?;
            // host writes of the geometry -> compute reads (the entry contract)
            let mb = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::HOST_WRITE)
                .dst_access_mask(vk::AccessFlags::SHADER_READ)];
            device.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::HOST,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::DependencyFlags::empty(),
                &mb,
                &[],
                &[],
            );
            // SAFETY: `cb` is recording on `ctx`'s device; the input buffers hold the geometry
            // described by `inputs`; `out` is used by no other submission (we wait below).
            builder.record_build(cb, &inputs, &mut out)?;
            pipe.record(&device, cb, &push, n as u32);
            let mb = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)];
            device.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &mb,
                &[],
                &[],
            );
            device.end_command_buffer(cb)?;
            device.queue_submit(queue, &[vk::SubmitInfo::default().command_buffers(&[cb])], fence)?;
            device.wait_for_fences(&[fence], true, u64::MAX)?;
            device.reset_fences(&[fence])?;
        }
        let st = out.status(&ctx)?;
        if st.bad_input {
            return Err(anyhow!("the build rejected the geometry: {st:?}"));
        }
        if !st.overflow {
            break st;
        }
        eprintln!("embed: the tree outgrew its buffers ({} nodes); growing them", st.nodes);
        out = builder.grown(&out)?;
    };
    let px = pixels.alloc.as_ref().unwrap().mapped_slice().unwrap()[..(n * 4) as usize].to_vec();
    image::save_buffer_with_format(&out_png, &px, width, height, image::ColorType::Rgba8, image::ImageFormat::Png)
        .with_context(|| format!("writing {out_png}"))?;
    if let Some(h) = hits_out {
        let hv: &[GpuHit] =
            bytemuck::cast_slice(&hits.alloc.as_ref().unwrap().mapped_slice().unwrap()[..(n * 16) as usize]);
        let raw: Vec<u8> = hv.iter().flat_map(|h| h.t.to_le_bytes().into_iter().chain(h.prim.to_le_bytes())).collect();
        std::fs::write(&h, raw)?;
    }
    println!(
        "embed: {} triangles, tree of {} nodes (depth {}), {} MiB of builder memory ({} MiB predicted), \
         wrote {out_png}",
        mesh.triangle_count(),
        st.nodes,
        st.depth,
        out.bytes() >> 20,
        req.total_bytes >> 20
    );

    // --- teardown: the crate's objects first, then the engine's -----------------------------------
    drop(out);
    drop(builder);
    drop(ctx);
    pipe.destroy(&device);
    teardown(&device, &allocator, [vb, ib, hits, pixels], fence, pool)?;
    drop(allocator);
    unsafe {
        device.destroy_device(None);
        instance.destroy_instance(None);
    }
    Ok(())
}

/// The engine's buffers, fence and pool, after the crate's objects are gone.
fn teardown(
    device: &ash::Device,
    allocator: &Arc<Mutex<Allocator>>,
    bufs: [EngineBuffer; 4],
    fence: vk::Fence,
    pool: vk::CommandPool,
) -> Result<()> {
    unsafe {
        for mut b in bufs {
            allocator.lock().unwrap().free(b.alloc.take().unwrap())?;
            device.destroy_buffer(b.raw, None);
        }
        device.destroy_fence(fence, None);
        device.destroy_command_pool(pool, None);
    }
    Ok(())
}

/// The two-level mode: a tree per mesh once, then one frame of instances written by the engine,
/// the top level built and the engine's traversal, in the engine's command buffer.
#[allow(clippy::too_many_arguments)]
fn run_instances(
    device: &ash::Device,
    ctx: &kdtree_vk::vk::Context,
    (queue, cb, fence): (vk::Queue, vk::CommandBuffer, vk::Fence),
    allocator: &Arc<Mutex<Allocator>>,
    count: usize,
    out_png: &str,
    (width, height): (u32, u32),
    hits_out: Option<String>,
) -> Result<()> {
    use kdtree_vk::kernels::tlas::{MeshSet, TopLevel};
    let sc = scene::instanced::scatter(count, 6);
    sc.validate()?;
    // a tree per mesh, once (the CPU reference builder here; an engine may load them from disk)
    let trees: Vec<kdtree_vk::kdtree::KdTree> =
        sc.meshes.iter().map(|m| kdtree_vk::kdtree::cpu::build(m, &Default::default())).collect();
    let refs: Vec<&kdtree_vk::kdtree::KdTree> = trees.iter().collect();
    let kernels = kdtree_vk::kernels::Kernels::new(ctx)?;
    let set = MeshSet::upload(ctx, &sc.meshes, &refs)?;
    let top = TopLevel::new(ctx, count as u32)?;
    // the engine's instances, written through host-visible memory and copied into the top level's
    // instance buffer inside its command buffer
    let inst: Vec<kdtree_vk::gpu_types::KdInstance> =
        sc.instances.iter().enumerate().map(|(i, x)| x.gpu(i as u32)).collect();
    let ibytes: &[u8] = bytemuck::cast_slice(&inst);
    let mut staging =
        engine_buffer(device, allocator, ibytes.len() as u64, MemoryLocation::CpuToGpu, "engine instances")?;
    staging.alloc.as_mut().unwrap().mapped_slice_mut().unwrap()[..ibytes.len()].copy_from_slice(ibytes);
    let n = (width * height) as u64;
    let hits = engine_buffer(device, allocator, n * 32, MemoryLocation::GpuToCpu, "engine instance hits")?;
    let pixels = engine_buffer(device, allocator, n * 4, MemoryLocation::GpuToCpu, "engine pixels")?;
    let pipe = engine_pipeline(device, include_bytes!(concat!(env!("OUT_DIR"), "/embed_trace_instances.spv")), 10)?;
    pipe.write(
        device,
        &[
            set.tree.raw(),
            set.refs.raw(),
            set.verts.raw(),
            set.indices.raw(),
            set.leaf_tris.raw(),
            set.meshes.raw(),
            top.tree().raw(),
            top.prepared().raw(),
            hits.raw,
            pixels.raw,
        ],
    );
    let b = sc.bounds();
    let cam = Camera::frame(&b, 45.0, width as f32 / height as f32);
    let push = cam.trace_push(width, height);
    let compute = vk::PipelineStageFlags::COMPUTE_SHADER;
    unsafe {
        device.begin_command_buffer(cb, &vk::CommandBufferBeginInfo::default())?;
        let r = [vk::BufferCopy { src_offset: 0, dst_offset: 0, size: ibytes.len() as u64 }];
        device.cmd_copy_buffer(cb, staging.raw, top.instance_buffer().raw(), &r);
        // the instance buffer's writes -> compute reads (record_build's entry contract)
        barrier(
            device,
            cb,
            (vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::TRANSFER_WRITE),
            (compute, vk::AccessFlags::SHADER_READ),
        );
        // SAFETY: `cb` is recording on `ctx`'s device
        top.record_build(ctx, &kernels, kdtree_vk::vk::Cmd::from_raw(cb), &set, count as u32)?;
        pipe.record(device, cb, &push, n as u32);
        barrier(
            device,
            cb,
            (compute, vk::AccessFlags::SHADER_WRITE),
            (vk::PipelineStageFlags::HOST, vk::AccessFlags::HOST_READ),
        );
        device.end_command_buffer(cb)?;
        let lock = ctx.queue_lock().ok_or_else(|| anyhow!("the context has no queue lock"))?;
        let guard = lock.lock().unwrap_or_else(|p| p.into_inner());
        device.queue_submit(queue, &[vk::SubmitInfo::default().command_buffers(&[cb])], fence)?;
        drop(guard);
        device.wait_for_fences(&[fence], true, u64::MAX)?;
        device.reset_fences(&[fence])?;
    }
    let st = top.status(ctx)?;
    let px = pixels.alloc.as_ref().unwrap().mapped_slice().unwrap()[..(n * 4) as usize].to_vec();
    image::save_buffer_with_format(out_png, &px, width, height, image::ColorType::Rgba8, image::ImageFormat::Png)
        .with_context(|| format!("writing {out_png}"))?;
    if let Some(h) = hits_out {
        let hv: &[kdtree_vk::gpu_types::InstanceHit] =
            bytemuck::cast_slice(&hits.alloc.as_ref().unwrap().mapped_slice().unwrap()[..(n * 32) as usize]);
        let raw: Vec<u8> = hv
            .iter()
            .flat_map(|h| h.t.to_le_bytes().into_iter().chain(h.prim.to_le_bytes()).chain(h.instance.to_le_bytes()))
            .collect();
        std::fs::write(&h, raw)?;
    }
    println!(
        "embed: {} instances of {} meshes ({} bad), top level built in the engine's command buffer, wrote {out_png}",
        st.instances,
        sc.meshes.len(),
        st.bad_instances
    );
    drop((set, top, kernels));
    pipe.destroy(device);
    unsafe {
        for mut b in [staging, hits, pixels] {
            allocator.lock().unwrap().free(b.alloc.take().unwrap())?;
            device.destroy_buffer(b.raw, None);
        }
    }
    Ok(())
}
