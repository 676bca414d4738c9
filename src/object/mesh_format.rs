//! Mesh files read into a [`RawMesh`]: Wavefront OBJ, OFF, and STL (ASCII
//! and binary). Pure parsers: text or bytes in, no file access.
//!
//! The parsers check syntax only. Whether the faces bound a closed solid is
//! decided by [`super::space::PolyhedralObject::new`] (and what solid they
//! bound otherwise by [`super::space::PolyhedralObject::repaired`]), which
//! name faces and vertices by their 0-based index in the [`RawMesh`]: the
//! order of `f` lines (OBJ), of face lines (OFF) or of facets (STL), and
//! the order of `v` lines, vertex lines or, for STL, of first appearance
//! after welding.
//!
//! Line numbers in errors count from 1, and blank and comment lines count.

use std::collections::HashMap;

/// A mesh as read from a file: vertex coordinates, and faces as 0-based
/// vertex indices in the order the file lists them. Nothing is validated:
/// indices may be out of range, coordinates non-finite, faces degenerate.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    pub vertices: Vec<[f64; 3]>,
    pub faces: Vec<Vec<usize>>,
}

/// What is wrong with a mesh file, and where: a line number (from 1) for the
/// text formats, a triangle index (from 0) and byte offset for binary STL.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FormatError {
    #[error("line {line}: {token:?} is not a number")]
    BadNumber { line: usize, token: String },
    #[error("line {line}: a vertex needs 3 coordinates, found {found}")]
    TooFewCoordinates { line: usize, found: usize },
    #[error("line {line}: face entry {token:?} is not a vertex index")]
    BadFaceEntry { line: usize, token: String },
    #[error("line {line}: OBJ vertex indices start at 1; 0 is not an index")]
    ZeroIndex { line: usize },
    #[error("line {line}: vertex index {index} is past the last vertex (the file has {vertices})")]
    IndexPastEnd {
        line: usize,
        index: usize,
        vertices: usize,
    },
    #[error(
        "line {line}: relative index {index} points before the first vertex ({defined} vertices defined so far)"
    )]
    RelativeIndexBeforeStart {
        line: usize,
        index: i64,
        defined: usize,
    },
    #[error("line {line}: unknown OBJ statement {keyword:?}")]
    UnknownKeyword { line: usize, keyword: String },
    #[error("line {line}: OBJ free-form geometry ({keyword:?}) is not supported; export polygons")]
    FreeForm { line: usize, keyword: String },
    #[error("line {line}: expected the OFF header, found {found:?}")]
    MissingOffHeader { line: usize, found: String },
    #[error("line {line}: unsupported OFF variant {header:?} (only 3-D text OFF is read)")]
    UnsupportedOffHeader { line: usize, header: String },
    #[error("line {line}: expected the OFF counts `vertices faces [edges]`, found {found:?}")]
    BadOffCounts { line: usize, found: String },
    #[error("line {line}: face declares {declared} vertices but lists {found}")]
    BadFaceSize {
        line: usize,
        declared: usize,
        found: usize,
    },
    #[error("line {line}: data after the last declared face")]
    TrailingData { line: usize },
    #[error("input ends after line {line}; expected {expected}")]
    UnexpectedEnd { line: usize, expected: String },
    #[error("line {line}: expected {expected}, found {found:?}")]
    Expected {
        line: usize,
        expected: &'static str,
        found: String,
    },
    #[error("line {line}: STL vertex has a non-finite coordinate")]
    AsciiStlNonFinite { line: usize },
    #[error("binary STL triangle {triangle}: non-finite coordinate at byte offset {offset}")]
    BinaryStlNonFinite { triangle: usize, offset: usize },
    #[error(
        "not an STL file: {len} bytes do not start with `solid` (ASCII STL), and a binary STL declaring {count} triangles has {expected} bytes"
    )]
    StlSize {
        len: usize,
        count: u32,
        expected: u64,
    },
    #[error("not an STL file: {len} bytes, no `solid` header, too short for binary STL (84 bytes at least)")]
    StlTooShort { len: usize },
    #[error("{name}: unknown mesh file extension {extension:?} (expected .obj, .off or .stl)")]
    UnknownExtension { name: String, extension: String },
}

