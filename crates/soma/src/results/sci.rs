//! Fast decimal formatting of the results files' numbers: the same text as Rust's `{:.9e}`
//! (10 significant digits, [`push_sci9`]) and `{:.9}` (9 decimals, [`push_fixed9`]).
//!
//! The results files print hundreds of numbers per output sample; the standard library's exact
//! formatting costs more than the dynamics of a step. Both functions scale |v| by exact powers
//! of ten in floating point, bound the rounding error of that scaling, and round the scaled
//! value to an integer only when it is unambiguously away from a half (the only place where
//! an error can change the result). When it is not (about one value in 10^5), and for the
//! values the scaling does not cover (zero is written directly; subnormal, non-finite and
//! extreme values), the standard library's exact formatting writes the value.
//!
//! Error bound of [`push_sci9`]. Let a = |v| (normal) and x = a 10^k exactly, k chosen so that
//! x lies in [10^9, 10^10) (or just outside, see below). 10^j is an exact double for
//! 0 <= j <= 22; x is computed as m = fl(a 10^k) (k <= 22), fl(fl(a 10^22) 10^(k-22))
//! (k <= 44), or the same with divisions for k < 0. Every operation is correctly rounded
//! with a normal result, so m = x (1 + d1)(1 + d2), |di| <= u = 2^-53, and
//! |m - x| <= |x| (2u + u^2) < 1.0001e10 * 2.3e-16 < 2.5e-6 (m is at most just above 10^10).
//! The fraction f = m - floor(m) is exact (Sterbenz). If |f - 1/2| > [`TOL`] = 1e-5 > 2.5e-6,
//! x rounds to the same integer as m, i.e. floor(m) + (f > 1/2). The decimal exponent is
//! first estimated from the binary exponent e2 (floor(e2 log10 2), either the exponent of a or
//! one less); when m lands outside [10^9, 10^10) the scaling is redone once from a with the
//! next k. Near the ends of the decade (x within 2.5e-6 of 10^9 or 10^10) m can be just
//! outside it; both sides then round to 10^9 or 10^10, which is written as 1.000000000 with
//! the exponent raised, the same text as the exact rounding on either side (the halfway points
//! of the neighbouring decade are 0.05 and 0.5 away). Checked against `{:.9e}` on tens of
//! millions of values in the tests.
//!
//! Error bound of [`push_fixed9`]: x = |t| 10^9 is computed as m = fl(|t| 10^9) (10^9 exact),
//! so |m - x| <= u m (or <= 2^-1075 when m is subnormal, where f < 1/4 is far from a half);
//! m is rounded to an integer only when |f - 1/2| > 2^-52 m = 2u m, and m >= 2^52 (where
//! doubles have no fraction left) is left to the standard library.

use std::io::Write;

/// How far from a half the fraction of the scaled value must be (see the module's bound).
const TOL: f64 = 1e-5;

/// 10^0 ..= 10^22, all exact doubles.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// a 10^k with one or two correctly rounded operations by exact powers of ten, |k| <= 44.
fn scale(a: f64, k: i32) -> f64 {
    let j = k.unsigned_abs() as usize;
    match (k >= 0, j > 22) {
        (true, false) => a * POW10[j],
        (true, true) => a * 1e22 * POW10[j - 22],
        (false, false) => a / POW10[j],
        (false, true) => a / 1e22 / POW10[j - 22],
    }
}

