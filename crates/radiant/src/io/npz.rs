//! Sparse matrix as `.npz` in the layout `scipy.sparse.save_npz` writes
//! for CSR, so `scipy.sparse.load_npz` reads it: a zip archive (entries
//! stored, not compressed) of the arrays `indices` (`<i4`), `indptr`
//! (`<i4`, or `<i8` when more than 2^31 - 1 entries are kept), `format`
//! (`|S3`, shape (), `b'csr'`), `shape` (`<i8`, (2,)) and `data` (`<f8`).
//! Entries with |F| below a threshold are dropped and their sum kept per
//! row. The surface names go to the sibling `<stem>.names.txt`.

use super::{AtomicFile, RowCounter, WriteError, create_names_file, npy};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use zip::ZipWriter;
use zip::write::SimpleFileOptions;

/// Writes the kept entries of a named N x N matrix row by row. The
/// entries go to two scratch files beside the target as they come (so
/// memory stays O(N) whatever the number of entries), and the archive is
/// assembled from them on [`NpzWriter::finish`].
#[derive(Debug)]
pub struct NpzWriter {
    file: AtomicFile,
    names: AtomicFile,
    rows: RowCounter,
    threshold: f64,
    data: Scratch,
    indices: Scratch,
    kept: u64,
    indptr: Vec<u64>,
    dropped: Vec<f64>,
}

impl NpzWriter {
    /// Creates the (temporary) archive and names files; entries with
    /// |F| < `threshold`, and exact zeros, will be dropped.
    pub fn create(path: &Path, names: Vec<String>, threshold: f64) -> Result<NpzWriter, WriteError> {
        let n = names.len();
        if n > i32::MAX as usize {
            let source = std::io::Error::other(format!("{n} rows: a .npz holds at most 2^31 - 1"));
            return Err(WriteError::Io { path: path.to_owned(), source });
        }
        let names = create_names_file(path, &names)?;
        let file = AtomicFile::create(path)?;
        let rows = RowCounter::new(path, n);
        Ok(NpzWriter {
            data: Scratch::create(path, "data")?,
            indices: Scratch::create(path, "indices")?,
            file,
            names,
            rows,
            threshold,
            kept: 0,
            indptr: vec![0],
            dropped: Vec::with_capacity(n),
        })
    }

    /// Keeps the row's entries at or above the threshold.
    pub fn write_row(&mut self, row: &[f64]) -> Result<(), WriteError> {
        self.rows.next(row)?;
        self.keep(row.iter().copied().enumerate())
    }

    /// [`NpzWriter::write_row`] for a row given by its non-zero entries
    /// `(j, F_ij)` in ascending j.
    pub fn write_sparse_row(&mut self, entries: &[(usize, f64)]) -> Result<(), WriteError> {
        self.rows.next_sparse(entries.iter().map(|e| e.0))?;
        self.keep(entries.iter().copied())
    }

    fn keep(&mut self, entries: impl Iterator<Item = (usize, f64)>) -> Result<(), WriteError> {
        let mut dropped = 0.0;
        for (j, v) in entries {
            if v == 0.0 || v.abs() < self.threshold {
                dropped += v;
            } else {
                self.data.write(&v.to_le_bytes())?;
                self.indices.write(&(j as i32).to_le_bytes())?;
                self.kept += 1;
            }
        }
        self.dropped.push(dropped);
        self.indptr.push(self.kept);
        Ok(())
    }

    /// Entries kept so far.
    pub fn kept(&self) -> u64 {
        self.kept
    }

