//! Statistics for the study report: means, standard deviations, 95 % confidence intervals and
//! the Wilcoxon signed-rank test for paired samples.
//!
//! Wilcoxon conventions (those of R's `wilcox.test(paired = TRUE)` and SciPy's
//! `wilcoxon(zero_method="wilcox", correction=True)`):
//! - **zero differences are dropped** before ranking (the documented choice: a participant who
//!   rated both interfaces the same carries no information about which is better);
//! - ties get their average rank;
//! - `V` is the sum of the ranks of the positive differences (`x − y > 0`);
//! - with fewer than 50 non-zero differences and no ties, p is **exact** (two-sided, from the
//!   full distribution of V); otherwise p comes from the **normal approximation** with the tie
//!   correction of the variance and a continuity correction of 0.5.

use serde::Serialize;

/// Mean of a sample (NaN when empty).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample standard deviation (n − 1); NaN below two values.
pub fn sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Two-sided 97.5 % quantiles of Student's t for 1..=30 degrees of freedom.
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// Half-width of the 95 % confidence interval of the mean (t distribution); NaN below two values.
pub fn ci95(x: &[f64]) -> f64 {
    let n = x.len();
    if n < 2 {
        return f64::NAN;
    }
    let t = T975.get(n - 2).copied().unwrap_or(1.96 + 2.4 / n as f64);
    t * sd(x) / (n as f64).sqrt()
}

/// How p was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PMethod {
    /// From the exact null distribution of V.
    Exact,
    /// Normal approximation with tie and continuity corrections.
    Normal,
}

/// The result of a Wilcoxon signed-rank test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wilcoxon {
    /// Pairs used (non-zero differences).
    pub n: usize,
    /// Pairs dropped for a zero difference.
    pub zeros: usize,
    /// True when some absolute differences were tied.
    pub ties: bool,
    /// Sum of the ranks of the positive differences.
    pub v: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// How p was computed.
    pub method: PMethod,
}

/// Differences smaller than this are zero (questionnaire scores are multiples of 1/n).
const ZERO: f64 = 1e-9;

/// The Wilcoxon signed-rank test of `x` against `y` (paired, two-sided). `None` when the
/// lengths differ or no pair differs.
pub fn wilcoxon(x: &[f64], y: &[f64]) -> Option<Wilcoxon> {
    if x.len() != y.len() {
        return None;
    }
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let nz: Vec<f64> = d.iter().copied().filter(|v| v.abs() > ZERO).collect();
    let zeros = d.len() - nz.len();
    let n = nz.len();
    if n == 0 {
        return None;
    }
    // Average ranks of |d|.
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| nz[a].abs().total_cmp(&nz[b].abs()));
    let mut ranks = vec![0.0; n];
    let mut tie_term = 0.0;
    let mut ties = false;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && (nz[idx[j + 1]].abs() - nz[idx[i]].abs()).abs() <= ZERO {
            j += 1;
        }
        let r = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            ranks[k] = r;
        }
        let t = (j - i + 1) as f64;
        if t > 1.0 {
            ties = true;
            tie_term += t * t * t - t;
        }
        i = j + 1;
    }
    // `+ 0.0` turns the empty sum's −0 into 0.
    let v: f64 = (0..n)
        .filter(|&k| nz[k] > 0.0)
        .map(|k| ranks[k])
        .sum::<f64>()
        + 0.0;
    let nf = n as f64;
    let (p, method) = if n < 50 && !ties {
        (exact_p(n, v), PMethod::Exact)
    } else {
        let mu = nf * (nf + 1.0) / 4.0;
        let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
        let diff = v - mu;
        let z = if var > 0.0 {
            (diff.abs() - 0.5).max(0.0) / var.sqrt()
        } else {
            0.0
        };
        ((2.0 * normal_sf(z)).min(1.0), PMethod::Normal)
    };
    Some(Wilcoxon {
        n,
        zeros,
        ties,
        v,
        p,
        method,
    })
}

/// Two-sided exact p of V for n untied ranks: 2 × P(V' ≤ min(V, n(n+1)/2 − V)), capped at 1.
fn exact_p(n: usize, v: f64) -> f64 {
    let max = n * (n + 1) / 2;
    // counts[s] = number of subsets of {1..n} with rank sum s.
    let mut counts = vec![0.0f64; max + 1];
    counts[0] = 1.0;
    for r in 1..=n {
        for s in (r..=max).rev() {
            counts[s] += counts[s - r];
        }
    }
    let total = 2f64.powi(n as i32);
    let lo = v.min(max as f64 - v).floor() as usize;
    let tail: f64 = counts[..=lo.min(max)].iter().sum::<f64>() / total;
    (2.0 * tail).min(1.0)
}

