//! Numbers as CSV text, fast: the files of a dense recording hold millions of values, and
//! `core::fmt` (with a `String` per value) was most of the time of writing them.
//!
//! [`push_f64`] writes exactly what `format!("{x}")` writes (shortest round-trip digits, never an
//! exponent, "NaN" for any NaN), through `ryu`; [`push_fixed`] writes a fixed-point value exactly.

/// Append `x` as `format!("{x}")` would (NaN as "NaN").
pub fn push_f64(out: &mut Vec<u8>, x: f64) {
    if x.is_nan() {
        out.extend_from_slice(b"NaN");
        return;
    }
    // The analyser's fixed-point values (1/256 px, integers, 1/1000 degree) exactly: with at
    // most 15 significant digits the exact text is the shortest one, what `Display` writes.
    let a = x.abs();
    if x != 0.0 && a < 1e7 {
        let q8 = x * 256.0;
        if q8.fract() == 0.0 {
            push_q(out, q8 as i64, 8);
            return;
        }
        let milli = (x * 1000.0).round();
        if milli / 1000.0 == x {
            push_milli(out, milli as i64);
            return;
        }
    }
    // ryu uses an exponent outside this range, `Display` never does: those few go through it.
    if x.is_infinite() || (a != 0.0 && !(1e-5..1e16).contains(&a)) {
        out.extend_from_slice(format!("{x}").as_bytes());
        return;
    }
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(x);
    // ryu writes integers as "3.0", Display as "3".
    let s = s.strip_suffix(".0").unwrap_or(s).as_bytes();
    // Where the exact value lies halfway between the two shortest candidates, ryu rounds to even
    // and `Display` does not. That needs an exact decimal one digit longer than the shortest,
    // so few fraction bits (more than 20 give more than 20 digits, beyond any tie).
    if (x * 1_048_576.0).fract() == 0.0 {
        let q16 = x * 65536.0;
        if a < 1e7 && q16.fract() == 0.0 {
            let mut exact = Vec::with_capacity(24);
            push_q(&mut exact, q16 as i64, 16);
            if exact.len() != s.len() + 1 || exact.last() != Some(&b'5') {
                out.extend_from_slice(s);
                return;
            }
        }
        out.extend_from_slice(format!("{x}").as_bytes());
        return;
    }
    out.extend_from_slice(s);
}

/// Append an integer.
pub fn push_int(out: &mut Vec<u8>, v: impl itoa::Integer) {
    out.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
}

/// Append `int + frac / 10^digits` (sign given by `negative`) exactly, trailing zeros of the
/// fraction dropped, no sign for zero.
pub fn push_fixed(out: &mut Vec<u8>, negative: bool, int: u64, frac: u64, digits: usize) {
    if negative && (int > 0 || frac > 0) {
        out.push(b'-');
    }
    push_int(out, int);
    if frac == 0 {
        return;
    }
    // All the digits, then the trailing zeros cut off the text (cheaper than dividing them off).
    let mut text = [b'0'; 20];
    let digits = digits.min(text.len());
    let mut f = frac;
    for d in text[..digits].iter_mut().rev() {
        *d = b'0' + (f % 10) as u8;
        f /= 10;
    }
    let len = text[..digits]
        .iter()
        .rposition(|&d| d != b'0')
        .map_or(0, |i| i + 1);
    out.push(b'.');
    out.extend_from_slice(&text[..len]);
}

/// The fraction texts (after the point, trailing zeros dropped) of `k / 10^D`, `k < N`: a table
/// lookup instead of a digit loop for the values written most (1/256 px and 1/1000 degree).
struct Fractions<const N: usize, const D: usize> {
    digits: [[u8; D]; N],
    len: [u8; N],
}

impl<const N: usize, const D: usize> Fractions<N, D> {
    /// `scale`: k-th entry is the fraction `k * scale / 10^D`.
    const fn new(scale: u64) -> Self {
        let mut digits = [[b'0'; D]; N];
        let mut len = [0u8; N];
        let mut k = 0;
        while k < N {
            let mut f = k as u64 * scale;
            let mut d = D;
            while d > 0 {
                digits[k][d - 1] = b'0' + (f % 10) as u8;
                f /= 10;
                d -= 1;
            }
            let mut l = D;
            while l > 0 && digits[k][l - 1] == b'0' {
                l -= 1;
            }
            len[k] = l as u8;
            k += 1;
        }
        Self { digits, len }
    }

    fn push(&self, out: &mut Vec<u8>, k: usize) {
        out.push(b'.');
        out.extend_from_slice(&self.digits[k][..usize::from(self.len[k])]);
    }
}

static EIGHTHS: Fractions<256, 8> = Fractions::new(390_625);
static MILLIS: Fractions<1000, 3> = Fractions::new(1);

/// Append `v / 2^bits` exactly (bits <= 16: `2^-bits` has exactly `bits` decimal digits).
pub fn push_q(out: &mut Vec<u8>, v: i64, bits: u32) {
    let a = v.unsigned_abs();
    if bits == 8 {
        if v < 0 {
            out.push(b'-');
        }
        push_int(out, a >> 8);
        if a & 255 != 0 {
            EIGHTHS.push(out, (a & 255) as usize);
        }
        return;
    }
    let mask = (1u64 << bits) - 1;
    push_fixed(
        out,
        v < 0,
        a >> bits,
        (a & mask) * 5u64.pow(bits),
        bits as usize,
    );
}

/// Append `v / 1000` exactly.
pub fn push_milli(out: &mut Vec<u8>, v: i64) {
    let a = v.unsigned_abs();
    if v < 0 {
        out.push(b'-');
    }
    push_int(out, a / 1000);
    if !a.is_multiple_of(1000) {
        MILLIS.push(out, (a % 1000) as usize);
    }
}

/// serde_json writes a non-finite number as `null`: read as NaN, so that a result read back
/// (`analyse merge`) is the one written.
pub fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn f(x: f64) -> String {
        let mut v = Vec::new();
        push_f64(&mut v, x);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn edge_values_are_what_display_gives() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -3.0,
            0.1,
            1e-5,
            9.99e-6,
            1e16,
            9.9e15,
            1e300,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
            123456.789,
            -1441462568.0 / 65536.0,
            1.0 / 1_048_576.0 + 3.0,
        ] {
            assert_eq!(f(x), format!("{x}"), "{x:e}");
        }
        assert_eq!(f(f64::NAN), "NaN");
        assert_eq!(f(-f64::NAN), "NaN");
    }

    proptest! {
        #[test]
        fn any_float_is_what_display_gives(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            let want = if x.is_nan() { "NaN".to_string() } else { format!("{x}") };
            prop_assert_eq!(f(x), want);
        }

        #[test]
        fn fixed_point_values_are_their_floats(v in any::<i32>(), k in 0usize..3) {
            // The analyser's 1/256, 1/65536 and 1/1000 values: exact text = the float's text.
            let mut out = Vec::new();
            let x = match k {
                0 => { push_q(&mut out, i64::from(v), 8); f64::from(v) / 256.0 }
                1 => { push_q(&mut out, i64::from(v), 16); f64::from(v) / 65536.0 }
                _ => { push_milli(&mut out, i64::from(v)); f64::from(v) / 1000.0 }
            };
            let exact = String::from_utf8(out).unwrap();
            prop_assert_eq!(exact.parse::<f64>().unwrap(), x);
            if k != 1 {
                // At most 15 significant digits: the exact text is the shortest one too.
                prop_assert_eq!(&exact, &format!("{x}"));
            }
            prop_assert_eq!(f(x), format!("{x}"));
        }
    }
}
