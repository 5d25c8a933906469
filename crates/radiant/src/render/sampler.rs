//! Deterministic sample streams: one per (seed, pixel, sample).
//!
//! The stream of sample `s` of pixel `p` depends on `(seed, p, s)` only,
//! never on the thread or the order of work, so an image depends on the
//! seed and the per-pixel sample counts alone (pbrt-v4's
//! `StartPixelSample`).
//!
//! Two-dimensional requests (film position, light point, BSDF direction)
//! are low-discrepancy: the first two Sobol dimensions, a (0, 2)-sequence,
//! with Owen scrambling and index shuffling by hashing (Burley 2020,
//! "Practical Hash-based Owen Scrambling", JCGT 9(4)), seeded per pixel and
//! per request, as pbrt-v4's `PaddedSobolSampler`. The shuffle keeps every
//! aligned power-of-two prefix of a pixel's samples a (0, m, 2)-net, so
//! any sample count stays stratified. One-dimensional requests (light and
//! lobe choice, Russian roulette) and 2D requests past [`QMC_PAIRS`] use a
//! PCG stream; the light choice is folded into the light's 2D point (see
//! `LightSet::sample`).

use rand::RngExt;
use rand_pcg::Pcg64Mcg;

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective mix that
/// turns nearby inputs into unrelated 64-bit values.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 2D requests per sample served by the scrambled Sobol points: the film
/// position and the light and BSDF samples of the first three vertices,
/// where stratification pays; deeper vertices see smooth, already
/// averaged light and use the cheaper PCG stream.
pub const QMC_PAIRS: u32 = 7;

/// The Laine-Karras permutation with Burley's constants: a hash in which
/// each output bit depends only on the input bits below it.
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Sobol dimension 1, bit-reversed, of each byte value at each byte
/// position of the index (the generator matrix is linear over GF(2), so
/// the XOR of the four entries is the point): direction numbers
/// `v_0 = 2^31`, `v_k = v_{k-1} xor (v_{k-1} >> 1)` (1, 3, 5, 15, 17, ...).
/// Stored reversed because the output scramble works on reversed digits.
const SOBOL1_REVERSED: [[u32; 256]; 4] = sobol1_tables();

const fn sobol1_tables() -> [[u32; 256]; 4] {
    let mut v = [0u32; 32];
    v[0] = 1 << 31;
    let mut k = 1;
    while k < 32 {
        v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        k += 1;
    }
    let mut tables = [[0u32; 256]; 4];
    let mut byte = 0;
    while byte < 4 {
        let mut value = 0;
        while value < 256 {
            let (mut x, mut bit) = (0u32, 0);
            while bit < 8 {
                if (value >> bit) & 1 == 1 {
                    x ^= v[byte * 8 + bit];
                }
                bit += 1;
            }
            tables[byte][value] = x.reverse_bits();
            value += 1;
        }
        byte += 1;
    }
    tables
}

/// Sobol dimension 1 of index `i`, bit-reversed.
fn sobol1_reversed(i: u32) -> u32 {
    let b = i.to_le_bytes();
    SOBOL1_REVERSED[0][b[0] as usize]
        ^ SOBOL1_REVERSED[1][b[1] as usize]
        ^ SOBOL1_REVERSED[2][b[2] as usize]
        ^ SOBOL1_REVERSED[3][b[3] as usize]
}

fn unit(x: u32) -> f64 {
    x as f64 * (1.0 / 4_294_967_296.0)
}

/// Uniform numbers in [0, 1) for one pixel sample.
pub struct Sampler {
    rng: Pcg64Mcg,
    /// Per-pixel key of the scrambles.
    pixel_key: u64,
    /// The sample index, bit-reversed (its van der Corput point).
    reversed_index: u32,
    pair: u32,
}

impl Sampler {
    /// The stream of sample `sample` of pixel `pixel` under `seed`.
    pub fn new(seed: u64, pixel: u64, sample: u64) -> Sampler {
        let hi = mix(seed ^ mix(pixel));
        let lo = mix(hi ^ mix(sample.wrapping_add(0x5851_F42D_4C95_7F2D)));
        // The MCG state must be odd.
        let rng = Pcg64Mcg::new(((hi as u128) << 64 | lo as u128) | 1);
        let index = sample.min(u32::MAX as u64) as u32;
        Sampler { rng, pixel_key: hi, reversed_index: index.reverse_bits(), pair: 0 }
    }

