//! `floor` and `ceil` without a function call. The baseline x86-64 target has no SSE4.1
//! rounding instruction, so `f64::floor` is a call into a software routine: 4 % of a strip
//! run's time went there, from the deck's hole lookup and the grid's cell index. These give
//! the same bits as the standard functions for every input (signed zeros, NaN and infinities
//! included).

/// The largest integer not above `x`, as `f64::floor` gives it.
#[inline(always)]
pub fn floor(x: f64) -> f64 {
    // below 2^62 in magnitude the cast to i64 is exact truncation; beyond it every f64 is an
    // integer already, and NaN and the infinities take the standard path
    if x.abs() < 4.0e18 {
        let t = x as i64 as f64;
        if t > x { t - 1.0 } else { t.copysign(x) }
    } else {
        x.floor()
    }
}

/// The smallest integer not below `x`, as `f64::ceil` gives it.
#[inline(always)]
pub fn ceil(x: f64) -> f64 {
    -floor(-x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same bits as the standard functions on the values where rounding can go wrong: both
    /// zeros, around integers (one ulp either side), halves, the limits of the fast path,
    /// beyond 2^53 and 2^63, the infinities, NaN, subnormals.
    #[test]
    fn floor_and_ceil_give_the_standard_bits() {
        let mut values = vec![0.0, -0.0, 0.5, -0.5, f64::MIN_POSITIVE, -f64::MIN_POSITIVE, 5e-324, -5e-324];
        values.extend([f64::INFINITY, f64::NEG_INFINITY, f64::MAX, f64::MIN, 4.0e18, -4.0e18, 9.3e18, -9.3e18]);
        for k in -1000i64..=1000 {
            let x = k as f64 * 0.37;
            values.extend([x, x.next_up(), x.next_down(), k as f64, (k as f64).next_up(), (k as f64).next_down()]);
        }
        for e in 0..64 {
            let x = 2f64.powi(e);
            values.extend([x, -x, x.next_up(), x.next_down(), -x.next_up(), -x.next_down(), x + 0.5, -x - 0.5]);
        }
        for x in values {
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "floor({x:e})");
            assert_eq!(ceil(x).to_bits(), x.ceil().to_bits(), "ceil({x:e})");
        }
        assert!(floor(f64::NAN).is_nan() && ceil(f64::NAN).is_nan());
    }
}
