//! The transcendental functions of the core, from the `libm` crate on every target: the
//! standard library's come from the platform's C library natively and from a Rust port in
//! WebAssembly, which differ in the last bit, so the same scene would give a different motion
//! in the page and in the shell (issue 14 §3, `e2e/scene.spec.ts`). Square roots, products and
//! sums are IEEE-exact everywhere and stay as they are; glam is built with its `libm` feature.
//! `clippy.toml` forbids the standard functions in the core so that none comes back.

/// The core's math on `f64`, the same to the bit on every target.
pub trait Det: Sized {
    fn dsin(self) -> Self;
    fn dcos(self) -> Self;
    fn dsin_cos(self) -> (Self, Self);
    fn datan(self) -> Self;
    fn datan2(self, x: Self) -> Self;
    fn dacos(self) -> Self;
    fn dasin(self) -> Self;
    fn dexp(self) -> Self;
    fn dexp2(self) -> Self;
    fn dln(self) -> Self;
    fn dhypot(self, y: Self) -> Self;
    /// `self` to an integer power by repeated squaring (the same products on every target).
    fn dpowi(self, n: i32) -> Self;
}

impl Det for f64 {
    #[inline]
    fn dsin(self) -> f64 {
        libm::sin(self)
    }
    #[inline]
    fn dcos(self) -> f64 {
        libm::cos(self)
    }
    #[inline]
    fn dsin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline]
    fn datan(self) -> f64 {
        libm::atan(self)
    }
    #[inline]
    fn datan2(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
    #[inline]
    fn dacos(self) -> f64 {
        libm::acos(self)
    }
    #[inline]
    fn dasin(self) -> f64 {
        libm::asin(self)
    }
    #[inline]
    fn dexp(self) -> f64 {
        libm::exp(self)
    }
    #[inline]
    fn dexp2(self) -> f64 {
        libm::exp2(self)
    }
    #[inline]
    fn dln(self) -> f64 {
        libm::log(self)
    }
    #[inline]
    fn dhypot(self, y: f64) -> f64 {
        libm::hypot(self, y)
    }
    #[inline]
    fn dpowi(self, n: i32) -> f64 {
        let mut base = if n < 0 { 1.0 / self } else { self };
        let mut e = n.unsigned_abs();
        let mut out = 1.0;
        while e > 0 {
            if e & 1 == 1 {
                out *= base;
            }
            base *= base;
            e >>= 1;
        }
        out
    }
}
