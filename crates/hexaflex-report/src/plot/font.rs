//! The one font every figure uses, compiled into the binary, so a figure looks the same on a
//! machine with no fonts installed.
//!
//! # The font
//!
//! DejaVu Sans (`crates/hexaflex-report/fonts/DejaVuSans.ttf`, Bitstream Vera licence, DejaVu
//! changes public domain; the licence is `fonts/LICENSE-DejaVu.txt`). It covers Latin, Greek and
//! the mathematical signs the labels use (µ, ², −, ·, ω).
//!
//! # How it reaches each output
//!
//! * **Layout**: plotters measures text with the same font ([`register`], the `ab_glyph`
//!   backend), under the family name [`PLOT_FAMILY`].
//! * **SVG**: text stays real `<text>` elements (searchable, readable by tests). A `<style>`
//!   block carries an `@font-face` rule whose `src` is a `data:` URL of a *subset* of the font
//!   holding only the glyphs the figure uses ([`subset_for`]), base64-encoded. The subset is
//!   made by `subsetter` (glyph outlines, metrics, names); because that crate drops the `cmap`
//!   and `OS/2` tables (it targets PDF), [`subset_for`] adds a format-4 `cmap` for the used
//!   characters and the original `OS/2`, and rebuilds the table directory with fresh checksums
//!   (OpenType spec, "Font file" and "cmap" chapters), so browsers accept it.
//! * **PNG**: resvg renders the same SVG with the full embedded font loaded into its font
//!   database ([`font_database`]); the SVG's `font-family` list names the font's own family
//!   (`DejaVu Sans`) after the subset's, so both renderers pick the same glyphs.

use std::collections::BTreeSet;
use std::sync::{Arc, Once};

use anyhow::{Result, anyhow};
use base64::Engine;

/// The font file, compiled in.
pub const FONT_BYTES: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");

/// The family name plotters lays text out with (and writes into the SVG before it is
/// finalised).
pub const PLOT_FAMILY: &str = "hexaflex-sans";

/// The family name of the embedded subset in the SVG's `@font-face` rule. Unique, so a
/// viewer's own fonts never shadow it.
pub const SVG_FAMILY: &str = "HexaflexSans";

/// The font's own family name (its `name` table), which resvg's font database knows it by.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// The `font-family` list written into finished SVGs: the embedded subset first, then the same
/// font if installed, then any sans-serif.
pub const SVG_FONT_FAMILY_LIST: &str = "HexaflexSans, 'DejaVu Sans', sans-serif";

static REGISTER: Once = Once::new();

/// Registers the embedded font with plotters under [`PLOT_FAMILY`] (once per process).
pub fn register() {
    REGISTER.call_once(|| {
        // The font is compiled in and known to parse (a test checks it), so a failure here
        // would be a build defect; it would surface as a plotting error naming the family.
        let _ = plotters::style::register_font(
            PLOT_FAMILY,
            plotters::style::FontStyle::Normal,
            FONT_BYTES,
        );
    });
}

/// plotters writes a text of size `s` px with `font-size` `s / 1.24` (plotters-svg's
/// `draw_text`): the size a text of plotters size `s` is drawn at.
pub fn svg_size(plot_px: f64) -> f64 {
    plot_px / 1.24
}

/// The box a text takes on the page: `(x0, y0, x1, y1)` in pixels, from the font's advance
/// widths, for an SVG `<text>` at `(x, y)` of `font-size` `size` with plotters' anchoring
/// (`text-anchor` from `h`, `dy` 0.76em, 0.5ex or −0.5ex from `v`). Vertically the box runs
/// from the cap height (0.76 em, the top anchor's shift) above the baseline to the descender
/// (0.24 em) below it.
pub fn text_box(
    text: &str,
    (x, y): (f64, f64),
    size: f64,
    h: plotters::style::text_anchor::HPos,
    v: plotters::style::text_anchor::VPos,
) -> (f64, f64, f64, f64) {
    use plotters::style::text_anchor::{HPos, VPos};
    let (advance, x_height) = metrics(text);
    let w = advance * size;
    let x0 = match h {
        HPos::Left => x,
        HPos::Center => x - w / 2.0,
        HPos::Right => x - w,
    };
    let baseline = y + size
        * match v {
            VPos::Top => 0.76,
            VPos::Center => 0.5 * x_height,
            VPos::Bottom => -0.5 * x_height,
        };
    (x0, baseline - 0.76 * size, x0 + w, baseline + 0.24 * size)
}