/// Reads a mesh, choosing the format by the extension of `name` (`.obj`,
/// `.off` or `.stl`, any case). Text formats are decoded as UTF-8, with
/// invalid bytes replaced (they can only matter inside comments and names).
pub fn parse_by_extension(name: &str, bytes: &[u8]) -> Result<RawMesh, FormatError> {
    let file = name.rsplit(['/', '\\']).next().unwrap_or(name);
    let extension = file.rsplit_once('.').map_or("", |(_, e)| e);
    match extension.to_ascii_lowercase().as_str() {
        "obj" => parse_obj(&String::from_utf8_lossy(bytes)),
        "off" => parse_off(&String::from_utf8_lossy(bytes)),
        "stl" => parse_stl(bytes),
        _ => Err(FormatError::UnknownExtension {
            name: name.to_string(),
            extension: extension.to_string(),
        }),
    }
}

/// The non-blank lines of `text` with `#` comments removed, trimmed, each
/// with its line number (from 1).
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.find('#').map_or(l, |k| &l[..k]).trim();
        (!l.is_empty()).then_some((i + 1, l))
    })
}

fn number(line: usize, token: &str) -> Result<f64, FormatError> {
    token.parse().map_err(|_| FormatError::BadNumber {
        line,
        token: token.to_string(),
    })
}

/// The first three of a vertex line's numbers; every token must be a number.
fn coordinates<'a>(
    line: usize,
    tokens: impl Iterator<Item = &'a str>,
) -> Result<[f64; 3], FormatError> {
    let nums = tokens
        .map(|t| number(line, t))
        .collect::<Result<Vec<f64>, _>>()?;
    match nums[..] {
        [x, y, z, ..] => Ok([x, y, z]),
        _ => Err(FormatError::TooFewCoordinates {
            line,
            found: nums.len(),
        }),
    }
}

/// OBJ statements that carry no polyhedral geometry and are skipped.
const OBJ_IGNORED: &[&str] = &[
    "vt",
    "vn",
    "vp",
    "g",
    "o",
    "s",
    "mg",
    "usemtl",
    "mtllib",
    "usemap",
    "maplib",
    "lod",
    "bevel",
    "c_interp",
    "d_interp",
    "shadow_obj",
    "trace_obj",
    "l",
    "p",
];

/// OBJ free-form (curve and surface) statements, which are rejected.
const OBJ_FREE_FORM: &[&str] = &[
    "cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp",
    "end", "con",
];

/// Reads Wavefront OBJ text: `v x y z` lines (further numbers, a weight or
/// a colour, are ignored) and `f` lines whose entries are `v`, `v/vt`,
/// `v/vt/vn` or `v//vn` with 1-based indices, or negative indices counting
/// back from the last vertex defined so far (`-1` is the latest). Texture
/// coordinates, normals, groups, objects, smoothing, materials, lines,
/// points and `#` comments are ignored; free-form geometry and unknown
/// statements are errors.
///
/// Positive indices are not range-checked here (the mesh check does that);
/// negative ones must point at a vertex already defined.
pub fn parse_obj(text: &str) -> Result<RawMesh, FormatError> {
    let mut mesh = RawMesh::default();
    // Each face's line, for an index past the file's last vertex.
    let mut face_lines = Vec::new();
    for (line, content) in content_lines(text) {
        let mut tokens = content.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            "v" => mesh.vertices.push(coordinates(line, tokens)?),
            "f" => {
                let defined = mesh.vertices.len();
                let face = tokens
                    .map(|t| obj_index(line, t, defined))
                    .collect::<Result<Vec<usize>, _>>()?;
                mesh.faces.push(face);
                face_lines.push(line);
            }
            k if OBJ_IGNORED.contains(&k) => {}
            k if OBJ_FREE_FORM.contains(&k) => {
                return Err(FormatError::FreeForm {
                    line,
                    keyword: k.to_string(),
                })
            }
            k => {
                return Err(FormatError::UnknownKeyword {
                    line,
                    keyword: k.to_string(),
                })
            }
        }
    }
    let vertices = mesh.vertices.len();
    for (face, &line) in mesh.faces.iter().zip(&face_lines) {
        if let Some(&i) = face.iter().find(|&&i| i >= vertices) {
            return Err(FormatError::IndexPastEnd {
                line,
                index: i + 1,
                vertices,
            });
        }
    }
    Ok(mesh)
}

