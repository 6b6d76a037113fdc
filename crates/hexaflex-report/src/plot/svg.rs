//! Turning plotters' raw SVG into a finished, self-contained figure, and rendering it to PNG.
//!
//! Finishing (see [`finish`]): tag colours become real colours, dash patterns and series labels
//! ([`super::style::Tags`]); the plotting font's family becomes the embedded font's
//! `font-family` list; a `<title>` names the figure; and a `<style>` with the `@font-face` of a
//! font subset holding exactly the characters of the figure's `<text>` elements makes it render
//! alike everywhere, with no file or network access.
//!
//! PNG ([`png`]): resvg renders the finished SVG with the full embedded font
//! ([`super::font::font_database`]) at a given pixel ratio. PDF ([`pdf`]): svg2pdf converts
//! the same SVG.
//!
//! Before finishing, the sub-pixel data groups of [`super::fine::Layer`] replace their
//! placeholders in plotters' output.

use std::collections::BTreeSet;

use anyhow::{Context, Result, anyhow, bail};

use super::fine::Layer;
use super::font;
use super::style::Tags;

/// Escapes text for an XML attribute value or element content.
pub fn escape_attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The inverse of [`escape_attr`] for the five predefined XML entities.
fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The characters of every `<text>` element's content in `svg`.
pub fn text_chars(svg: &str) -> BTreeSet<char> {
    let mut chars = BTreeSet::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        rest = &rest[start..];
        let Some(open_end) = rest.find('>') else {
            break;
        };
        let Some(close) = rest.find("</text>") else {
            break;
        };
        if open_end < close {
            chars.extend(unescape(&rest[open_end + 1..close]).chars());
        }
        rest = &rest[close + 7..];
    }
    chars.retain(|c| !c.is_control());
    chars.insert(' ');
    chars
}

/// Finishes plotters' SVG `raw`: the sub-pixel groups of `layer` in place of their
/// placeholders, tags applied, font embedded, title added (see the module doc).
pub fn finish(raw: &str, layer: &Layer, tags: &Tags, title: &str) -> Result<String> {
    let drawn = layer.apply(raw);
    if let Some(attribute) = non_finite_attribute(&drawn) {
        bail!(
            "figure \"{title}\": a drawn coordinate is not finite (attribute {attribute}): a model value is outside the range this computation can represent"
        );
    }
    let svg = tags.apply(&drawn).replace(
        &format!("font-family=\"{}\"", font::PLOT_FAMILY),
        &format!("font-family=\"{}\"", font::SVG_FONT_FAMILY_LIST),
    );
    let chars = text_chars(&svg);
    let style = font::font_face_style(&chars)?;
    let open_end = svg
        .find("<svg")
        .and_then(|i| svg[i..].find('>').map(|j| i + j + 1))
        .ok_or_else(|| anyhow!("plotting produced no <svg> element"))?;
    let mut out = String::with_capacity(svg.len() + style.len() + 200);
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str(&svg[..open_end]);
    out.push('\n');
    out.push_str(&format!("<title>{}</title>\n", escape_attr(title)));
    out.push_str(&style);
    out.push_str(&svg[open_end..]);
    Ok(out)
}

/// The name of the first attribute of `svg` whose value shows a NaN or an infinity (a
/// coordinate or a length computed from a non-finite number), if any.
fn non_finite_attribute(svg: &str) -> Option<&str> {
    let mut rest = svg;
    while let Some(at) = rest.find("=\"") {
        let name_start = rest[..at]
            .rfind(|c: char| c.is_whitespace() || c == '<')
            .map_or(0, |i| i + 1);
        let value = &rest[at + 2..];
        let end = value.find('"').unwrap_or(value.len());
        if hexaflex::finite::shows_non_finite(&value[..end]) {
            return Some(&rest[name_start..at]);
        }
        rest = &value[end.min(value.len())..];
        rest = rest.strip_prefix('"').unwrap_or(rest);
    }
    None
}

/// The PNG of a finished SVG at `pixel_ratio` device pixels per SVG pixel.
pub fn png(svg: &str, pixel_ratio: f32) -> Result<Vec<u8>> {
    let options = resvg::usvg::Options {
        fontdb: font::font_database(),
        font_family: font::FONT_FAMILY.to_string(),
        ..Default::default()
    };
    let tree = resvg::usvg::Tree::from_str(svg, &options).context("parsing the figure's SVG")?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(pixel_ratio)
        .ok_or_else(|| {
            anyhow!(
                "figure size {:?} at ratio {pixel_ratio} is empty",
                tree.size()
            )
        })?;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| anyhow!("cannot allocate a {}x{} image", size.width(), size.height()))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(pixel_ratio, pixel_ratio),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().context("encoding the PNG")
}

/// The PDF of a finished SVG: svg2pdf converts usvg's tree of it (text kept as text, in a
/// subset of the embedded font) on a page of 96 SVG pixels per inch.
pub fn pdf(svg: &str) -> Result<Vec<u8>> {
    let options = resvg::usvg::Options {
        fontdb: font::font_database(),
        font_family: font::FONT_FAMILY.to_string(),
        ..Default::default()
    };
    let tree = resvg::usvg::Tree::from_str(svg, &options).context("parsing the figure's SVG")?;
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions { dpi: 96.0 },
    )
    .map_err(|e| anyhow!("converting the figure to PDF: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_coordinate_is_found_by_its_attribute() {
        let ok = r#"<svg width="10"><path d="M 1.25 2 L 3 4" stroke-width="1"/><text x="1">NaN inf</text></svg>"#;
        assert_eq!(non_finite_attribute(ok), None);
        let bad = r#"<svg width="10"><path d="M 1.25 2 L NaN 4"/></svg>"#;
        assert_eq!(non_finite_attribute(bad), Some("d"));
        let bad = r#"<svg><circle cx="3" r="inf"/></svg>"#;
        assert_eq!(non_finite_attribute(bad), Some("r"));
    }

    #[test]
    fn text_characters_are_collected_unescaped() {
        let svg = "<svg><text x=\"1\">\nA &amp; µ\n</text><text>B&lt;</text></svg>";
        let chars: String = text_chars(svg).into_iter().collect();
        assert_eq!(chars, " &<ABµ");
    }
}
