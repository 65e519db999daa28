//! Ray casting: upload a scene and its tree (`GpuScene`), render an image in one submission
//! (primary rays, shadow rays, composite; GPU-timestamped), trace arbitrary rays, and verify GPU hits
//! against the f64 brute force (`reference`).
pub mod instanced;
#[cfg(feature = "reference")]
pub mod reference;

use crate::gpu_types::*;
use crate::kdtree::KdTree;
use crate::kernels::trace::{record_composite, record_shade, record_trace, SceneBuffers, SceneRefs};
use crate::kernels::Kernels;
use crate::scene::{Camera, Mesh};
use crate::vk::{Buffer, BufferUsage, Cmd, Context, Timestamps};
use crate::{Error, Result};
use glam::Vec3;

pub use crate::gpu_types::SENTINEL;

/// Intensity of the point light (composite.comp's `pc.light.w`; the reference image uses it too).
pub const LIGHT_INTENSITY: f32 = 0.9;

/// A mesh and its tree on the GPU.
pub struct GpuScene {
    /// Tree, leaf references, vertices and indices.
    pub buffers: SceneBuffers,
    /// Triangles in the index buffer.
    pub tri_count: u32,
}

impl GpuScene {
    /// The four buffers, borrowed (what the passes bind).
    pub fn refs(&self) -> SceneRefs<'_> {
        self.buffers.refs()
    }

    /// Uploads a mesh and its tree.
    pub fn upload(ctx: &Context, mesh: &Mesh, tree: &KdTree) -> Result<GpuScene> {
        let refs: &[u32] = if tree.refs.is_empty() { &[0] } else { &tree.refs };
        let leaf_tris = match crate::kernels::trace::leaf_tris_bytes(ctx, tree.refs.len() as u64)
            .and_then(|_| tree.leaf_triangles(mesh))
        {
            Some(t) => Some(Buffer::from_slice(ctx, "kd leaf triangles", &t)?),
            None => None,
        };
        // (the boxes as a GPU build on this device makes them: the same shipped trace for both trees)
        let boxes = crate::kernels::build::expert::Tuning::for_device(ctx).leaf_boxes && leaf_tris.is_some();
        let fits = crate::kernels::trace::leaf_boxes_bytes(ctx, tree.nodes.len() as u64).is_some();
        let leaf_boxes = match (boxes && fits).then(|| tree.leaf_boxes(mesh)).flatten() {
            Some(b) => Some(Buffer::from_slice(ctx, "kd leaf boxes", &b)?),
            None => None,
        };
        Ok(GpuScene {
            buffers: SceneBuffers {
                tree: Buffer::from_slice(ctx, "kd tree", &tree.gpu_bytes())?,
                refs: Buffer::from_slice(ctx, "kd leaf refs", refs)?,
                verts: Buffer::from_slice(ctx, "vertices", mesh.flat_positions())?,
                indices: Buffer::from_slice(ctx, "indices", mesh.flat_indices())?,
                leaf_tris,
                leaf_boxes,
            },
            tri_count: mesh.triangle_count() as u32,
        })
    }
}

/// A rendered image with its GPU timings.
pub struct RenderOutput {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Pixels, RGBA8, row-major (empty unless read).
    pub rgba: Vec<u8>,
    /// GPU ms of the primary rays.
    pub primary_ms: f64,
    /// GPU ms of the shadow-ray setup.
    pub shade_ms: f64,
    /// GPU ms of the shadow rays.
    pub shadow_ms: f64,
    /// GPU ms of the composite pass.
    pub composite_ms: f64,
    /// Total GPU ms.
    pub total_ms: f64,
    /// Primary rays cast.
    pub primary_rays: u64,
    /// Primary rays that hit.
    pub primary_hits: u64,
    /// Shadow rays cast.
    pub shadow_rays: u64,
    /// the primary hits, row-major (filled by the one-shot `render`; a `Renderer` reads them on
    /// request with `primary_hits`)
    pub hits: Vec<GpuHit>,
}