/// Upper tail of the standard normal, P(Z > z).
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// The complementary error function (W. J. Cody's rational Chebyshev approximations, relative
/// error below 1e-15 in double precision; the coefficients are his, digit for digit).
#[allow(clippy::excessive_precision)]
pub fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 0.5 {
        return 1.0 - erf_small(x);
    }
    if x < 4.0 {
        const P: [f64; 9] = [
            5.641_884_969_886_700_89e-1,
            8.883_149_794_388_375_94,
            6.611_919_063_714_162_95e1,
            2.986_351_381_974_001_31e2,
            8.819_522_212_417_690_90e2,
            1.712_047_612_634_070_58e3,
            2.051_078_377_826_071_46e3,
            1.230_339_354_797_997_25e3,
            2.153_115_354_744_038_46e-8,
        ];
        const Q: [f64; 8] = [
            1.574_492_611_070_983_47e1,
            1.176_939_508_913_124_99e2,
            5.371_811_018_620_098_57e2,
            1.621_389_574_566_690_19e3,
            3.290_799_235_733_459_77e3,
            4.362_619_090_143_247_16e3,
            3.439_367_674_143_721_64e3,
            1.230_339_354_803_749_42e3,
        ];
        let mut num = P[8] * x;
        let mut den = x;
        for i in 0..7 {
            num = (num + P[i]) * x;
            den = (den + Q[i]) * x;
        }
        return (-x * x).exp() * (num + P[7]) / (den + Q[7]);
    }
    const P: [f64; 6] = [
        3.053_266_349_612_323_44e-1,
        3.603_448_999_498_044_39e-1,
        1.257_817_261_112_292_46e-1,
        1.608_378_514_874_227_66e-2,
        6.587_491_615_298_378_03e-4,
        1.631_538_713_730_209_78e-2,
    ];
    const Q: [f64; 5] = [
        2.568_520_192_289_822_42,
        1.872_952_849_923_460_47,
        5.279_051_029_514_284_12e-1,
        6.051_834_131_244_131_91e-2,
        2.335_204_976_268_691_85e-3,
    ];
    let z = 1.0 / (x * x);
    let mut num = P[5] * z;
    let mut den = z;
    for i in 0..4 {
        num = (num + P[i]) * z;
        den = (den + Q[i]) * z;
    }
    let r = z * (num + P[4]) / (den + Q[4]);
    let r = (1.0 / std::f64::consts::PI.sqrt() - r) / x;
    (-x * x).exp() * r
}

#[allow(clippy::excessive_precision)]
fn erf_small(x: f64) -> f64 {
    const A: [f64; 5] = [
        3.161_123_743_870_565_60,
        1.138_641_541_510_501_56e2,
        3.774_852_376_853_020_21e2,
        3.209_377_589_138_469_47e3,
        1.857_777_061_846_031_53e-1,
    ];
    const B: [f64; 4] = [
        2.360_129_095_234_412_09e1,
        2.440_246_379_344_441_73e2,
        1.282_616_526_077_372_28e3,
        2.844_236_833_439_170_62e3,
    ];
    let z = x * x;
    let mut num = A[4] * z;
    let mut den = z;
    for i in 0..3 {
        num = (num + A[i]) * z;
        den = (den + B[i]) * z;
    }
    x * (num + A[3]) / (den + B[3])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::excessive_precision)]
    fn erfc_matches_known_values() {
        for (x, want) in [
            (0.0, 1.0),
            (0.3, 0.671_373_240_540_872_7),
            (1.0, 0.157_299_207_050_285_1),
            (2.5, 4.069_520_174_449_590e-4),
            (5.0, 1.537_459_794_428_034_8e-12),
            (-1.0, 1.842_700_792_949_715),
        ] {
            let got = erfc(x);
            assert!(
                ((got - want) / want).abs() < 1e-12,
                "erfc({x}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn the_paper_case_all_ten_one_way_is_p_0_002() {
        let x: Vec<f64> = (1..=10).map(|i| i as f64 * 1.1).collect();
        let y: Vec<f64> = x.iter().map(|v| v + 10.0 + v * 0.01).collect();
        let w = wilcoxon(&x, &y).unwrap();
        assert_eq!((w.v, w.method), (0.0, PMethod::Exact));
        assert!((w.p - 2.0 / 1024.0).abs() < 1e-12, "{}", w.p);
    }

    #[test]
    fn ci_of_a_known_sample() {
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert!((mean(&x) - 5.0).abs() < 1e-12);
        assert!((sd(&x) - 2.138_089_935_299_395).abs() < 1e-12);
        assert!((ci95(&x) - 2.365 * 2.138_089_935_299_395 / 8f64.sqrt()).abs() < 1e-12);
    }
}
