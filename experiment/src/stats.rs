//! Descriptive statistics over seeds: count, mean, standard deviation, minimum and maximum.
//!
//! The standard deviation is the sample one (divided by n - 1), the spread one would expect
//! between seeds; with fewer than two values it is undefined and given as `None`, as are all
//! the statistics of no values, rather than a zero that would look like a measurement.

use serde::Serialize;

/// Statistics of a list of numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// How many values there were.
    pub count: usize,
    pub mean: Option<f64>,
    /// The sample standard deviation; `None` for fewer than two values.
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Stats {
    /// The statistics of `values`, summed in the order given so the result does not depend on
    /// anything but the values and their order.
    pub fn of(values: &[f64]) -> Stats {
        let count = values.len();
        if count == 0 {
            return Stats { count, mean: None, sd: None, min: None, max: None };
        }
        let mean = values.iter().sum::<f64>() / count as f64;
        let sd = (count >= 2).then(|| {
            let squares: f64 = values.iter().map(|value| (value - mean) * (value - mean)).sum();
            (squares / (count - 1) as f64).sqrt()
        });
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Stats { count, mean: Some(mean), sd, min: Some(min), max: Some(max) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_values_have_no_statistics() {
        assert_eq!(Stats::of(&[]), Stats { count: 0, mean: None, sd: None, min: None, max: None });
    }

    #[test]
    fn one_value_has_no_standard_deviation() {
        let stats = Stats::of(&[14.0]);
        assert_eq!(
            stats,
            Stats { count: 1, mean: Some(14.0), sd: None, min: Some(14.0), max: Some(14.0) }
        );
    }

    #[test]
    fn the_standard_deviation_is_the_sample_one() {
        let stats = Stats::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(stats.count, 8);
        assert_eq!(stats.mean, Some(5.0));
        // The squares sum to 32; 32 / 7 is the sample variance.
        let sd = stats.sd.unwrap();
        assert!((sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-12, "{sd}");
        assert_eq!((stats.min, stats.max), (Some(2.0), Some(9.0)));
        assert_eq!(Stats::of(&[3.0, 3.0]).sd, Some(0.0));
    }
}