/// The 0-based vertex index of one OBJ face entry, with `defined` vertices
/// read so far.
fn obj_index(line: usize, token: &str, defined: usize) -> Result<usize, FormatError> {
    let bad = || FormatError::BadFaceEntry {
        line,
        token: token.to_string(),
    };
    let mut parts = token.split('/');
    let first = parts.next().unwrap_or("");
    let rest: Vec<&str> = parts.collect();
    if rest.len() > 2
        || rest
            .iter()
            .any(|p| !p.is_empty() && p.parse::<i64>().is_err())
    {
        return Err(bad());
    }
    let index: i64 = first.parse().map_err(|_| bad())?;
    if index == 0 {
        return Err(FormatError::ZeroIndex { line });
    }
    if index > 0 {
        return usize::try_from(index - 1).map_err(|_| bad());
    }
    let back = usize::try_from(index.unsigned_abs()).map_err(|_| bad())?;
    if back > defined {
        return Err(FormatError::RelativeIndexBeforeStart {
            line,
            index,
            defined,
        });
    }
    Ok(defined - back)
}

/// Allocation cap for counts read from a file, so a bogus count cannot
/// reserve gigabytes before the data runs out.
const RESERVE_CAP: usize = 1 << 16;

/// Reads OFF text: the header `OFF` (also `COFF`, `NOFF`, `STOFF` and their
/// combinations: per-vertex extras after x y z are ignored), the counts
/// `vertices faces [edges]` (on the header line or the next), one vertex per
/// line, then one face per line as `k i0 … ik-1` with 0-based indices
/// (further values, a colour, are ignored). `#` starts a comment. Data after
/// the last face is an error, so a wrong count does not pass silently.
pub fn parse_off(text: &str) -> Result<RawMesh, FormatError> {
    let last_line = text.lines().count();
    let end = |expected: String| FormatError::UnexpectedEnd {
        line: last_line,
        expected,
    };
    let mut lines = content_lines(text);
    let (header_line, header) = lines
        .next()
        .ok_or_else(|| end("the OFF header".to_string()))?;
    let mut tokens = header.split_whitespace();
    let keyword = tokens.next().unwrap_or("");
    check_off_keyword(header_line, keyword, header)?;
    let rest: Vec<&str> = tokens.collect();
    if rest
        .first()
        .is_some_and(|t| t.eq_ignore_ascii_case("BINARY"))
    {
        return Err(FormatError::UnsupportedOffHeader {
            line: header_line,
            header: header.to_string(),
        });
    }
    let (count_line, counts) = if rest.is_empty() {
        let (l, c) = lines
            .next()
            .ok_or_else(|| end("the OFF counts line".to_string()))?;
        (l, c)
    } else {
        (header_line, header[keyword.len()..].trim())
    };
    let bad_counts = || FormatError::BadOffCounts {
        line: count_line,
        found: counts.to_string(),
    };
    let numbers = counts
        .split_whitespace()
        .map(|t| t.parse::<usize>().map_err(|_| bad_counts()))
        .collect::<Result<Vec<usize>, _>>()?;
    let (nv, nf) = match numbers[..] {
        [nv, nf] | [nv, nf, _] => (nv, nf),
        _ => return Err(bad_counts()),
    };
    let mut mesh = RawMesh {
        vertices: Vec::with_capacity(nv.min(RESERVE_CAP)),
        faces: Vec::with_capacity(nf.min(RESERVE_CAP)),
    };
    for i in 0..nv {
        let (line, content) = lines
            .next()
            .ok_or_else(|| end(format!("vertex {i} of {nv}")))?;
        let tokens: Vec<&str> = content.split_whitespace().collect();
        mesh.vertices
            .push(coordinates(line, tokens.iter().take(3).copied())?);
    }
    for i in 0..nf {
        let (line, content) = lines
            .next()
            .ok_or_else(|| end(format!("face {i} of {nf}")))?;
        let tokens: Vec<&str> = content.split_whitespace().collect();
        let entry = |t: &str| {
            t.parse::<usize>().map_err(|_| FormatError::BadFaceEntry {
                line,
                token: t.to_string(),
            })
        };
        // A content line has at least one token.
        let (first, listed) = tokens.split_first().unwrap_or((&"", &[]));
        let declared = entry(first)?;
        if listed.len() < declared {
            return Err(FormatError::BadFaceSize {
                line,
                declared,
                found: listed.len(),
            });
        }
        let face = listed[..declared]
            .iter()
            .map(|t| entry(t))
            .collect::<Result<Vec<usize>, _>>()?;
        mesh.faces.push(face);
    }
    if let Some((line, _)) = lines.next() {
        return Err(FormatError::TrailingData { line });
    }
    Ok(mesh)
}

