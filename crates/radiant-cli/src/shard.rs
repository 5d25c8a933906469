//! Sharded runs (`--shard I/N`): which part of the work shard I of N
//! does, and the self-describing partial file it writes at its `-o` path
//! (whatever that path's extension), which `radiant merge` joins into
//! exactly what one machine would have written.
//!
//! File layout: the line `radiant-shard 1`, one line of JSON ([`Header`]:
//! the command, the inputs' fingerprint, the options as text, the shard
//! index and count, the range of work units it holds and their total),
//! the payload (little endian, as the command defines it), then a trailer
//! of the payload's length (u64) and its FNV-1a 64-bit hash (u64). A file
//! that fails any check is refused with exit code 2, naming it.
//!
//! Resume (`--shard-resume`): a shard whose file at `-o` already exists,
//! verifies (checksum, length) and has this run's header (same fingerprint,
//! index and count) is skipped; any other file there is computed again and
//! replaced.

use crate::failure::{InputContext, bad_input_msg};
use anyhow::{Context, Result};
use std::io::Write;
use std::ops::Range;
use std::path::Path;

/// The first line of every partial file.
const MAGIC: &[u8] = b"radiant-shard 1\n";

/// Most shards a run may be split into.
pub const MAX_SHARDS: u32 = 1_000_000;

/// Shard `index` of `count` (index from 0, as `SLURM_ARRAY_TASK_ID` and
/// Kubernetes' `JOB_COMPLETION_INDEX` count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// Parses `I/N`, 0 <= I < N <= [`MAX_SHARDS`].
    fn from_str(text: &str) -> Result<Shard, String> {
        let bad = || format!("{text:?}: give I/N with 0 <= I < N <= {MAX_SHARDS}, e.g. 0/8");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u32 = i.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The flags every shardable command takes.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ShardArgs {
    /// Computes only shard I of N (I from 0) and writes it as a partial
    /// file at --output (any extension); `radiant merge` joins the N parts
    /// into what one run would have written, bit for bit.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// With --shard: skips the shard when the file at --output already
    /// holds this shard of these inputs and verifies (a re-run of a failed
    /// array job redoes only the shards that did not finish).
    #[arg(long, requires = "shard")]
    pub shard_resume: bool,
}

impl ShardArgs {
    /// The shard to compute and its output path (required with --shard).
    pub fn target<'a>(&self, output: Option<&'a Path>) -> Result<Option<(Shard, &'a Path)>> {
        match (self.shard, output) {
            (None, _) => Ok(None),
            (Some(s), Some(path)) => Ok(Some((s, path))),
            (Some(s), None) => Err(bad_input_msg(format!(
                "--shard {}/{}: give --output PATH for the partial file",
                s.index, s.count
            ))),
        }
    }
}

/// Splits units `0..costs.len()` into `count` contiguous blocks of about
/// equal total cost and returns block `index`: block k starts at the first
/// unit whose preceding cost reaches k/count of the total. Deterministic
/// (integer arithmetic), every unit in exactly one block.
pub fn balanced_range(costs: &[u64], shard: Shard) -> Range<usize> {
    let total: u128 = costs.iter().map(|&c| c as u128).sum();
    let start_of = |k: u32| -> usize {
        if k == 0 {
            return 0;
        }
        if k == shard.count {
            return costs.len();
        }
        let goal = total * k as u128 / shard.count as u128;
        let mut before = 0u128;
        for (u, &c) in costs.iter().enumerate() {
            if before >= goal {
                return u;
            }
            before += c as u128;
        }
        costs.len()
    };
    start_of(shard.index)..start_of(shard.index + 1)
}

/// FNV-1a, 64-bit (Fowler, Noll & Vo), over everything fed to it.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn feed(&mut self, bytes: &[u8]) -> &mut Fnv {
        for b in bytes {
            self.0 = (self.0 ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
        }
        self
    }

    /// Feeds a string and a separator (so "ab","c" differs from "a","bc").
    pub fn text(&mut self, text: &str) -> &mut Fnv {
        self.feed(text.as_bytes()).feed(&[0])
    }

    /// Feeds the bytes of the file at `path` (exit 2 naming it when unreadable).
    pub fn file(&mut self, path: &Path) -> Result<&mut Fnv> {
        let bytes = radiant::io::input::read(path)
            .map_err(|e| bad_input_msg(format!("{}: cannot read: {e}", path.display())))?;
        Ok(self.feed(&bytes))
    }

    /// Feeds a mesh's surfaces (names) and patches (surface, vertices' bits).
    pub fn mesh(&mut self, mesh: &radiant::geom::Mesh) -> &mut Fnv {
        for s in mesh.surfaces() {
            self.text(&s.name);
        }
        for p in mesh.patches() {
            self.feed(&p.surface.to_le_bytes());
            for v in p.polygon.vertices() {
                for c in [v.x, v.y, v.z] {
                    self.feed(&c.to_le_bytes());
                }
            }
        }
        self
    }

    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// What a partial file says about itself (its JSON line).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Header {
    /// The command that wrote it: viewfactors, heat or render.
    pub command: String,
    /// FNV-1a of the inputs' bytes and of every option that changes the
    /// result (hex).
    pub fingerprint: String,
    /// Those options as text, for people and for the refusal message.
    pub options: String,
    pub shard: u32,
    pub count: u32,
    /// The work units (rows, bands) this part holds, and their total.
    pub start: u64,
    pub end: u64,
    pub total: u64,
    /// What a unit is ("patch rows", "surface rows", "image rows").
    pub units: String,
}

