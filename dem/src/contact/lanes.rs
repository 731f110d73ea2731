//! Lane types for the contact kernels: the same source runs on one contact (`f64`) or on four
//! contacts at once (`F64x4`, AVX2 when the CPU has it).
//!
//! Every operation is an IEEE-754 lane-wise operation (no fused multiply-add, no reassociation),
//! so a contact gives **bit-identical** results whether it went through the scalar or the
//! four-lane path: the choice of path (CPU features, batch remainders) never changes results.

use std::ops::{Add, Mul, Neg, Sub};

/// A real number, or several of them evaluated together.
pub trait Real: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self> {
    /// Comparison result.
    type Mask: Copy;
    /// All lanes = `v`.
    fn splat(v: f64) -> Self;
    /// Lane-wise division.
    fn div(self, o: Self) -> Self;
    /// Lane-wise square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// Lane-wise |x|.
    fn abs(self) -> Self;
    /// Lane-wise max(x, 0) (`limitForce on`).
    fn max0(self) -> Self;
    /// Lane-wise `self > o`.
    fn gt(self, o: Self) -> Self::Mask;
    /// Lane-wise `m ? a : b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// True if any lane of `m` is set (lets a kernel skip work no lane needs; the results do
    /// not change, since unselected lanes are discarded anyway).
    fn any(m: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self / o
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        if self > 0.0 { self } else { 0.0 }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
}

/// A 3-vector of lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V3<T> {
    /// x.
    pub x: T,
    /// y.
    pub y: T,
    /// z.
    pub z: T,
}

impl<T: Real> V3<T> {
    /// (x, y, z).
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }
    /// All zero.
    #[inline(always)]
    pub fn zero() -> Self {
        let z = T::splat(0.0);
        V3 { x: z, y: z, z }
    }
    /// `(x·o.x + y·o.y) + z·o.z`.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product (same operation order as glam's `DVec3::cross`).
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        V3 { x: self.y * o.z - o.y * self.z, y: self.z * o.x - o.z * self.x, z: self.x * o.y - o.x * self.y }
    }
    /// `self · s`.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        V3 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    /// |self|².
    #[inline(always)]
    pub fn length_squared(self) -> T {
        self.dot(self)
    }
    /// Lane-wise `m ? a : b`.
    #[inline(always)]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        V3 { x: T::select(m, a.x, b.x), y: T::select(m, a.y, b.y), z: T::select(m, a.z, b.z) }
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

impl V3<f64> {
    /// From glam.
    #[inline(always)]
    pub fn from_d(v: glam::DVec3) -> Self {
        V3 { x: v.x, y: v.y, z: v.z }
    }
    /// To glam.
    #[inline(always)]
    pub fn to_d(self) -> glam::DVec3 {
        glam::DVec3::new(self.x, self.y, self.z)
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx::F64x4;

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Real, V3};
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul, Neg, Sub};

    /// Four f64 lanes in an AVX register. Only to be used inside functions compiled with
    /// `#[target_feature(enable = "avx2")]`, after checking `is_x86_feature_detected!("avx2")`.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct F64x4(pub __m256d);

    impl F64x4 {
        /// Lanes from an array.
        #[inline(always)]
        pub fn from_array(a: [f64; 4]) -> Self {
            // built in registers (a stack round trip would defeat store forwarding)
            unsafe { F64x4(_mm256_set_pd(a[3], a[2], a[1], a[0])) }
        }
        /// Lanes to an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        /// Load 4 consecutive values.
        ///
        /// # Safety
        /// `p` must be valid for reading 4 f64.
        #[inline(always)]
        pub unsafe fn load(p: *const f64) -> Self {
            unsafe { F64x4(_mm256_loadu_pd(p)) }
        }
    }

    impl V3<F64x4> {
        /// Lanes from four glam vectors.
        #[inline(always)]
        pub fn gather(v: [glam::DVec3; 4]) -> Self {
            V3 {
                x: F64x4::from_array([v[0].x, v[1].x, v[2].x, v[3].x]),
                y: F64x4::from_array([v[0].y, v[1].y, v[2].y, v[3].y]),
                z: F64x4::from_array([v[0].z, v[1].z, v[2].z, v[3].z]),
            }
        }
        /// Four glam vectors from the lanes.
        #[inline(always)]
        pub fn scatter(self) -> [glam::DVec3; 4] {
            let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
            [0, 1, 2, 3].map(|l| glam::DVec3::new(x[l], y[l], z[l]))
        }
    }

    impl Add for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { F64x4(_mm256_add_pd(self.0, o.0)) }
        }
    }
    impl Sub for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { F64x4(_mm256_sub_pd(self.0, o.0)) }
        }
    }
    impl Mul for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            unsafe { F64x4(_mm256_mul_pd(self.0, o.0)) }
        }
    }
    impl Neg for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            // flips the sign bit, exactly as scalar negation
            unsafe { F64x4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }

    impl Real for F64x4 {
        type Mask = __m256d;
        #[inline(always)]
        fn splat(v: f64) -> Self {
            unsafe { F64x4(_mm256_set1_pd(v)) }
        }
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            unsafe { F64x4(_mm256_div_pd(self.0, o.0)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { F64x4(_mm256_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { F64x4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        fn max0(self) -> Self {
            // scalar: if x > 0 { x } else { 0 }
            let z = Self::splat(0.0);
            Self::select(self.gt(z), self, z)
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __m256d, a: Self, b: Self) -> Self {
            unsafe { F64x4(_mm256_blendv_pd(b.0, a.0, m)) }
        }
        #[inline(always)]
        fn any(m: __m256d) -> bool {
            unsafe { _mm256_movemask_pd(m) != 0 }
        }
    }
}
