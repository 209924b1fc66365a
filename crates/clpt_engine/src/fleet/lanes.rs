//! Lanes of f64 for the ensemble kernels: one small vocabulary of vector
//! operations, implemented with explicit intrinsics for each instruction set
//! the kernels run on (x86-64 SSE2, AVX2 + FMA, AVX-512F; WebAssembly
//! `simd128`) and as plain `f64` for every other target.
//!
//! Written by hand rather than with a SIMD crate: the kernels need exactly
//! these operations, the browser build compiles at `opt-level = "s"`, where
//! rustc does not vectorise loops by itself, and the portable-SIMD crates on
//! stable Rust either lack WebAssembly or runtime AVX-512 selection.
//!
//! `Pair` runs two vectors side by side: the kernels' square root → division
//! chains are long, and two independent chains per iteration keep the
//! divider busy while one waits (the vehicles are independent). Natively
//! that doubles the speed; in Chromium 156's V8 it does not help
//! (measured), so the wasm kernel runs one vector per iteration.
//!
//! Every operation is `#[inline(always)]`, so it compiles into the
//! `#[target_feature]` function that instantiates a kernel.

/// A vector of [`Lanes::N`] f64 values (one per vehicle).
pub trait Lanes: Copy {
    /// Number of f64 lanes.
    const N: usize;
    /// A short name of the instruction set and the lane layout.
    const NAME: &'static str;
    /// All lanes `v`.
    fn splat(v: f64) -> Self;
    /// Lanes `s[0..N]` (`s` must hold at least `N` values).
    fn load(s: &[f64]) -> Self;
    /// Writes the lanes to `s[0..N]` (`s` must hold at least `N` values).
    fn store(self, s: &mut [f64]);
    /// `self + o`.
    fn add(self, o: Self) -> Self;
    /// `self − o`.
    fn sub(self, o: Self) -> Self;
    /// `self × o`.
    fn mul(self, o: Self) -> Self;
    /// `self × b + c` (fused where the instruction set has it).
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `c − self × b` (fused where the instruction set has it).
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// Lane-wise minimum.
    fn min(self, o: Self) -> Self;
    /// Lane-wise maximum.
    fn max(self, o: Self) -> Self;
    /// `x` where `self > o`, else `y`, lane by lane.
    fn gt_select(self, o: Self, x: Self, y: Self) -> Self;
    /// Bit `i` set where lane `i` of `self` is at most that of `o`.
    fn le_bits(self, o: Self) -> u32;
    /// `(1/√a, √b)` for `a > 0`, `b ≥ 0`, to within a few units in the last
    /// place (exact square roots and a division, or an approximation refined
    /// by Newton steps where that is faster). `one` is all lanes 1, held by
    /// the caller: in the wasm kernel a constant written here would be
    /// rematerialised by V8 at every use inside the loop.
    fn inv_sqrt_and_sqrt(a: Self, b: Self, one: Self) -> (Self, Self);
    /// A gridded flow's value in one cell: the corners' `[u(t₀), v(t₀), u(t₁),
    /// v(t₁)]` weighted by the bilinear `weights` (corners `[00, 10, 01, 11]`,
    /// summed in that order), then by the time weights `w` — the same
    /// operations in the same order for every instruction set, so the same
    /// numbers; where the instruction set has four-lane vectors they do the
    /// four components at once.
    #[inline(always)]
    fn bilinear(corners: [&[f64; 4]; 4], weights: [f64; 4], w: [f64; 2]) -> (f64, f64) {
        let [a, b, d, e] = corners;
        let [c00, c10, c01, c11] = weights;
        let sum: [f64; 4] = std::array::from_fn(|j| a[j] * c00 + b[j] * c10 + d[j] * c01 + e[j] * c11);
        (w[0] * sum[0] + w[1] * sum[2], w[0] * sum[1] + w[1] * sum[3])
    }
}

/// Plain f64: one lane (every target without a vector path).
#[derive(Clone, Copy, Debug)]
pub struct Scalar(pub f64);

