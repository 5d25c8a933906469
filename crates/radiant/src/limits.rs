//! Size limits as part of the interface: what an image, a mesh or a dense
//! matrix will need is estimated from its dimensions and refused, with a
//! message that names the size and the limit, before anything is
//! allocated (a request that cannot be met must not end in an allocation
//! failure, which aborts the process).
//!
//! The memory budget is the machine's physical memory (`MemTotal` of
//! `/proc/meminfo`; 16 GiB where that cannot be read), or the
//! `RADIANT_MEMORY_LIMIT` environment variable (bytes, with an optional
//! `K`, `M`, `G` or `T` suffix, powers of 1024). The estimates are lower
//! bounds of the main arrays, so a refused request could never have run;
//! one that passes may still be slow. See docs/RELIABILITY.md.

use std::fmt;
use thiserror::Error;

/// The environment variable that overrides the memory budget.
pub const MEMORY_LIMIT_VAR: &str = "RADIANT_MEMORY_LIMIT";

/// The budget used where the machine's memory cannot be read (bytes).
const FALLBACK_MEMORY: u64 = 16 << 30;

/// Bytes a rendered pixel holds per film layer: the Welford statistics
/// (count, mean, M2: 56 bytes) and the splat sums (32 bytes), plus the
/// displayed image (24 bytes) and an 8-bit copy for PNG and the preview.
pub const IMAGE_BYTES_PER_PIXEL_LAYER: u64 = 56 + 32 + 24 + 8;

/// Bytes a patch of a mesh holds at least: its polygon (up to four
/// vertices), measures and surface (about 160 bytes), with the per-patch
/// arrays of the solvers and the ray-casting structures built on it.
pub const BYTES_PER_PATCH: u64 = 512;

/// Most patches (or radiosity elements) a mesh may have: patch ids are
/// 32-bit.
pub const MAX_PATCHES: u64 = u32::MAX as u64;

/// Most pixels an image may have: pixel indices are 32-bit.
pub const MAX_PIXELS: u64 = u32::MAX as u64;

/// A request that is too large.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum LimitError {
    /// More memory than the budget.
    #[error("{what} needs about {} of memory, more than the limit of {} ({}); {hint}", Bytes(*needs), Bytes(*limit), limit_source())]
    Memory { what: String, needs: u64, limit: u64, hint: String },
    /// More items than the program can index.
    #[error("{what}: {count} is more than the {max} radiant can index; {hint}")]
    Count { what: String, count: u128, max: u64, hint: String },
}

/// Where the budget came from, for messages.
fn limit_source() -> String {
    match std::env::var(MEMORY_LIMIT_VAR) {
        Ok(_) => format!("set by {MEMORY_LIMIT_VAR}"),
        Err(_) => format!("this machine's memory; {MEMORY_LIMIT_VAR} overrides it"),
    }
}

/// A byte count in binary units, for messages.
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
        let mut value = self.0 as f64;
        let mut unit = 0;
        while value >= 1024.0 && unit + 1 < units.len() {
            value /= 1024.0;
            unit += 1;
        }
        if unit == 0 { write!(f, "{} B", self.0) } else { write!(f, "{value:.1} {}", units[unit]) }
    }
}

/// The limits a run works within.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Memory budget in bytes.
    pub memory_bytes: u64,
}

impl Default for Limits {
    /// The budget of this process: `RADIANT_MEMORY_LIMIT` if set and
    /// valid, else the machine's physical memory.
    fn default() -> Limits {
        let env = std::env::var(MEMORY_LIMIT_VAR).ok().and_then(|v| parse_bytes(&v));
        Limits { memory_bytes: env.unwrap_or_else(physical_memory) }
    }
}

