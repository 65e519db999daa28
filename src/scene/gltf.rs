//! glTF 2.0 input (feature `gltf`): a `.gltf` file with its buffers (files next to it or base64 data
//! URIs) or a `.glb`, as a two-level scene: each glTF mesh (its triangle primitives merged) a mesh,
//! each node that holds a mesh an instance with the node's world transform (the hierarchy's
//! matrices multiplied down from the scene's roots), and each triangle's base colour from its
//! material's `baseColorFactor` (textures are not read).
//!
//! Bad files get an `Error::Scene` naming the file and the problem: unreadable or missing buffers,
//! accessors beyond their buffer, primitives that are not triangles, meshes without positions,
//! non-affine or non-finite transforms (the last through `InstancedScene::validate`).
use super::{Instance, InstancedScene, Mesh};
use crate::{Error, Result};
use glam::{Affine3A, Mat4};
use std::path::Path;

/// Loads a `.gltf` or `.glb` file (validated).
pub fn load_gltf(path: &Path) -> Result<InstancedScene> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| Error::Scene(format!("cannot read {name}: {e}")))?;
    let s = parse_gltf(&name, &bytes, path.parent())?;
    s.validate()?;
    Ok(s)
}

/// Parses glTF bytes; external buffers are read from `dir` (None: only embedded ones are allowed).
pub fn parse_gltf(name: &str, bytes: &[u8], dir: Option<&Path>) -> Result<InstancedScene> {
    let bad = |what: String| Error::Scene(format!("{name}: {what}"));
    let g = gltf::Gltf::from_slice(bytes).map_err(|e| bad(format!("not a valid glTF file ({e})")))?;
    // the buffers' bytes, each checked against its declared length
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in g.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g
                .blob
                .clone()
                .ok_or_else(|| bad(format!("buffer {} is the GLB binary chunk, which is missing", b.index())))?,
            gltf::buffer::Source::Uri(uri) => read_uri(name, uri, dir)?,
        };
        if data.len() < b.length() {
            return Err(bad(format!("buffer {} has {} bytes but declares {}", b.index(), data.len(), b.length())));
        }
        buffers.push(data);
    }
    let mut meshes = Vec::new();
    let mut colors = Vec::new();
    for m in g.document.meshes() {
        let (mesh, c) = read_mesh(name, &m, &buffers)?;
        meshes.push(mesh);
        colors.push(c);
    }
    if colors.iter().all(|c: &Vec<[f32; 3]>| c.is_empty()) {
        colors.clear();
    } else {
        for (c, m) in colors.iter_mut().zip(&meshes) {
            if c.is_empty() {
                *c = vec![crate::render::instanced::DEFAULT_ALBEDO; m.triangle_count()];
            }
        }
    }
    // the instances: every node holding a mesh, in the default scene (or the first, or every root)
    let mut instances = Vec::new();
    let roots: Vec<gltf::Node> = match g.document.default_scene().or_else(|| g.document.scenes().next()) {
        Some(sc) => sc.nodes().collect(),
        None => {
            let children: std::collections::HashSet<usize> =
                g.document.nodes().flat_map(|n| n.children().map(|c| c.index())).collect();
            g.document.nodes().filter(|n| !children.contains(&n.index())).collect()
        }
    };
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = roots.into_iter().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    let mut visits = 0usize;
    while let Some((node, parent, depth)) = stack.pop() {
        visits += 1;
        if depth > 256 || visits > 1 << 24 {
            return Err(bad("the node hierarchy is deeper than 256 levels or has a cycle".into()));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(m) = node.mesh() {
            let r = world.row(3);
            if r != glam::Vec4::new(0.0, 0.0, 0.0, 1.0) && r.is_finite() {
                return Err(bad(format!("node {} has a projective transform (last row {r})", node.index())));
            }
            let a = Affine3A::from_mat4(world);
            instances.push(Instance::new(m.index() as u32, a));
        }
        for c in node.children() {
            stack.push((c, world, depth + 1));
        }
    }
    if meshes.is_empty() {
        return Err(bad("the file has no meshes".into()));
    }
    if instances.is_empty() {
        return Err(bad("no node of the scene holds a mesh".into()));
    }
    Ok(InstancedScene { name: name.to_string(), meshes, instances, colors })
}

