//! The arithmetic the contact law is written in: `Real` (a number, with the masked select a
//! branch-free law needs) and `V3` (three of them, without glam's fused operations).
//!
//! Every operation is a plain IEEE-754 operation in a fixed order (no fused multiply-add, no
//! reassociation), so a contact's result does not depend on the compiler's choices or the CPU,
//! and a kernel over several contacts at once can be written from the same source and give
//! the same bits. (A four-lane AVX2 kernel did so; it was dropped: 1.05x on one CPU, 0.5x on
//! another: ../benches/results/kernels-2026-12-22.txt.)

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