impl Lanes for Scalar {
    const N: usize = 1;
    const NAME: &'static str = "scalar f64";
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self(v)
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        Self(s[0])
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[0] = self.0;
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self(self.0 + o.0)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self(self.0 - o.0)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self(self.0 * o.0)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Self(self.0 * b.0 + c.0)
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        Self(c.0 - self.0 * b.0)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self(if self.0 < o.0 { self.0 } else { o.0 })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self(if self.0 > o.0 { self.0 } else { o.0 })
    }
    #[inline(always)]
    fn gt_select(self, o: Self, x: Self, y: Self) -> Self {
        if self.0 > o.0 { x } else { y }
    }
    #[inline(always)]
    fn le_bits(self, o: Self) -> u32 {
        u32::from(self.0 <= o.0)
    }
    #[inline(always)]
    fn inv_sqrt_and_sqrt(a: Self, b: Self, _one: Self) -> (Self, Self) {
        (Self(1.0 / a.0.sqrt()), Self(b.0.sqrt()))
    }
}

/// Two vectors side by side (twice the lanes, two independent dependency chains).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Pair<V>(pub V, pub V);

#[cfg(target_arch = "x86_64")]
impl<V: Lanes> Lanes for Pair<V> {
    const N: usize = 2 * V::N;
    const NAME: &'static str = V::NAME;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self(V::splat(v), V::splat(v))
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        Self(V::load(s), V::load(&s[V::N..]))
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        self.0.store(s);
        self.1.store(&mut s[V::N..]);
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self(self.0.add(o.0), self.1.add(o.1))
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self(self.0.sub(o.0), self.1.sub(o.1))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self(self.0.mul(o.0), self.1.mul(o.1))
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Self(self.0.mul_add(b.0, c.0), self.1.mul_add(b.1, c.1))
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        Self(self.0.neg_mul_add(b.0, c.0), self.1.neg_mul_add(b.1, c.1))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Self(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn gt_select(self, o: Self, x: Self, y: Self) -> Self {
        Self(self.0.gt_select(o.0, x.0, y.0), self.1.gt_select(o.1, x.1, y.1))
    }
    #[inline(always)]
    fn le_bits(self, o: Self) -> u32 {
        self.0.le_bits(o.0) | (self.1.le_bits(o.1) << V::N)
    }
    #[inline(always)]
    fn inv_sqrt_and_sqrt(a: Self, b: Self, one: Self) -> (Self, Self) {
        let (p0, q0) = V::inv_sqrt_and_sqrt(a.0, b.0, one.0);
        let (p1, q1) = V::inv_sqrt_and_sqrt(a.1, b.1, one.1);
        (Self(p0, p1), Self(q0, q1))
    }
    #[inline(always)]
    fn bilinear(corners: [&[f64; 4]; 4], weights: [f64; 4], w: [f64; 2]) -> (f64, f64) {
        V::bilinear(corners, weights, w)
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Lanes;
    use std::arch::x86_64::*;

    /// SSE2 (every x86-64 CPU): two lanes, no FMA.
    #[derive(Clone, Copy, Debug)]
    pub struct Sse2(pub __m128d);

    // SAFETY (whole impl): SSE2 is part of the x86-64 baseline; the loads and
    // stores index the slice first, so they stay in bounds.
    impl Lanes for Sse2 {
        const N: usize = 2;
        const NAME: &'static str = "SSE2, 2 lanes of f64";
        #[inline(always)]
        fn splat(v: f64) -> Self {
            Self(unsafe { _mm_set1_pd(v) })
        }
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            let s = &s[..2];
            Self(unsafe { _mm_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            let s = &mut s[..2];
            unsafe { _mm_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Self(unsafe { _mm_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Self(unsafe { _mm_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Self(unsafe { _mm_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            self.mul(b).add(c)
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            c.sub(self.mul(b))
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            Self(unsafe { _mm_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Self(unsafe { _mm_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn gt_select(self, o: Self, x: Self, y: Self) -> Self {
            unsafe {
                let m = _mm_cmpgt_pd(self.0, o.0);
                Self(_mm_or_pd(_mm_and_pd(m, x.0), _mm_andnot_pd(m, y.0)))
            }
        }
        #[inline(always)]
        fn le_bits(self, o: Self) -> u32 {
            unsafe { _mm_movemask_pd(_mm_cmple_pd(self.0, o.0)) as u32 }
        }
        #[inline(always)]
        fn inv_sqrt_and_sqrt(a: Self, b: Self, one: Self) -> (Self, Self) {
            unsafe { (Self(_mm_div_pd(one.0, _mm_sqrt_pd(a.0))), Self(_mm_sqrt_pd(b.0))) }
        }
    }

    /// AVX2 with FMA: four lanes. Only instantiated inside functions compiled
    /// with `avx2,fma`, which run only after runtime detection.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx2(pub __m256d);

    // SAFETY (whole impl): the kernels that use `Avx2` are `#[target_feature(enable = "avx2,fma")]`
    // functions called only when the CPU has both; loads and stores index the slice first.
    impl Lanes for Avx2 {
        const N: usize = 4;
        const NAME: &'static str = "AVX2 + FMA, 4 lanes of f64";
        #[inline(always)]
        fn splat(v: f64) -> Self {
            Self(unsafe { _mm256_set1_pd(v) })
        }
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            let s = &s[..4];
            Self(unsafe { _mm256_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            let s = &mut s[..4];
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Self(unsafe { _mm256_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Self(unsafe { _mm256_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Self(unsafe { _mm256_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            Self(unsafe { _mm256_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            Self(unsafe { _mm256_fnmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            Self(unsafe { _mm256_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Self(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn gt_select(self, o: Self, x: Self, y: Self) -> Self {
            unsafe { Self(_mm256_blendv_pd(y.0, x.0, _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0))) }
        }
        #[inline(always)]
        fn le_bits(self, o: Self) -> u32 {
            unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0)) as u32 }
        }
        /// `1/√a` from the f32 estimate `vrsqrtps` (relative error ≤ 1.5·2⁻¹²)
        /// refined by two Newton steps (≈ 1e-14), on the FMA units; `√b` by
        /// `vsqrtpd` on the divider, so both kinds of unit work at once.
        #[inline(always)]
        fn inv_sqrt_and_sqrt(a: Self, b: Self, _one: Self) -> (Self, Self) {
            unsafe {
                let y0 = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(a.0)));
                let half_a = _mm256_mul_pd(a.0, _mm256_set1_pd(0.5));
                let three_halves = _mm256_set1_pd(1.5);
                let y1 = _mm256_mul_pd(y0, _mm256_fnmadd_pd(_mm256_mul_pd(half_a, y0), y0, three_halves));
                let y2 = _mm256_mul_pd(y1, _mm256_fnmadd_pd(_mm256_mul_pd(half_a, y1), y1, three_halves));
                (Self(y2), Self(_mm256_sqrt_pd(b.0)))
            }
        }
        /// The four components in one vector; products and sums unfused, in
        /// the default's order (so its numbers).
        #[inline(always)]
        fn bilinear(corners: [&[f64; 4]; 4], weights: [f64; 4], w: [f64; 2]) -> (f64, f64) {
            unsafe {
                // Written out, not with closures or `map`: those would not take the kernel's target features.
                let [a, b, d, e] = corners;
                let mut sum = _mm256_mul_pd(_mm256_loadu_pd(a.as_ptr()), _mm256_set1_pd(weights[0]));
                sum = _mm256_add_pd(
                    sum,
                    _mm256_mul_pd(_mm256_loadu_pd(b.as_ptr()), _mm256_set1_pd(weights[1])),
                );
                sum = _mm256_add_pd(
                    sum,
                    _mm256_mul_pd(_mm256_loadu_pd(d.as_ptr()), _mm256_set1_pd(weights[2])),
                );
                sum = _mm256_add_pd(
                    sum,
                    _mm256_mul_pd(_mm256_loadu_pd(e.as_ptr()), _mm256_set1_pd(weights[3])),
                );
                // [w₀ u₀, w₀ v₀, w₁ u₁, w₁ v₁]: the two halves added give (u, v).
                let t = _mm256_mul_pd(sum, _mm256_setr_pd(w[0], w[0], w[1], w[1]));
                let uv = _mm_add_pd(_mm256_castpd256_pd128(t), _mm256_extractf128_pd::<1>(t));
                (_mm_cvtsd_f64(uv), _mm_cvtsd_f64(_mm_unpackhi_pd(uv, uv)))
            }
        }
    }

    /// AVX-512F: eight lanes. Only instantiated inside functions compiled with
    /// `avx512f`, which run only after runtime detection.
    #[derive(Clone, Copy, Debug)]
    pub struct Avx512(pub __m512d);

    // SAFETY (whole impl): the kernels that use `Avx512` are `#[target_feature(enable = "avx512f")]`
    // functions called only when the CPU has it; loads and stores index the slice first.
    impl Lanes for Avx512 {
        const N: usize = 8;
        const NAME: &'static str = "AVX-512F, 8 lanes of f64";
        #[inline(always)]
        fn splat(v: f64) -> Self {
            Self(unsafe { _mm512_set1_pd(v) })
        }
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            let s = &s[..8];
            Self(unsafe { _mm512_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            let s = &mut s[..8];
            unsafe { _mm512_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Self(unsafe { _mm512_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Self(unsafe { _mm512_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Self(unsafe { _mm512_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            Self(unsafe { _mm512_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            Self(unsafe { _mm512_fnmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            Self(unsafe { _mm512_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Self(unsafe { _mm512_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn gt_select(self, o: Self, x: Self, y: Self) -> Self {
            unsafe {
                Self(_mm512_mask_blend_pd(
                    _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0),
                    y.0,
                    x.0,
                ))
            }
        }
        #[inline(always)]
        fn le_bits(self, o: Self) -> u32 {
            unsafe { u32::from(_mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, o.0)) }
        }
        /// `1/√a` from `vrsqrt14pd` (relative error ≤ 2⁻¹⁴) refined by two
        /// Newton steps; `√b` by `vsqrtpd`.
        #[inline(always)]
        fn inv_sqrt_and_sqrt(a: Self, b: Self, _one: Self) -> (Self, Self) {
            unsafe {
                let y0 = _mm512_rsqrt14_pd(a.0);
                let half_a = _mm512_mul_pd(a.0, _mm512_set1_pd(0.5));
                let three_halves = _mm512_set1_pd(1.5);
                let y1 = _mm512_mul_pd(y0, _mm512_fnmadd_pd(_mm512_mul_pd(half_a, y0), y0, three_halves));
                let y2 = _mm512_mul_pd(y1, _mm512_fnmadd_pd(_mm512_mul_pd(half_a, y1), y1, three_halves));
                (Self(y2), Self(_mm512_sqrt_pd(b.0)))
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2, Avx512, Sse2};

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod wasm {
    use super::Lanes;
    use core::arch::wasm32::*;

    /// WebAssembly `simd128`: two lanes of f64 (V8 maps them to SSE/AVX on x86-64).
    #[derive(Clone, Copy, Debug)]
    pub struct Simd128(pub v128);

    // SAFETY (whole impl): simd128 is enabled for the whole build (this module
    // exists only then); loads and stores index the slice first.
    impl Lanes for Simd128 {
        const N: usize = 2;
        const NAME: &'static str = "WebAssembly simd128, 2 lanes of f64";
        #[inline(always)]
        fn splat(v: f64) -> Self {
            Self(f64x2_splat(v))
        }
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            let s = &s[..2];
            Self(unsafe { v128_load(s.as_ptr().cast()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            let s = &mut s[..2];
            unsafe { v128_store(s.as_mut_ptr().cast(), self.0) }
        }
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Self(f64x2_add(self.0, o.0))
        }
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Self(f64x2_sub(self.0, o.0))
        }
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Self(f64x2_mul(self.0, o.0))
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            self.mul(b).add(c)
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            c.sub(self.mul(b))
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // `pmin` (o < self ? o : self) lowers to one minpd; `f64x2_min` needs a NaN fix-up sequence.
            Self(f64x2_pmin(self.0, o.0))
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            Self(f64x2_pmax(self.0, o.0))
        }
        #[inline(always)]
        fn gt_select(self, o: Self, x: Self, y: Self) -> Self {
            Self(v128_bitselect(x.0, y.0, f64x2_gt(self.0, o.0)))
        }
        #[inline(always)]
        fn le_bits(self, o: Self) -> u32 {
            u32::from(i64x2_bitmask(f64x2_le(self.0, o.0)))
        }
        #[inline(always)]
        fn inv_sqrt_and_sqrt(a: Self, b: Self, one: Self) -> (Self, Self) {
            // √a · (1/a): the division and the square roots do not wait for
            // each other (1/√a would chain them), within ~2 ulp of 1/√a.
            let inv_a = f64x2_div(one.0, a.0);
            (Self(f64x2_mul(f64x2_sqrt(a.0), inv_a)), Self(f64x2_sqrt(b.0)))
        }
        /// `[u, v]` of both times in two vectors; the default's products and
        /// sums in its order (so its numbers).
        #[inline(always)]
        fn bilinear(corners: [&[f64; 4]; 4], weights: [f64; 4], w: [f64; 2]) -> (f64, f64) {
            let [a, b, d, e] = corners;
            let (mut lo, mut hi) = (f64x2_splat(0.0), f64x2_splat(0.0));
            for (k, c) in [a, b, d, e].into_iter().enumerate() {
                let wk = f64x2_splat(weights[k]);
                // SAFETY: each corner holds four f64, so both halves are in bounds.
                let (c_lo, c_hi) = unsafe { (v128_load(c.as_ptr().cast()), v128_load(c[2..].as_ptr().cast())) };
                let (p_lo, p_hi) = (f64x2_mul(c_lo, wk), f64x2_mul(c_hi, wk));
                (lo, hi) = if k == 0 {
                    (p_lo, p_hi)
                } else {
                    (f64x2_add(lo, p_lo), f64x2_add(hi, p_hi))
                };
            }
            let uv = f64x2_add(f64x2_mul(lo, f64x2_splat(w[0])), f64x2_mul(hi, f64x2_splat(w[1])));
            (f64x2_extract_lane::<0>(uv), f64x2_extract_lane::<1>(uv))
        }
    }
}

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
pub use wasm::Simd128;

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::{Avx2, Lanes, Scalar};

    /// `Avx2::bilinear` in the context it runs in (the AVX2 kernel's features).
    #[target_feature(enable = "avx2,fma")]
    fn avx2_bilinear(corners: [&[f64; 4]; 4], weights: [f64; 4], w: [f64; 2]) -> (f64, f64) {
        Avx2::bilinear(corners, weights, w)
    }

    #[test]
    fn avx2_bilinear_gives_the_default_numbers_bit_for_bit() {
        if !(std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")) {
            return;
        }
        // A fixed pseudo-random sequence of values of mixed signs and magnitudes.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut differing_from_fused = 0;
        for _ in 0..10_000 {
            let nodes: [[f64; 4]; 4] = std::array::from_fn(|_| std::array::from_fn(|_| next() * 1.5));
            let bx = 0.5 * (next() + 1.0);
            let by = 0.5 * (next() + 1.0);
            let weights = [(1.0 - bx) * (1.0 - by), bx * (1.0 - by), (1.0 - bx) * by, bx * by];
            let tw = 0.5 * (next() + 1.0);
            let w = [1.0 - tw, tw];
            let corners = [&nodes[0], &nodes[1], &nodes[2], &nodes[3]];
            let want = Scalar::bilinear(corners, weights, w);
            // SAFETY: AVX2 and FMA were detected above.
            let got = unsafe { avx2_bilinear(corners, weights, w) };
            assert_eq!((got.0.to_bits(), got.1.to_bits()), (want.0.to_bits(), want.1.to_bits()));
            let fused = nodes[0][0].mul_add(weights[0], nodes[1][0] * weights[1]);
            differing_from_fused += usize::from(fused != nodes[0][0] * weights[0] + nodes[1][0] * weights[1]);
        }
        // The comparison can see rounding: fusing the first two products alone changes some sums.
        assert!(differing_from_fused > 100, "{differing_from_fused}");
    }
}
