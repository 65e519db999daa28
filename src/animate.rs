//! Real time, rebuilt every frame: the mesh is deformed on the GPU (deform.comp twists it), the
//! kd-tree is rebuilt from the moved vertices with `KdBuilder::record_build`, and the frame is cast -
//! all in one submission per frame, reusing every buffer (nothing is allocated after `new`).
use crate::embed::{BuildInputs, BuildOutputs, KdBuilder, VertexInput};
use crate::kernels::build::expert::Plan;
use crate::kernels::trace::SceneRefs;
use crate::render::{default_light, RenderOutput, Renderer};
use crate::scene::{Camera, Mesh};
use crate::vk::{Buffer, BufferUsage, Cmd, Kernel, Timestamps};
use crate::{Gpu, Result};
use glam::Vec3;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct DeformPush {
    angle: f32,
    center_x: f32,
    center_z: f32,
    y_min: f32,
    y_extent: f32,
    vertex_count: u32,
    pad: [u32; 2],
}

/// GPU times of one frame, in ms.
#[derive(Clone, Copy, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct FrameTimes {
    /// The deformation pass.
    pub deform_ms: f64,
    /// The GPU build (`record_build`).
    pub build_ms: f64,
    /// Primary and shadow rays.
    pub trace_ms: f64,
    /// Total GPU ms.
    pub total_ms: f64,
    /// Whether the frame's build paused (its tree deeper than the levels recorded) and was
    /// continued (`KdBuilder::record_continuation`), its cast done again.
    pub continued: bool,
    /// Whether the frame's build outgrew the dispatch bounds fitted to the last tree
    /// (`BuildStatus::bounds_short`) and the frame ran again without them; its times include
    /// both runs.
    pub redone: bool,
}

/// Deforms, rebuilds and casts a mesh every frame, reusing all its buffers.
pub struct Animator {
    builder: KdBuilder,
    out: BuildOutputs,
    rest: Buffer,
    moved: Buffer,
    indices: Buffer,
    renderer: Renderer,
    deform: Kernel,
    ts: Timestamps,
    vertex_count: u32,
    tri_count: u32,
    push: DeformPush,
    /// Point light position.
    pub light: Vec3,
}

impl Animator {
    /// Allocates everything for `mesh` at `width` x `height`; nothing is allocated per frame.
    pub fn new(g: &Gpu, mesh: &Mesh, width: u32, height: u32) -> Result<Animator> {
        Self::with_plan(g, mesh, width, height, &Plan::for_device(&Default::default(), &g.ctx))
    }

    /// The same with the builds of `plan` (a bench configuration's, `animate --config`).
    pub fn with_plan(g: &Gpu, mesh: &Mesh, width: u32, height: u32, plan: &Plan) -> Result<Animator> {
        mesh.validate()?;
        let ctx = &g.ctx;
        let builder = KdBuilder::new(ctx)?;
        let (nv, nt) = (mesh.positions.len() as u32, mesh.triangle_count() as u32);
        let out = builder.create_outputs_planned(nt, nv, plan)?;
        let b = mesh.bounds();
        Ok(Animator {
            out,
            rest: Buffer::from_slice(ctx, "rest pose", mesh.flat_positions())?,
            moved: Buffer::new(ctx, "moved vertices", nv as u64 * 12, BufferUsage::Storage)?,
            indices: Buffer::from_slice(ctx, "indices", mesh.flat_indices())?,
            renderer: Renderer::new(ctx, width, height)?,
            deform: crate::kernels::make(ctx, "deform")?,
            ts: Timestamps::new(ctx, 4)?,
            vertex_count: nv,
            tri_count: nt,
            push: DeformPush {
                angle: 0.0,
                center_x: b.center().x,
                center_z: b.center().z,
                y_min: b.min.y,
                y_extent: b.extent().y,
                vertex_count: nv,
                pad: [0; 2],
            },
            light: default_light(mesh),
            builder,
        })
    }

