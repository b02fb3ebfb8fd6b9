//! The rollouts' Gaussian noise for eight consecutive samples of a chunk in AVX2
//! registers: `noise::normals` operation for operation (no FMA, IEEE division and square
//! root), so every lane holds the same bits as the scalar draw.

use std::arch::x86_64::*;
use std::f32::consts::{FRAC_PI_2, LN_2, SQRT_2};

use super::noise::{INV_2_22, INV_2_24, NoiseKey, counter};

#[inline]
#[target_feature(enable = "avx2")]
fn mix32(x: __m256i) -> __m256i {
    let x = _mm256_xor_si256(x, _mm256_srli_epi32::<16>(x));
    let x = _mm256_mullo_epi32(x, _mm256_set1_epi32(0x7feb_352d));
    let x = _mm256_xor_si256(x, _mm256_srli_epi32::<15>(x));
    let x = _mm256_mullo_epi32(x, _mm256_set1_epi32(0x846c_a68b_u32 as i32));
    _mm256_xor_si256(x, _mm256_srli_epi32::<16>(x))
}

#[inline]
#[target_feature(enable = "avx2")]
fn bits(key: NoiseKey, counter: __m256i) -> __m256i {
    let first = mix32(_mm256_add_epi32(counter, _mm256_set1_epi32(key.add as i32)));
    mix32(_mm256_xor_si256(first, _mm256_set1_epi32(key.xor as i32)))
}

/// `noise::ln_unit` on eight lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn ln_unit(u: __m256) -> __m256 {
    let (mul, add, sub, set) = (_mm256_mul_ps, _mm256_add_ps, _mm256_sub_ps, _mm256_set1_ps);
    let one = set(1.0);
    let bits = _mm256_castps_si256(u);
    let e = _mm256_sub_epi32(_mm256_srli_epi32::<23>(bits), _mm256_set1_epi32(127));
    let m = _mm256_castsi256_ps(_mm256_or_si256(
        _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff)),
        _mm256_set1_epi32(0x3f80_0000),
    ));
    let big = _mm256_cmp_ps::<_CMP_GT_OQ>(m, set(SQRT_2));
    let m = _mm256_blendv_ps(m, mul(m, set(0.5)), big);
    let e = _mm256_sub_epi32(e, _mm256_castps_si256(big));
    let s = _mm256_div_ps(sub(m, one), add(m, one));
    let s2 = mul(s, s);
    let p = mul(s2, add(set(1.0 / 7.0), mul(s2, set(1.0 / 9.0))));
    let p = add(one, mul(s2, add(set(1.0 / 3.0), mul(s2, add(set(1.0 / 5.0), p)))));
    add(mul(_mm256_cvtepi32_ps(e), set(LN_2)), mul(mul(set(2.0), s), p))
}

/// `noise::sin_cos_quarter` on eight lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn sin_cos_quarter(phi: __m256) -> (__m256, __m256) {
    let (mul, sub, set) = (_mm256_mul_ps, _mm256_sub_ps, _mm256_set1_ps);
    let p2 = mul(phi, phi);
    let s = sub(set(1.0 / 5040.0), mul(p2, set(1.0 / 362_880.0)));
    let s = sub(set(1.0 / 6.0), mul(p2, sub(set(1.0 / 120.0), mul(p2, s))));
    let s = mul(phi, sub(set(1.0), mul(p2, s)));
    let c = sub(set(1.0 / 40_320.0), mul(p2, set(1.0 / 3_628_800.0)));
    let c = sub(set(1.0 / 24.0), mul(p2, sub(set(1.0 / 720.0), mul(p2, c))));
    let c = sub(set(1.0), mul(p2, sub(set(0.5), mul(p2, c))));
    (c, s)
}

/// `noise::normal_pair` on eight lanes of counters.
#[inline]
#[target_feature(enable = "avx2")]
fn normal_pair(key: NoiseKey, counter: __m256i) -> (__m256, __m256) {
    let (mul, sub, set) = (_mm256_mul_ps, _mm256_sub_ps, _mm256_set1_ps);
    let h1 = bits(key, counter);
    let h2 = bits(key, _mm256_add_epi32(counter, _mm256_set1_epi32(1)));
    let k = _mm256_add_epi32(_mm256_srli_epi32::<8>(h1), _mm256_set1_epi32(1));
    let u = mul(_mm256_cvtepi32_ps(k), set(INV_2_24));
    let r = _mm256_sqrt_ps(mul(set(-2.0), ln_unit(u)));
    let f = _mm256_and_si256(_mm256_srli_epi32::<8>(h2), _mm256_set1_epi32(0x003f_ffff));
    let phi = mul(sub(mul(_mm256_cvtepi32_ps(f), set(INV_2_22)), set(0.5)), set(FRAC_PI_2));
    let (c, s) = sin_cos_quarter(phi);
    // Quadrant q: odd ones swap cos and sin; cos is negated for q = 1, 2, sin for 2, 3.
    let q = _mm256_srli_epi32::<30>(h2);
    let one = _mm256_set1_epi32(1);
    let swap = _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(q, one), one));
    let (c, s) = (_mm256_blendv_ps(c, s, swap), _mm256_blendv_ps(s, c, swap));
    let c_sign = _mm256_slli_epi32::<31>(_mm256_xor_si256(q, _mm256_srli_epi32::<1>(q)));
    let s_sign = _mm256_slli_epi32::<31>(_mm256_srli_epi32::<1>(q));
    let c = _mm256_xor_ps(c, _mm256_castsi256_ps(c_sign));
    let s = _mm256_xor_ps(s, _mm256_castsi256_ps(s_sign));
    (mul(r, c), mul(r, s))
}

/// `noise::normals` of samples `first..first + 8` of a chunk in hold period `period`.
#[inline]
#[target_feature(enable = "avx2")]
pub(crate) fn normals(key: NoiseKey, first: usize, period: usize, holonomic: bool) -> [__m256; 3] {
    // Consecutive samples' counters are 4 apart.
    let lanes = _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28);
    let (v, w) = normal_pair(
        key,
        _mm256_add_epi32(_mm256_set1_epi32(counter(first, period, 0) as i32), lanes),
    );
    let vy = if holonomic {
        let at = _mm256_add_epi32(_mm256_set1_epi32(counter(first, period, 1) as i32), lanes);
        normal_pair(key, at).0
    } else {
        _mm256_setzero_ps()
    };
    [v, vy, w]
}

/// [`normals`] as one `[v, vy, w]` array per sample.
#[cfg(test)]
#[target_feature(enable = "avx2")]
pub(crate) fn normals_lanes(
    key: NoiseKey,
    first: usize,
    period: usize,
    holonomic: bool,
) -> [[f32; 3]; 8] {
    // SAFETY: `__m256` and `[f32; 8]` have the same size and every bit pattern is valid.
    let [v, vy, w] = normals(key, first, period, holonomic)
        .map(|r| unsafe { std::mem::transmute::<__m256, [f32; 8]>(r) });
    std::array::from_fn(|l| [v[l], vy[l], w[l]])
}
