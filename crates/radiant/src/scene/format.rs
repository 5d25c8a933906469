//! Which format a scene or mesh file is in, by its content and its name.
//!
//! The first bytes decide where they are a format's signature: PLY's
//! `ply` line, glTF's binary `glTF` magic, Mitsuba's `serialized` magic
//! `0x041C`, a binary STL whose length is `84 + 50 n` for the triangle
//! count `n` in its header, an ASCII STL's `solid ... facet`, a Mitsuba
//! `<scene>`, a glTF JSON `"asset"`, and images and archives that are no
//! scene at all. OBJ and radiant TOML have no signature; their statements
//! only hint, so the extension decides for them. A file whose signature
//! says one format while its extension says another is refused with both
//! named: guessing would hide a mistake.

use std::path::Path;
use thiserror::Error;

/// The scene and mesh formats radiant reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// radiant's TOML scene (docs/scene-format.md).
    Toml,
    /// Mitsuba 3 XML scene.
    Mitsuba,
    /// Wavefront OBJ (with its MTL files).
    Obj,
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`).
    Gltf,
    /// Stanford PLY, ASCII or binary.
    Ply,
    /// STL, ASCII or binary.
    Stl,
    /// Mitsuba's compressed `serialized` meshes.
    Serialized,
}

/// Every format, for listings.
pub const FORMATS: [Format; 7] =
    [Format::Toml, Format::Mitsuba, Format::Obj, Format::Gltf, Format::Ply, Format::Stl, Format::Serialized];

impl Format {
    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Toml => "radiant TOML scene",
            Format::Mitsuba => "Mitsuba 3 XML scene",
            Format::Obj => "Wavefront OBJ mesh",
            Format::Gltf => "glTF 2.0 scene",
            Format::Ply => "PLY mesh",
            Format::Stl => "STL mesh",
            Format::Serialized => "Mitsuba serialized mesh",
        }
    }

    /// File extensions (lower case, without the dot).
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Toml => &["toml"],
            Format::Mitsuba => &["xml"],
            Format::Obj => &["obj"],
            Format::Gltf => &["gltf", "glb"],
            Format::Ply => &["ply"],
            Format::Stl => &["stl"],
            Format::Serialized => &["serialized"],
        }
    }

    /// The format an extension names, if any (case-insensitive).
    pub fn from_extension(ext: &str) -> Option<Format> {
        let ext = ext.to_ascii_lowercase();
        FORMATS.into_iter().find(|f| f.extensions().contains(&ext.as_str()))
    }

    /// True for formats that hold only geometry (no camera, materials or
    /// lights of their own, OBJ's MTL aside).
    pub fn is_mesh(self) -> bool {
        matches!(self, Format::Obj | Format::Ply | Format::Stl | Format::Serialized)
    }
}

/// Why a file's format could not be settled.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum FormatError {
    #[error("{file}: the file is a {content}, but its extension .{ext} says {named}; rename it to .{fix}")]
    Mismatch { file: String, content: &'static str, ext: String, named: &'static str, fix: &'static str },
    #[error("{file}: the file is {what}, not a scene or mesh (radiant reads {known})")]
    NotAScene { file: String, what: &'static str, known: String },
    #[error("{file}: unknown file type (radiant reads {known})")]
    Unknown { file: String, known: String },
}

/// Files that are known but hold no scene.
const FOREIGN: &[(&[u8], &str)] = &[
    (b"\x89PNG", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"\x76\x2f\x31\x01", "an OpenEXR image"),
    (b"#?RADIANCE", "a Radiance HDR image"),
    (b"#?RGBE", "a Radiance HDR image"),
    (b"PK\x03\x04", "a zip archive (an .npz?)"),
    (b"\x1f\x8b", "a gzip-compressed file"),
    (b"\x93NUMPY", "a NumPy array"),
    (b"%PDF", "a PDF document"),
];

/// What the first bytes say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sniff {
    /// A signature: the file is this format.
    Signature(Format),
    /// Statements typical of a format without a signature.
    Hint(Format),
    /// A known kind of file that holds no scene.
    Foreign(&'static str),
    Unknown,
}

/// The format of a file from its first bytes (`head`, a few KB) and its
/// total length (for binary STL).
fn sniff(head: &[u8], len: u64) -> Sniff {
    if let Some((_, what)) = FOREIGN.iter().find(|(magic, _)| head.starts_with(magic)) {
        return Sniff::Foreign(what);
    }
    if head.starts_with(b"glTF") {
        return Sniff::Signature(Format::Gltf);
    }
    if head.starts_with(b"ply\n") || head.starts_with(b"ply\r\n") {
        return Sniff::Signature(Format::Ply);
    }
    if head.starts_with(&[0x1c, 0x04]) {
        return Sniff::Signature(Format::Serialized);
    }
    // Before the text tests: a binary STL's header may begin "solid" (an
    // ASCII STL's bytes 80..84 are text, never a count that fits its size).
    if is_binary_stl(head, len) {
        return Sniff::Signature(Format::Stl);
    }
    let text = String::from_utf8_lossy(head);
    let text = text.trim_start_matches('\u{feff}').trim_start();
    if text.starts_with("solid") && text.contains("facet") {
        return Sniff::Signature(Format::Stl);
    }
    if text.starts_with('<') {
        return match text.contains("<scene") {
            true => Sniff::Signature(Format::Mitsuba),
            false => Sniff::Foreign("an XML file without a Mitsuba <scene>"),
        };
    }
    if text.starts_with('{') && text.contains("\"asset\"") {
        return Sniff::Signature(Format::Gltf);
    }
    text_hint(text)
}

/// A binary STL: an 80-byte header, a little-endian u32 triangle count
/// `n`, and `50 n` bytes of triangles.
fn is_binary_stl(head: &[u8], len: u64) -> bool {
    let Some(count) = head.get(80..84) else { return false };
    let n = u32::from_le_bytes([count[0], count[1], count[2], count[3]]) as u64;
    n > 0 && len == 84 + 50 * n
}

/// OBJ or TOML from the first statement, or an MTL file.
fn text_hint(text: &str) -> Sniff {
    let first = text.lines().map(str::trim).find(|l| !l.is_empty() && !l.starts_with('#'));
    let Some(line) = first else { return Sniff::Unknown };
    match line.split_whitespace().next().unwrap_or("") {
        "newmtl" => Sniff::Foreign("a Wavefront MTL material library (give its .obj)"),
        "v" | "vt" | "vn" | "f" | "g" | "o" | "mtllib" | "usemtl" | "s" => Sniff::Hint(Format::Obj),
        _ if line.starts_with('[') || line.contains('=') => Sniff::Hint(Format::Toml),
        _ => Sniff::Unknown,
    }
}

fn known() -> String {
    let names: Vec<String> =
        FORMATS.iter().map(|f| format!("{} (.{})", f.name(), f.extensions().join(", ."))).collect();
    names.join(", ")
}

/// The format of `file`, from its first bytes `head`, its length and its
/// extension; see the module docs.
pub fn detect(file: &Path, head: &[u8], len: u64) -> Result<Format, FormatError> {
    let ext = file.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    let by_name = ext.as_deref().and_then(Format::from_extension);
    let shown = file.display().to_string();
    match (sniff(head, len), by_name) {
        (Sniff::Signature(content), Some(named)) if content != named => Err(FormatError::Mismatch {
            file: shown,
            content: content.name(),
            ext: ext.unwrap_or_default(),
            named: named.name(),
            fix: content.extensions()[0],
        }),
        (Sniff::Signature(content), _) => Ok(content),
        (Sniff::Foreign(what), _) => Err(FormatError::NotAScene { file: shown, what, known: known() }),
        (_, Some(named)) => Ok(named),
        (Sniff::Hint(format), None) => Ok(format),
        (Sniff::Unknown, None) => Err(FormatError::Unknown { file: shown, known: known() }),
    }
}

/// Reads the first bytes of `path` and its length, then [`detect`]s.
pub fn detect_file(path: &Path) -> std::io::Result<Result<Format, FormatError>> {
    use std::io::Read;
    let (file, len) = crate::io::input::open(path)?;
    let mut head = Vec::with_capacity(4096);
    file.take(4096).read_to_end(&mut head)?;
    Ok(detect(path, &head, len))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(name: &str, head: &[u8]) -> Result<Format, FormatError> {
        detect(Path::new(name), head, head.len() as u64)
    }

    #[test]
    fn signatures_decide_and_extensions_break_ties() {
        assert_eq!(at("a.ply", b"ply\nformat ascii 1.0\n"), Ok(Format::Ply));
        assert_eq!(at("mesh", b"ply\r\nformat binary_little_endian 1.0\n"), Ok(Format::Ply));
        assert_eq!(at("a.txt", b"<?xml version=\"1.0\"?>\n<scene version=\"3.0.0\">"), Ok(Format::Mitsuba));
        assert_eq!(at("a", b"solid cube\n facet normal 0 0 1\n"), Ok(Format::Stl));
        let mut stl = vec![0u8; 84 + 50];
        stl[80] = 1;
        assert_eq!(at("part.bin", &stl), Ok(Format::Stl));
        assert_eq!(at("a.glb", b"glTF\x02\x00\x00\x00"), Ok(Format::Gltf));
        assert_eq!(at("a.gltf", b"{ \"asset\": {\"version\": \"2.0\"} }"), Ok(Format::Gltf));
        assert_eq!(at("m.serialized", &[0x1c, 0x04, 0x04, 0x00]), Ok(Format::Serialized));
        assert_eq!(at("box", b"# a box\nv 0 0 0\n"), Ok(Format::Obj));
        assert_eq!(at("scene", b"[camera]\neye = [0, 0, 1]\n"), Ok(Format::Toml));
        // No signature: the extension decides, whatever the statements hint.
        assert_eq!(at("odd.toml", b"v = 1\n"), Ok(Format::Toml));
        assert_eq!(at("EMPTY.OBJ", b""), Ok(Format::Obj));
    }

    #[test]
    fn wrong_and_foreign_files_are_named() {
        let e = at("cbox.obj", b"ply\nformat binary_little_endian 1.0\n").unwrap_err().to_string();
        assert!(e.contains("cbox.obj") && e.contains("PLY mesh") && e.contains("rename it to .ply"), "{e}");
        let e = at("scene.toml", b"<scene version=\"3.0.0\">").unwrap_err().to_string();
        assert!(e.contains("Mitsuba 3 XML scene") && e.contains(".toml"), "{e}");
        let e = at("image.obj", b"\x89PNG\r\n\x1a\n").unwrap_err().to_string();
        assert!(e.contains("PNG image") && e.contains("Wavefront OBJ mesh (.obj)"), "{e}");
        let e = at("room.mtl", b"newmtl white\nKd 1 1 1\n").unwrap_err().to_string();
        assert!(e.contains("MTL material library"), "{e}");
        assert!(matches!(at("notes.txt", b"hello"), Err(FormatError::Unknown { .. })));
    }
}
