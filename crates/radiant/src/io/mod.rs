//! Writers: view-factor matrices (CSV, NPY, plain text, sparse NPZ),
//! meshes (OBJ, VTU with point and cell data, PLY with vertex colours), images (EXR, PNG) and
//! false-colour pictures ([`plot`]), all written atomically (see
//! [`atomic`]).
//!
//! A matrix writer is a sink that takes the rows of an N x N matrix in
//! order ([`MatrixWriter::write_row`]), so a solver can stream a matrix it
//! never holds whole; [`MatrixWriter::finish`] checks that N rows came and
//! only then makes the file appear. Formats follow the CLI contract in
//! ARCHITECTURE.md ("View factor matrix output").

pub mod atomic;
mod csv;
mod image;
pub mod input;
mod npy;
mod npz;
mod obj;
pub mod plot;
mod ply;
mod text;
mod vtu;

pub use atomic::{AtomicFile, check_writable, write_verified};
pub use csv::CsvWriter;
pub use image::{
    ImageWriteError, read_exr, srgb_encode, write_exr, write_exr_layers, write_png, write_png_rgb8,
};
pub use npy::{NpyWriter, ReadError, read_npy_f64, write_image_npy};
pub use npz::NpzWriter;
pub use obj::write_obj;
pub use ply::write_ply;
pub use text::TextWriter;
pub use vtu::{CellMesh, DataArray, write_vtu};

use std::path::{Path, PathBuf};
use thiserror::Error;

/// The matrix file extensions [`MatrixFormat::from_path`] knows.
pub const MATRIX_EXTENSIONS: &str = ".csv, .npy, .txt, .npz";

/// Why a file could not be written. Every variant names the file.
#[derive(Debug, Error)]
pub enum WriteError {
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: row {row} has {got} values, expected {expected}", path.display())]
    RowLength { path: PathBuf, row: usize, got: usize, expected: usize },
    #[error("{}: {got} rows were written, expected {expected}", path.display())]
    RowCount { path: PathBuf, got: usize, expected: usize },
    #[error("{}: unknown matrix format; the supported extensions are {MATRIX_EXTENSIONS}", path.display())]
    UnsupportedFormat { path: PathBuf },
    #[error("{}: the checkpoint did not verify; the old file was kept", path.display())]
    Unverified { path: PathBuf },
    #[error("{}: cannot write the surface name {name:?}: {why}", path.display())]
    Name { path: PathBuf, name: String, why: &'static str },
}

impl WriteError {
    fn io(path: &Path) -> impl Fn(std::io::Error) -> WriteError + '_ {
        move |source| WriteError::Io { path: path.to_owned(), source }
    }
}

/// A matrix file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MatrixFormat {
    /// `surface,<names>` header, then `<name_i>,F_i1,...,F_iN` (RFC 4180).
    Csv,
    /// NumPy `.npy` v1.0, `<f8`, C order, N x N; names in `<stem>.names.txt`.
    Npy,
    /// A `# <names>` header line, then one whitespace-separated row per line
    /// (`numpy.loadtxt` reads it as is).
    Text,
    /// `scipy.sparse.save_npz` CSR layout, small entries dropped; names in
    /// `<stem>.names.txt`.
    Npz,
}

impl MatrixFormat {
    /// The format named by the path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<MatrixFormat, WriteError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(MatrixFormat::Csv),
            Some("npy") => Ok(MatrixFormat::Npy),
            Some("txt") => Ok(MatrixFormat::Text),
            Some("npz") => Ok(MatrixFormat::Npz),
            _ => Err(WriteError::UnsupportedFormat { path: path.to_owned() }),
        }
    }
}

/// Settings of the matrix writers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatrixOptions {
    /// Sparse formats drop entries with |F| below this (exact zeros are
    /// always dropped); the dense formats keep every entry.
    pub sparse_threshold: f64,
}