/// The advance width of `text` and the font's x-height, in em.
fn metrics(text: &str) -> (f64, f64) {
    let Ok(face) = ttf_parser::Face::parse(FONT_BYTES, 0) else {
        return (0.6 * text.chars().count() as f64, 0.55);
    };
    let upm = f64::from(face.units_per_em());
    let advance: f64 = text
        .chars()
        .map(|c| {
            face.glyph_index(c)
                .and_then(|g| face.glyph_hor_advance(g))
                .map_or(0.6 * upm, f64::from)
        })
        .sum();
    let x_height = face
        .x_height()
        .or_else(|| {
            face.glyph_index('x')
                .and_then(|g| face.glyph_bounding_box(g))
                .map(|b| b.y_max)
        })
        .map_or(0.55 * upm, f64::from);
    (advance / upm, x_height / upm)
}

/// resvg's font database holding only the embedded font, with it as every generic family.
pub fn font_database() -> Arc<resvg::usvg::fontdb::Database> {
    let mut db = resvg::usvg::fontdb::Database::new();
    db.load_font_data(FONT_BYTES.to_vec());
    db.set_sans_serif_family(FONT_FAMILY);
    db.set_serif_family(FONT_FAMILY);
    db.set_monospace_family(FONT_FAMILY);
    Arc::new(db)
}

/// The `<style>` element with the `@font-face` rule for a subset holding `chars`.
pub fn font_face_style(chars: &BTreeSet<char>) -> Result<String> {
    let subset = subset_for(chars)?;
    let b64 = base64::engine::general_purpose::STANDARD.encode(subset);
    Ok(format!(
        "<style>@font-face{{font-family:{SVG_FAMILY};src:url(data:font/ttf;base64,{b64}) format(\"truetype\");}}</style>"
    ))
}

/// A TrueType font holding the glyphs of `chars` (and `.notdef`), with a `cmap` mapping each
/// character to its glyph. Characters the font lacks are left out (they render as the viewer's
/// fallback).
pub fn subset_for(chars: &BTreeSet<char>) -> Result<Vec<u8>> {
    let face = ttf_parser::Face::parse(FONT_BYTES, 0)
        .map_err(|e| anyhow!("embedded font does not parse: {e}"))?;
    let mut remapper = subsetter::GlyphRemapper::new();
    let mut mapped: Vec<(char, u16)> = Vec::new();
    for &c in chars {
        if let Some(gid) = face.glyph_index(c) {
            mapped.push((c, gid.0));
        }
    }
    for &(_, gid) in &mapped {
        remapper.remap(gid);
    }
    let sub = subsetter::subset(FONT_BYTES, 0, &remapper)
        .map_err(|e| anyhow!("cannot subset the embedded font: {e}"))?;
    let cmap_entries: Vec<(u16, u16)> = mapped
        .iter()
        .filter(|(c, _)| (*c as u32) < 0xFFFF)
        .filter_map(|&(c, gid)| remapper.get(gid).map(|new| (c as u16, new)))
        .collect();
    let os2 = face
        .raw_face()
        .table(ttf_parser::Tag::from_bytes(b"OS/2"))
        .ok_or_else(|| anyhow!("embedded font has no OS/2 table"))?;
    add_tables(
        &sub,
        &[
            (*b"cmap", cmap_format4(&cmap_entries)),
            (*b"OS/2", os2.to_vec()),
        ],
    )
}

/// A `cmap` table (version 0, one Windows Unicode BMP subtable, format 4) mapping each
/// `(code, glyph)` pair; one segment per character plus the final `0xFFFF` segment.
fn cmap_format4(entries: &[(u16, u16)]) -> Vec<u8> {
    let mut entries = entries.to_vec();
    entries.sort_unstable();
    entries.dedup_by_key(|e| e.0);
    let seg_count = entries.len() + 1;
    let seg_x2 = (2 * seg_count) as u16;
    let log2 = (seg_count as f64).log2().floor() as u16;
    let search_range = 2 * (1u16 << log2);
    let mut sub: Vec<u8> = Vec::new();
    let len = 16 + 8 * seg_count;
    for v in [
        4u16,
        len as u16,
        0,
        seg_x2,
        search_range,
        log2,
        seg_x2 - search_range,
    ] {
        sub.extend(v.to_be_bytes());
    }
    // endCode, reservedPad, startCode, idDelta, idRangeOffset.
    for &(c, _) in &entries {
        sub.extend(c.to_be_bytes());
    }
    sub.extend(0xFFFFu16.to_be_bytes());
    sub.extend(0u16.to_be_bytes());
    for &(c, _) in &entries {
        sub.extend(c.to_be_bytes());
    }
    sub.extend(0xFFFFu16.to_be_bytes());
    for &(c, g) in &entries {
        sub.extend(g.wrapping_sub(c).to_be_bytes());
    }
    sub.extend(1u16.to_be_bytes());
    for _ in 0..seg_count {
        sub.extend(0u16.to_be_bytes());
    }
    debug_assert_eq!(sub.len(), len);
    let mut table = Vec::with_capacity(12 + sub.len());
    // version 0, one subtable: platform 3 (Windows), encoding 1 (Unicode BMP), offset 12.
    for v in [0u16, 1, 3, 1] {
        table.extend(v.to_be_bytes());
    }
    table.extend(12u32.to_be_bytes());
    table.extend(sub);
    table
}

