//! A small HTML5 writer for the report: escaping, headings, tables, matrices and figures.
//! Everything it writes is plain, valid HTML5 (checked by a parser in the tests) with no
//! external resource; the only script is the inlined one of the 3D mode view
//! ([`crate::plot::mode3d`]).

use std::fmt::Write;

use hexaflex::math::Mat6;

use hexaflex::finite::shows_non_finite;

/// Escapes text for HTML content and attribute values (the five XML entities, which HTML5
/// knows too).
pub use crate::plot::svg::escape_attr as esc;

/// A number in scientific notation with `digits` significant digits, `0` for zero; with a
/// real minus sign.
pub fn sci(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let s = format!("{:.*e}", digits.saturating_sub(1), x);
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    let e: i32 = e.parse().unwrap_or(0);
    let m = m.replace('-', "−");
    if e == 0 {
        m
    } else {
        format!("{m}×10<sup>{}</sup>", e.to_string().replace('-', "−"))
    }
}

/// A number with `decimals` decimals and a real minus sign.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    let s = if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    };
    s.replace('-', "−")
}

/// An HTML document being written.
#[derive(Debug, Default)]
pub struct Page {
    body: String,
    /// The first table cell that shows a NaN or an infinity, as `caption: column`.
    non_finite: Option<String>,
}

impl Page {
    /// A new, empty page.
    pub fn new() -> Self {
        Self::default()
    }

    /// The first table cell that shows a NaN or an infinity (`caption: column`), if any: a
    /// report must not present one as a result.
    pub fn non_finite(&self) -> Option<&str> {
        self.non_finite.as_deref()
    }

    /// Appends raw (already escaped) HTML.
    pub fn raw(&mut self, html: &str) {
        self.body.push_str(html);
        self.body.push('\n');
    }

    /// A section heading with an anchor id.
    pub fn h2(&mut self, id: &str, text: &str) {
        let _ = writeln!(self.body, "<h2 id=\"{}\">{}</h2>", esc(id), esc(text));
    }

    /// A sub-heading.
    pub fn h3(&mut self, text: &str) {
        let _ = writeln!(self.body, "<h3>{}</h3>", esc(text));
    }

    /// A paragraph of plain text.
    pub fn p(&mut self, text: &str) {
        let _ = writeln!(self.body, "<p>{}</p>", esc(text));
    }

    /// A paragraph of HTML.
    pub fn p_html(&mut self, html: &str) {
        let _ = writeln!(self.body, "<p>{html}</p>");
    }