/// Accepts `[ST][C][N]OFF`; rejects the 4-D and n-D variants.
fn check_off_keyword(line: usize, keyword: &str, header: &str) -> Result<(), FormatError> {
    let mut k = keyword;
    for prefix in ["ST", "C", "N"] {
        k = k.strip_prefix(prefix).unwrap_or(k);
    }
    if k == "OFF" {
        Ok(())
    } else if keyword.ends_with("OFF") {
        Err(FormatError::UnsupportedOffHeader {
            line,
            header: header.to_string(),
        })
    } else {
        Err(FormatError::MissingOffHeader {
            line,
            found: header.to_string(),
        })
    }
}

/// Merges vertices with equal coordinates (bit-identical, except that −0
/// and +0 are the same) into one, numbered by first appearance.
#[derive(Default)]
struct Welder {
    index: HashMap<[u64; 3], usize>,
    vertices: Vec<[f64; 3]>,
}

impl Welder {
    fn add(&mut self, p: [f64; 3]) -> usize {
        // Adding +0 turns −0 into +0 and changes nothing else.
        let p = p.map(|c| c + 0.0);
        let next = self.vertices.len();
        let i = *self.index.entry(p.map(f64::to_bits)).or_insert(next);
        if i == next {
            self.vertices.push(p);
        }
        i
    }
}

/// The triangle count of a binary STL, when the size is exactly
/// 84 + 50 × count.
fn binary_stl_count(bytes: &[u8]) -> Option<u32> {
    let count = u32::from_le_bytes(bytes.get(80..84)?.try_into().ok()?);
    (bytes.len() as u64 == 84 + 50 * u64::from(count)).then_some(count)
}

/// Reads STL, binary or ASCII. The file is binary when its size is exactly
/// 84 + 50 × (the little-endian u32 at byte 80), even if its header starts
/// with `solid`; otherwise it must be ASCII: `solid [name]`, then facets
/// `facet normal nx ny nz / outer loop / vertex x y z` ×3 `/ endloop /
/// endfacet`, then `endsolid [name]` (several solids may follow one
/// another; keywords in any case). Stored normals are ignored. Vertices
/// with equal coordinates are welded into one vertex (numbered by first
/// appearance), each facet becoming a face of three indices. Non-finite
/// coordinates are rejected here, naming the line or triangle.
///
/// A file that starts with `solid` but does not parse as ASCII and holds
/// NUL bytes is reported as a binary STL of the wrong size.
pub fn parse_stl(bytes: &[u8]) -> Result<RawMesh, FormatError> {
    if let Some(count) = binary_stl_count(bytes) {
        return parse_binary_stl(bytes, count);
    }
    let size_error = || match bytes.get(80..84) {
        Some(c) => {
            let count = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
            FormatError::StlSize {
                len: bytes.len(),
                count,
                expected: 84 + 50 * u64::from(count),
            }
        }
        None => FormatError::StlTooShort { len: bytes.len() },
    };
    let text = String::from_utf8_lossy(bytes);
    let starts_solid = text
        .trim_start()
        .get(..5)
        .is_some_and(|s| s.eq_ignore_ascii_case("solid"));
    if !starts_solid {
        return Err(size_error());
    }
    parse_ascii_stl(&text).map_err(|e| {
        if bytes.len() >= 84 && bytes.contains(&0) {
            size_error()
        } else {
            e
        }
    })
}

fn parse_binary_stl(bytes: &[u8], count: u32) -> Result<RawMesh, FormatError> {
    let mut welder = Welder::default();
    let mut faces = Vec::with_capacity(count as usize);
    for (triangle, record) in bytes[84..].chunks_exact(50).enumerate() {
        let mut face = Vec::with_capacity(3);
        for v in 0..3 {
            let mut p = [0.0; 3];
            for (c, slot) in p.iter_mut().enumerate() {
                let at = 12 + 12 * v + 4 * c;
                let x = f32::from_le_bytes([
                    record[at],
                    record[at + 1],
                    record[at + 2],
                    record[at + 3],
                ]);
                if !x.is_finite() {
                    return Err(FormatError::BinaryStlNonFinite {
                        triangle,
                        offset: 84 + 50 * triangle + at,
                    });
                }
                *slot = f64::from(x);
            }
            face.push(welder.add(p));
        }
        faces.push(face);
    }
    Ok(RawMesh {
        vertices: welder.vertices,
        faces,
    })
}

