//! One row of a form-factor matrix.

/// The factors F_i* from one patch i to every patch j, stored densely with a
/// list of the entries touched since the last clear, so clearing and
/// iterating cost O(entries seen) rather than O(N).
#[derive(Clone, Debug)]
pub struct FormFactorRow {
    values: Vec<f64>,
    touched: Vec<u32>,
    /// Estimated absolute error of each entry (empty until an engine
    /// gives one; then as long as `values`).
    errors: Vec<f64>,
}

impl FormFactorRow {
    /// A zero row over `len` patches.
    pub fn new(len: usize) -> FormFactorRow {
        FormFactorRow { values: vec![0.0; len], touched: Vec::new(), errors: Vec::new() }
    }

    /// Number of patches the row spans.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True for a row over no patches.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Sets every entry to zero.
    pub fn clear(&mut self) {
        for &j in &self.touched {
            self.values[j as usize] = 0.0;
            if let Some(e) = self.errors.get_mut(j as usize) {
                *e = 0.0;
            }
        }
        self.touched.clear();
    }

    /// Adds `factor` (>= 0) to F_ij.
    #[inline]
    pub fn add(&mut self, j: usize, factor: f64) {
        debug_assert!(factor >= 0.0, "form factors are non-negative");
        if factor <= 0.0 {
            return;
        }
        self.touch(j);
        self.values[j] += factor;
    }

    /// Records j as touched the first time it gets a value or an error.
    fn touch(&mut self, j: usize) {
        if self.values[j] == 0.0 && self.errors.get(j).is_none_or(|&e| e == 0.0) {
            self.touched.push(j as u32);
        }
    }

    /// Adds `factor` (>= 0) to F_ij with its estimated absolute error
    /// `error` (>= 0).
    pub fn add_estimate(&mut self, j: usize, factor: f64, error: f64) {
        if self.errors.is_empty() {
            self.errors = vec![0.0; self.values.len()];
        }
        if factor <= 0.0 && error <= 0.0 {
            return;
        }
        self.touch(j);
        self.values[j] += factor.max(0.0);
        self.errors[j] += error.max(0.0);
    }

    /// The estimated absolute error of F_ij (0 when the engine gives none).
    pub fn error(&self, j: usize) -> f64 {
        self.errors.get(j).copied().unwrap_or(0.0)
    }

    /// Σ_j of the estimated entry errors: a bound on the row's L1 error by
    /// the engine's own estimate (0 when it gives none).
    pub fn error_sum(&self) -> f64 {
        if self.errors.is_empty() {
            return 0.0;
        }
        self.touched.iter().map(|&j| self.errors[j as usize]).sum()
    }

    /// The dense entries, indexed by patch.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Keeps the entries for which `keep(j, F_ij)` is true and sets the
    /// others to zero.
    pub fn retain(&mut self, mut keep: impl FnMut(usize, f64) -> bool) {
        let (values, errors) = (&mut self.values, &mut self.errors);
        self.touched.retain(|&j| {
            let j = j as usize;
            let kept = keep(j, values[j]);
            if !kept {
                values[j] = 0.0;
                if let Some(e) = errors.get_mut(j) {
                    *e = 0.0;
                }
            }
            kept
        });
    }

    /// The non-zero entries `(j, F_ij)` in ascending j.
    pub fn nonzeros(&mut self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.touched.sort_unstable();
        let values = &self.values;
        self.touched.iter().map(move |&j| (j as usize, values[j as usize]))
    }

    /// The non-zero entries `(j, F_ij, estimated error)` in ascending j.
    pub fn estimates(&mut self) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
        self.touched.sort_unstable();
        let (values, errors) = (&self.values, &self.errors);
        self.touched.iter().map(move |&j| {
            let j = j as usize;
            (j, values[j], errors.get(j).copied().unwrap_or(0.0))
        })
    }

    /// Sum over j of F_ij: 1 for a patch inside a closed enclosure.
    pub fn sum(&self) -> f64 {
        self.touched.iter().map(|&j| self.values[j as usize]).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn add_clear_and_iterate() {
        let mut row = FormFactorRow::new(5);
        row.add(3, 0.25);
        row.add(1, 0.5);
        row.add(3, 0.25);
        assert_eq!(row.values(), &[0.0, 0.5, 0.0, 0.5, 0.0]);
        assert_eq!(row.sum(), 1.0);
        assert_eq!(row.nonzeros().collect::<Vec<_>>(), vec![(1, 0.5), (3, 0.5)]);
        row.clear();
        assert!(row.values().iter().all(|&f| f == 0.0));
        assert_eq!(row.nonzeros().count(), 0);
        assert_eq!(row.error_sum(), 0.0);
        row.add_estimate(2, 0.5, 1e-3);
        row.add_estimate(4, 0.0, 2e-3);
        assert_eq!((row.error(2), row.error(4), row.error(0)), (1e-3, 2e-3, 0.0));
        assert!((row.error_sum() - 3e-3).abs() < 1e-18);
        row.clear();
        assert_eq!(row.error_sum(), 0.0);
    }
}
