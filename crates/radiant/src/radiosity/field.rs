//! [`BandField`]: a spectral quantity per item (element, patch, or pair of
//! patches), the shape of every per-element value of the radiosity
//! solvers: radiosity B and unshot radiosity ΔB (W/m²), irradiance H
//! (W/m²), radiance I (W/(m² sr)), one value per band.
//!
//! Items are stored item-major (`values[item * bands + band]`), the layout
//! of [`super::ProgressiveState`]'s vectors, so a field can be built from
//! them and handed back without copying element by element.

/// One value per item and band, item-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BandField {
    bands: usize,
    values: Vec<f64>,
}

impl BandField {
    /// `items` items of `bands` zeros.
    pub fn zeros(items: usize, bands: usize) -> BandField {
        BandField { bands, values: vec![0.0; items * bands] }
    }

    /// A field over the item-major `values` (its length a multiple of `bands`).
    ///
    /// # Panics
    /// If `bands` is 0 or does not divide the length.
    pub fn from_values(bands: usize, values: Vec<f64>) -> BandField {
        assert!(bands > 0 && values.len().is_multiple_of(bands), "{} values in {bands} bands", values.len());
        BandField { bands, values }
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// Number of items.
    pub fn items(&self) -> usize {
        self.values.len().checked_div(self.bands).unwrap_or(0)
    }

    /// The bands of item `i`.
    #[inline]
    pub fn get(&self, item: usize) -> &[f64] {
        &self.values[item * self.bands..][..self.bands]
    }

    /// The bands of item `i`, mutable.
    #[inline]
    pub fn get_mut(&mut self, item: usize) -> &mut [f64] {
        &mut self.values[item * self.bands..][..self.bands]
    }

    /// Adds `scale × x` (one value per band) to item `i`.
    #[inline]
    pub fn add_scaled(&mut self, item: usize, x: &[f64], scale: f64) {
        for (v, x) in self.get_mut(item).iter_mut().zip(x) {
            *v += scale * x;
        }
    }

    /// Sets every value of item `i` to zero.
    pub fn clear_item(&mut self, item: usize) {
        self.get_mut(item).fill(0.0);
    }

    /// Sets every value to zero.
    pub fn clear(&mut self) {
        self.values.fill(0.0);
    }

    /// Σ_b |x_b| of item `i`.
    pub fn magnitude(&self, item: usize) -> f64 {
        self.get(item).iter().map(|x| x.abs()).sum()
    }

    /// The item-major values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The item-major values, giving up the field.
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }

    /// Every item, in order.
    pub fn iter(&self) -> std::slice::ChunksExact<'_, f64> {
        self.values.chunks_exact(self.bands.max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_are_band_slices_in_item_major_order() {
        let mut f = BandField::zeros(3, 2);
        f.add_scaled(1, &[1.0, -2.0], 0.5);
        f.add_scaled(1, &[1.0, 0.0], 1.0);
        assert_eq!(f.get(1), &[1.5, -1.0]);
        assert_eq!(f.magnitude(1), 2.5);
        assert_eq!(f.values(), &[0.0, 0.0, 1.5, -1.0, 0.0, 0.0]);
        assert_eq!(f.items(), 3);
        assert_eq!(f.iter().nth(1), Some(&[1.5, -1.0][..]));
        f.clear_item(1);
        assert_eq!(f, BandField::zeros(3, 2));
        let g = BandField::from_values(2, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(g.get(1), &[3.0, 4.0]);
        assert_eq!(g.into_values(), vec![1.0, 2.0, 3.0, 4.0]);
    }
}
