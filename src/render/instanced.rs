//! Two-level scenes end to end: build every mesh's tree once, upload the set and the instances,
//! build the top level on the GPU, trace rays (closest or any hit, back-face culling, an instance
//! mask), and verify against the f64 brute force over every instance (`reference_instanced`).
use crate::gpu_types::*;
use crate::kernels::tlas::{record_composite, record_shade, record_trace, MeshSet, TlasStatus, TopLevel};
use crate::scene::InstancedScene;
use crate::vk::{Buffer, BufferUsage, Timestamps};
use crate::{BuilderKind, Error, Gpu, Result};

/// A two-level scene on the GPU: the mesh set and a built top level.
pub struct GpuInstancedScene {
    /// Every mesh's tree and geometry.
    pub set: MeshSet,
    /// The top level over the instances.
    pub top: TopLevel,
    /// Instances in the top level.
    pub instances: u32,
    /// GPU ms of the last top-level build.
    pub top_build_ms: f64,
    /// ms to build every mesh's tree (wall time for the CPU builder, GPU time for the GPU's).
    pub mesh_build_ms: f64,
    /// Per triangle of the set: its base colour, packed linear RGBA8 (one word when none).
    pub colors: Buffer,
    /// Whether the scene has colours.
    pub has_colors: bool,
    /// The render's buffers, kept between frames of one size.
    targets: Option<Targets>,
    /// Host-visible copy of the instances `frame` writes (grown as needed).
    staging: Option<Buffer>,
}

/// A frame's buffers and timestamps (`GpuInstancedScene::render` and `frame`), made once per size.
struct Targets {
    f: super::FrameBuffers,
    /// the top level's build (frame)
    build_ts: Timestamps,
}

impl GpuInstancedScene {
    /// Builds every mesh's tree with `builder`, uploads the set and the instances and builds the top
    /// level. An error names a bad mesh or instance (`InstancedScene::validate`).
    pub fn new(gpu: &Gpu, scene: &InstancedScene, builder: BuilderKind) -> Result<GpuInstancedScene> {
        scene.validate()?;
        let mut ms = 0.0;
        let mut trees = Vec::with_capacity(scene.meshes.len());
        for m in &scene.meshes {
            let b = gpu.build(m, builder)?;
            ms += b.build_ms;
            trees.push(b.into_tree()?);
        }
        let refs: Vec<&crate::kdtree::KdTree> = trees.iter().collect();
        let set = MeshSet::upload(&gpu.ctx, &scene.meshes, &refs)?;
        let top = TopLevel::new(&gpu.ctx, scene.instances.len() as u32)?;
        let has_colors = scene.colors.iter().any(|c| !c.is_empty());
        let packed: Vec<u32> = if has_colors {
            scene
                .meshes
                .iter()
                .enumerate()
                .flat_map(|(k, m)| {
                    let c = scene.colors.get(k).filter(|c| !c.is_empty());
                    (0..m.triangle_count()).map(move |t| pack_color(c.map_or(DEFAULT_ALBEDO, |c| c[t])))
                })
                .collect()
        } else {
            vec![0]
        };
        let colors = Buffer::from_slice(&gpu.ctx, "triangle colours", &packed)?;
        let mut s = GpuInstancedScene {
            set,
            top,
            instances: 0,
            top_build_ms: 0.0,
            mesh_build_ms: ms,
            colors,
            has_colors,
            targets: None,
            staging: None,
        };
        s.set_instances(gpu, scene)?;
        Ok(s)
    }

    /// Uploads the scene's instances (same meshes, moved or changed) and rebuilds the top level.
    pub fn set_instances(&mut self, gpu: &Gpu, scene: &InstancedScene) -> Result<TlasStatus> {
        self.check_instances(scene)?;
        if scene.instances.len() > self.top.capacity() as usize {
            self.top = TopLevel::new(&gpu.ctx, scene.instances.len() as u32)?;
        }
        let inst: Vec<KdInstance> = scene.instances.iter().enumerate().map(|(i, x)| x.gpu(i as u32)).collect();
        self.top.upload(&gpu.ctx, &inst)?;
        self.instances = inst.len() as u32;
        self.rebuild(gpu)
    }