    /// Checks the row count, writes the archive and makes both files
    /// appear; returns the dropped sum of each row.
    pub fn finish(mut self) -> Result<Vec<f64>, WriteError> {
        self.rows.finish()?;
        self.data.flush()?;
        self.indices.flush()?;
        let path = self.file.target().to_owned();
        let zip_error = |e: zip::result::ZipError| WriteError::Io { path: path.clone(), source: e.into() };
        // scipy picks 32-bit indices when both the entry count and N fit;
        // the column indices always fit here (N < 2^31, see `RowCounter`).
        let wide = self.kept > i32::MAX as u64;
        let mut zip = ZipWriter::new(self.file);
        let n = self.rows.n as u64;
        let kept = self.kept as usize;
        let entries: [(&str, Array); 5] = [
            ("indices", Array::Scratch(&self.indices, "<i4", kept, 4)),
            ("indptr", Array::Index(&self.indptr, wide)),
            ("format", Array::Bytes(b"csr")),
            ("shape", Array::Index(&[n, n], true)),
            ("data", Array::Scratch(&self.data, "<f8", kept, 8)),
        ];
        for (name, array) in entries {
            let options = SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Stored)
                .large_file(array.byte_len() >= u32::MAX as usize / 2);
            zip.start_file(format!("{name}.npy"), options).map_err(zip_error)?;
            array.write(&mut zip).map_err(WriteError::io(&path))?;
        }
        zip.finish().map_err(zip_error)?.commit()?;
        self.names.commit()?;
        Ok(self.dropped)
    }
}

/// A scratch file beside the target, removed when dropped.
#[derive(Debug)]
struct Scratch {
    path: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl Scratch {
    fn create(target: &Path, what: &str) -> Result<Scratch, WriteError> {
        let mut name = std::ffi::OsString::from(".");
        name.push(target.file_name().unwrap_or_default());
        name.push(format!(".{}.{what}.part", std::process::id()));
        let path = target.with_file_name(name);
        let file = File::create(&path).map_err(WriteError::io(target))?;
        Ok(Scratch { path, writer: Some(BufWriter::with_capacity(1 << 20, file)) })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), WriteError> {
        match &mut self.writer {
            Some(w) => w.write_all(bytes).map_err(WriteError::io(&self.path)),
            None => Ok(()),
        }
    }

    fn flush(&mut self) -> Result<(), WriteError> {
        match &mut self.writer {
            Some(w) => w.flush().map_err(WriteError::io(&self.path)),
            None => Ok(()),
        }
    }

    /// Copies everything written (and flushed) into `out`.
    fn copy_to(&self, out: &mut impl Write) -> std::io::Result<()> {
        let mut file = File::open(&self.path)?;
        std::io::copy(&mut file, out).map(|_| ())
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        self.writer = None;
        let _ = std::fs::remove_file(&self.path);
    }
}

/// One array of the archive.
enum Array<'a> {
    /// `len` items of `size` bytes with dtype `descr`, from a scratch file.
    Scratch(&'a Scratch, &'static str, usize, usize),
    /// Integers as `<i8` (wide) or `<i4`.
    Index(&'a [u64], bool),
    /// A 0-d byte string `|S<len>`.
    Bytes(&'a [u8]),
}

impl Array<'_> {
    fn byte_len(&self) -> usize {
        match self {
            Array::Scratch(_, _, len, size) => len * size,
            Array::Index(v, wide) => v.len() * if *wide { 8 } else { 4 },
            Array::Bytes(b) => b.len(),
        }
    }

    /// Writes the `.npy` header and the data, in chunks.
    fn write(&self, out: &mut impl Write) -> std::io::Result<()> {
        const CHUNK: usize = 8192;
        match self {
            Array::Scratch(scratch, descr, len, _) => {
                out.write_all(&npy::header(descr, &[*len]))?;
                scratch.copy_to(out)
            }
            Array::Index(v, true) => {
                out.write_all(&npy::header("<i8", &[v.len()]))?;
                v.chunks(CHUNK).try_for_each(|c| out.write_all(&le_bytes(c, |x| (*x as i64).to_le_bytes())))
            }
            Array::Index(v, false) => {
                out.write_all(&npy::header("<i4", &[v.len()]))?;
                v.chunks(CHUNK).try_for_each(|c| out.write_all(&le_bytes(c, |x| (*x as i32).to_le_bytes())))
            }
            Array::Bytes(b) => {
                out.write_all(&npy::header(&format!("|S{}", b.len()), &[]))?;
                out.write_all(b)
            }
        }
    }
}

fn le_bytes<T, const K: usize>(values: &[T], bytes: impl Fn(&T) -> [u8; K]) -> Vec<u8> {
    values.iter().flat_map(bytes).collect()
}
