//! Self-contained HTML pages (`report.html`): a small data model — a [`Page`] of [`Section`]s
//! holding paragraphs, [`Table`]s and SVG [`Image`]s — rendered to one file that opens in any
//! browser with no server and no network: the CSS is inline and every image is a `data:` URI.
//!
//! The model knows nothing of runs, so a report ([`crate::report::Report::to_page`]) and a diff
//! of two runs render through the same [`Page::render`]. Every text is escaped ([`escape`]).
//!
//! ```
//! use esail_bench::html::{Block, Cell, Page, Section, Table, Tone};
//! let page = Page {
//!     title: "a <run>".into(),
//!     verdict: Some(("PASS".into(), Tone::Pass)),
//!     sections: vec![Section {
//!         heading: "Assertions".into(),
//!         blocks: vec![Block::Table(Table {
//!             columns: vec!["metric".into(), "passed".into()],
//!             rows: vec![vec![Cell::plain("x < 1"), Cell::toned("yes", Tone::Pass)]],
//!         })],
//!     }],
//! };
//! let html = page.render();
//! assert!(html.contains("a &lt;run&gt;") && html.contains("x &lt; 1"));
//! ```

use std::fmt::Write;

/// One page.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// The page title (also its first heading).
    pub title: String,
    /// The verdict shown under the title, with its colour (`None`: no verdict line).
    pub verdict: Option<(String, Tone)>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

/// A titled part of a page.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Its heading.
    pub heading: String,
    /// Its content, in order.
    pub blocks: Vec<Block>,
}

/// A piece of content.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of text.
    Paragraph(String),
    /// A table.
    Table(Table),
    /// An SVG image.
    Image(Image),
}

/// A table with a header row.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The column headings.
    pub columns: Vec<String>,
    /// The rows (each as many cells as there are columns, or fewer).
    pub rows: Vec<Vec<Cell>>,
}

/// A table cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Its text.
    pub text: String,
    /// Its colour.
    pub tone: Tone,
}

impl Cell {
    /// A cell of plain text.
    pub fn plain(text: impl Into<String>) -> Self {
        Self::toned(text, Tone::Neutral)
    }

    /// A coloured cell.
    pub fn toned(text: impl Into<String>, tone: Tone) -> Self {
        Cell {
            text: text.into(),
            tone,
        }
    }
}

/// Colour of a verdict or a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tone {
    /// Nothing to say.
    Neutral,
    /// Green: passed, identical.
    Pass,
    /// Red: failed, different.
    Fail,
    /// Amber: interrupted, worth a look.
    Warn,
}

impl Tone {
    /// The CSS class of this tone (empty for neutral).
    fn name(self) -> &'static str {
        match self {
            Tone::Neutral => "",
            Tone::Pass => "pass",
            Tone::Fail => "fail",
            Tone::Warn => "warn",
        }
    }

    /// ` class="..."` for an element, or nothing when neutral.
    fn class(self) -> String {
        match self {
            Tone::Neutral => String::new(),
            tone => format!(" class=\"{}\"", tone.name()),
        }
    }
}

/// An SVG image, embedded in the page as a `data:` URI.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Its caption (and alt text), e.g. the plot's file name.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