    pub fn next_1d(&mut self) -> f64 {
        self.rng.random()
    }

    /// A 2D point: scrambled Sobol for the first [`QMC_PAIRS`] requests.
    ///
    /// Owen scrambling of a binary fraction `x` is `rev(LK(rev(x)))` with
    /// the Laine-Karras hash `LK`, and the index shuffle is the same
    /// scramble of the index `i`: `j = rev(LK(rev(i)))`. Dimension 0 of `j`
    /// is `rev(j)`, so its scrambled value is `rev(LK(j))`; dimension 1's
    /// is `rev(LK(rev(sobol_1(j))))`, with `rev(sobol_1)` tabulated. The
    /// reversals that cancel are not computed and `rev(i)` is kept.
    pub fn next_2d(&mut self) -> [f64; 2] {
        if self.pair >= QMC_PAIRS {
            return [self.next_1d(), self.next_1d()];
        }
        let h = mix(self.pixel_key ^ (self.pair as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        self.pair += 1;
        let shuffled = laine_karras(self.reversed_index, h as u32).reverse_bits();
        let seed_y = ((h >> 32) as u32).rotate_left(13) ^ 0x68e3_1da4;
        let x = laine_karras(shuffled, (h >> 32) as u32).reverse_bits();
        let y = laine_karras(sobol1_reversed(shuffled), seed_y).reverse_bits();
        [unit(x), unit(y)]
    }

    /// One PCG number, then a 2D point (a choice, then a position).
    pub fn next_3d(&mut self) -> [f64; 3] {
        let c = self.next_1d();
        let [u, v] = self.next_2d();
        [c, u, v]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every aligned power-of-two prefix of a pixel's 2D points is a
    /// (0, m, 2)-net: each of the 2^m elementary boxes of every shape
    /// (2^a x 2^(m-a)) holds exactly one point.
    #[test]
    fn pairs_are_stratified_nets_for_every_prefix() {
        for m in [2u32, 4, 6] {
            let n = 1usize << m;
            for request in 0..3 {
                let points: Vec<[f64; 2]> = (0..n as u64)
                    .map(|s| {
                        let mut sampler = Sampler::new(5, 77, s);
                        for _ in 0..request {
                            let _ = sampler.next_2d();
                        }
                        sampler.next_2d()
                    })
                    .collect();
                for a in 0..=m {
                    let (nx, ny) = (1usize << a, 1usize << (m - a));
                    let mut seen = vec![0; n];
                    for [x, y] in &points {
                        seen[(x * nx as f64) as usize * ny + (y * ny as f64) as usize] += 1;
                    }
                    assert!(seen.iter().all(|c| *c == 1), "m {m} request {request} boxes {nx}x{ny}");
                }
            }
        }
    }

    /// The byte tables reproduce the first direction numbers of Sobol's
    /// second dimension (Joe & Kuo: m = 1, 3, 5, 15, 17, 51).
    #[test]
    fn sobol_second_dimension_matches_its_direction_numbers() {
        let m = [1u32, 3, 5, 15, 17, 51];
        for (k, mk) in m.iter().enumerate() {
            assert_eq!(sobol1_reversed(1 << k).reverse_bits(), mk << (31 - k), "v_{k}");
        }
        assert_eq!(sobol1_reversed(3).reverse_bits(), (1u32 << 31) ^ (3 << 30));
    }

    #[test]
    fn streams_depend_only_on_their_key() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut s = Sampler::new(7, 12, 3);
                move |_| s.next_1d()
            })
            .collect();
        let mut again = Sampler::new(7, 12, 3);
        assert!(a.iter().all(|v| *v == again.next_1d()));
        assert_ne!(Sampler::new(7, 12, 4).next_1d(), a[0]);
        assert_ne!(Sampler::new(7, 13, 3).next_1d(), a[0]);
        assert_ne!(Sampler::new(8, 12, 3).next_1d(), a[0]);
    }
}
