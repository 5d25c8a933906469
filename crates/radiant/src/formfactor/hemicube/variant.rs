//! Which hemi-cube variant to run: the accelerations of Rushmeier, Baum &
//! Hall (1991, Table 1) and radiant's two extensions, each on or off.
//!
//! The paper's variants (its SW, and its SC and PC applied to software):
//! - **SW**: every polygon to every face, depth buffer and item buffer,
//!   one delta form factor added per pixel (Cohen & Greenberg 1985).
//! - **SC** (spatial coherence): only the polygons listed in cells of a
//!   fixed uniform grid that lie at least partly in front of the shooter
//!   are sent to the faces ([`super::grid`]).
//! - **PC** (pixel coherence): the same rasterisation; the item buffer is
//!   summed in scan order with cumulative delta form factors, one
//!   difference per run of equal ids, i.e. one addition per change of id.
//!
//! radiant's extensions, named as such (not in the paper):
//! - **FC** (face culling): per face, skip the polygons with every vertex
//!   outside one of the face's frustum planes (the paper proposes culling
//!   grid cells per face, and did not build it).
//! - **SB** (span buffer): visibility resolved per scan line as sorted
//!   visible segments ([`super::spans`]) instead of depth and item
//!   buffers; with PC each segment costs one difference of cumulative
//!   factors, without PC its pixels' delta factors are added one by one.
//!
//! Every combination gives the same item buffers pixel for pixel, so the
//! same matrix up to the order of summation (see [`super`]).

use std::fmt;
use std::str::FromStr;

/// A hemi-cube variant: any combination of SC, PC, FC and SB
/// (SW when none is on). Written as `sw` or the names joined by `+`,
/// e.g. `sc+pc` (the paper's best) or `sc+pc+fc+sb` (the default).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Coherence {
    /// SC: send only polygons in grid cells in front of the shooter.
    pub spatial: bool,
    /// PC: sum cumulative factors per run of equal ids.
    pub pixel: bool,
    /// FC (extension): per face, skip polygons outside its frustum.
    pub face_culling: bool,
    /// SB (extension): span buffer instead of depth and item buffers.
    pub span_buffer: bool,
}

impl Default for Coherence {
    /// Everything on: the fastest variant.
    fn default() -> Coherence {
        Coherence::ALL_ON
    }
}

/// The accessor of one switch.
type Switch = fn(&mut Coherence) -> &mut bool;

/// Names of the switches in written order, with their accessors.
const SWITCHES: [(&str, Switch); 4] = [
    ("sc", |c| &mut c.spatial),
    ("pc", |c| &mut c.pixel),
    ("fc", |c| &mut c.face_culling),
    ("sb", |c| &mut c.span_buffer),
];

impl Coherence {
    /// SW: the original algorithm.
    pub const SW: Coherence =
        Coherence { spatial: false, pixel: false, face_culling: false, span_buffer: false };
    /// SC alone.
    pub const SC: Coherence = Coherence { spatial: true, ..Coherence::SW };
    /// PC alone.
    pub const PC: Coherence = Coherence { pixel: true, ..Coherence::SW };
    /// SC and PC: the paper's best software-applicable combination.
    pub const SC_PC: Coherence = Coherence { spatial: true, pixel: true, ..Coherence::SW };
    /// SC, PC and both extensions (the default).
    pub const ALL_ON: Coherence =
        Coherence { spatial: true, pixel: true, face_culling: true, span_buffer: true };
    /// The paper's four variants, in Table 1's order of accelerations.
    pub const PAPER: [Coherence; 4] = [Coherence::SW, Coherence::SC, Coherence::PC, Coherence::SC_PC];

    /// All 16 combinations (SW first, everything on last).
    pub fn all() -> impl Iterator<Item = Coherence> {
        (0u8..16).map(|bits| {
            let mut c = Coherence::SW;
            for (k, (_, switch)) in SWITCHES.iter().enumerate() {
                *switch(&mut c) = bits & (1 << k) != 0;
            }
            c
        })
    }

    /// True when an extension (FC or SB) is on.
    pub fn has_extension(self) -> bool {
        self.face_culling || self.span_buffer
    }
}

impl fmt::Display for Coherence {
    /// `sw`, or the switches that are on joined by `+` in the order sc, pc, fc, sb.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut copy = *self;
        let names: Vec<&str> =
            SWITCHES.iter().filter_map(|(name, switch)| (*switch(&mut copy)).then_some(*name)).collect();
        if names.is_empty() { f.write_str("sw") } else { f.write_str(&names.join("+")) }
    }
}

/// A `--coherence` value that names no variant.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown hemi-cube variant {0:?}: give sw, or any of sc, pc, fc, sb joined by + (e.g. sc+pc), or all"
)]
pub struct CoherenceParseError(pub String);

impl FromStr for Coherence {
    type Err = CoherenceParseError;

    /// `sw`, `all`, or switch names joined by `+` in any order (each once).
    fn from_str(text: &str) -> Result<Coherence, CoherenceParseError> {
        let lower = text.trim().to_ascii_lowercase();
        match lower.as_str() {
            "sw" => return Ok(Coherence::SW),
            "all" => return Ok(Coherence::ALL_ON),
            _ => {}
        }
        let bad = || CoherenceParseError(text.to_string());
        let mut c = Coherence::SW;
        for token in lower.split('+') {
            let (_, switch) = SWITCHES.iter().find(|(name, _)| *name == token.trim()).ok_or_else(bad)?;
            let on = switch(&mut c);
            if *on {
                return Err(bad());
            }
            *on = true;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_for_every_combination() {
        let all: Vec<Coherence> = Coherence::all().collect();
        assert_eq!(all.len(), 16);
        assert_eq!(all[0], Coherence::SW);
        assert_eq!(all[15], Coherence::ALL_ON);
        for c in all {
            let text = c.to_string();
            assert_eq!(text.parse::<Coherence>(), Ok(c), "{text}");
        }
        assert_eq!(Coherence::SC_PC.to_string(), "sc+pc");
        assert_eq!(Coherence::default().to_string(), "sc+pc+fc+sb");
    }

    #[test]
    fn parsing_accepts_any_order_and_refuses_the_rest() {
        assert_eq!("PC+sc".parse(), Ok(Coherence::SC_PC));
        assert_eq!("all".parse(), Ok(Coherence::ALL_ON));
        assert_eq!(" sw ".parse(), Ok(Coherence::SW));
        for bad in ["", "both", "sc+sc", "sc+", "sw+pc", "pixel"] {
            assert!(bad.parse::<Coherence>().is_err(), "{bad:?}");
        }
        assert!(!Coherence::SC_PC.has_extension() && Coherence::default().has_extension());
    }
}
