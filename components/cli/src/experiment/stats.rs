//! Summary statistics of the experiment: means, quartiles, and the Wilcoxon
//! signed-rank test for paired samples (normal approximation with the tie
//! correction; zero differences are dropped, as in Wilcoxon's method). With
//! hundreds of configurations the approximation is what R's `wilcox.test`
//! uses too (`exact = FALSE, correct = FALSE`).

/// Mean of `xs` (NaN when empty).
pub fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The `q`-quantile (0..=1) of sorted `xs`, linear interpolation (NaN when empty).
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// A Wilcoxon signed-rank test's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wilcoxon {
    /// Non-zero differences used.
    pub n: usize,
    /// Sum of the ranks of the positive differences.
    pub w_plus: f64,
    /// Standard normal statistic (W+ − mean) / sd.
    pub z: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// The test of `a[i] − b[i]` against a median of zero.
pub fn wilcoxon(a: &[f64], b: &[f64]) -> Wilcoxon {
    let mut d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| x - y)
        .filter(|d| d.is_finite() && d.abs() > 1e-12)
        .collect();
    d.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
    let n = d.len();
    let (mut w_plus, mut ties) = (0.0, 0.0);
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && (d[j + 1].abs() - d[i].abs()).abs() <= 1e-12 {
            j += 1;
        }
        // Ranks i+1 ..= j+1 share their mean.
        let rank = (i + j + 2) as f64 / 2.0;
        let t = (j - i + 1) as f64;
        ties += t * t * t - t;
        w_plus += d[i..=j].iter().filter(|x| **x > 0.0).count() as f64 * rank;
        i = j + 1;
    }
    let nf = n as f64;
    let mu = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - ties / 48.0;
    let z = if var > 0.0 {
        (w_plus - mu) / var.sqrt()
    } else {
        0.0
    };
    Wilcoxon {
        n,
        w_plus,
        z,
        p: if n == 0 {
            1.0
        } else {
            erfc(z.abs() / std::f64::consts::SQRT_2)
        },
    }
}

/// The complementary error function (W. J. Cody's rational Chebyshev
/// approximation as in Numerical Recipes' `erfcc`, relative error < 1.2e-7).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilcoxon_matches_a_hand_computed_case() {
        // d = 1.5, −0.5, 2, 3, −1, 2.5 → |d| ranks 3, 1, 4, 6, 2, 5;
        // W+ = 3 + 4 + 6 + 5 = 18; μ = 6·7/4 = 10.5; σ² = 6·7·13/24 = 22.75;
        // z = 7.5 / 4.76970 = 1.57243; p = 2(1 − Φ(z)) = 0.11586.
        let a = [2.5, 1.0, 4.0, 5.0, 1.0, 3.5];
        let b = [1.0, 1.5, 2.0, 2.0, 2.0, 1.0];
        let w = wilcoxon(&a, &b);
        assert_eq!((w.n, w.w_plus), (6, 18.0));
        assert!((w.z - 1.572_43).abs() < 1e-4, "{w:?}");
        assert!((w.p - 0.115_86).abs() < 1e-4, "{w:?}");
    }

    #[test]
    fn wilcoxon_drops_zeros_and_corrects_for_ties() {
        // d = 1, −1, 2, 2, 0 → n = 4, ranks 1.5, 1.5, 3.5, 3.5; W+ = 8.5;
        // σ² = 4·5·9/24 − (6 + 6)/48 = 7.25; z = 3.5 / 2.69258 = 1.29987.
        let w = wilcoxon(&[1.0, 0.0, 2.0, 2.0, 5.0], &[0.0, 1.0, 0.0, 0.0, 5.0]);
        assert_eq!((w.n, w.w_plus), (4, 8.5));
        assert!((w.z - 1.299_87).abs() < 1e-4, "{w:?}");
        // Swapping the samples flips the sign, not the p-value.
        let v = wilcoxon(&[0.0, 1.0, 0.0, 0.0, 5.0], &[1.0, 0.0, 2.0, 2.0, 5.0]);
        assert!((v.z + w.z).abs() < 1e-12 && (v.p - w.p).abs() < 1e-12);
    }

    #[test]
    fn erfc_and_quantiles_at_known_points() {
        assert!((erfc(0.0) - 1.0).abs() < 1e-7);
        assert!((erfc(1.0) - 0.157_299_2).abs() < 1e-6);
        assert!((erfc(-1.0) - 1.842_700_8).abs() < 1e-6);
        let s = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&s, 0.5), 2.5);
        assert_eq!(quantile(&s, 0.0), 1.0);
        assert_eq!(quantile(&s, 1.0), 4.0);
        assert_eq!(mean(&s), 2.5);
    }
}