impl RenderOutput {
    /// Primary and shadow rays per second, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        (self.primary_rays + self.shadow_rays) as f64 / (self.primary_ms + self.shadow_ms).max(1e-9) / 1e3
    }
    /// Writes the image as a PNG (feature `png`).
    #[cfg(feature = "png")]
    pub fn save_png(&self, path: &std::path::Path) -> Result<()> {
        image::save_buffer_with_format(
            path,
            &self.rgba,
            self.width,
            self.height,
            image::ColorType::Rgba8,
            image::ImageFormat::Png,
        )
        .map_err(|e| Error::Io(std::io::Error::other(format!("writing {}: {e}", path.display()))))
    }
}

/// Where the point light goes for a scene with bounds `b` (under the top, toward the front).
pub fn default_light(mesh: &Mesh) -> Vec3 {
    let b = mesh.bounds();
    let e = b.extent();
    b.center() + Vec3::new(0.1 * e.x, 0.45 * e.y, 0.25 * e.z)
}

/// Number of pixels of a `width` x `height` image, or an error if the device cannot hold its buffers.
pub fn check_size(ctx: &Context, width: u32, height: u32) -> Result<u64> {
    if width == 0 || height == 0 {
        return Err(Error::Invalid(format!("image size {width}x{height} is empty")));
    }
    let n = width as u64 * height as u64;
    let bytes = n * std::mem::size_of::<GpuRay>() as u64;
    if n > u32::MAX as u64 / 2 || bytes > ctx.max_storage_buffer_range() {
        return Err(Error::TooLarge(format!(
            "{width}x{height} rays need {bytes} bytes of ray buffer; the device's maxStorageBufferRange is {}",
            ctx.max_storage_buffer_range()
        )));
    }
    Ok(n)
}

/// Ray-cast shortcuts, on by default; the benchmark's ablation switches them off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// no shadow ray where the light is behind the surface (it is unlit either way)
    pub skip_unlit_shadow_rays: bool,
    /// shadow rays stop at the first hit found (any-hit) instead of finding the closest
    pub shadow_any_hit: bool,
    /// the trace kernel (the benchmark's ray-buffer traces; `render` uses the shipped one)
    pub trace: crate::kernels::trace::TraceVariant,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { skip_unlit_shadow_rays: true, shadow_any_hit: true, trace: Default::default() }
    }
}

/// Buffers for rendering one image size, reusable across frames and cameras.
pub struct Renderer {
    /// Shortcuts of the ray cast (all on by default).
    pub options: RenderOptions,
    f: FrameBuffers,
}

/// One image size's render buffers: primary hits (records of `hit_bytes` each), shadow rays and
/// their hits, pixels, the composite's counts, the five timestamps and a host-visible readback
/// of `READBACK_WORDS` words (the counts, then what the caller copies there: the two-level
/// scene's top-level status), so a frame's small results come back in its own submission. The
/// one-level `Renderer` and the two-level scene's render both keep one.
pub(crate) struct FrameBuffers {
    pub(crate) size: (u32, u32),
    pub(crate) primary: Buffer,
    pub(crate) shadow_rays: Buffer,
    pub(crate) shadow_hits: Buffer,
    pub(crate) pixels: Buffer,
    pub(crate) stats: Buffer,
    pub(crate) readback: Buffer,
    pub(crate) ts: Timestamps,
}

/// Words of `FrameBuffers::readback`: the composite's four counts, then four of the caller's.
pub(crate) const READBACK_WORDS: usize = 8;

impl FrameBuffers {
    pub(crate) fn new(ctx: &Context, (width, height): (u32, u32), hit_bytes: u64) -> Result<FrameBuffers> {
        let n = check_size(ctx, width, height)?;
        let ray_bytes = n * std::mem::size_of::<GpuRay>() as u64;
        Ok(FrameBuffers {
            size: (width, height),
            primary: Buffer::new(ctx, "primary hits", n * hit_bytes, BufferUsage::Storage)?,
            shadow_rays: Buffer::new(ctx, "shadow rays", ray_bytes, BufferUsage::Storage)?,
            shadow_hits: Buffer::new(ctx, "shadow hits", n * hit_bytes, BufferUsage::Storage)?,
            pixels: Buffer::new(ctx, "pixels", n * 4, BufferUsage::Storage)?,
            stats: Buffer::new(ctx, "render stats", 16, BufferUsage::Storage)?,
            readback: Buffer::new(ctx, "render readback", READBACK_WORDS as u64 * 4, BufferUsage::Readback)?,
            ts: Timestamps::new(ctx, 5)?,
        })
    }