const STYLE: &str = "body{font-family:sans-serif;margin:2em auto;max-width:1000px;color:#222}\
h1{margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
table{border-collapse:collapse;margin:.5em 0;font-size:90%}\
th,td{border:1px solid #ccc;padding:.2em .6em;text-align:left;vertical-align:top}\
th{background:#f3f3f3}td{font-variant-numeric:tabular-nums}\
.pass{background:#dff3e3;color:#125d24}.fail{background:#fbe0e0;color:#8a1414}\
.warn{background:#fdf1d6;color:#7a5200}\
.verdict{display:inline-block;font-size:140%;font-weight:bold;padding:.2em .8em;border-radius:.3em}\
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{font-size:85%;color:#555}";

impl Page {
    /// The whole page as one HTML document.
    pub fn render(&self) -> String {
        let mut out = String::new();
        let _ = write!(
            out,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            escape(&self.title),
            escape(&self.title)
        );
        if let Some((text, tone)) = &self.verdict {
            let _ = writeln!(
                out,
                "<p><span id=\"verdict\" class=\"verdict {}\">{}</span></p>",
                tone.name(),
                escape(text)
            );
        }
        for section in &self.sections {
            let _ = writeln!(out, "<h2>{}</h2>", escape(&section.heading));
            for block in &section.blocks {
                render_block(&mut out, block);
            }
        }
        out.push_str("</body>\n</html>\n");
        out
    }
}

fn render_block(out: &mut String, block: &Block) {
    match block {
        Block::Paragraph(text) => {
            let _ = writeln!(out, "<p>{}</p>", escape(text));
        }
        Block::Table(table) => {
            out.push_str("<table>\n<tr>");
            for c in &table.columns {
                let _ = write!(out, "<th>{}</th>", escape(c));
            }
            out.push_str("</tr>\n");
            for row in &table.rows {
                out.push_str("<tr>");
                for cell in row {
                    let _ = write!(out, "<td{}>{}</td>", cell.tone.class(), escape(&cell.text));
                }
                out.push_str("</tr>\n");
            }
            out.push_str("</table>\n");
        }
        Block::Image(image) => {
            let caption = escape(&image.caption);
            let _ = writeln!(
                out,
                "<figure><img alt=\"{caption}\" src=\"data:image/svg+xml;charset=utf-8,{}\">\
                 <figcaption>{caption}</figcaption></figure>",
                percent_encode(&image.svg)
            );
        }
    }
}

/// `text` safe inside HTML text and double- or single-quoted attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Percent-encoding for a `data:` URI: every byte but unreserved ASCII is `%XX` (so quotes,
/// `#` and `%` in the SVG cannot end the attribute or the URI).
fn percent_encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len() * 2);
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.' | b'~' | b'/') {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_everywhere_and_images_cannot_break_out_of_their_attribute() {
        let nasty = "<script>alert('x')</script> & \"q\"";
        let page = Page {
            title: nasty.into(),
            verdict: Some((nasty.into(), Tone::Fail)),
            sections: vec![Section {
                heading: nasty.into(),
                blocks: vec![
                    Block::Paragraph(nasty.into()),
                    Block::Table(Table {
                        columns: vec![nasty.into()],
                        rows: vec![vec![Cell::toned(nasty, Tone::Warn)]],
                    }),
                    Block::Image(Image {
                        caption: nasty.into(),
                        svg: format!("<svg xmlns=\"x\"><text>{nasty} # %</text></svg>"),
                    }),
                ],
            }],
        };
        let html = page.render();
        assert!(!html.contains("<script"), "{html}");
        assert!(!html.contains("'x'"));
        // One `src="` and the attribute's closing quote only after the whole URI.
        let src = html.split("src=\"").nth(1).unwrap();
        let uri = src.split('"').next().unwrap();
        assert!(uri.starts_with("data:image/svg+xml;charset=utf-8,%3Csvg"));
        assert!(uri.ends_with("%3C/svg%3E"), "{uri}");
        assert!(!uri.contains('#') && !uri.contains('<'));
        assert!(html.contains("<td class=\"warn\">"));
        assert!(html.contains("class=\"verdict fail\""));
    }

    #[test]
    fn the_percent_encoding_round_trips() {
        let svg = "<svg a=\"1\">µs ≤ 100 % #x</svg>";
        let enc = percent_encode(svg);
        let mut bytes = Vec::new();
        let mut it = enc.bytes();
        while let Some(b) = it.next() {
            if b == b'%' {
                let hex = [it.next().unwrap(), it.next().unwrap()];
                bytes.push(u8::from_str_radix(std::str::from_utf8(&hex).unwrap(), 16).unwrap());
            } else {
                bytes.push(b);
            }
        }
        assert_eq!(String::from_utf8(bytes).unwrap(), svg);
    }
}
