//! An engine embedding kdtree-vk: it sets up Vulkan itself (instance, device, queue, allocator, its
//! own vertex and index buffers), records the kd-tree build into its own command buffer with
//! `KdBuilder::record_build`, traverses the tree from its own compute shader (examples/embed_trace.comp,
//! which includes the crate's glsl/kdtree_trace.glsl) in the same command buffer, and writes a PNG.
//!
//!   cargo run --release --example embed -- [SCENE.obj[.gz]|default] [OUT.png] [WIDTH HEIGHT] [HITS.bin]
//!
//! HITS.bin (optional) receives the primary hits (t: f32, prim: u32, per pixel, row-major), which the
//! tests compare with `kdtree-vk render --hits-out` of the same scene and camera.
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

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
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
    // the device has what `requirements()` names; no queue is handed over.
    let ctx = unsafe {
        kdtree_vk::vk::Context::from_raw(kdtree_vk::vk::RawDevice {
            entry: entry.clone(),
            instance: instance.clone(),
            device: device.clone(),
            physical,
            queue_family: qf,
            queue: None,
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

    // --- the engine's own traversal pipeline (set 0: tree, refs, verts, indices, hits, pixels) -----
    let spv = include_bytes!(concat!(env!("OUT_DIR"), "/embed_trace.spv"));
    let code = ash::util::read_spv(&mut std::io::Cursor::new(&spv[..]))?;
    let module = unsafe { device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None)? };
    let bindings: Vec<_> = (0..6)
        .map(|i| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        })
        .collect();
    let dsl = unsafe {
        device.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings), None)?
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
    let sizes = [vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 6 }];
    let dpool = unsafe {
        device.create_descriptor_pool(&vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes), None)?
    };
    let set = unsafe {
        device.allocate_descriptor_sets(
            &vk::DescriptorSetAllocateInfo::default().descriptor_pool(dpool).set_layouts(&dsls),
        )?
    }[0];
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
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> =
            bufs.iter().map(|&b| [vk::DescriptorBufferInfo { buffer: b, offset: 0, range: vk::WHOLE_SIZE }]).collect();
        let writes: Vec<_> = infos
            .iter()
            .enumerate()
            .map(|(i, inf)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(i as u32)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(inf)
            })
            .collect();
        unsafe {
            device.update_descriptor_sets(&writes, &[]);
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
            device.cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, pipeline);
            device.cmd_bind_descriptor_sets(cb, vk::PipelineBindPoint::COMPUTE, layout, 0, &[set], &[]);
            device.cmd_push_constants(cb, layout, vk::ShaderStageFlags::COMPUTE, 0, bytemuck::bytes_of(&push));
            device.cmd_dispatch(cb, (n as u32).div_ceil(64).min(65535), (n as u32).div_ceil(64).div_ceil(65535), 1);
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
    unsafe {
        device.destroy_descriptor_pool(dpool, None);
        device.destroy_pipeline(pipeline, None);
        device.destroy_pipeline_layout(layout, None);
        device.destroy_descriptor_set_layout(dsl, None);
        device.destroy_shader_module(module, None);
        for mut b in [vb, ib, hits, pixels] {
            allocator.lock().unwrap().free(b.alloc.take().unwrap())?;
            device.destroy_buffer(b.raw, None);
        }
        device.destroy_fence(fence, None);
        device.destroy_command_pool(pool, None);
    }
    drop(allocator);
    unsafe {
        device.destroy_device(None);
        instance.destroy_instance(None);
    }
    Ok(())
}