impl Header {
    /// True when `other` is the same shard of the same run.
    pub fn same_shard(&self, other: &Header) -> bool {
        self.command == other.command
            && self.fingerprint == other.fingerprint
            && self.shard == other.shard
            && self.count == other.count
    }
}

/// A partial file being written: header first, payload streamed, trailer
/// and rename on [`PartWriter::finish`] (a failed or interrupted shard
/// leaves no file).
pub struct PartWriter {
    file: std::io::BufWriter<radiant::io::AtomicFile>,
    hash: Fnv,
    len: u64,
    path: std::path::PathBuf,
}

impl PartWriter {
    pub fn create(path: &Path, header: &Header) -> Result<PartWriter> {
        let file = radiant::io::AtomicFile::create(path).input()?;
        let mut file = std::io::BufWriter::with_capacity(1 << 20, file);
        let line = serde_json::to_string(header)?;
        let mut w = |b: &[u8]| file.write_all(b).with_context(|| format!("writing {}", path.display()));
        w(MAGIC)?;
        w(line.as_bytes())?;
        w(b"\n")?;
        Ok(PartWriter { file, hash: Fnv::default(), len: 0, path: path.to_owned() })
    }

    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        self.hash.feed(bytes);
        self.len += bytes.len() as u64;
        self.file.write_all(bytes).with_context(|| format!("writing {}", self.path.display()))
    }

    pub fn u32(&mut self, x: u32) -> Result<()> {
        self.write(&x.to_le_bytes())
    }

    pub fn u64(&mut self, x: u64) -> Result<()> {
        self.write(&x.to_le_bytes())
    }

    pub fn f64(&mut self, x: f64) -> Result<()> {
        self.write(&x.to_le_bytes())
    }

    pub fn text(&mut self, s: &str) -> Result<()> {
        self.u64(s.len() as u64)?;
        self.write(s.as_bytes())
    }

    /// Writes the trailer and renames the file into place.
    pub fn finish(mut self) -> Result<()> {
        let trailer = [self.len.to_le_bytes(), self.hash.0.to_le_bytes()].concat();
        let context = || format!("writing {}", self.path.display());
        self.file.write_all(&trailer).with_context(context)?;
        let file = self.file.into_inner().map_err(|e| e.into_error()).with_context(context)?;
        file.commit().with_context(context)
    }
}

/// A partial file read and verified.
pub struct Part {
    pub path: std::path::PathBuf,
    pub header: Header,
    pub payload: Vec<u8>,
}

impl Part {
    /// Reads and verifies the file at `path`; any problem is bad input
    /// (exit 2) naming the file.
    pub fn read(path: &Path) -> Result<Part> {
        let bad = |why: &str| bad_input_msg(format!("{}: {why}", path.display()));
        let mut bytes = std::fs::read(path).map_err(|e| bad(&format!("cannot read: {e}")))?;
        if !bytes.starts_with(MAGIC) {
            return Err(bad("not a radiant shard file (no \"radiant-shard 1\" line)"));
        }
        let line_end = bytes[MAGIC.len()..]
            .iter()
            .position(|&b| b == b'\n')
            .map(|k| MAGIC.len() + k)
            .ok_or_else(|| bad("truncated (no header line)"))?;
        let header: Header = serde_json::from_slice(&bytes[MAGIC.len()..line_end])
            .map_err(|e| bad(&format!("damaged header: {e}")))?;
        let body = line_end + 1;
        if bytes.len() < body + 16 {
            return Err(bad("truncated (no trailer): the shard did not finish"));
        }
        let tail = bytes.split_off(bytes.len() - 16);
        let word = |k: usize| u64::from_le_bytes(tail[8 * k..8 * k + 8].try_into().unwrap_or_default());
        let payload = bytes.split_off(body);
        if payload.len() as u64 != word(0) {
            return Err(bad(&format!(
                "truncated or padded: the payload is {} bytes, its trailer says {}",
                payload.len(),
                word(0)
            )));
        }
        if Fnv::default().feed(&payload).0 != word(1) {
            return Err(bad("corrupt: the payload's checksum does not match"));
        }
        Ok(Part { path: path.to_owned(), header, payload })
    }

    /// A reader over the payload that names this file when it runs short.
    pub fn reader(&self) -> Reader<'_> {
        Reader { bytes: &self.payload, at: 0, path: &self.path }
    }
}

/// True when `--shard-resume` finds this shard already done at `path`
/// (says so unless `quiet`).
pub fn already_done(path: &Path, header: &Header, quiet: bool) -> bool {
    let done = path.exists() && Part::read(path).is_ok_and(|p| p.header.same_shard(header));
    if done && !quiet {
        eprintln!(
            "shard {}/{}: {} already holds it (verified); skipped (--shard-resume)",
            header.shard,
            header.count,
            path.display()
        );
    }
    done
}