    /// A table: a caption, header cells (plain text) and rows of HTML cells; `class` styles it.
    pub fn table(&mut self, class: &str, caption: &str, header: &[&str], rows: &[Vec<String>]) {
        let _ = writeln!(self.body, "<table class=\"{}\">", esc(class));
        let _ = writeln!(self.body, "<caption>{}</caption>", esc(caption));
        self.body.push_str("<thead><tr>");
        for h in header {
            let _ = write!(self.body, "<th scope=\"col\">{}</th>", esc(h));
        }
        self.body.push_str("</tr></thead>\n<tbody>\n");
        for row in rows {
            self.body.push_str("<tr>");
            for (column, cell) in row.iter().enumerate() {
                if self.non_finite.is_none() && shows_non_finite(cell) {
                    let name = header.get(column).copied().unwrap_or_default();
                    self.non_finite = Some(format!("{caption}: {name}"));
                }
                // Numbers align right (on their digits), words left.
                let numeric = cell
                    .trim_start()
                    .starts_with(|c: char| c.is_ascii_digit() || "−-+.".contains(c));
                if numeric {
                    let _ = write!(self.body, "<td class=\"n\">{cell}</td>");
                } else {
                    let _ = write!(self.body, "<td>{cell}</td>");
                }
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</tbody>\n</table>\n");
    }

    /// A 6x6 matrix with DOF labels, entries below `1e-12` of the largest shown as 0.
    pub fn matrix(&mut self, caption: &str, m: &Mat6, labels: &[&str; 6]) {
        let max = m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let mut header = vec![""];
        header.extend(labels.iter());
        let rows: Vec<Vec<String>> = (0..6)
            .map(|i| {
                let mut row = vec![format!("<b>{}</b>", esc(labels[i]))];
                row.extend((0..6).map(|j| {
                    let v = m[(i, j)];
                    sci(if v.abs() < 1e-12 * max { 0.0 } else { v }, 5)
                }));
                row
            })
            .collect();
        self.table("matrix", caption, &header, &rows);
    }

    /// A figure referencing an image file beside the page, with a caption.
    pub fn figure(&mut self, src: &str, alt: &str, caption: &str) {
        let _ = writeln!(
            self.body,
            "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
            esc(src),
            esc(alt),
            esc(caption)
        );
    }

    /// Preformatted text (escaped).
    pub fn pre(&mut self, text: &str) {
        let _ = writeln!(self.body, "<pre>{}</pre>", esc(text));
    }

    /// The whole document with `title` and the navigation `nav` (pairs of id and label).
    pub fn document(&self, title: &str, nav: &[(String, String)]) -> String {
        let mut out = String::with_capacity(self.body.len() + 4096);
        out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
        out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
        let _ = writeln!(out, "<title>{}</title>", esc(title));
        out.push_str("<style>\n");
        out.push_str(CSS);
        out.push_str(crate::plot::mode3d::STYLE);
        out.push_str("\n</style>\n</head>\n<body>\n<nav><ul>\n");
        for (id, label) in nav {
            let _ = writeln!(out, "<li><a href=\"#{}\">{}</a></li>", esc(id), esc(label));
        }
        out.push_str("</ul></nav>\n<main>\n");
        out.push_str(&self.body);
        out.push_str("</main>\n</body>\n</html>\n");
        out
    }
}

/// The report's style sheet: system fonts only (nothing to fetch), tables that read in print.
const CSS: &str = r#"
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: #222; margin: 0; line-height: 1.45; }
nav { position: fixed; top: 0; left: 0; width: 12rem; height: 100%; overflow-y: auto; background: #f6f6f6; border-right: 1px solid #ddd; font-size: 0.9rem; }
nav ul { list-style: none; padding: 1rem; margin: 0; }
nav li { margin: 0.3rem 0; }
nav a { color: #0072B2; text-decoration: none; }
main { margin-left: 13rem; padding: 1rem 2rem 4rem; max-width: 78rem; }
h1 { font-size: 1.7rem; margin-bottom: 0.2rem; }
h2 { font-size: 1.35rem; border-bottom: 2px solid #0072B2; padding-bottom: 0.2rem; margin-top: 2.5rem; }
h3 { font-size: 1.1rem; margin-top: 1.5rem; }
table { border-collapse: collapse; margin: 0.8rem 0 1.2rem; font-size: 0.9rem; }
caption { text-align: left; font-weight: bold; padding-bottom: 0.3rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.55rem; }
th { background: #eef3f8; }
td { text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
table.matrix td { min-width: 6.5rem; }
.pass { color: #006d4f; font-weight: bold; }
.fail { color: #b34700; font-weight: bold; }
.verdict { font-size: 1.2rem; padding: 0.5rem 0.8rem; border-radius: 4px; display: inline-block; }
.verdict.pass { background: #e3f4ee; }
.verdict.fail { background: #fbe9dd; }
figure { margin: 1rem 0 2rem; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9rem; color: #555; margin-top: 0.3rem; }
pre { background: #f6f6f6; border: 1px solid #ddd; padding: 0.8rem; overflow-x: auto; font-size: 0.85rem; }
.meta td, .meta th { text-align: left; }
code { font-size: 0.9em; }
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_a_person_writes_them() {
        assert_eq!(sci(1.310839e-6, 4), "1.311×10<sup>−6</sup>");
        assert_eq!(sci(-2.5, 2), "−2.5");
        assert_eq!(sci(0.0, 3), "0");
        assert_eq!(fixed(-0.0001, 2), "0.00");
        assert_eq!(fixed(-1.5, 1), "−1.5");
    }

    #[test]
    fn a_non_finite_cell_is_named_by_its_table_and_column() {
        let mut page = Page::new();
        page.table(
            "t",
            "Modes",
            &["mode", "f (Hz)"],
            &[vec!["1".into(), fixed(1.5, 2)]],
        );
        assert_eq!(page.non_finite(), None);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut page = Page::new();
            let rows = [
                vec!["1".into(), fixed(1.5, 2)],
                vec!["2".into(), sci(bad, 4)],
            ];
            page.table("t", "Modes", &["mode", "f (Hz)"], &rows);
            assert_eq!(page.non_finite(), Some("Modes: f (Hz)"), "{bad}");
        }
        assert!(!shows_non_finite("information, infinite stiffness"));
        assert!(shows_non_finite("1.5 ± NaN"));
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
    }
}
