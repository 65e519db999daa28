//! glTF 2.0 input: files the test writes (a .gltf with its .bin, the same as a .glb), read as a
//! two-level scene (node hierarchy, a mesh instanced twice, base colours) and checked against the
//! transforms written; traced on the GPU against the f64 brute force; and bad files, each an error
//! naming the problem.
mod common;
use common::*;
use glam::{Affine3A, Quat, Vec3};
use kdtree_vk::render::instanced::{compare_instanced, GpuInstancedScene};
use kdtree_vk::render::reference::closest_hits_instanced;
use kdtree_vk::scene::gltf::{load_gltf, parse_gltf};
use kdtree_vk::BuilderKind;

/// Little-endian bytes of a cube (8 vertices, 12 triangles) then a quad (4 vertices, 2 triangles).
fn geometry() -> (Vec<u8>, [usize; 4]) {
    let mut b = Vec::new();
    let cube_v: Vec<[f32; 3]> =
        (0..8).map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32]).collect();
    let cube_i: [u16; 36] =
        [0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5];
    let quad_v: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 2.0, 0.0], [0.0, 2.0, 0.0]];
    let quad_i: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let o0 = b.len();
    cube_v.iter().flatten().for_each(|f| b.extend(f.to_le_bytes()));
    let o1 = b.len();
    cube_i.iter().for_each(|i| b.extend(i.to_le_bytes()));
    b.extend([0, 0]); // 4-byte alignment
    let o2 = b.len();
    quad_v.iter().flatten().for_each(|f| b.extend(f.to_le_bytes()));
    let o3 = b.len();
    quad_i.iter().for_each(|i| b.extend(i.to_le_bytes()));
    b.extend([0, 0]);
    (b, [o0, o1, o2, o3])
}