/// Append v as `{:.9e}` would (e.g. `-2.387933097e-5`, `1.010600000e0`).
pub(crate) fn push_sci9(out: &mut Vec<u8>, v: f64) {
    if v == 0.0 {
        let text: &[u8] = if v.is_sign_negative() {
            b"-0.000000000e0"
        } else {
            b"0.000000000e0"
        };
        out.extend_from_slice(text);
        return;
    }
    if !v.is_normal() {
        return fallback_sci(out, v);
    }
    let a = v.abs();
    let e2 = ((a.to_bits() >> 52) as i32) - 1023;
    // floor(e2 log10 2), exact for |e2| < 2600.
    let estimate = (e2 * 78_913) >> 18;
    if !(-34..=52).contains(&estimate) {
        return fallback_sci(out, v);
    }
    let mut k = 9 - estimate;
    let mut m = scale(a, k);
    if m >= 1e10 {
        k -= 1;
        m = scale(a, k);
    } else if m < 1e9 {
        k += 1;
        m = scale(a, k);
    }
    let floor = m as u64;
    let f = m - floor as f64;
    if (f - 0.5).abs() <= TOL {
        return fallback_sci(out, v);
    }
    let mut d = floor + u64::from(f > 0.5);
    let mut e10 = 9 - k;
    if d == 10_000_000_000 {
        d = 1_000_000_000;
        e10 += 1;
    }
    if !(1_000_000_000..10_000_000_000).contains(&d) {
        // Not reachable by the bound above; kept so that a wrong digit can never be written.
        return fallback_sci(out, v);
    }
    // d.ddddddddd, 'e', '-', up to 2 exponent digits, assembled in a register (16 bytes, the
    // first character in the lowest byte): written byte by byte into a buffer and then copied
    // as a whole, the text stalled the store forwarding of every number.
    let rest = (d % 1_000_000_000) as u32;
    let mut w = (b'0' as u128 + (d / 1_000_000_000) as u128)
        | (b'.' as u128) << 8
        | (b'0' as u128 + (rest / 100_000_000) as u128) << 16
        | (eight_digits_ascii(rest % 100_000_000) as u128) << 24
        | (b'e' as u128) << 88;
    let mut len = 12;
    // |e10| <= 54 here.
    let ae = e10.unsigned_abs().min(99);
    let (mut exp, mut exp_len) = if ae < 10 {
        (u32::from(b'0') + ae, 1)
    } else {
        (
            (u32::from(b'0') + ae / 10) | (u32::from(b'0') + ae % 10) << 8,
            2,
        )
    };
    if e10 < 0 {
        exp = u32::from(b'-') | exp << 8;
        exp_len += 1;
    }
    w |= (exp as u128) << 96;
    len += exp_len;
    if v < 0.0 {
        w = w << 8 | b'-' as u128;
        len += 1;
    }
    // A copy of constant length (no call to memcpy), then the length of the text.
    let at = out.len();
    out.extend_from_slice(&w.to_le_bytes());
    out.truncate(at + len);
}

/// The 8 decimal digits of n < 10^8 as ASCII, the first in the lowest byte, by arithmetic
/// on lanes of one u64: n = 10^4 hi + lo into two 32-bit lanes, each split by 100 into two
/// 16-bit lanes, each split by 10 into two bytes. The divisions are multiplications by
/// reciprocals that are exact on the lanes' ranges (x / 100 = (5243 x) >> 19 for x < 10^4,
/// x / 10 = (103 x) >> 10 for x < 100), and no lane's product reaches the next lane.
fn eight_digits_ascii(n: u32) -> u64 {
    let x = u64::from(n / 10_000) | u64::from(n % 10_000) << 32;
    let q = ((x * 5243) >> 19) & 0x0000_007F_0000_007F;
    let y = q | (x - q * 100) << 16;
    let t = ((y * 103) >> 10) & 0x000F_000F_000F_000F;
    let z = t | (y - t * 10) << 8;
    z | 0x3030_3030_3030_3030
}

fn fallback_sci(out: &mut Vec<u8>, v: f64) {
    let _ = write!(out, "{v:.9e}");
}

/// Append t as `{:.9}` would (e.g. `0.010000000`, `-12.500000000`).
pub(crate) fn push_fixed9(out: &mut Vec<u8>, t: f64) {
    let m = t.abs() * 1e9;
    // m < 2^52 (also false for NaN and infinities).
    if m.partial_cmp(&4_503_599_627_370_496.0) != Some(std::cmp::Ordering::Less) {
        return fallback_fixed(out, t);
    }
    let floor = m as u64;
    let f = m - floor as f64;
    if (f - 0.5).abs() <= m * f64::EPSILON {
        return fallback_fixed(out, t);
    }
    let d = floor + u64::from(f > 0.5);
    let (int, frac) = (d / 1_000_000_000, (d % 1_000_000_000) as u32);
    // sign, up to 7 integer digits (int < 2^52 / 10^9), '.', 9 decimals.
    let mut b = [0u8; 20];
    let mut n = 0;
    if t.is_sign_negative() {
        b[0] = b'-';
        n = 1;
    }
    let mut digits = [0u8; 8];
    let mut len = 0;
    let mut i = int;
    loop {
        digits[len] = b'0' + (i % 10) as u8;
        len += 1;
        i /= 10;
        if i == 0 {
            break;
        }
    }
    for &c in digits[..len].iter().rev() {
        b[n] = c;
        n += 1;
    }
    b[n] = b'.';
    b[n + 1] = b'0' + (frac / 100_000_000) as u8;
    b[n + 2..n + 10].copy_from_slice(&eight_digits_ascii(frac % 100_000_000).to_le_bytes());
    n += 10;
    out.extend_from_slice(&b[..n]);
}