impl Default for MatrixOptions {
    fn default() -> Self {
        MatrixOptions { sparse_threshold: 1e-12 }
    }
}

/// What a finished matrix writer reports.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixReport {
    /// Per row, the sum of the entries a sparse format dropped (all zero
    /// for the dense formats): how far the written row sum falls short.
    pub dropped: Vec<f64>,
}

/// A streaming writer of an N x N matrix whose rows and columns are named
/// surfaces.
#[derive(Debug)]
pub enum MatrixWriter {
    Csv(CsvWriter),
    Npy(NpyWriter),
    Text(TextWriter),
    Npz(NpzWriter),
}

impl MatrixWriter {
    /// Starts writing to `path` in the format of its extension.
    pub fn create<S: AsRef<str>>(
        path: &Path,
        names: &[S],
        options: MatrixOptions,
    ) -> Result<Self, WriteError> {
        MatrixWriter::with_format(path, MatrixFormat::from_path(path)?, names, options)
    }

    /// Starts writing to `path` in `format`.
    pub fn with_format<S: AsRef<str>>(
        path: &Path,
        format: MatrixFormat,
        names: &[S],
        options: MatrixOptions,
    ) -> Result<Self, WriteError> {
        let names: Vec<String> = names.iter().map(|s| s.as_ref().to_owned()).collect();
        Ok(match format {
            MatrixFormat::Csv => MatrixWriter::Csv(CsvWriter::create(path, names)?),
            MatrixFormat::Npy => MatrixWriter::Npy(NpyWriter::create(path, names)?),
            MatrixFormat::Text => MatrixWriter::Text(TextWriter::create(path, names)?),
            MatrixFormat::Npz => MatrixWriter::Npz(NpzWriter::create(path, names, options.sparse_threshold)?),
        })
    }

    /// Writes the next row (N values).
    pub fn write_row(&mut self, row: &[f64]) -> Result<(), WriteError> {
        match self {
            MatrixWriter::Csv(w) => w.write_row(row),
            MatrixWriter::Npy(w) => w.write_row(row),
            MatrixWriter::Text(w) => w.write_row(row),
            MatrixWriter::Npz(w) => w.write_row(row),
        }
    }

    /// Checks that all N rows came and makes the file(s) appear.
    pub fn finish(self) -> Result<MatrixReport, WriteError> {
        match self {
            MatrixWriter::Csv(w) => w.finish().map(|n| MatrixReport { dropped: vec![0.0; n] }),
            MatrixWriter::Npy(w) => w.finish().map(|n| MatrixReport { dropped: vec![0.0; n] }),
            MatrixWriter::Text(w) => w.finish().map(|n| MatrixReport { dropped: vec![0.0; n] }),
            MatrixWriter::Npz(w) => w.finish().map(|dropped| MatrixReport { dropped }),
        }
    }
}

/// Writes a whole matrix (`values` row-major, N x N for N names).
pub fn write_matrix<S: AsRef<str>>(
    path: &Path,
    names: &[S],
    values: &[f64],
    options: MatrixOptions,
) -> Result<MatrixReport, WriteError> {
    let mut writer = MatrixWriter::create(path, names, options)?;
    for row in values.chunks(names.len().max(1)) {
        writer.write_row(row)?;
    }
    writer.finish()
}

/// Counts rows and checks their length, for every matrix writer.
#[derive(Debug)]
struct RowCounter {
    path: PathBuf,
    n: usize,
    rows: usize,
}

impl RowCounter {
    fn new(path: &Path, n: usize) -> RowCounter {
        RowCounter { path: path.to_owned(), n, rows: 0 }
    }

    /// Checks the next row; returns its 0-based index.
    fn next(&mut self, row: &[f64]) -> Result<usize, WriteError> {
        let path = || self.path.clone();
        if row.len() != self.n {
            return Err(WriteError::RowLength {
                path: path(),
                row: self.rows + 1,
                got: row.len(),
                expected: self.n,
            });
        }
        if self.rows == self.n {
            return Err(WriteError::RowCount { path: path(), got: self.rows + 1, expected: self.n });
        }
        self.rows += 1;
        Ok(self.rows - 1)
    }

