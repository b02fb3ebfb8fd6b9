//! The noise stream against independent expectations: the polynomial logarithm and
//! sine/cosine against `f64`'s, the draws' moments and tail fractions against the
//! standard normal's, no correlation between channels or periods, and the AVX2 draws
//! equal to the scalar ones bit for bit.

use super::*;

#[test]
fn streams_differ_by_seed_call_and_chunk_and_repeat() {
    let first = |s, i, c| normals(chunk_key(s, i, c), 0, 0, true);
    assert_eq!(first(1, 2, 3), first(1, 2, 3));
    assert_ne!(first(1, 2, 3), first(2, 2, 3));
    assert_ne!(first(1, 2, 3), first(1, 3, 3));
    assert_ne!(first(1, 2, 3), first(1, 2, 4));
}

#[test]
fn polynomial_logarithm_and_rotation_match_f64() {
    for k in (1..=1u32 << 24).step_by(997).chain([1, 2, 3, (1 << 24) - 1, 1 << 24]) {
        let u = k as f32 * INV_2_24;
        let want = f64::from(u).ln();
        let got = f64::from(ln_unit(u));
        assert!((got - want).abs() <= 2e-6 + 1e-6 * want.abs(), "ln({u}) = {got}, not {want}");
    }
    for i in -1000..=1000 {
        let phi = i as f32 * (std::f32::consts::FRAC_PI_4 / 1000.0);
        let (c, s) = sin_cos_quarter(phi);
        let (ws, wc) = f64::from(phi).sin_cos();
        assert!((f64::from(c) - wc).abs() < 2e-7 && (f64::from(s) - ws).abs() < 2e-7, "{phi}");
    }
}

/// Fraction of standard normal draws with |z| < 1, 2, 3 (erf(k / sqrt 2)).
const WITHIN: [f64; 3] = [0.682_689_5, 0.954_499_7, 0.997_300_2];

#[test]
fn draws_are_standard_normal_and_independent() {
    let mut values = [Vec::new(), Vec::new(), Vec::new()];
    for chunk in 0..40 {
        let key = chunk_key(7, 3, chunk);
        for sample in 0..CHUNK_SAMPLES {
            for period in 0..40 {
                let d = normals(key, sample, period, true);
                for ch in 0..3 {
                    values[ch].push(f64::from(d[ch]));
                }
            }
        }
    }
    let n = values[0].len() as f64;
    for (ch, z) in values.iter().enumerate() {
        let mean = z.iter().sum::<f64>() / n;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let kurtosis = z.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n / (var * var);
        assert!(mean.abs() < 0.01, "channel {ch}: mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "channel {ch}: variance {var}");
        assert!((kurtosis - 3.0).abs() < 0.06, "channel {ch}: kurtosis {kurtosis}");
        for (k, want) in WITHIN.iter().enumerate() {
            let got = z.iter().filter(|x| x.abs() < (k + 1) as f64).count() as f64 / n;
            assert!((got - want).abs() < 0.005, "channel {ch}: P(|z| < {}) = {got}", k + 1);
        }
        assert!(z.iter().all(|x| x.abs() <= 5.78));
    }
    // Channels of a draw, and a channel in consecutive periods, are uncorrelated.
    let corr = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>() / n;
    assert!(corr(&values[0], &values[2]).abs() < 0.01);
    assert!(corr(&values[0], &values[1]).abs() < 0.01);
    assert!(corr(&values[1], &values[2]).abs() < 0.01);
    let next = |z: &[f64]| corr(&z[..z.len() - 1], &z[1..]);
    assert!(next(&values[0]).abs() < 0.01 && next(&values[2]).abs() < 0.01);
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_draws_equal_the_scalar_draws() {
    if !std::arch::is_x86_feature_detected!("avx2") {
        return;
    }
    for chunk in 0..20 {
        let key = chunk_key(11, chunk, chunk * 7);
        for first in [0, 8, 16, 24] {
            for period in [0, 1, 2, 13, 1000, 1 << 26] {
                for holonomic in [false, true] {
                    // SAFETY: the CPU has AVX2.
                    let lanes = unsafe {
                        super::super::noise_avx2::normals_lanes(key, first, period, holonomic)
                    };
                    for (l, lane) in lanes.iter().enumerate() {
                        let want = normals(key, first + l, period, holonomic);
                        assert_eq!(lane.map(f32::to_bits), want.map(f32::to_bits));
                    }
                }
            }
        }
    }
}