    /// The twist (radians at the top) of frame `i`.
    pub fn angle(i: u32) -> f32 {
        0.8 * (i as f32 * 0.15).sin()
    }

    /// The frame's cast through the tree in `out`, and the frame's last timestamp.
    fn record_cast(&mut self, g: &Gpu, cmd: Cmd, cam: &Camera) -> Result<()> {
        let s = SceneRefs {
            tree: self.out.tree(),
            refs: self.out.leaf_refs(),
            verts: self.out.vertices(),
            indices: self.out.indices(),
            // (the engine build records no leaf triangles: the frame traces through the refs)
            leaf_tris: None,
            wide: None,
            boxes: None,
        };
        self.renderer.record(&g.ctx, &g.kernels, cmd, s, cam, self.light)?;
        self.ts.write(cmd, 3);
        Ok(())
    }

    /// After a frame whose build paused (`levels_short`): the rest of the build and the cast, in
    /// one submission (another where the tree goes deeper than a continuation's levels). Returns
    /// the continuations' build ms and the last cast's ms; None where one overflowed, stalled or
    /// made no progress (never seen: the caller builds the frame again).
    fn continue_frame(&mut self, g: &Gpu, cam: &Camera) -> Result<Option<(f64, f64)>> {
        let ctx = &g.ctx;
        let mut build_ms = 0.0;
        let mut depth = self.out.status(ctx)?.depth;
        loop {
            ctx.submit("animation frame (continued)", |cmd| {
                self.ts.reset(cmd);
                self.ts.write(cmd, 0);
                self.ts.write(cmd, 1);
                // SAFETY: `cmd` is this submission's command buffer on the builder's device; the
                // paused build's submission was waited for, and `out` is ours alone
                unsafe { self.builder.record_continuation(cmd.0, &mut self.out)? };
                self.ts.write(cmd, 2);
                self.record_cast(g, cmd, cam)
            })?;
            let t = self.ts.read_ms(4)?;
            build_ms += t[2] - t[1];
            let st = self.out.status(ctx)?;
            // (paused again where it was: never seen, but a loop here must end)
            if st.overflow || st.scan_stalled || (st.levels_short && st.depth <= depth) {
                return Ok(None);
            }
            if !st.levels_short {
                return Ok(Some((build_ms, t[3] - t[2])));
            }
            depth = st.depth;
        }
    }

