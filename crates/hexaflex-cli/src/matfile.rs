//! MATLAB's level-5 MAT-file format (the `-v6` form: uncompressed), for real `double` matrices
//! and cell arrays of strings (MathWorks, "MAT-File Format", the Level 5 chapter).
//!
//! A 128-byte header (116 bytes of text, 8 bytes of subsystem offset, the version `0x0100` and
//! the endian indicator `IM`), then one `miMATRIX` data element per variable: array flags
//! (`miUINT32`: class), dimensions (`miINT32`), the name (`miINT8`), the real part (`miDOUBLE`,
//! column-major), each sub-element padded to 8 bytes. A cell array holds one `miMATRIX` per
//! cell, of class `mxCHAR` with its characters as `miUINT16`.
//!
//! Written by hand: of the Rust crates, `matio-rs` binds the C library libmatio (a system
//! library that a user's machine may not have), `matfile` only reads, and `matrw`, the one
//! pure-Rust writer, is a young 0.1 series with a single maintainer; the subset needed here is
//! these few element types, and a test reads the file back with SciPy's `loadmat`.

use nalgebra::DMatrix;

const MI_INT8: u32 = 1;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MX_CELL_CLASS: u32 = 1;
const MX_CHAR_CLASS: u32 = 4;
const MX_DOUBLE_CLASS: u32 = 6;

/// A MAT-file being assembled.
pub struct MatFile {
    bytes: Vec<u8>,
}

/// A data element: tag (type, byte count) and data padded to 8 bytes.
fn element(out: &mut Vec<u8>, kind: u32, data: &[u8]) {
    out.extend_from_slice(&kind.to_le_bytes());
    // Variables here are far below 4 GiB.
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out.resize(out.len().next_multiple_of(8), 0);
}

/// A `miMATRIX` element of `class` with the given dimensions, name and payload elements.
fn matrix_element(
    out: &mut Vec<u8>,
    class: u32,
    rows: usize,
    cols: usize,
    name: &str,
    payload: &[u8],
) {
    let mut body = Vec::new();
    let flags: Vec<u8> = [class, 0].iter().flat_map(|v| v.to_le_bytes()).collect();
    element(&mut body, MI_UINT32, &flags);
    let dims: Vec<u8> = [rows as i32, cols as i32]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    element(&mut body, MI_INT32, &dims);
    element(&mut body, MI_INT8, name.as_bytes());
    body.extend_from_slice(payload);
    element(out, MI_MATRIX, &body);
}

impl MatFile {
    /// An empty file whose header text says `description`.
    pub fn new(description: &str) -> Self {
        let mut text =
            format!("MATLAB 5.0 MAT-file, Platform: any, Created by: {description}").into_bytes();
        text.truncate(116);
        text.resize(116, b' ');
        let mut bytes = text;
        bytes.extend_from_slice(&[0; 8]);
        bytes.extend_from_slice(&0x0100u16.to_le_bytes());
        bytes.extend_from_slice(b"IM");
        Self { bytes }
    }

    /// Adds a real double matrix named `name`.
    pub fn matrix(&mut self, name: &str, m: &DMatrix<f64>) {
        let mut payload = Vec::new();
        // nalgebra stores column-major, as MATLAB does.
        let data: Vec<u8> = m.iter().flat_map(|v| v.to_le_bytes()).collect();
        element(&mut payload, MI_DOUBLE, &data);
        matrix_element(
            &mut self.bytes,
            MX_DOUBLE_CLASS,
            m.nrows(),
            m.ncols(),
            name,
            &payload,
        );
    }

    /// Adds a 1 x n cell array of strings named `name`.
    pub fn strings(&mut self, name: &str, list: &[String]) {
        let mut cells = Vec::new();
        for s in list {
            let units: Vec<u16> = s.encode_utf16().collect();
            let mut payload = Vec::new();
            let data: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
            element(&mut payload, MI_UINT16, &data);
            matrix_element(&mut cells, MX_CHAR_CLASS, 1, units.len(), "", &payload);
        }
        matrix_element(&mut self.bytes, MX_CELL_CLASS, 1, list.len(), name, &cells);
    }

    /// The file's bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_are_tagged_and_padded_to_eight_bytes() {
        let mut f = MatFile::new("test");
        assert_eq!(f.bytes.len(), 128);
        assert_eq!(&f.bytes[126..128], b"IM");
        f.matrix("A", &DMatrix::from_row_slice(1, 2, &[1.0, 2.0]));
        // miMATRIX tag (8) + flags (16) + dims (16) + name (8 + 8) + data (8 + 16).
        assert_eq!(f.bytes.len(), 128 + 8 + 16 + 16 + 16 + 24);
        assert_eq!(
            u32::from_le_bytes(f.bytes[128..132].try_into().unwrap()),
            14
        );
        assert_eq!(
            u32::from_le_bytes(f.bytes[132..136].try_into().unwrap()),
            72
        );
    }
}
