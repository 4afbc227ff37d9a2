//! The page's formatting helpers: HTML escaping and tables, base64 for the data URIs, numbers
//! and ranges as the page prints them (and the range of a column, `extremes`). A leaf: it uses
//! no other module of the crate.

use std::fmt::Write;

/// The smallest and largest finite value, as they are (no widening: a constant stays one
/// value); None without any.
pub fn extremes(values: &[f64]) -> Option<(f64, f64)> {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |r, &v| match r {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// "6.1414e-6 m³ (constant)" or "6.1e-6–6.2e-6 m³ (+1.6%)": a range as it was logged.
pub fn volume_text((lo, hi): (f64, f64)) -> String {
    if hi - lo <= 1e-12 * hi.abs() {
        format!("{} m³ (constant)", sci(lo))
    } else {
        format!(
            "{}–{} m³ ({:+.2}%)",
            sci(lo),
            sci(hi),
            100.0 * (hi - lo) / lo.abs()
        )
    }
}

/// Five significant digits in scientific notation without a padded exponent: 6.1414e-6.
fn sci(v: f64) -> String {
    format!("{v:.4e}")
}

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 (RFC 4648) of `bytes`, for the figures' data URIs.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

pub(crate) fn num(v: f64) -> String {
    if !v.is_finite() {
        "—".into()
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.4e}")
    } else {
        format!("{:.4}", v)
    }
}

pub(crate) fn table(out: &mut String, head: &[&str], rows: &[Vec<String>], numeric_from: usize) {
    out.push_str("<table><tr>");
    for h in head {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr>\n");
    for r in rows {
        out.push_str("<tr>");
        for (k, v) in r.iter().enumerate() {
            let class = if k >= numeric_from {
                " class=\"n\""
            } else {
                ""
            };
            let _ = write!(out, "<td{class}>{}</td>", escape(v));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(super::base64(plain.as_bytes()), coded);
        }
    }
}