    /// The instances' host checks (`InstancedScene::validate_instances`) and their meshes against
    /// this scene's set.
    fn check_instances(&self, scene: &InstancedScene) -> Result<()> {
        scene.validate_instances()?;
        let have = self.set.mesh_count();
        match scene.instances.iter().position(|x| x.mesh >= have) {
            Some(i) => Err(Error::Scene(format!(
                "{}: instance {i} uses mesh {} but the GPU scene holds {have} meshes",
                scene.name, scene.instances[i].mesh
            ))),
            None => Ok(()),
        }
    }

    /// Rebuilds the top level from the instance buffer as it is (one submission, GPU-timed).
    pub fn rebuild(&mut self, gpu: &Gpu) -> Result<TlasStatus> {
        let ts = Timestamps::new(&gpu.ctx, 2)?;
        gpu.ctx.submit("top-level build", |cmd| {
            ts.reset(cmd);
            ts.write(cmd, 0);
            self.top.record_build(&gpu.ctx, &gpu.kernels, cmd, &self.set, self.instances)?;
            ts.write(cmd, 1);
            Ok(())
        })?;
        let t = ts.read_ms(2)?;
        self.top_build_ms = t[1] - t[0];
        let st = self.top.status(&gpu.ctx)?;
        if st.instances != self.instances {
            return Err(Error::Gpu(format!("the top level holds {} of {} instances", st.instances, self.instances)));
        }
        Ok(st)
    }

    /// Traces `rays` (flags: TRACE_FLAG_ANY_HIT, TRACE_FLAG_CULL_BACK; `mask`: the ray's instance
    /// mask). Returns the hits and the GPU ms of the trace.
    pub fn trace(&self, gpu: &Gpu, rays: &[GpuRay], flags: u32, mask: u32) -> Result<(Vec<InstanceHit>, f64)> {
        super::check_rays(rays)?;
        if rays.is_empty() {
            return Ok((Vec::new(), 0.0));
        }
        let ctx = &gpu.ctx;
        let ray_buf = Buffer::from_slice(ctx, "rays", rays)?;
        let hits = Buffer::new(
            ctx,
            "instance hits",
            rays.len() as u64 * std::mem::size_of::<InstanceHit>() as u64,
            BufferUsage::Storage,
        )?;
        let ms = self.trace_buffer(gpu, &ray_buf, rays.len() as u32, &hits, flags, mask)?;
        let out: Vec<InstanceHit> = ctx.read(&hits, rays.len())?;
        if let Some(i) = out.iter().position(|h| h.prim == SENTINEL && h.t.to_bits() == SENTINEL) {
            return Err(Error::Gpu(format!("hit {i} was never written")));
        }
        Ok((out, ms))
    }

    /// Traces the first `n` rays of a ray buffer already on the GPU into `hits` (`InstanceHit`
    /// records, filled with the sentinel first, outside the timed part); returns the trace's GPU ms.
    pub fn trace_buffer(&self, gpu: &Gpu, rays: &Buffer, n: u32, hits: &Buffer, flags: u32, mask: u32) -> Result<f64> {
        let ctx = &gpu.ctx;
        let need = n as u64 * std::mem::size_of::<InstanceHit>() as u64;
        if rays.size < n as u64 * std::mem::size_of::<GpuRay>() as u64 || hits.size < need {
            return Err(Error::Invalid(format!("{n} rays need larger ray and hit buffers")));
        }
        let ts = Timestamps::new(ctx, 2)?;
        let mut push = TracePush::for_buffer(n, false);
        push.flags = flags;
        push.mask = mask;
        ctx.submit("two-level trace", |cmd| {
            ctx.cmd_fill(cmd, hits, SENTINEL);
            ctx.transfer_to_compute(cmd);
            ts.reset(cmd);
            ts.write(cmd, 0);
            record_trace(&gpu.kernels, cmd, &self.set, &self.top, rays, hits, &push);
            ts.write(cmd, 1);
            ctx.compute_to_transfer(cmd);
            Ok(())
        })?;
        let t = ts.read_ms(2)?;
        Ok(t[1] - t[0])
    }