/// `"1.5G"`, `"512M"`, `"100000"`: bytes with an optional binary suffix.
pub fn parse_bytes(text: &str) -> Option<u64> {
    let text = text.trim();
    let (number, scale) = match text.char_indices().last()? {
        (k, 'k' | 'K') => (&text[..k], 1u64 << 10),
        (k, 'm' | 'M') => (&text[..k], 1 << 20),
        (k, 'g' | 'G') => (&text[..k], 1 << 30),
        (k, 't' | 'T') => (&text[..k], 1 << 40),
        _ => (text, 1),
    };
    let value = number.trim().parse::<f64>().ok().filter(|v| v.is_finite() && *v > 0.0)?;
    let bytes = value * scale as f64;
    (bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// `MemTotal` of `/proc/meminfo`, else [`FALLBACK_MEMORY`].
fn physical_memory() -> u64 {
    let text = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    text.lines()
        .find_map(|l| l.strip_prefix("MemTotal:"))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|kb| kb.trim().parse::<u64>().ok())
        .map_or(FALLBACK_MEMORY, |kb| kb.saturating_mul(1024))
}

impl Limits {
    /// Refuses `needs` bytes for `what` when they exceed the budget.
    pub fn memory(&self, what: impl Into<String>, needs: u64, hint: &str) -> Result<(), LimitError> {
        if needs <= self.memory_bytes {
            return Ok(());
        }
        Err(LimitError::Memory { what: what.into(), needs, limit: self.memory_bytes, hint: hint.into() })
    }

    /// Refuses a `width` x `height` image of `layers` film layers that
    /// cannot be indexed or would not fit in memory.
    pub fn image(&self, width: u32, height: u32, layers: usize) -> Result<(), LimitError> {
        let what = format!("a {width} x {height} image");
        let hint = "give a smaller --width/--height";
        let pixels = u64::from(width) * u64::from(height);
        if pixels > MAX_PIXELS {
            return Err(LimitError::Count { what, count: pixels.into(), max: MAX_PIXELS, hint: hint.into() });
        }
        let needs = pixels.saturating_mul(IMAGE_BYTES_PER_PIXEL_LAYER).saturating_mul(layers.max(1) as u64);
        self.memory(what, needs, hint)
    }

    /// Refuses a mesh of `patches` patches (a count from
    /// [`crate::geom::Mesh::subdivided_count`]) that cannot be indexed or
    /// would not fit in memory.
    pub fn patches(&self, patches: u128, hint: &str) -> Result<(), LimitError> {
        let what = format!("a mesh of {patches} patches");
        if patches > MAX_PATCHES as u128 {
            return Err(LimitError::Count { what, count: patches, max: MAX_PATCHES, hint: hint.into() });
        }
        self.memory(what, (patches as u64).saturating_mul(BYTES_PER_PATCH), hint)
    }

    /// Refuses a dense `n` x `n` matrix of f64 that would not fit.
    pub fn dense_matrix(&self, n: usize, hint: &str) -> Result<(), LimitError> {
        let needs = (n as u64).saturating_mul(n as u64).saturating_mul(8);
        self.memory(format!("a dense {n} x {n} matrix"), needs, hint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_counts_parse_with_binary_suffixes() {
        assert_eq!(parse_bytes("100000"), Some(100_000));
        assert_eq!(parse_bytes("2K"), Some(2048));
        assert_eq!(parse_bytes("1.5g"), Some(3 << 29));
        assert_eq!(parse_bytes(" 8 G "), Some(8 << 30));
        for bad in ["", "G", "-1G", "nan", "1e300T", "12Q"] {
            assert_eq!(parse_bytes(bad), None, "{bad}");
        }
        assert_eq!(Bytes(1536).to_string(), "1.5 KiB");
        assert_eq!(Bytes(12).to_string(), "12 B");
    }

    #[test]
    fn images_beyond_the_budget_or_the_index_are_refused() {
        let limits = Limits { memory_bytes: 1 << 30 };
        limits.image(1024, 1024, 1).unwrap();
        let err = limits.image(30_000, 30_000, 1).unwrap_err();
        assert!(matches!(err, LimitError::Memory { .. }), "{err}");
        assert!(err.to_string().contains("30000 x 30000") && err.to_string().contains("1.0 GiB"), "{err}");
        let huge = Limits { memory_bytes: u64::MAX }.image(1_000_000_000, 1_000_000_000, 1);
        assert!(matches!(huge, Err(LimitError::Count { .. })));
    }

    #[test]
    fn meshes_and_matrices_are_estimated() {
        let limits = Limits { memory_bytes: 1 << 30 };
        limits.patches(1000, "").unwrap();
        assert!(limits.patches(1 << 40, "").is_err());
        assert!(limits.patches(u128::MAX, "").is_err());
        limits.dense_matrix(1000, "").unwrap();
        assert!(limits.dense_matrix(20_000, "").is_err());
    }
}