/// The glTF JSON: the cube under a translated parent twice (once rotated and scaled), the quad once;
/// `uri`: the buffer's (None: the GLB chunk). `edit` changes the JSON text (bad files).
fn json(len: usize, o: [usize; 4], uri: Option<&str>) -> String {
    let buffer = match uri {
        Some(u) => format!(r#"{{"byteLength": {len}, "uri": "{u}"}}"#),
        None => format!(r#"{{"byteLength": {len}}}"#),
    };
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 3]}}],
  "nodes": [
    {{"translation": [10, 0, 0], "children": [1, 2]}},
    {{"mesh": 0}},
    {{"mesh": 0, "translation": [0, 3, 0], "rotation": [0, 0.38268343, 0, 0.9238795], "scale": [2, 1, 0.5]}},
    {{"mesh": 1, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, -4,0,-2,1]}}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 2}}, "indices": 3, "material": 1, "mode": 4}}]}}
  ],
  "materials": [
    {{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.1, 0.1, 1.0]}}}},
    {{"pbrMetallicRoughness": {{"baseColorFactor": [0.1, 0.7, 0.2, 1.0]}}}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [0,0,0], "max": [1,1,1]}},
    {{"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}},
    {{"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [2,2,0]}},
    {{"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}}
  ],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": {}, "byteLength": {}}},
    {{"buffer": 0, "byteOffset": {}, "byteLength": 72}},
    {{"buffer": 0, "byteOffset": {}, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": {}, "byteLength": 12}}
  ],
  "buffers": [{buffer}]
}}"#,
        o[0],
        o[1] - o[0],
        o[1],
        o[2],
        o[3]
    )
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend(0x4654_6C67u32.to_le_bytes());
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(&j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(&b);
    out
}

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("kdtree-gltf-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_gltf_file_and_its_glb_give_the_hierarchys_instances_and_colours() {
    let (bin, o) = geometry();
    let dir = tmpdir("ok");
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    std::fs::write(dir.join("scene.gltf"), json(bin.len(), o, Some("scene.bin"))).unwrap();
    std::fs::write(dir.join("scene.glb"), glb(&json(bin.len(), o, None), &bin)).unwrap();
    for f in ["scene.gltf", "scene.glb"] {
        let s = load_gltf(&dir.join(f)).unwrap();
        assert_eq!((s.meshes.len(), s.instances.len()), (2, 3), "{f}");
        assert_eq!(s.meshes[0].triangle_count(), 12);
        assert_eq!(s.colors[1][0], [0.1, 0.7, 0.2]);
        // the transforms as written: the parent's translation times each child's own
        let want = [
            Affine3A::from_translation(Vec3::new(10.0, 0.0, 0.0)),
            Affine3A::from_translation(Vec3::new(10.0, 0.0, 0.0))
                * Affine3A::from_scale_rotation_translation(
                    Vec3::new(2.0, 1.0, 0.5),
                    Quat::from_xyzw(0.0, 0.382_683_43, 0.0, 0.923_879_5),
                    Vec3::new(0.0, 3.0, 0.0),
                ),
            Affine3A::from_translation(Vec3::new(-4.0, 0.0, -2.0)),
        ];
        for w in &want {
            let found = s.instances.iter().any(|i| {
                let p = Vec3::new(1.0, 1.0, 1.0);
                (i.transform.transform_point3(p) - w.transform_point3(p)).length() < 1e-5
            });
            assert!(found, "{f}: no instance with the transform {w:?}: {:?}", s.instances);
        }
        assert_eq!(s.instances.iter().filter(|i| i.mesh == 0).count(), 2, "the cube is instanced twice");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_gltf_scene_traces_as_the_f64_brute_force_says() {
    let Some(g) = gpu() else { return };
    let (bin, o) = geometry();
    let s = parse_gltf("scene.glb", &glb(&json(bin.len(), o, None), &bin), None).unwrap();
    s.validate().unwrap();
    let mut gs = GpuInstancedScene::new(&g, &s, BuilderKind::Gpu).unwrap();
    let cam = kdtree_vk::scene::Camera::frame(&s.bounds(), 50.0, 1.0);
    let (rays, _) = kdtree_vk::render::camera_rays(&cam, 64, 64);
    let (hits, _) = gs.trace(&g, &rays, 0, u32::MAX).unwrap();
    let v = compare_instanced(&hits, &closest_hits_instanced(&s, &rays, 0, u32::MAX), false);
    assert_eq!(v.report.mismatches, 0, "{:?}", v.report.examples);
    assert!(v.report.hits > 40, "only {} hits", v.report.hits);
    let img = gs.render(&g, &cam, Vec3::new(0.0, 10.0, 10.0), 64, 64).unwrap();
    // the quad's green and the cubes' red both show
    let px: Vec<&[u8]> = img.rgba.chunks_exact(4).collect();
    assert!(px.iter().any(|p| p[1] > 2 * p[0] && p[1] > 60), "no green pixel");
    assert!(px.iter().any(|p| p[0] > 2 * p[1] && p[0] > 60), "no red pixel");
}

#[test]
fn bad_gltf_files_are_errors_naming_the_problem() {
    let (bin, o) = geometry();
    let good = json(bin.len(), o, Some("scene.bin"));
    let dir = tmpdir("bad");
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    let case = |text: &str, want: &str| {
        let p = dir.join("case.gltf");
        std::fs::write(&p, text).unwrap();
        let e = load_gltf(&p).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(want), "wanted '{want}' in: {e}");
    };
    case(&good.replace("scene.bin", "missing.bin"), "missing buffer 'missing.bin'");
    case(&good.replace(r#""count": 36"#, r#""count": 3600"#), "reaches beyond its buffer view");
    case(&good.replace(r#""mode": 4"#, r#""mode": 1"#), "not triangles");
    case(&good.replace(r#""translation": [10, 0, 0]"#, r#""translation": [1e39, 0, 0]"#), "non-finite transform");
    case(&good.replace(r#""byteLength": 12}"#, r#""byteLength": 12000}"#), "beyond");
    case("{ not json", "not a valid glTF file");
    let e = load_gltf(&dir.join("nothing-here.gltf")).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("cannot read"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