/// The sum of big-endian `u32`s of `data` padded with zeros (the OpenType table checksum).
fn checksum(data: &[u8]) -> u32 {
    data.chunks(4).fold(0u32, |sum, chunk| {
        let mut b = [0u8; 4];
        b[..chunk.len()].copy_from_slice(chunk);
        sum.wrapping_add(u32::from_be_bytes(b))
    })
}

/// The font `font` with the tables `extra` added (replacing any of the same tag), its table
/// directory rebuilt sorted by tag, checksums and `head.checksumAdjustment` recomputed.
fn add_tables(font: &[u8], extra: &[([u8; 4], Vec<u8>)]) -> Result<Vec<u8>> {
    let raw = ttf_parser::RawFace::parse(font, 0)
        .map_err(|e| anyhow!("font subset does not parse: {e}"))?;
    let mut tables: Vec<([u8; 4], Vec<u8>)> = Vec::new();
    for rec in raw.table_records {
        let tag = rec.tag.to_bytes();
        if extra.iter().any(|(t, _)| *t == tag) {
            continue;
        }
        let start = rec.offset as usize;
        let data = font
            .get(start..start + rec.length as usize)
            .ok_or_else(|| anyhow!("font subset has a table outside the file"))?;
        tables.push((tag, data.to_vec()));
    }
    tables.extend(extra.iter().cloned());
    tables.sort_by_key(|(t, _)| *t);
    let count = tables.len() as u16;
    let log2 = (f64::from(count)).log2().floor() as u16;
    let search_range = 16 * (1u16 << log2);
    let mut out: Vec<u8> = Vec::new();
    out.extend(font.get(0..4).unwrap_or(&[0, 1, 0, 0]));
    for v in [count, search_range, log2, count * 16 - search_range] {
        out.extend(v.to_be_bytes());
    }
    let mut offset = 12 + 16 * tables.len();
    let mut head_offset = None;
    for (tag, data) in &mut tables {
        if tag == b"head" && data.len() >= 12 {
            data[8..12].fill(0);
            head_offset = Some(offset + 8);
        }
        out.extend(tag.iter());
        out.extend(checksum(data).to_be_bytes());
        out.extend((offset as u32).to_be_bytes());
        out.extend((data.len() as u32).to_be_bytes());
        offset += data.len().div_ceil(4) * 4;
    }
    for (_, data) in &tables {
        out.extend(data.iter());
        out.resize(out.len().div_ceil(4) * 4, 0);
    }
    if let Some(i) = head_offset {
        let adjust = 0xB1B0_AFBAu32.wrapping_sub(checksum(&out));
        out[i..i + 4].copy_from_slice(&adjust.to_be_bytes());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_parses_and_has_the_label_glyphs() {
        let face = ttf_parser::Face::parse(FONT_BYTES, 0).unwrap();
        for c in "Aa0µ²−·ωθ".chars() {
            assert!(face.glyph_index(c).is_some(), "no glyph for {c}");
        }
    }

    #[test]
    fn a_subset_maps_each_character_to_the_original_outline() {
        let chars: BTreeSet<char> = "Frequency (Hz) µm² −1".chars().collect();
        let sub = subset_for(&chars).unwrap();
        assert!(
            sub.len() < FONT_BYTES.len() / 10,
            "subset is {} bytes",
            sub.len()
        );
        let original = ttf_parser::Face::parse(FONT_BYTES, 0).unwrap();
        let face = ttf_parser::Face::parse(&sub, 0).unwrap();
        assert!(face.tables().os2.is_some());
        for &c in &chars {
            let new = face.glyph_index(c).unwrap_or_else(|| panic!("no {c}"));
            let old = original.glyph_index(c).unwrap();
            assert_eq!(
                face.glyph_hor_advance(new),
                original.glyph_hor_advance(old),
                "advance of {c}"
            );
            assert_eq!(
                face.glyph_bounding_box(new),
                original.glyph_bounding_box(old),
                "outline of {c}"
            );
        }
        // A character that was not asked for is absent.
        assert!(face.glyph_index('Q').is_none());
        // Every table's checksum is right, and the whole file sums to the magic number.
        let raw = ttf_parser::RawFace::parse(&sub, 0).unwrap();
        for rec in raw.table_records {
            let data = &sub[rec.offset as usize..(rec.offset + rec.length) as usize];
            if &rec.tag.to_bytes() != b"head" {
                assert_eq!(checksum(data), rec.check_sum, "{:?}", rec.tag);
            }
        }
        assert_eq!(checksum(&sub), 0xB1B0_AFBA);
    }
}
