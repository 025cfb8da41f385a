//! Reading a collision mesh file (STL binary or ASCII, OBJ) into a triangle soup.
//!
//! Only what the collision model needs is kept: vertex positions (scaled, in the mesh's own
//! frame) and triangles. Every failure names the file and says what is wrong with it.

use std::io::{BufReader, Cursor};
use std::path::Path;

use crate::error::{CoreError, CoreResult};
use crate::math::{is_valid_point, Point3};

/// Vertices and triangles of one mesh file, scaled.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions in the mesh frame (m, after `scale`).
    pub vertices: Vec<Point3>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// A [`CoreError::RobotFile`] naming `file`, `element` and what went wrong.
pub(crate) fn file_err(
    file: &Path,
    element: impl Into<String>,
    reason: impl Into<String>,
) -> CoreError {
    CoreError::RobotFile {
        file: file.display().to_string(),
        element: element.into(),
        reason: reason.into(),
    }
}

/// Reads `path` (`.stl` or `.obj`, case-insensitive), multiplying coordinates by `scale`.
///
/// `element` names the URDF element that referenced the file, for error messages. A missing
/// or unreadable file, a truncated or malformed STL, an OBJ whose faces name missing
/// vertices, a mesh with no triangles or a non-finite coordinate is a
/// [`CoreError::RobotFile`]. Non-manifold or open meshes are accepted: a convex hull needs
/// only the vertices.
pub fn load_mesh(path: &Path, scale: [f64; 3], element: &str) -> CoreResult<TriangleMesh> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = std::fs::read(path)
        .map_err(|e| file_err(path, element, format!("cannot read the mesh file: {e}")))?;
    let mesh = match ext.as_deref() {
        Some("stl") => read_stl(path, element, &bytes)?,
        Some("obj") => read_obj(path, element, &bytes)?,
        other => {
            return Err(file_err(
                path,
                element,
                format!(
                    "unsupported mesh format {:?}: use .stl (binary or ASCII) or .obj (.dae is a visual format)",
                    other.unwrap_or("")
                ),
            ))
        }
    };
    finish(path, element, mesh, scale)
}

fn read_stl(path: &Path, element: &str, bytes: &[u8]) -> CoreResult<TriangleMesh> {
    // A binary STL states its triangle count; stl_io trusts it, so check the length first to
    // give "truncated" rather than a generic read error.
    let looks_ascii = bytes.starts_with(b"solid") && !binary_length_matches(bytes);
    if !looks_ascii && bytes.len() >= 84 && !binary_length_matches(bytes) {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
        return Err(file_err(
            path,
            element,
            format!(
                "truncated binary STL: the header states {n} triangles ({} bytes) but the file has {} bytes",
                84 + 50 * u64::from(n),
                bytes.len()
            ),
        ));
    }
    let mut cursor = Cursor::new(bytes);
    let indexed = stl_io::read_stl(&mut cursor)
        .map_err(|e| file_err(path, element, format!("malformed STL: {e}")))?;
    let vertices = indexed
        .vertices
        .iter()
        .map(|v| Point3::new(f64::from(v.0[0]), f64::from(v.0[1]), f64::from(v.0[2])))
        .collect();
    let mut triangles = Vec::with_capacity(indexed.faces.len());
    for f in &indexed.faces {
        let [a, b, c] = f.vertices;
        let idx = |i: usize| u32::try_from(i).unwrap_or(u32::MAX);
        triangles.push([idx(a), idx(b), idx(c)]);
    }
    Ok(TriangleMesh {
        vertices,
        triangles,
    })
}

/// True when `bytes` has exactly the length a binary STL with its stated count has.
fn binary_length_matches(bytes: &[u8]) -> bool {
    if bytes.len() < 84 {
        return false;
    }
    let n = u64::from(u32::from_le_bytes([
        bytes[80], bytes[81], bytes[82], bytes[83],
    ]));
    bytes.len() as u64 == 84 + 50 * n
}

fn read_obj(path: &Path, element: &str, bytes: &[u8]) -> CoreResult<TriangleMesh> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ..Default::default()
    };
    let mut reader = BufReader::new(Cursor::new(bytes));
    // Materials are irrelevant to collisions: never open .mtl files.
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::GenericFailure)
    })
    .map_err(|e| file_err(path, element, format!("malformed OBJ: {e}")))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in &models {
        let base = u32::try_from(vertices.len()).unwrap_or(u32::MAX);
        let n = m.mesh.positions.len() / 3;
        for p in m.mesh.positions.chunks_exact(3) {
            vertices.push(Point3::new(p[0], p[1], p[2]));
        }
        for t in m.mesh.indices.chunks_exact(3) {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= n) {
                return Err(file_err(
                    path,
                    element,
                    format!(
                        "OBJ object '{}' has a face naming vertex {bad} of {n}",
                        m.name
                    ),
                ));
            }
            triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    Ok(TriangleMesh {
        vertices,
        triangles,
    })
}

fn finish(
    path: &Path,
    element: &str,
    mut mesh: TriangleMesh,
    scale: [f64; 3],
) -> CoreResult<TriangleMesh> {
    if !scale.iter().all(|s| s.is_finite() && *s != 0.0) {
        return Err(file_err(
            path,
            element,
            format!("mesh scale {scale:?} must be finite and non-zero"),
        ));
    }
    if mesh.triangles.is_empty() {
        return Err(file_err(path, element, "the mesh has no triangles"));
    }
    for p in &mut mesh.vertices {
        *p = Point3::new(p.x * scale[0], p.y * scale[1], p.z * scale[2]);
    }
    if let Some(i) = mesh.vertices.iter().position(|p| !is_valid_point(p)) {
        return Err(file_err(
            path,
            element,
            format!("vertex {i} = {:?} is not finite", mesh.vertices[i]),
        ));
    }
    Ok(mesh)
}
