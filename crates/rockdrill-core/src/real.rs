//! The scalar the equations are written in: `f64` for values, `Dual64` for exact
//! Jacobian-vector products of the very same code. Smooth helpers for switches live here.

use num_dual::DualNum;

pub use num_dual::{Dual64, DualStruct};

/// A number the model equations accept (f64 or a forward-mode dual number).
pub trait Real: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Real for T {}

#[inline]
pub fn c<T: Real>(x: f64) -> T {
    T::from(x)
}

/// Smooth max(x, 0): `(x + sqrt(x^2 + eps^2)) / 2`; exact to O(eps^2/x) away from 0.
#[inline]
pub fn smax0<T: Real>(x: T, eps: f64) -> T {
    (x + (x * x + eps * eps).sqrt()) * 0.5
}

/// Smooth min(a, b).
#[inline]
pub fn smin<T: Real>(a: T, b: T, eps: f64) -> T {
    let d = a - b;
    (a + b - (d * d + eps * eps).sqrt()) * 0.5
}

/// Smooth sign, `tanh(x / width)`.
#[inline]
pub fn ssign<T: Real>(x: T, width: f64) -> T {
    tanh(x * (1.0 / width))
}

/// tanh through `exp(-2|x|)`: num-dual's sinh/cosh quotient overflows to NaN in the
/// derivative for |x| > ~355.
#[inline]
pub fn tanh<T: Real>(x: T) -> T {
    let e = (x.abs() * -2.0).exp();
    let t = (-e + 1.0) / (e + 1.0);
    if x < 0.0 { -t } else { t }
}

/// Smooth step from 0 (x <= 0) to 1 (x >= width), C1 (cubic Hermite), exact outside.
#[inline]
pub fn step01<T: Real>(x: T, width: f64) -> T {
    if x <= 0.0 {
        c(0.0)
    } else if x >= width {
        c(1.0)
    } else {
        let s = x * (1.0 / width);
        s * s * (s * (-2.0) + 3.0)
    }
}

/// Exact max(x, 0) (a kink at 0 that the solver's step control handles, used where an exact
/// energy function is needed).
#[inline]
pub fn pos<T: Real>(x: T) -> T {
    if x > 0.0 { x } else { c(0.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_helpers_limits() {
        assert!((smax0(5.0_f64, 1e-3) - 5.0).abs() < 1e-6);
        assert!(smax0(-5.0_f64, 1e-3).abs() < 1e-6);
        assert!((smin(2.0_f64, 3.0, 1e-3) - 2.0).abs() < 1e-6);
        assert_eq!(step01(-1.0_f64, 1.0), 0.0);
        assert_eq!(step01(2.0_f64, 1.0), 1.0);
        assert!((step01(0.5_f64, 1.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn tanh_is_finite_with_derivative_for_large_arguments() {
        for x in [-1e4, -400.0, -1.0, 0.0, 0.3, 400.0, 1e4] {
            let d = tanh(Dual64::new(x, 1.0));
            assert!((d.re - x.tanh()).abs() < 1e-15);
            let exact = 1.0 - x.tanh().powi(2);
            assert!(d.eps.is_finite() && (d.eps - exact).abs() < 1e-12, "{x}: {}", d.eps);
        }
    }

    #[test]
    fn dual_derivative_of_smax() {
        let x = Dual64::new(0.0, 1.0);
        let y = smax0(x, 1e-3);
        assert!((y.eps - 0.5).abs() < 1e-12);
    }
}
