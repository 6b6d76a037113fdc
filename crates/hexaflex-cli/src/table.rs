//! Plain-text formatting of numbers, vectors and matrices for the terminal.

use std::fmt::Write;

use hexaflex::math::Mat6;

/// A number in engineering-friendly scientific notation, width 12.
pub fn sci(x: f64) -> String {
    if x == 0.0 {
        format!("{:>12}", "0")
    } else {
        format!("{x:>12.4e}")
    }
}

/// A 6x6 matrix with row and column DOF labels.
pub fn matrix6(m: &Mat6, labels: &[&str; 6]) -> String {
    let mut out = String::new();
    let _ = write!(out, "{:>6}", "");
    for l in labels {
        let _ = write!(out, "{l:>12}");
    }
    out.push('\n');
    for (i, l) in labels.iter().enumerate() {
        let _ = write!(out, "{l:>6}");
        for j in 0..6 {
            out.push_str(&sci(m[(i, j)]));
        }
        out.push('\n');
    }
    out
}