/// Says what a shard wrote (and prints its header as JSON with `json`).
pub fn report(header: &Header, path: &Path, json: bool, quiet: bool) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string(header)?);
    }
    if !quiet {
        eprintln!(
            "wrote shard {}/{} ({} {}..{} of {}) to {}; join the parts with radiant merge",
            header.shard,
            header.count,
            header.units,
            header.start,
            header.end,
            header.total,
            path.display()
        );
    }
    Ok(())
}

/// Little-endian reads from a payload; running short is "corrupt".
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a Path,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or_else(|| {
            bad_input_msg(format!("{}: corrupt: the payload ends early", self.path.display()))
        })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    pub fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into()?))
    }

    pub fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into()?))
    }

    pub fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into()?))
    }

    /// A count of items of at least `item_bytes` each, refused when the
    /// payload cannot hold that many (so a damaged count cannot allocate).
    pub fn count(&mut self, item_bytes: usize) -> Result<usize> {
        let n = self.u64()? as usize;
        if n.saturating_mul(item_bytes.max(1)) > self.bytes.len() - self.at {
            return Err(bad_input_msg(format!(
                "{}: corrupt: a count exceeds the payload",
                self.path.display()
            )));
        }
        Ok(n)
    }

    pub fn text(&mut self) -> Result<String> {
        let n = self.count(1)?;
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| bad_input_msg(format!("{}: corrupt: a name is not UTF-8", self.path.display())))
    }

    /// Skips `n` bytes.
    pub fn skip(&mut self, n: usize) -> Result<()> {
        self.take(n).map(|_| ())
    }

    /// The bytes left (all taken).
    pub fn rest(&mut self) -> &[u8] {
        let out = &self.bytes[self.at..];
        self.at = self.bytes.len();
        out
    }

    /// Bytes left.
    pub fn rest_len(&self) -> usize {
        self.bytes.len() - self.at
    }

    pub fn is_done(&self) -> bool {
        self.at == self.bytes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_index_over_count_and_refuses_the_rest() {
        assert_eq!("3/8".parse::<Shard>(), Ok(Shard { index: 3, count: 8 }));
        assert_eq!("0/1".parse::<Shard>(), Ok(Shard { index: 0, count: 1 }));
        for bad in ["8/8", "1/0", "-1/4", "a/4", "3", "3/", "/4", "2/2000000"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    /// Every unit lands in exactly one block, in order, and blocks of
    /// unequal costs carry about equal totals.
    #[test]
    fn blocks_cover_every_unit_once_with_balanced_cost() {
        let costs: Vec<u64> = (0..1000u64).rev().collect(); // upper rows: n - 1 - i pairs
        for count in [1, 2, 3, 7, 16, 1000, 1500] {
            let blocks: Vec<Range<usize>> =
                (0..count).map(|index| balanced_range(&costs, Shard { index, count })).collect();
            assert_eq!(blocks[0].start, 0);
            assert_eq!(blocks.last().unwrap().end, costs.len());
            assert!(blocks.windows(2).all(|w| w[0].end == w[1].start));
            if count <= 16 {
                let total: u64 = costs.iter().sum();
                for b in &blocks {
                    let cost: u64 = costs[b.clone()].iter().sum();
                    let ideal = total / count as u64;
                    assert!(cost.abs_diff(ideal) <= 1000, "{count}: {cost} vs {ideal}");
                }
            }
        }
        // Cost-balanced, not count-balanced: the first block of two is the short one.
        let halves = balanced_range(&costs, Shard { index: 0, count: 2 });
        assert!(halves.end < 350, "{halves:?}");
    }

    #[test]
    fn a_written_part_reads_back_and_any_damage_is_refused() {
        let dir = std::env::temp_dir().join(format!("radiant-shard-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("part.bin");
        let header = Header {
            command: "test".into(),
            fingerprint: "00ff".into(),
            options: "o".into(),
            shard: 1,
            count: 2,
            start: 5,
            end: 10,
            total: 10,
            units: "rows".into(),
        };
        let mut w = PartWriter::create(&path, &header).unwrap();
        w.u32(7).unwrap();
        w.f64(0.1).unwrap();
        w.text("név").unwrap();
        w.finish().unwrap();
        let part = Part::read(&path).unwrap();
        assert_eq!(part.header, header);
        let mut r = part.reader();
        assert_eq!((r.u32().unwrap(), r.f64().unwrap().to_bits()), (7, 0.1f64.to_bits()));
        assert_eq!(r.text().unwrap(), "név");
        assert!(r.is_done() && r.u32().is_err());
        assert!(already_done(&path, &header, true));
        let mut bytes = std::fs::read(&path).unwrap();
        let k = bytes.len() - 20;
        bytes[k] ^= 1;
        std::fs::write(&path, &bytes).unwrap();
        let e = Part::read(&path).err().unwrap().to_string();
        assert!(e.contains("checksum") && e.contains("part.bin"), "{e}");
        assert!(!already_done(&path, &header, true));
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        assert!(Part::read(&path).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