    /// Records the sentinel fills (hits, rays, pixels), zeroed counts and the timestamps' reset;
    /// exit: visible to compute.
    pub(crate) fn record_clear(&self, ctx: &Context, cmd: Cmd) {
        for buf in [&self.primary, &self.shadow_rays, &self.shadow_hits, &self.pixels] {
            ctx.cmd_fill(cmd, buf, SENTINEL);
        }
        ctx.cmd_fill(cmd, &self.stats, 0);
        ctx.transfer_to_compute(cmd);
        self.ts.reset(cmd);
    }

    /// Records, after the composite (entry: compute -> transfer), the copy of its counts into the
    /// readback, and of `extra` (a buffer, an offset, four words) after them; exit: visible to
    /// the host.
    pub(crate) fn record_readback(&self, ctx: &Context, cmd: Cmd, extra: Option<(&Buffer, u64)>) {
        ctx.cmd_copy(cmd, &self.stats, &self.readback, 16);
        if let Some((b, offset)) = extra {
            ctx.cmd_copy_at(cmd, (b, offset), (&self.readback, 16), 16);
        }
        ctx.transfer_to_host(cmd);
    }

    /// The render's output after its submission (which recorded `record_readback`) completed
    /// (`collect_render`), and the readback's words (the caller's four after the counts).
    pub(crate) fn collect(&self, ctx: &Context, read_image: bool) -> Result<(RenderOutput, [u32; READBACK_WORDS])> {
        let bytes = ctx.read_mapped(&self.readback)?;
        let w: [u32; READBACK_WORDS] = bytemuck::pod_read_unaligned(&bytes[..READBACK_WORDS * 4]);
        let out = collect_render(ctx, &self.ts, &self.pixels, [w[0], w[1], w[2], w[3]], self.size, read_image)?;
        Ok((out, w))
    }
}

impl Renderer {
    /// Allocates the buffers for `width` x `height` pixels.
    pub fn new(ctx: &Context, width: u32, height: u32) -> Result<Renderer> {
        let f = FrameBuffers::new(ctx, (width, height), std::mem::size_of::<GpuHit>() as u64)?;
        Ok(Renderer { options: RenderOptions::default(), f })
    }

    /// Renders with primary rays from `cam` and shadow rays to `light`, in one submission.
    /// `read_image`: false skips the readback (benchmarks); the timings are always read.
    pub fn render(
        &mut self,
        ctx: &Context,
        k: &Kernels,
        scene: SceneRefs,
        cam: &Camera,
        light: Vec3,
        read_image: bool,
    ) -> Result<RenderOutput> {
        ctx.submit("render", |cmd| self.record(ctx, k, cmd, scene, cam, light))?;
        self.finish(ctx, read_image)
    }

    /// Records the four passes (sentinel fills, primary rays, shadow-ray setup, shadow rays,
    /// composite) into `cmd`. Entry: the scene buffers are visible to compute reads. Exit: pixels
    /// and hits written and visible to transfers. Read the result with `finish` after the submission.
    ///
    /// Takes `&mut self`: the renderer's buffers serve one render at a time, so two threads
    /// cannot record into the same renderer; the caller waits for the submission before the next.
    pub fn record(
        &mut self,
        ctx: &Context,
        k: &Kernels,
        cmd: Cmd,
        b: SceneRefs,
        cam: &Camera,
        light: Vec3,
    ) -> Result<()> {
        cam.validate()?;
        if !light.is_finite() {
            return Err(Error::Invalid(format!("light position is not finite: {light}")));
        }
        let (width, height) = self.f.size;
        let n = width as u64 * height as u64;
        let mut tp = cam.trace_push(width, height);
        tp.mode = TRACE_MODE_CAMERA;
        let sp = ShadePush {
            light: light.extend(LIGHT_INTENSITY).into(),
            eye: cam.eye.extend(0.0).into(),
            ray_count: n as u32,
            width,
            height,
            flags: if self.options.skip_unlit_shadow_rays { 0 } else { SHADE_FLAG_ALL_HITS },
            ..Default::default()
        };
        let flags = if self.options.shadow_any_hit { TRACE_FLAG_ANY_HIT } else { 0 };
        let stp = TracePush {
            ray_count: n as u32,
            mode: TRACE_MODE_BUFFER,
            flags,
            width,
            height,
            mask: u32::MAX,
            ..Default::default()
        };
        let f = &self.f;
        let ts = &f.ts;
        f.record_clear(ctx, cmd);
        ts.write(cmd, 0);
        record_trace(k, cmd, b, &f.shadow_rays, &f.primary, &tp);
        ts.write(cmd, 1);
        ctx.compute_to_compute(cmd);
        record_shade(k, cmd, b, &f.primary, &f.shadow_rays, &sp);
        ts.write(cmd, 2);
        ctx.compute_to_compute(cmd);
        record_trace(k, cmd, b, &f.shadow_rays, &f.shadow_hits, &stp);
        ts.write(cmd, 3);
        ctx.compute_to_compute(cmd);
        record_composite(k, cmd, b, &f.primary, &f.shadow_hits, &f.pixels, &f.stats, &sp);
        ts.write(cmd, 4);
        ctx.compute_to_transfer(cmd);
        f.record_readback(ctx, cmd, None);
        Ok(())
    }

