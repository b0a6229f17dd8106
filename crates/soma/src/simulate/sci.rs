//! Fast scientific notation with 10 significant digits, the same text as Rust's `{:.9e}`.
//!
//! The results files print hundreds of numbers per output sample; the standard library's exact
//! formatting of `{:.9e}` costs more than the dynamics of a step. This formats the shortest
//! round-trip decimal D of v (Żmij, the `zmij` crate: shortest, and the closest to v among the
//! shortest) and rounds D to 10 significant digits. That equals the exact rounding of v
//! except when D itself lies on a rounding boundary (11 significant digits ending in 5), where
//! v may lie on either side: then the standard library formats it. Checked against `{:.9e}`
//! on millions of values in the tests.

use std::fmt::Write;

/// Append v as `{:.9e}` would (e.g. `-2.387933097e-5`, `1.010600000e0`).
pub(crate) fn push_sci9(out: &mut String, v: f64) {
    // Subnormal numbers have fewer than 10 significant digits of precision: the argument
    // below needs the spacing of doubles to be far below the 10th digit.
    if v == 0.0 {
        out.push_str("0.000000000e0");
        return;
    }
    if !v.is_normal() {
        return fallback(out, v);
    }
    let mut buf = zmij::Buffer::new();
    let text = buf.format_finite(v);
    let bytes = text.as_bytes();
    // Parse: sign, digits with an optional point, optional exponent.
    let mut digits = [0u8; 40];
    let mut nd = 0usize;
    let mut point: Option<usize> = None;
    let mut exp: i32 = 0;
    let mut i = 0;
    let negative = bytes.first() == Some(&b'-');
    if negative {
        i = 1;
    }
    while i < bytes.len() {
        match bytes[i] {
            b'0'..=b'9' => {
                if nd == digits.len() {
                    return fallback(out, v);
                }
                digits[nd] = bytes[i] - b'0';
                nd += 1;
            }
            b'.' => point = Some(nd),
            b'e' | b'E' => {
                match text[i + 1..].parse::<i32>() {
                    Ok(e) => exp = e,
                    Err(_) => return fallback(out, v),
                }
                break;
            }
            _ => return fallback(out, v),
        }
        i += 1;
    }
    let point = point.unwrap_or(nd) as i32;
    let lead = digits[..nd].iter().take_while(|&&d| d == 0).count();
    let mut end = nd;
    while end > lead && digits[end - 1] == 0 {
        end -= 1;
    }
    if end == lead {
        return fallback(out, v);
    }
    let sig = &digits[lead..end];
    // The decimal exponent of the first significant digit.
    let mut e10 = point - lead as i32 - 1 + exp;
    let mut m = [0u8; 10];
    if sig.len() <= 10 {
        m[..sig.len()].copy_from_slice(sig);
    } else {
        if sig.len() == 11 && sig[10] == 5 {
            // D is on a boundary; v may be on either side of it.
            return fallback(out, v);
        }
        m.copy_from_slice(&sig[..10]);
        // Beyond half when the 11th digit is over 5, or 5 followed by more digits.
        if sig[10] >= 5 {
            let mut k = 9;
            loop {
                if m[k] < 9 {
                    m[k] += 1;
                    break;
                }
                m[k] = 0;
                if k == 0 {
                    m[0] = 1;
                    e10 += 1;
                    break;
                }
                k -= 1;
            }
        }
    }
    // sign, d.ddddddddd, e, exponent: at most 1 + 11 + 1 + 4 bytes.
    let mut b = [0u8; 20];
    let mut k = 0;
    if negative {
        b[0] = b'-';
        k = 1;
    }
    b[k] = b'0' + m[0];
    b[k + 1] = b'.';
    k += 2;
    for &d in &m[1..] {
        b[k] = b'0' + d;
        k += 1;
    }
    b[k] = b'e';
    k += 1;
    if e10 < 0 {
        b[k] = b'-';
        k += 1;
    }
    let x = e10.unsigned_abs();
    let (d3, d2, d1) = ((x / 100) as u8, ((x / 10) % 10) as u8, (x % 10) as u8);
    if x >= 100 {
        b[k] = b'0' + d3;
        k += 1;
    }
    if x >= 10 {
        b[k] = b'0' + d2;
        k += 1;
    }
    b[k] = b'0' + d1;
    k += 1;
    // Only ASCII digits, signs, '.' and 'e' were written.
    out.push_str(std::str::from_utf8(&b[..k]).unwrap_or("NaN"));
}

fn fallback(out: &mut String, v: f64) {
    let _ = write!(out, "{v:.9e}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::Lcg;

    fn check(v: f64) {
        let mut a = String::new();
        push_sci9(&mut a, v);
        assert_eq!(a, format!("{v:.9e}"), "{v:e}");
    }

    #[test]
    fn equals_the_standard_format() {
        for v in [
            1.0,
            -1.0,
            1.0106,
            2.387933097e-5,
            9.9999999995,
            9.99999999949,
            -9.9999999996e-7,
            0.1,
            1e300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            123456789012.0,
            0.5,
            1.25,
            12345678905.0,
            1.2345678905,
        ] {
            check(v);
            check(-v);
        }
        let mut r = Lcg(99);
        for _ in 0..300_000 {
            let m = r.next();
            let e = (r.next() * 30.0).round() as i32;
            check(m * 10f64.powi(e));
            // Short decimals (as in the data) and their neighbours.
            let d = (m * 1e6).round() / 1e3;
            check(d);
            check(f64::from_bits(d.to_bits() + 1));
        }
        for bits in (0..1_000_000u64).map(|i| i.wrapping_mul(0x9E37_79B9_7F4A_7C15)) {
            let v = f64::from_bits(bits);
            if v.is_finite() {
                check(v);
            }
        }
    }
}