/// A buffer's bytes from its URI: a base64 data URI, or a file relative to `dir`.
fn read_uri(name: &str, uri: &str, dir: Option<&Path>) -> Result<Vec<u8>> {
    use base64::Engine;
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest
            .split_once(";base64,")
            .ok_or_else(|| Error::Scene(format!("{name}: a data URI buffer that is not base64")))?;
        return base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| Error::Scene(format!("{name}: a base64 buffer that does not decode ({e})")));
    }
    let dir = dir.ok_or_else(|| Error::Scene(format!("{name}: buffer '{uri}' is an external file")))?;
    if uri.contains("..") || uri.starts_with('/') || uri.contains("://") {
        return Err(Error::Scene(format!("{name}: buffer '{uri}' is outside the file's directory")));
    }
    let p = dir.join(uri);
    std::fs::read(&p).map_err(|e| Error::Scene(format!("{name}: missing buffer '{uri}' ({}: {e})", p.display())))
}

/// Whether an accessor's elements all lie within its view and the view within the buffer.
fn accessor_in_range(a: &gltf::Accessor, buffers: &[Vec<u8>]) -> std::result::Result<(), String> {
    let v =
        a.view().ok_or_else(|| format!("accessor {} has no buffer view (sparse accessors are not read)", a.index()))?;
    let buf = buffers.get(v.buffer().index()).ok_or_else(|| format!("view {} names a missing buffer", v.index()))?;
    let elem = a.size();
    let stride = v.stride().unwrap_or(elem);
    let need = if a.count() == 0 { 0 } else { a.offset() + (a.count() - 1) * stride + elem };
    if need > v.length() || v.offset() + v.length() > buf.len() {
        return Err(format!(
            "accessor {} ({} elements of {elem} bytes) reaches beyond its buffer view or buffer",
            a.index(),
            a.count()
        ));
    }
    Ok(())
}

fn read_mesh(name: &str, m: &gltf::Mesh, buffers: &[Vec<u8>]) -> Result<(Mesh, Vec<[f32; 3]>)> {
    let bad = |what: String| Error::Scene(format!("{name}: mesh {}: {what}", m.index()));
    let mut mesh = Mesh { name: format!("{name} mesh {}", m.index()), ..Default::default() };
    let mut colors = Vec::new();
    let mut any_material = false;
    for p in m.primitives() {
        if p.mode() != gltf::mesh::Mode::Triangles {
            return Err(bad(format!("primitive {} is {:?}, not triangles", p.index(), p.mode())));
        }
        let pos =
            p.get(&gltf::Semantic::Positions).ok_or_else(|| bad(format!("primitive {} has no POSITION", p.index())))?;
        if pos.data_type() != gltf::accessor::DataType::F32 || pos.dimensions() != gltf::accessor::Dimensions::Vec3 {
            return Err(bad(format!("primitive {}'s POSITION is not float VEC3", p.index())));
        }
        accessor_in_range(&pos, buffers).map_err(bad)?;
        if let Some(ix) = p.indices() {
            accessor_in_range(&ix, buffers).map_err(bad)?;
        }
        let reader = p.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
        // the reader slices the buffers as the accessors say (checked above); a panic in it is an
        // error all the same
        let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let positions: Vec<[f32; 3]> = reader.read_positions().map(|it| it.collect()).unwrap_or_default();
            let indices: Option<Vec<u32>> = reader.read_indices().map(|i| i.into_u32().collect());
            (positions, indices)
        }));
        let (positions, indices) = read.map_err(|_| bad(format!("primitive {} could not be read", p.index())))?;
        let nv = positions.len() as u32;
        let indices = indices.unwrap_or_else(|| (0..nv).collect());
        if indices.len() % 3 != 0 {
            return Err(bad(format!("primitive {} has {} indices, not a multiple of 3", p.index(), indices.len())));
        }
        if let Some(&i) = indices.iter().find(|&&i| i >= nv) {
            return Err(bad(format!("primitive {} uses vertex {i} but has {nv} vertices", p.index())));
        }
        let part = Mesh {
            name: String::new(),
            positions,
            indices: indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        let mat = p.material();
        any_material |= mat.index().is_some();
        let f = mat.pbr_metallic_roughness().base_color_factor();
        colors.extend(std::iter::repeat_n([f[0], f[1], f[2]], part.triangle_count()));
        mesh.append(&part);
    }
    if !any_material {
        colors.clear();
    }
    Ok((mesh, colors))
}