/// Whitespace-separated tokens with their line numbers.
struct Tokens<'a> {
    tokens: Vec<(usize, &'a str)>,
    at: usize,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        let tokens = text
            .lines()
            .enumerate()
            .flat_map(|(i, l)| l.split_whitespace().map(move |t| (i + 1, t)))
            .collect();
        Tokens {
            tokens,
            at: 0,
            last_line: text.lines().count(),
        }
    }

    fn next(&mut self, expected: &'static str) -> Result<(usize, &'a str), FormatError> {
        let t = self
            .tokens
            .get(self.at)
            .copied()
            .ok_or_else(|| FormatError::UnexpectedEnd {
                line: self.last_line,
                expected: expected.to_string(),
            })?;
        self.at += 1;
        Ok(t)
    }

    fn keyword(&mut self, keyword: &'static str) -> Result<usize, FormatError> {
        let (line, t) = self.next(keyword)?;
        if t.eq_ignore_ascii_case(keyword) {
            Ok(line)
        } else {
            Err(FormatError::Expected {
                line,
                expected: keyword,
                found: t.to_string(),
            })
        }
    }

    fn number(&mut self) -> Result<(usize, f64), FormatError> {
        let (line, t) = self.next("a number")?;
        Ok((line, number(line, t)?))
    }

    /// Skips the rest of `line` (a solid's name).
    fn skip_line(&mut self, line: usize) {
        while self.tokens.get(self.at).is_some_and(|t| t.0 == line) {
            self.at += 1;
        }
    }

    fn done(&self) -> bool {
        self.at >= self.tokens.len()
    }
}

fn parse_ascii_stl(text: &str) -> Result<RawMesh, FormatError> {
    let mut tokens = Tokens::new(text);
    let mut welder = Welder::default();
    let mut faces = Vec::new();
    let line = tokens.keyword("solid")?;
    tokens.skip_line(line);
    loop {
        let (line, t) = tokens.next("facet or endsolid")?;
        if t.eq_ignore_ascii_case("facet") {
            tokens.keyword("normal")?;
            for _ in 0..3 {
                tokens.number()?;
            }
            tokens.keyword("outer")?;
            tokens.keyword("loop")?;
            let mut face = Vec::with_capacity(3);
            for _ in 0..3 {
                let line = tokens.keyword("vertex")?;
                let mut p = [0.0; 3];
                for slot in &mut p {
                    *slot = tokens.number()?.1;
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(FormatError::AsciiStlNonFinite { line });
                }
                face.push(welder.add(p));
            }
            tokens.keyword("endloop")?;
            tokens.keyword("endfacet")?;
            faces.push(face);
        } else if t.eq_ignore_ascii_case("endsolid") {
            tokens.skip_line(line);
            if tokens.done() {
                break;
            }
            let line = tokens.keyword("solid")?;
            tokens.skip_line(line);
        } else {
            return Err(FormatError::Expected {
                line,
                expected: "facet or endsolid",
                found: t.to_string(),
            });
        }
    }
    Ok(RawMesh {
        vertices: welder.vertices,
        faces,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_entries_and_relative_indices() {
        let m = parse_obj("v 0 0 0\nv 1 0 0 1\nv 0 1 0\nf 1/1 2/2/2 3//3\nf -3 -2 -1\n").unwrap();
        assert_eq!(m.faces, vec![vec![0, 1, 2], vec![0, 1, 2]]);
        assert_eq!(m.vertices[1], [1.0, 0.0, 0.0]);
    }

    #[test]
    fn welding_merges_signed_zeros() {
        let mut w = Welder::default();
        assert_eq!(w.add([0.0, 1.0, 2.0]), 0);
        assert_eq!(w.add([-0.0, 1.0, 2.0]), 0);
        assert_eq!(w.add([0.0, 1.0, 2.5]), 1);
    }
}
