//! Wavefront OBJ (and gzip-compressed `.obj.gz`) through tobj: positions and faces (polygons are
//! triangulated by tobj), and with `load_obj_colors` each triangle's MTL diffuse colour (`Kd`; a
//! missing or unreadable `.mtl` leaves the default colour).
//! Every failure is an `Error::Scene` naming the file and the problem.
use super::Mesh;
use crate::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Loads an OBJ or .obj.gz file (not yet validated).
pub fn load_obj(path: &Path) -> Result<Mesh> {
    Ok(load_obj_with(path, false)?.0)
}

/// The same with each triangle's diffuse colour (`Kd`) from the file's MTL libraries next to it:
/// empty when no face has a material with one.
pub fn load_obj_colors(path: &Path) -> Result<(Mesh, Vec<[f32; 3]>)> {
    load_obj_with(path, true)
}

fn load_obj_with(path: &Path, colors: bool) -> Result<(Mesh, Vec<[f32; 3]>)> {
    let name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::Scene(format!("cannot read {name}: {e}")))?;
    if meta.is_dir() {
        return Err(Error::Scene(format!("cannot read {name}: it is a directory, not an OBJ file")));
    }
    let raw = std::fs::read(path).map_err(|e| Error::Scene(format!("cannot read {name}: {e}")))?;
    let gz = path.to_string_lossy().ends_with(".gz") || raw.starts_with(&[0x1f, 0x8b]);
    let bytes = if gz {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(&raw[..])
            .read_to_end(&mut out)
            .map_err(|e| Error::Scene(format!("cannot read {name}: broken or truncated gzip data ({e})")))?;
        out
    } else {
        raw
    };
    let dir = path.parent().map(Path::to_path_buf);
    parse(&name, &bytes, dir.as_deref().filter(|_| colors))
}

/// Parses OBJ text already in memory; `name` is used in messages.
pub fn parse_obj(name: &str, bytes: &[u8]) -> Result<Mesh> {
    Ok(parse(name, bytes, None)?.0)
}

/// `mtl_dir`: where the MTL libraries are read from (None: materials are not read).
fn parse(name: &str, bytes: &[u8], mtl_dir: Option<&Path>) -> Result<(Mesh, Vec<[f32; 3]>)> {
    if bytes.is_empty() {
        return Err(Error::Scene(format!("{name}: the file is empty")));
    }
    if bytes.contains(&0) || std::str::from_utf8(bytes).is_err() {
        return Err(Error::Scene(format!("{name}: not an OBJ file (binary data, not text)")));
    }
    let (nv, nf) = check_faces(name, bytes)?;
    if nf == 0 {
        return Err(Error::Scene(if nv == 0 {
            format!("{name}: the mesh is empty (no vertices and no faces)")
        } else {
            format!("{name}: the mesh has {nv} vertices but no triangles (no 'f' lines with three or more vertices)")
        }));
    }
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    let mut reader = std::io::BufReader::new(bytes);
    // tobj is not trusted with hostile input: a panic inside it becomes an error.
    let res = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut reader, &opts, |p| {
            let dir = mtl_dir.ok_or(tobj::LoadError::OpenFileFailed)?;
            let f = std::fs::File::open(dir.join(p)).map_err(|_| tobj::LoadError::OpenFileFailed)?;
            tobj::load_mtl_buf(&mut std::io::BufReader::new(f))
        })
    }));
    let (models, materials) = match res {
        Ok(Ok(m)) => m,
        Ok(Err(e)) => return Err(Error::Scene(format!("{name}: not a valid OBJ file ({e})"))),
        Err(_) => return Err(Error::Scene(format!("{name}: not a valid OBJ file (the parser gave up)"))),
    };
    let materials = materials.unwrap_or_default();
    let mut colors: Vec<[f32; 3]> = Vec::new();
    let mut any_color = false;
    let mut mesh = Mesh { name: name.to_string(), ..Default::default() };
    for m in &models {
        let kd = m.mesh.material_id.and_then(|i| materials.get(i)).and_then(|mat| mat.diffuse);
        any_color |= kd.is_some();
        let kd = kd.filter(|c| c.iter().all(|x| x.is_finite())).unwrap_or(crate::render::instanced::DEFAULT_ALBEDO);
        colors.extend(std::iter::repeat_n(kd, m.mesh.indices.len() / 3));
        let p = &m.mesh.positions;
        if p.len() % 3 != 0 || m.mesh.indices.len() % 3 != 0 {
            return Err(Error::Scene(format!("{name}: malformed mesh '{}'", m.name)));
        }
        let nv = p.len() / 3;
        let part = Mesh {
            name: String::new(),
            positions: p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            indices: m.mesh.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        };
        if let Some(bad) = part.indices.iter().flatten().find(|&&i| i as usize >= nv) {
            return Err(Error::Scene(format!(
                "{name}: a face uses vertex index {} but there are only {nv} vertices",
                *bad as u64 + 1
            )));
        }
        mesh.append(&part);
    }
    if !any_color || mtl_dir.is_none() {
        colors.clear();
    }
    Ok((mesh, colors))
}

/// Checks what tobj would silently accept or mangle: face indices of zero, out of range (positive or
/// negative), non-numeric, and faces with fewer than three vertices. Reports the line.
fn check_faces(name: &str, bytes: &[u8]) -> Result<(usize, usize)> {
    let text = std::str::from_utf8(bytes).expect("checked utf-8");
    let total_v = text.lines().filter(|l| l.split_whitespace().next() == Some("v")).count() as i64;
    let mut nv: i64 = 0;
    let mut nf = 0usize;
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<_> = it.take(3).collect();
                if c.len() < 3 {
                    return Err(Error::Scene(format!("{name}:{}: vertex with fewer than three coordinates", ln + 1)));
                }
                for s in &c {
                    match s.parse::<f32>() {
                        Ok(v) if v.is_finite() => {}
                        Ok(_) => {
                            return Err(Error::Scene(format!(
                                "{name}:{}: vertex {} has a non-finite coordinate '{s}'",
                                ln + 1,
                                nv + 1
                            )))
                        }
                        Err(_) => {
                            return Err(Error::Scene(format!(
                                "{name}:{}: vertex {} has a coordinate that is not a number: '{s}'",
                                ln + 1,
                                nv + 1
                            )))
                        }
                    }
                }
                nv += 1;
            }
            Some("f") => {
                let mut count = 0;
                for tok in it {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| Error::Scene(format!("{name}:{}: face vertex '{tok}' is not an index", ln + 1)))?;
                    if i == 0 {
                        return Err(Error::Scene(format!(
                            "{name}:{}: face index 0 is out of range (OBJ indices start at 1)",
                            ln + 1
                        )));
                    }
                    if i < 0 && nv + 1 + i < 1 {
                        return Err(Error::Scene(format!(
                            "{name}:{}: face index {i} is out of range (only {nv} vertices defined before it)",
                            ln + 1
                        )));
                    }
                    if i > total_v {
                        return Err(Error::Scene(format!(
                            "{name}:{}: face index {i} is out of range (the file has {total_v} vertices)",
                            ln + 1
                        )));
                    }
                    count += 1;
                }
                if count < 3 {
                    return Err(Error::Scene(format!(
                        "{name}:{}: face with {count} vertices (a face needs at least three)",
                        ln + 1
                    )));
                }
                nf += 1;
            }
            _ => {}
        }
    }
    Ok((nv as usize, nf))
}