    /// The shadow rays toward `light` from `n` primary hits (`InstanceHit`s of rays from `eye`):
    /// the render's shadow-ray setup, one ray per hit, an inactive one (tmax < tmin) per miss.
    pub fn shadow_rays(
        &self,
        gpu: &Gpu,
        primary: &Buffer,
        n: u32,
        eye: glam::Vec3,
        light: glam::Vec3,
    ) -> Result<Buffer> {
        let ctx = &gpu.ctx;
        if primary.size < n as u64 * std::mem::size_of::<InstanceHit>() as u64 {
            return Err(Error::Invalid(format!("{n} primary hits need a larger hit buffer")));
        }
        let rays = Buffer::new(
            ctx,
            "shadow rays",
            n.max(1) as u64 * std::mem::size_of::<GpuRay>() as u64,
            BufferUsage::Storage,
        )?;
        let sp = ShadePush {
            light: light.extend(super::LIGHT_INTENSITY).into(),
            eye: eye.extend(0.0).into(),
            ray_count: n,
            width: n,
            height: 1,
            ..Default::default()
        };
        ctx.submit("two-level shadow rays", |cmd| {
            ctx.cmd_fill(cmd, &rays, SENTINEL);
            ctx.transfer_to_compute(cmd);
            record_shade(&gpu.kernels, cmd, &self.set, &self.top, primary, &rays, &sp);
            ctx.compute_to_transfer(cmd);
            Ok(())
        })?;
        Ok(rays)
    }

    /// Bytes a trace reads: the mesh set's buffers and the top level's nodes and instances.
    pub fn bytes(&self) -> u64 {
        self.set.bytes() + self.top.tree().size + self.top.prepared().size
    }
}

/// The base colour of a triangle without one (the default shading's, before its normal tint).
pub const DEFAULT_ALBEDO: [f32; 3] = [0.78, 0.74, 0.68];

/// A linear RGB colour as the composite pass reads it (`unpackUnorm4x8`).
pub fn pack_color(c: [f32; 3]) -> u32 {
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u32;
    q(c[0]) | (q(c[1]) << 8) | (q(c[2]) << 16) | (255 << 24)
}