    /// Checks the next row given by its column indices (ascending).
    fn next_sparse(&mut self, columns: impl Iterator<Item = usize>) -> Result<usize, WriteError> {
        let mut last = None;
        for j in columns {
            if j >= self.n || last.is_some_and(|l| j <= l) {
                let source =
                    std::io::Error::other(format!("row {}: column {j} out of order or range", self.rows + 1));
                return Err(WriteError::Io { path: self.path.clone(), source });
            }
            last = Some(j);
        }
        if self.rows == self.n {
            return Err(WriteError::RowCount {
                path: self.path.clone(),
                got: self.rows + 1,
                expected: self.n,
            });
        }
        self.rows += 1;
        Ok(self.rows - 1)
    }

    /// Checks that all rows came.
    fn finish(&self) -> Result<(), WriteError> {
        match self.rows == self.n {
            true => Ok(()),
            false => Err(WriteError::RowCount { path: self.path.clone(), got: self.rows, expected: self.n }),
        }
    }
}

/// Formats a value with the fewest digits that read back to the same f64
/// (Rust's shortest round-trip formatting), in plain notation for
/// 1e-5 <= |v| < 1e16 and scientific notation otherwise, so tiny factors
/// stay short.
fn format_value(v: f64) -> String {
    if v == 0.0 || (1e-5..1e16).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

/// The names file written beside a binary matrix: `<stem>.names.txt`, one
/// name per line.
fn names_path(path: &Path) -> PathBuf {
    path.with_extension("names.txt")
}

/// Starts the names file of a binary matrix; names with line breaks cannot
/// be written one per line.
fn create_names_file(path: &Path, names: &[String]) -> Result<AtomicFile, WriteError> {
    use std::io::Write;
    let names_path = names_path(path);
    if let Some(bad) = names.iter().find(|n| n.contains(['\n', '\r'])) {
        return Err(WriteError::Name {
            path: names_path,
            name: bad.clone(),
            why: "it contains a line break",
        });
    }
    let mut file = AtomicFile::create(&names_path)?;
    names.iter().try_for_each(|n| writeln!(file, "{n}")).map_err(WriteError::io(&names_path))?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(MatrixFormat::from_path(Path::new("a/F.CSV")).unwrap(), MatrixFormat::Csv);
        assert_eq!(MatrixFormat::from_path(Path::new("F.npz")).unwrap(), MatrixFormat::Npz);
        let err = MatrixFormat::from_path(Path::new("F.xlsx")).unwrap_err().to_string();
        assert!(err.contains("F.xlsx") && err.contains(MATRIX_EXTENSIONS), "{err}");
    }

    #[test]
    fn values_round_trip_exactly() {
        for v in [0.0, -0.0, 0.1, 1.0 / 3.0, 1e-5, 9.99e-6, 2.5e-300, 5e-324, 1e16, f64::MAX, -0.19982] {
            let s = format_value(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(format_value(0.25), "0.25");
        assert_eq!(format_value(1e-7), "1e-7");
    }

    #[test]
    fn row_counter_rejects_wrong_shapes() {
        let mut c = RowCounter::new(Path::new("m.csv"), 2);
        assert!(matches!(c.next(&[1.0]), Err(WriteError::RowLength { row: 1, got: 1, expected: 2, .. })));
        assert_eq!(c.next(&[1.0, 2.0]).unwrap(), 0);
        assert!(matches!(c.finish(), Err(WriteError::RowCount { got: 1, expected: 2, .. })));
        c.next(&[1.0, 2.0]).unwrap();
        c.finish().unwrap();
        assert!(matches!(c.next(&[1.0, 2.0]), Err(WriteError::RowCount { got: 3, .. })));
    }
}
