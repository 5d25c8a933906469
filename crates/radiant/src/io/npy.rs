//! Dense matrix as NumPy `.npy` (format version 1.0: magic, header dict,
//! raw data; numpy's `numpy.lib.format` specification), `<f8`, C order,
//! N x N, streamed row by row after the header. The surface names go to the
//! sibling `<stem>.names.txt`, one per line.

use super::{AtomicFile, RowCounter, WriteError, create_names_file};
use std::io::Write;
use std::path::Path;

/// The header of a version 1.0 `.npy` array of `descr` (e.g. `<f8`) and
/// `shape` in C order: magic `\x93NUMPY`, version 1.0, the header length
/// (u16, little-endian) and the dict, padded with spaces and a newline so
/// the data starts at a multiple of 64 bytes, as numpy writes it.
pub(super) fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    const PREFIX: usize = 6 + 2 + 2;
    let padded = (PREFIX + dict.len() + 1).div_ceil(64) * 64;
    dict.push_str(&" ".repeat(padded - PREFIX - dict.len() - 1));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    // A 2-D shape needs far fewer than 65535 bytes.
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Streams the rows of a named N x N matrix into a `.npy` file.
#[derive(Debug)]
pub struct NpyWriter {
    file: AtomicFile,
    names: AtomicFile,
    rows: RowCounter,
}

impl NpyWriter {
    /// Creates the (temporary) array and names files and writes the header.
    pub fn create(path: &Path, names: Vec<String>) -> Result<NpyWriter, WriteError> {
        let n = names.len();
        let names = create_names_file(path, &names)?;
        let mut file = AtomicFile::create(path)?;
        file.write_all(&header("<f8", &[n, n])).map_err(WriteError::io(path))?;
        Ok(NpyWriter { file, names, rows: RowCounter::new(path, n) })
    }

    /// Writes the next row.
    pub fn write_row(&mut self, row: &[f64]) -> Result<(), WriteError> {
        self.rows.next(row)?;
        let bytes: Vec<u8> = row.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.file.write_all(&bytes).map_err(WriteError::io(self.file.target()))
    }

    /// Checks the row count and makes both files appear; returns N.
    pub fn finish(self) -> Result<usize, WriteError> {
        self.rows.finish()?;
        self.file.commit()?;
        self.names.commit()?;
        Ok(self.rows.n)
    }
}

/// Writes linear RGB as a `.npy` array of shape (height, width, 3),
/// `<f4`, C order (atomically): the values an EXR of the image holds, as
/// `numpy.load` reads them.
pub fn write_image_npy(path: &Path, image: &crate::render::Image) -> Result<(), WriteError> {
    let (w, h) = (image.width as usize, image.height as usize);
    let mut file = AtomicFile::create(path)?;
    let mut bytes = header("<f4", &[h, w, 3]);
    for p in &image.pixels {
        for v in [p.r as f32, p.g as f32, p.b as f32] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    file.write_all(&bytes).map_err(WriteError::io(path))?;
    file.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_aligned_and_parse_back() {
        for (shape, dims) in [(vec![3, 3], "(3, 3)"), (vec![2], "(2,)"), (vec![], "()")] {
            let h = header("<f8", &shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
            assert_eq!(u16::from_le_bytes([h[8], h[9]]) as usize, h.len() - 10);
            let dict = std::str::from_utf8(&h[10..]).unwrap();
            assert!(dict.ends_with('\n'));
            assert!(
                dict.starts_with(&format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {dims}, }}"))
            );
        }
    }

    #[test]
    fn images_are_written_as_height_width_rgb_float32() {
        use crate::material::Rgb;
        let dir = std::env::temp_dir().join(format!("radiant-npy-image-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("i.npy");
        let pixels = vec![Rgb::new(0.1, 2.0, -3.0), Rgb::new(1.0, 0.0, 1e-3)];
        write_image_npy(&path, &crate::render::Image { width: 1, height: 2, pixels }).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let data_start = header("<f4", &[2, 1, 3]).len();
        assert!(std::str::from_utf8(&bytes[10..data_start]).unwrap().contains("'shape': (2, 1, 3)"));
        let values: Vec<f32> =
            bytes[data_start..].chunks(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        assert_eq!(values, [0.1, 2.0, -3.0, 1.0, 0.0, 1e-3]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// Why an NPY file cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {why}")]
pub struct ReadError {
    pub path: String,
    pub why: String,
}

/// Reads a little-endian float64 NPY array (format 1.0-3.0, C order):
/// its shape and values in row-major order.
pub fn read_npy_f64(path: &Path) -> Result<(Vec<usize>, Vec<f64>), ReadError> {
    let fail = |why: String| ReadError { path: path.display().to_string(), why };
    let bytes = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(fail("not an NPY file (bad magic)".into()));
    }
    let (len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => {
            (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12)
        }
        v => return Err(fail(format!("unsupported NPY version {v}"))),
    };
    let header = bytes.get(start..start + len).ok_or_else(|| fail("truncated header".into()))?;
    let header = std::str::from_utf8(header).map_err(|_| fail("header is not text".into()))?;
    let field = |key: &str| {
        let at = header.find(&format!("'{key}'"))? + key.len() + 2;
        Some(header[at..].trim_start_matches([':', ' ']))
    };
    if !field("descr").is_some_and(|d| d.starts_with("'<f8'")) {
        return Err(fail(format!("only little-endian float64 ('<f8') arrays are read; header: {header}")));
    }
    if !field("fortran_order").is_some_and(|d| d.starts_with("False")) {
        return Err(fail("only C-order arrays are read".into()));
    }
    let shape_text = field("shape").and_then(|s| s.strip_prefix('(')).and_then(|s| s.split(')').next());
    let shape: Vec<usize> = shape_text
        .ok_or_else(|| fail("no shape in header".into()))?
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().map_err(|_| fail(format!("bad shape entry {s:?}"))))
        .collect::<Result<_, _>>()?;
    let count: usize = shape.iter().product();
    let data = &bytes[start + len..];
    if data.len() != 8 * count {
        return Err(fail(format!("{} data bytes for shape {shape:?}, expected {}", data.len(), 8 * count)));
    }
    let values = data.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default())).collect();
    Ok((shape, values))
}

#[cfg(test)]
mod read_tests {
    use super::*;

    #[test]
    fn reads_back_what_the_writer_wrote_and_refuses_junk() {
        let dir = std::env::temp_dir().join(format!("radiant-npy-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.npy");
        let mut w = NpyWriter::create(&path, vec!["a".into(), "b".into()]).unwrap();
        w.write_row(&[1.0, 0.25]).unwrap();
        w.write_row(&[-3.5, 1e-300]).unwrap();
        w.finish().unwrap();
        let (shape, values) = read_npy_f64(&path).unwrap();
        assert_eq!(shape, vec![2, 2]);
        assert_eq!(values, vec![1.0, 0.25, -3.5, 1e-300]);
        std::fs::write(&path, b"not numpy").unwrap();
        assert!(read_npy_f64(&path).unwrap_err().to_string().contains("bad magic"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