    /// Timings (and the image) of the last recorded render, after its submission completed.
    pub fn finish(&self, ctx: &Context, read_image: bool) -> Result<RenderOutput> {
        Ok(self.f.collect(ctx, read_image)?.0)
    }
}

/// A render's output after its submission: the five timestamps of `ts` (primary, shade, shadow,
/// composite), the pixels (with `read_image`; an error names one still holding the sentinel) and
/// the composite pass's counts `st`, read back in the render's submission (an error if any ray
/// hit a traversal fault). The one-level
/// `Renderer` and the two-level scene's render both end here.
fn collect_render(
    ctx: &Context,
    ts: &Timestamps,
    pixels: &Buffer,
    st: [u32; 4],
    (width, height): (u32, u32),
    read_image: bool,
) -> Result<RenderOutput> {
    let n = width as u64 * height as u64;
    let t = ts.read_ms(5)?;
    let mut out = RenderOutput {
        width,
        height,
        rgba: Vec::new(),
        primary_ms: t[1] - t[0],
        shade_ms: t[2] - t[1],
        shadow_ms: t[3] - t[2],
        composite_ms: t[4] - t[3],
        total_ms: t[4],
        primary_rays: n,
        primary_hits: 0,
        shadow_rays: 0,
        hits: Vec::new(),
    };
    if read_image {
        out.rgba = ctx.read_bytes(pixels, n * 4)?;
        if let Some(i) = out.rgba.chunks_exact(4).position(|p| u32::from_le_bytes([p[0], p[1], p[2], p[3]]) == SENTINEL)
        {
            return Err(Error::Gpu(format!("pixel {i} was never written")));
        }
    }
    // 16 bytes of counts instead of both hit buffers (2 x 16 bytes per pixel) every frame
    if st[2] > 0 {
        return Err(Error::Gpu(format!("{} rays hit a traversal fault (corrupt tree or stack overflow)", st[2])));
    }
    out.primary_hits = st[0] as u64;
    out.shadow_rays = st[1] as u64;
    Ok(out)
}

impl Renderer {
    /// The primary hits of the last `render`, row-major.
    pub fn primary_hits(&self, ctx: &Context) -> Result<Vec<GpuHit>> {
        ctx.read(&self.f.primary, (self.f.size.0 * self.f.size.1) as usize)
    }
}

/// Renders `width` x `height` pixels with primary rays from `cam` and shadow rays to `light`.
pub fn render(
    ctx: &Context,
    k: &Kernels,
    scene: SceneRefs,
    cam: &Camera,
    light: Vec3,
    width: u32,
    height: u32,
) -> Result<RenderOutput> {
    cam.validate()?;
    let mut r = Renderer::new(ctx, width, height)?;
    let mut out = r.render(ctx, k, scene, cam, light, true)?;
    out.hits = r.primary_hits(ctx)?;
    Ok(out)
}

