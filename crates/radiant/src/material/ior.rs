//! Named refractive indices: dielectrics (real index) and conductors
//! (complex index `eta + i k` per sRGB band).
//!
//! Dielectric indices are those of Mitsuba 3's manual ("IOR values", from
//! standard handbooks at visible wavelengths). Conductor spectra are in
//! `data/conductors.txt` (the luxpop.com database, compiled from Palik,
//! "Handbook of Optical Constants of Solids", Academic Press 1985-1998, as
//! shipped with Mitsuba 3; written by `benchmarks/conductor_data.py`); each
//! of `eta` and `k` is turned into linear sRGB by integrating against the
//! CIE 1931 colour matching functions under an equal-energy illuminant
//! ([`SampledSpectrum::to_linear_srgb`]), the conversion Mitsuba 3's RGB
//! modes apply to spectral properties.

use super::{Rgb, SampledSpectrum};

/// Indices of refraction by name (Mitsuba 3 manual, "IOR values").
pub const DIELECTRIC_IORS: &[(&str, f64)] = &[
    ("vacuum", 1.0),
    ("helium", 1.00004),
    ("hydrogen", 1.00013),
    ("air", 1.00028),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.575),
    ("diamond", 2.419),
];

/// The index of refraction of a named dielectric (case-insensitive).
pub fn dielectric_ior(name: &str) -> Option<f64> {
    DIELECTRIC_IORS.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)).map(|(_, v)| *v)
}

const CONDUCTOR_DATA: &str = include_str!("data/conductors.txt");

/// The names of the tabulated conductors (chemical symbols and compounds;
/// `_palik` variants where the database has a second source).
pub fn conductor_names() -> Vec<&'static str> {
    CONDUCTOR_DATA.lines().filter_map(|l| l.strip_prefix("material ")).collect()
}

/// The complex index `(eta, k)` of a named conductor in linear sRGB; the
/// name `none` is a perfect reflector (`eta = 0`, `k = infinity` in the
/// limit, returned as `k` = 1e6).
pub fn conductor_ior(name: &str) -> Option<(Rgb, Rgb)> {
    if name == "none" {
        return Some((Rgb::BLACK, Rgb::splat(1e6)));
    }
    let mut lines = CONDUCTOR_DATA.lines().skip_while(|l| l.strip_prefix("material ") != Some(name));
    lines.next()?;
    let (mut w, mut eta, mut k) = (Vec::new(), Vec::new(), Vec::new());
    for line in lines.take_while(|l| !l.starts_with("material ")) {
        let v: Vec<f64> = line.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if let [l, e, kk] = v[..] {
            w.push(l);
            eta.push(e);
            k.push(kk);
        }
    }
    let to_rgb = |v: Vec<f64>| SampledSpectrum::new(w.clone(), v).ok().map(|s| s.to_linear_srgb());
    Some((to_rgb(eta)?, to_rgb(k)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against Mitsuba 3.9's own conversion of the same spectra in its
    /// `scalar_rgb` mode (values printed by `mi.traverse` of a conductor
    /// BSDF): our CIE fit (Wyman et al. 2013) is good to about 1 % of each
    /// colour matching function's peak, so a few percent per band.
    #[test]
    fn named_conductors_match_mitsubas_rgb() {
        let mitsuba = [
            ("Au", [0.143036, 0.375307, 1.44205], [3.983, 2.38556, 1.60336]),
            ("Ag", [0.155276, 0.116728, 0.138388], [4.82835, 3.12222, 2.1469]),
            ("Al", [1.6575, 0.880405, 0.521244], [9.22381, 6.2695, 4.837]),
            ("Cu", [0.201005, 0.92375, 1.10222], [3.91326, 2.45305, 2.14209]),
            ("Cr", [4.36967, 2.91651, 1.6549], [5.20655, 4.23131, 3.7547]),
        ];
        for (name, eta, k) in mitsuba {
            let (e, kk) = conductor_ior(name).unwrap();
            for (got, want) in e.to_array().iter().zip(eta).chain(kk.to_array().iter().zip(k)) {
                assert!((got - want).abs() < 0.03 * want + 0.01, "{name}: {e:?} {kk:?}");
            }
        }
        assert!(conductor_names().len() > 40 && conductor_ior("Unobtainium").is_none());
        assert_eq!(dielectric_ior("BK7"), Some(1.5046));
    }
}
