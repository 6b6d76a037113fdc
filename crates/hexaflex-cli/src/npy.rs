//! The NumPy `.npy` format, version 1.0, for a row-major matrix of little-endian `f64`
//! (<https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html>): the magic
//! `\x93NUMPY`, the version `1 0`, a little-endian `u16` header length, an ASCII dict padded
//! with spaces and a newline so that the data starts at a multiple of 64 bytes, then the data.

use nalgebra::DMatrix;

/// The `.npy` bytes of a matrix (shape `(rows, cols)`, C order).
pub fn matrix(m: &DMatrix<f64>) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}",
        m.nrows(),
        m.ncols()
    );
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * m.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    // The header is at most a few hundred bytes: it fits the format's u16 length.
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for r in 0..m.nrows() {
        for c in 0..m.ncols() {
            out.extend_from_slice(&m[(r, c)].to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_data_row_major() {
        let m = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let bytes = matrix(&m);
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0);
        assert_eq!(bytes[10 + len - 1], b'\n');
        let data = &bytes[10 + len..];
        assert_eq!(data.len(), 48);
        assert_eq!(f64::from_le_bytes(data[8..16].try_into().unwrap()), 2.0);
    }
}