/// Traces the given rays on the GPU (closest hit unless `any_hit`). Returns the hits and GPU ms.
pub fn trace_rays(
    ctx: &Context,
    k: &Kernels,
    scene: SceneRefs,
    rays: &[GpuRay],
    any_hit: bool,
) -> Result<(Vec<GpuHit>, f64)> {
    check_rays(rays)?;
    if rays.is_empty() {
        return Ok((Vec::new(), 0.0));
    }
    let n = rays.len() as u64;
    let ray_buf = Buffer::from_slice(ctx, "rays", rays)?;
    let hits = Buffer::new(ctx, "hits", n * std::mem::size_of::<GpuHit>() as u64, BufferUsage::Storage)?;
    let ts = Timestamps::new(ctx, 2)?;
    let kernel = crate::kernels::trace::trace_kernel(k, ctx, Default::default(), &scene, false)?;
    let ms = trace_buffer(ctx, kernel, scene, &ray_buf, n as u32, any_hit, &hits, &ts)?;
    let out: Vec<GpuHit> = ctx.read(&hits, rays.len())?;
    if let Some(i) = out.iter().position(|h| h.prim == SENTINEL && h.t.to_bits() == SENTINEL) {
        return Err(Error::Gpu(format!("hit {i} was never written")));
    }
    Ok((out, ms))
}

/// An error naming the first ray with a NaN or infinite component or a zero direction.
pub fn check_rays(rays: &[GpuRay]) -> Result<()> {
    for (i, r) in rays.iter().enumerate() {
        let ok = r.org_tmin.iter().chain(&r.dir_tmax[..3]).all(|c| c.is_finite()) && !r.dir_tmax[3].is_nan();
        if !ok {
            return Err(Error::Invalid(format!("ray {i} has a NaN or infinite component")));
        }
        if r.dir_tmax[..3].iter().all(|&c| c == 0.0) {
            return Err(Error::Invalid(format!("ray {i} has a zero direction")));
        }
    }
    Ok(())
}

/// Traces the first `n` rays of the device buffer `rays` into `hits` (filled with the sentinel
/// first; closest hit unless `any_hit`) with the trace kernel `k` and its bindings
/// (`kernels::trace::trace_kernel`) in one submission, and returns the GPU ms of the trace alone.
#[allow(clippy::too_many_arguments)]
pub fn trace_buffer(
    ctx: &Context,
    (k, binds): (&crate::vk::Kernel, crate::kernels::trace::TraceBinds),
    scene: SceneRefs,
    rays: &Buffer,
    n: u32,
    any_hit: bool,
    hits: &Buffer,
    ts: &Timestamps,
) -> Result<f64> {
    let push = TracePush::for_buffer(n, any_hit);
    ctx.submit("ray-buffer trace", |cmd| {
        ctx.cmd_fill(cmd, hits, SENTINEL);
        ctx.transfer_to_compute(cmd);
        ts.reset(cmd);
        ts.write(cmd, 0);
        crate::kernels::trace::record_trace_with(k, binds, cmd, scene, rays, hits, None, &push);
        ts.write(cmd, 1);
        ctx.compute_to_transfer(cmd);
        Ok(())
    })?;
    let t = ts.read_ms(2)?;
    Ok(t[1] - t[0])
}

/// Secondary rays from the first `push.ray_count` hits of `hits` into `rays` (shade.comp: shadow
/// rays toward `push.light`, or diffuse bounce rays with `SHADE_FLAG_DIFFUSE`), in one submission.
pub fn shade_rays(
    ctx: &Context,
    k: &Kernels,
    scene: SceneRefs,
    hits: &Buffer,
    rays: &Buffer,
    push: &ShadePush,
) -> Result<()> {
    ctx.submit("secondary rays", |cmd| {
        ctx.cmd_fill(cmd, rays, SENTINEL);
        ctx.transfer_to_compute(cmd);
        record_shade(k, cmd, scene, hits, rays, push);
        ctx.compute_to_transfer(cmd);
        Ok(())
    })
}