fn fallback_fixed(out: &mut Vec<u8>, t: f64) {
    let _ = write!(out, "{t:.9}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::scenario::BUILTIN_SCENARIOS;
    use crate::simulate::{run, Recorder, RunSettings, Sample};
    use crate::test_util::Lcg;
    use std::fmt::Write as _;
    use std::sync::atomic::AtomicBool;

    /// Compares both functions with the standard library, reusing the buffers.
    struct Checker {
        ours: Vec<u8>,
        std: String,
        checked: u64,
    }

    impl Checker {
        fn new() -> Checker {
            Checker {
                ours: Vec::with_capacity(64),
                std: String::with_capacity(1100),
                checked: 0,
            }
        }

        /// `ours` and the standard library's `{:.9e}` (`sci`) or `{:.9}` write the same text.
        fn compare(&mut self, v: f64, ours: fn(&mut Vec<u8>, f64), sci: bool) {
            self.ours.clear();
            self.std.clear();
            ours(&mut self.ours, v);
            let _ = if sci {
                write!(self.std, "{v:.9e}")
            } else {
                write!(self.std, "{v:.9}")
            };
            assert_eq!(self.ours, self.std.as_bytes(), "{v:e} ({:#x})", v.to_bits());
            self.checked += 1;
        }

        fn sci(&mut self, v: f64) {
            self.compare(v, push_sci9, true);
        }

        fn fixed(&mut self, t: f64) {
            self.compare(t, push_fixed9, false);
        }

        /// v, -v and their neighbouring doubles.
        fn sci_around(&mut self, v: f64) {
            for w in [v, v.next_up(), v.next_down()] {
                self.sci(w);
                self.sci(-w);
            }
        }
    }

    const SPECIAL: [f64; 24] = [
        0.0,
        1.0,
        1.0106,
        2.387933097e-5,
        9.9999999995,
        9.99999999949,
        9.9999999996e-7,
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
        1e-35,
        1e53,
        1e53 - 1e37,
        f64::INFINITY,
        f64::NAN,
        1e9,
        1e10,
    ];

    // The values below are split over several tests so that the test harness spreads them
    // over the cores: more than 20 million values in all.

    #[test]
    fn sci9_equals_the_standard_format_on_special_values() {
        let mut c = Checker::new();
        for v in SPECIAL {
            c.sci_around(v);
        }
    }

    #[test]
    fn sci9_equals_the_standard_format_on_random_bit_patterns() {
        // Every exponent, subnormals, infinities and NaNs.
        let mut c = Checker::new();
        let mut r = Lcg(99);
        for _ in 0..5_000_000 {
            r.next();
            c.sci(f64::from_bits(r.0));
        }
        assert_eq!(c.checked, 5_000_000);
    }

    #[test]
    fn sci9_equals_the_standard_format_on_random_values_of_every_decade() {
        // Uniform in [-1, 1) times 10^e, e from -37 to 53: the fast path's range and beyond.
        let mut c = Checker::new();
        let mut r = Lcg(5);
        for _ in 0..7_000_000 {
            let e = (r.next() * 45.0).round() as i32 + 8;
            c.sci(r.next() * 10f64.powi(e));
        }
        assert_eq!(c.checked, 7_000_000);
    }

    #[test]
    fn sci9_equals_the_standard_format_near_rounding_boundaries() {
        // d.ddddddddd5 x 10^e and the doubles next to it (exact ties among them, e.g.
        // 12345678905 x 10^j): here the fast path must fall back.
        let mut c = Checker::new();
        let mut r = Lcg(11);
        for _ in 0..1_000_000 {
            let digits = ((r.next() + 1.0) * 4.5e9) as u64 + 1_000_000_000;
            let e = (r.next() * 22.0).round() as i32 - 12;
            c.sci_around((digits as f64 + 0.5) * 10f64.powi(e));
        }
        assert_eq!(c.checked, 6_000_000);
    }

    #[test]
    fn sci9_equals_the_standard_format_near_powers_of_ten_and_on_short_decimals() {
        let mut c = Checker::new();
        for e in -40..=60 {
            let p = 10f64.powi(e);
            c.sci_around(p);
            // The decade's ends and the halfway points next to them.
            for s in [0.99999999995, 0.999999999949, 0.999999999951, 1.0000000005] {
                c.sci_around(p * s);
            }
            let (mut lo, mut hi) = (p, p);
            for _ in 0..3000 {
                lo = lo.next_down();
                hi = hi.next_up();
                c.sci(lo);
                c.sci(hi);
            }
        }
        // Integers and short decimals, as in the data (masses, lengths, times, angles).
        for i in 0..700_000u32 {
            let i = f64::from(i);
            c.sci(i);
            c.sci(i / 1000.0);
            c.sci(i * 1e-6);
            c.sci(i * 0.01);
        }
        assert!(c.checked > 3_000_000, "{}", c.checked);
    }

    /// Checks every number a results folder prints of each sample, as it prints it.
    struct ResultsValues(Checker);

    impl Recorder for ResultsValues {
        type Error = std::convert::Infallible;
        fn record(&mut self, s: &Sample) -> Result<(), Self::Error> {
            let c = &mut self.0;
            c.fixed(s.t);
            let vectors = [s.mass_center, s.linear_momentum, s.angular_momentum];
            let values = s.q.iter().chain(s.y).chain(s.ydot).chain(s.joint_moments);
            let values = values.chain(s.driver_moments).copied();
            let values = values.chain(s.q[3..].iter().map(|a| a.to_degrees()));
            let values = values.chain(vectors.iter().flat_map(|v| v.iter().copied()));
            let values = values.chain([s.angular_momentum.norm()]);
            let e = s.energy;
            let values = values.chain([e.kinetic, e.potential, e.elastic, e.total]);
            for v in values {
                c.sci(v);
                c.sci(v + 0.0);
            }
            for k in s.contacts {
                for &v in k.force.iter().chain(k.point.iter()).chain([&k.depth]) {
                    c.sci(v);
                    c.sci(v + 0.0);
                }
            }
            Ok(())
        }
    }

    #[test]
    fn both_equal_the_standard_format_on_the_values_of_the_built_in_scenarios() {
        let mut rec = ResultsValues(Checker::new());
        for b in BUILTIN_SCENARIOS {
            let (sc, y0) = crate::test_util::builtin_scenario(b.name);
            let settings = RunSettings {
                duration: sc.settings.duration.min(0.5),
                ..sc.settings
            };
            let stop = AtomicBool::new(false);
            let cfg = &sc.initial.configuration;
            let _ = run(
                &sc.model,
                &sc.setup,
                cfg,
                &y0,
                &settings,
                &mut rec,
                &stop,
                &mut |_| {},
            );
        }
        assert!(rec.0.checked > 100_000, "{}", rec.0.checked);
    }

    #[test]
    fn eight_digits_are_those_of_the_standard_format() {
        // Every 10^8 / 97 th number, the ends, and both sides of each lane's boundaries.
        let mut text = String::with_capacity(8);
        let edges = [0, 9, 10, 99, 100, 9_999, 10_000, 99_999_999];
        for n in (0..100_000_000).step_by(97).chain(edges) {
            text.clear();
            let _ = write!(text, "{n:08}");
            assert_eq!(&eight_digits_ascii(n).to_le_bytes(), text.as_bytes(), "{n}");
        }
    }

    #[test]
    fn fixed9_equals_the_standard_format() {
        let mut c = Checker::new();
        for v in SPECIAL {
            for w in [v, v.next_up(), v.next_down()] {
                c.fixed(w);
                c.fixed(-w);
            }
        }
        // The times of the output samples: i * dt for common intervals, and sums of steps.
        for dt in [1e-3, 2e-3, 5e-3, 1e-2, 1.0 / 60.0, 1.0 / 3.0, 0.1, 2.5e-4] {
            let mut sum = 0.0;
            for i in 0..200_000u32 {
                c.fixed(f64::from(i) * dt);
                c.fixed(sum);
                sum += dt;
            }
        }
        let mut r = Lcg(7);
        // Random bit patterns (few: most print hundreds of digits, slowly).
        for _ in 0..50_000 {
            r.next();
            c.fixed(f64::from_bits(r.0));
        }
        for _ in 0..1_000_000 {
            let e = (r.next() * 12.0).round() as i32 - 4;
            c.fixed(r.next() * 10f64.powi(e));
            // Halfway between two 9-decimal values, and next to it.
            let d = (r.next().abs() * 1e13) as u64;
            let h = (d as f64 + 0.5) * 1e-9;
            c.fixed(h);
            c.fixed(h.next_up());
            c.fixed(h.next_down());
        }
        assert!(c.checked > 7_000_000, "{}", c.checked);
    }
}