    /// Deforms, rebuilds and casts frame `i` in one submission.
    pub fn frame(&mut self, g: &Gpu, i: u32, cam: &Camera, read_image: bool) -> Result<(FrameTimes, RenderOutput)> {
        let ctx = &g.ctx;
        self.push.angle = Self::angle(i);
        let inputs = BuildInputs {
            vertices: VertexInput { buffer: self.moved.raw(), offset: 0, stride: 12, count: self.vertex_count },
            indices: Some(crate::embed::IndexInput { buffer: self.indices.raw(), offset: 0 }),
            triangles: self.tri_count,
        };
        ctx.submit("animation frame", |cmd| {
            self.ts.reset(cmd);
            self.ts.write(cmd, 0);
            self.deform.bind(cmd, &[&self.rest, &self.moved], &self.push);
            self.deform.dispatch_1d(cmd, self.vertex_count as u64);
            ctx.compute_to_compute(cmd);
            self.ts.write(cmd, 1);
            // SAFETY: `cmd` is this submission's command buffer on the builder's device; `moved`
            // and `indices` hold the geometry `inputs` describes; `out` is ours alone and the
            // submission is waited for before it is read or recorded again.
            unsafe { self.builder.record_build(cmd.0, &inputs, &mut self.out)? };
            self.ts.write(cmd, 2);
            self.record_cast(g, cmd, cam)
        })?;
        let st = self.out.status(ctx)?;
        if st.scan_stalled {
            // no forward progress between workgroups on this device: the 3-pass node scan from now on
            self.out = self.builder.without_lookback(&self.out)?;
            return self.frame(g, i, cam, read_image);
        }
        if st.overflow {
            // this frame's tree outgrew the buffers: grow once (an allocation, reported) and redo it
            self.out = self.builder.grown(&self.out)?;
            return self.frame(g, i, cam, read_image);
        }
        if st.bounds_short {
            // a level wider than the last tree's by more than its dispatches' room: the frame again
            // with the capacities' dispatches (the next frame fits to this one), both runs' times
            let t = self.ts.read_ms(4)?;
            self.out.all_levels();
            let (mut times, img) = self.frame(g, i, cam, read_image)?;
            times.build_ms += t[2] - t[1];
            times.total_ms += t[3];
            times.redone = true;
            return Ok((times, img));
        }
        let mut t = self.ts.read_ms(4)?;
        let continued = st.levels_short;
        if st.levels_short {
            // this frame's tree is deeper than the last one's by more than the margin: its build
            // paused before the first level it lacks; the rest of it, and the frame's cast again
            // on the finished tree (the next frame fits to this one)
            let Some((more_build, trace)) = self.continue_frame(g, cam)? else {
                self.out.all_levels();
                return self.frame(g, i, cam, read_image);
            };
            // (the frame's times: its deformation, both parts of its build, the casts of both)
            let build = t[2] - t[1] + more_build;
            t = vec![t[0], t[1], t[1] + build, t[3] + more_build + trace];
        }
        // the next frame records the levels and bin passes this frame's tree used (and a margin)
        self.out.fit_levels(ctx)?;
        let img = self.renderer.finish(ctx, read_image)?;
        let times = FrameTimes {
            deform_ms: t[1],
            build_ms: t[2] - t[1],
            trace_ms: t[3] - t[2],
            total_ms: t[3],
            continued,
            redone: false,
        };
        Ok((times, img))
    }

    /// Test hook: the next frame's build records only `levels` levels and bin passes (it then
    /// pauses and continues where its tree needs more).
    #[cfg(feature = "test-hooks")]
    pub fn shorten_levels(&mut self, levels: u32) {
        self.out.shorten_levels(levels);
    }

    /// Test hook: the next frame's build dispatches its levels for `bounds` (where they are
    /// direct; `Capacities::bounds`) instead of those fitted to the last tree.
    #[cfg(feature = "test-hooks")]
    pub fn set_bounds(&mut self, bounds: Option<crate::kernels::build::LevelBounds>) {
        self.out.set_bounds(bounds);
    }

    /// The current (moved) vertices, for checking a frame against the brute force.
    pub fn moved_mesh(&self, g: &Gpu, rest: &Mesh) -> Result<Mesh> {
        let v: Vec<[f32; 3]> = g.ctx.read(&self.moved, self.vertex_count as usize)?;
        Ok(Mesh { name: format!("{} (moved)", rest.name), positions: v, indices: rest.indices.clone() })
    }

    /// The tree of the last frame, read back.
    pub fn tree(&self, g: &Gpu) -> Result<crate::kdtree::KdTree> {
        let st = self.out.status(&g.ctx)?;
        crate::kernels::build::read_tree_buffers(
            &g.ctx,
            self.out.tree(),
            self.out.leaf_refs(),
            st.nodes,
            st.leaf_refs,
            st.valid_triangles,
        )
    }

    /// Bytes the build's outputs hold (constant across frames unless a frame overflowed).
    pub fn gpu_bytes(&self) -> u64 {
        self.out.bytes()
    }
}

/// The process's resident set size in bytes (Linux: /proc/self/statm; None elsewhere), for soak
/// runs that check nothing grows from frame to frame.
pub fn process_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = s.split_whitespace().nth(1)?.parse().ok()?;
    // the page size is 4 KiB on every Linux target this crate is built for (x86_64, aarch64 default)
    Some(pages * 4096)
}