/// Primary rays of a camera in 8x8-tile order (the reference culls per tile); with pixel indices.
pub fn camera_rays(cam: &Camera, width: u32, height: u32) -> (Vec<GpuRay>, Vec<u32>) {
    let b = cam.basis(width, height);
    let mut rays = Vec::with_capacity((width * height) as usize);
    let mut pix = Vec::with_capacity(rays.capacity());
    for ty in (0..height).step_by(8) {
        for tx in (0..width).step_by(8) {
            for y in ty..(ty + 8).min(height) {
                for x in tx..(tx + 8).min(width) {
                    let d = b.ray_dir(x, y);
                    rays.push(GpuRay { org_tmin: b.eye.extend(0.0).into(), dir_tmax: d.extend(f32::MAX).into() });
                    pix.push(y * width + x);
                }
            }
        }
    }
    (rays, pix)
}

/// Outcome of comparing GPU hits with the f64 reference.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct VerifyReport {
    /// Rays compared.
    pub rays: u64,
    /// Rays that hit (by the reference).
    pub hits: u64,
    /// Rays that differ from the f64 brute force (verify rules).
    pub mismatches: u64,
    /// Largest relative distance error among rays both hit.
    pub max_rel_t_error: f64,
    /// up to 10 mismatches: (ray, gpu prim, gpu t, ref prim, ref t)
    pub examples: Vec<(u64, i64, f64, i64, f64)>,
}

/// A ray mismatches if hit/miss differs or t differs by more than 1e-4 relative.
pub const REL_T_TOLERANCE: f64 = 1e-4;

#[cfg(all(test, feature = "reference"))]
mod tests {
    use super::*;
    use reference::RefHit;

    #[test]
    fn any_hit_comparison_counts_only_whether_something_is_hit() {
        let hit = |t: f32, prim: u32| GpuHit { t, prim, u: 0.0, v: 0.0 };
        let miss = hit(-1.0, KD_MISS);
        let truth = [Some(RefHit { t: 2.0, prim: 7 }), None, Some(RefHit { t: 1.0, prim: 3 }), None];
        // the first hit found (another triangle, farther) matches for shadow rays, not for closest
        let gpu = [hit(5.0, 9), miss, miss, hit(-1.0, KD_FAULT)];
        let any = compare_with(&gpu, &truth, true);
        assert_eq!((any.mismatches, any.hits), (2, 2), "{:?}", any.examples);
        assert_eq!(any.examples.iter().map(|e| e.0).collect::<Vec<_>>(), [2, 3]);
        assert_eq!(compare(&gpu, &truth).mismatches, 3);
        assert_eq!(compare_with(&[hit(2.0, 7), miss], &truth[..2], true).mismatches, 0);
    }
}

/// Compares GPU hits with the f64 reference under the verify rules.
#[cfg(feature = "reference")]
pub fn compare(gpu: &[GpuHit], reference: &[Option<reference::RefHit>]) -> VerifyReport {
    compare_with(gpu, reference, false)
}

/// `compare`, or with `any_hit` for rays traced to their first hit (shadow rays): only whether
/// something is hit in (tmin, tmax) counts, not which triangle or where.
#[cfg(feature = "reference")]
pub fn compare_with(gpu: &[GpuHit], reference: &[Option<reference::RefHit>], any_hit: bool) -> VerifyReport {
    let mut r = VerifyReport { rays: gpu.len() as u64, ..Default::default() };
    for (i, (g, f)) in gpu.iter().zip(reference).enumerate() {
        let g_hit = g.prim < KD_SKIPPED;
        let bad = match (g_hit, f) {
            (true, Some(_)) if any_hit => {
                r.hits += 1;
                false
            }
            (true, Some(f)) => {
                r.hits += 1;
                let e = (g.t as f64 - f.t).abs() / f.t.abs().max(1e-30);
                r.max_rel_t_error = r.max_rel_t_error.max(e);
                e > REL_T_TOLERANCE
            }
            (false, None) => g.prim == KD_FAULT,
            (true, None) | (false, Some(_)) => {
                if f.is_some() {
                    r.hits += 1;
                }
                true
            }
        };
        if bad {
            r.mismatches += 1;
            if r.examples.len() < 10 {
                let gp = if g_hit { g.prim as i64 } else { -1 };
                r.examples.push((i as u64, gp, g.t as f64, f.map_or(-1, |f| f.prim as i64), f.map_or(-1.0, |f| f.t)));
            }
        }
    }
    r
}