impl GpuInstancedScene {
    /// Renders `width` x `height` pixels of the scene from `cam` with shadow rays to `light`
    /// (primary rays, shadow-ray setup, any-hit shadow rays, composite: one submission, as the
    /// one-level `Renderer`); base colours where the scene has them. The buffers are kept for the
    /// next render of the same size.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        cam: &crate::scene::Camera,
        light: glam::Vec3,
        width: u32,
        height: u32,
    ) -> Result<super::RenderOutput> {
        Ok(self.render_with(gpu, None, cam, light, (width, height), true)?.0)
    }

    /// One animation frame in one submission: the scene's instances (the same meshes, moved)
    /// copied from a host-visible buffer into the top level's, the top level rebuilt
    /// (`top_build_ms`), and the render as `render` does it; no buffer is made after the first
    /// frame of a size. `read_image`: also read the pixels back (else `rgba` stays empty).
    pub fn frame(
        &mut self,
        gpu: &Gpu,
        scene: &InstancedScene,
        cam: &crate::scene::Camera,
        light: glam::Vec3,
        (width, height): (u32, u32),
        read_image: bool,
    ) -> Result<super::RenderOutput> {
        self.check_instances(scene)?;
        let n = scene.instances.len();
        if n as u32 != self.instances {
            return Err(Error::Invalid(format!(
                "a frame moves the scene's {} instances; it got {n} (set_instances changes the count)",
                self.instances
            )));
        }
        let inst: Vec<KdInstance> = scene.instances.iter().enumerate().map(|(i, x)| x.gpu(i as u32)).collect();
        let bytes: &[u8] = bytemuck::cast_slice(&inst);
        if self.staging.as_ref().is_none_or(|b| b.size < bytes.len() as u64) {
            self.staging = Some(Buffer::new(&gpu.ctx, "instance staging", bytes.len() as u64, BufferUsage::Upload)?);
        }
        self.staging.as_mut().expect("made above").write_mapped(bytes)?;
        // the top level's instance count comes back with the counts, in the frame's submission
        let (out, w) = self.render_with(gpu, Some(bytes.len() as u64), cam, light, (width, height), read_image)?;
        if w[4] != self.instances {
            return Err(Error::Gpu(format!("the top level holds {} of {} instances", w[4], self.instances)));
        }
        Ok(out)
    }

    /// The render, after a copy of `upload` bytes of instances from the staging buffer and a
    /// top-level build when given; with the readback's words (the top level's status at 4..8).
    fn render_with(
        &mut self,
        gpu: &Gpu,
        upload: Option<u64>,
        cam: &crate::scene::Camera,
        light: glam::Vec3,
        (width, height): (u32, u32),
        read_image: bool,
    ) -> Result<(super::RenderOutput, [u32; super::READBACK_WORDS])> {
        cam.validate()?;
        if !light.is_finite() {
            return Err(Error::Invalid(format!("light position is not finite: {light}")));
        }
        let ctx = &gpu.ctx;
        if self.targets.as_ref().is_none_or(|t| t.f.size != (width, height)) {
            self.targets = None;
            let hit_bytes = std::mem::size_of::<InstanceHit>() as u64;
            let f = super::FrameBuffers::new(ctx, (width, height), hit_bytes)?;
            self.targets = Some(Targets { f, build_ts: Timestamps::new(ctx, 2)? });
        }
        let t = self.targets.as_ref().expect("made above");
        let f = &t.f;
        let n = width as u64 * height as u64;
        let tp = cam.trace_push(width, height);
        let sp = ShadePush {
            light: light.extend(super::LIGHT_INTENSITY).into(),
            eye: cam.eye.extend(0.0).into(),
            ray_count: n as u32,
            width,
            height,
            flags: if self.has_colors { SHADE_FLAG_COLORS } else { 0 },
            ..Default::default()
        };
        let stp = TracePush {
            ray_count: n as u32,
            mode: TRACE_MODE_BUFFER,
            flags: TRACE_FLAG_ANY_HIT,
            width,
            height,
            mask: u32::MAX,
            ..Default::default()
        };
        let k = &gpu.kernels;
        let (set, top) = (&self.set, &self.top);
        ctx.submit("two-level render", |cmd| {
            if let (Some(len), Some(staging)) = (upload, &self.staging) {
                t.build_ts.reset(cmd);
                ctx.cmd_copy(cmd, staging, top.instance_buffer(), len);
                ctx.transfer_to_compute(cmd);
                t.build_ts.write(cmd, 0);
                top.record_build(ctx, k, cmd, set, self.instances)?;
                t.build_ts.write(cmd, 1);
                ctx.compute_to_compute(cmd);
            }
            f.record_clear(ctx, cmd);
            f.ts.write(cmd, 0);
            record_trace(k, cmd, set, top, &f.shadow_rays, &f.primary, &tp);
            f.ts.write(cmd, 1);
            ctx.compute_to_compute(cmd);
            record_shade(k, cmd, set, top, &f.primary, &f.shadow_rays, &sp);
            f.ts.write(cmd, 2);
            ctx.compute_to_compute(cmd);
            record_trace(k, cmd, set, top, &f.shadow_rays, &f.shadow_hits, &stp);
            f.ts.write(cmd, 3);
            ctx.compute_to_compute(cmd);
            record_composite(k, cmd, set, top, &self.colors, (&f.primary, &f.shadow_hits), &f.pixels, &f.stats, &sp);
            f.ts.write(cmd, 4);
            ctx.compute_to_transfer(cmd);
            // the counts, and the top level's status words (instance count first) after them
            f.record_readback(ctx, cmd, Some((top.tree(), TlasHeader::STATUS)));
            Ok(())
        })?;
        if upload.is_some() {
            let b = t.build_ts.read_ms(2)?;
            self.top_build_ms = b[1] - b[0];
        }
        f.collect(ctx, read_image)
    }
}

/// Outcome of `verify_instanced`: the usual report, and rays whose instance differs from the
/// reference's where both hit at the same distance (not a mismatch: overlapping copies).
#[cfg(feature = "reference")]
#[derive(Clone, Debug, Default)]
pub struct InstancedVerify {
    /// The hit comparison (verify rules: hit or miss, and t within `REL_T_TOLERANCE`).
    pub report: super::VerifyReport,
    /// Rays that hit the same distance in another instance than the reference's.
    pub other_instance: u64,
}

/// Compares two-level GPU hits with the f64 reference (`any_hit`: only whether something is hit).
#[cfg(feature = "reference")]
pub fn compare_instanced(
    gpu: &[InstanceHit],
    reference: &[Option<super::reference::RefInstHit>],
    any_hit: bool,
) -> InstancedVerify {
    let hits: Vec<GpuHit> = gpu.iter().map(|h| h.hit()).collect();
    let flat: Vec<Option<super::reference::RefHit>> =
        reference.iter().map(|r| r.map(|r| super::reference::RefHit { t: r.t, prim: r.prim })).collect();
    let report = super::compare_with(&hits, &flat, any_hit);
    let other_instance = gpu
        .iter()
        .zip(reference)
        .filter(|(g, r)| matches!(r, Some(r) if g.prim < KD_SKIPPED && g.instance != r.instance))
        .count() as u64;
    InstancedVerify { report, other_instance }
}
