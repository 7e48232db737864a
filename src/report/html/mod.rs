//! One self-contained HTML page: sections of text, figures (inline SVG), tables and captions.
//!
//! The page needs nothing beside it to be read: the CSS is inline, the figures are inline SVG,
//! there is no script and no network reference (links to the CSV/JSON files beside the page are
//! relative and optional). Like the rest of [`crate::report`] it knows nothing about rotors,
//! except [`rotor`] (a rotor drawn to scale), which turns a rotor file into an SVG drawing.
//!
//! ```
//! use ambrotor::report::html::{Block, Page, Section};
//! let page = Page::new("Report").section(
//!     Section::new("modes", "Modes")
//!         .block(Block::text("Two modes."))
//!         .block(Block::table("Frequencies", &["mode", "f [Hz]"], vec![vec!["1".into(), "160".into()]])),
//! );
//! assert!(page.to_html().contains("<table"));
//! ```

pub mod rotor;

use std::fmt::Write as _;
use std::path::Path;

/// A piece of a section.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of plain text (escaped).
    Text(String),
    /// An inline SVG figure (the markup of one `<svg>` element, e.g. a file written by
    /// [`crate::report::Figure::save`]) with its caption and links to its data files.
    Figure {
        svg: String,
        caption: String,
        links: Vec<String>,
    },
    /// A table of text cells with a caption.
    Table {
        caption: String,
        headers: Vec<String>,
        rows: Vec<Vec<String>>,
    },
}

impl Block {
    pub fn text(t: impl Into<String>) -> Self {
        Block::Text(t.into())
    }

    /// A figure from SVG markup; an XML declaration or DOCTYPE before `<svg` is dropped.
    pub fn figure(svg: &str, caption: impl Into<String>, links: &[&str]) -> Self {
        let start = svg.find("<svg").unwrap_or(0);
        Block::Figure {
            svg: svg[start..].to_string(),
            caption: caption.into(),
            links: links.iter().map(|s| s.to_string()).collect(),
        }
    }

    pub fn table(caption: impl Into<String>, headers: &[&str], rows: Vec<Vec<String>>) -> Self {
        Block::Table {
            caption: caption.into(),
            headers: headers.iter().map(|s| s.to_string()).collect(),
            rows,
        }
    }
}

/// A titled part of the page, with an anchor `id` for the table of contents.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    pub id: String,
    pub title: String,
    pub blocks: Vec<Block>,
}

impl Section {
    pub fn new(id: impl Into<String>, title: impl Into<String>) -> Self {
        Self {
            id: id.into(),
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    pub fn block(mut self, b: Block) -> Self {
        self.blocks.push(b);
        self
    }
}

/// The page: a title, an introduction and sections in order, with a table of contents.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Page {
    pub title: String,
    pub intro: Vec<String>,
    pub sections: Vec<Section>,
}

/// `&`, `<`, `>`, `"` escaped for HTML text and attribute values.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            c => o.push(c),
        }
    }
    o
}

/// A table cell longer than this many characters is text (a verdict, a list), set flush left.
const WORDS_CELL: usize = 40;

const CSS: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1100px;\
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
figure{margin:1.5em 0;border:1px solid #ddd;padding:.5em;background:#fff}\
figure svg{width:100%;height:auto;display:block}\
figcaption{font-size:.92em;color:#333;margin-top:.4em}\
table{border-collapse:collapse;margin:1em 0;font-size:.92em}\
caption{text-align:left;font-weight:bold;padding:.3em 0}\
td,th{border:1px solid #ccc;padding:.2em .6em;text-align:right;vertical-align:top}\
th{background:#f2f2f2}td:first-child,th:first-child,td.w{text-align:left}\
nav ol{columns:2}code{background:#f4f4f4;padding:0 .2em}";

impl Page {
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    pub fn intro(mut self, t: impl Into<String>) -> Self {
        self.intro.push(t.into());
        self
    }

    pub fn section(mut self, s: Section) -> Self {
        self.sections.push(s);
        self
    }

    /// The whole page as one HTML5 document.
    pub fn to_html(&self) -> String {
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            escape(&self.title),
            escape(&self.title)
        );
        for p in &self.intro {
            let _ = writeln!(h, "<p>{}</p>", escape(p));
        }
        h.push_str("<nav><ol>\n");
        for s in &self.sections {
            let _ = writeln!(
                h,
                "<li><a href=\"#{}\">{}</a></li>",
                escape(&s.id),
                escape(&s.title)
            );
        }
        h.push_str("</ol></nav>\n");
        for s in &self.sections {
            let _ = writeln!(
                h,
                "<section id=\"{}\">\n<h2>{}</h2>",
                escape(&s.id),
                escape(&s.title)
            );
            for b in &s.blocks {
                block_html(&mut h, b);
            }
            h.push_str("</section>\n");
        }
        h.push_str("</body>\n</html>\n");
        h
    }

    /// Writes the page to `path` through a temporary file renamed into place, so that a stopped
    /// run never leaves a half-written page.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        write_atomic(path, self.to_html().as_bytes())
    }
}

fn block_html(h: &mut String, b: &Block) {
    match b {
        Block::Text(t) => {
            let _ = writeln!(h, "<p>{}</p>", escape(t));
        }
        Block::Figure {
            svg,
            caption,
            links,
        } => {
            let _ = write!(h, "<figure>\n{svg}\n<figcaption>{}", escape(caption));
            if !links.is_empty() {
                h.push_str(" Data: ");
                let l: Vec<String> = links
                    .iter()
                    .map(|f| format!("<a href=\"{0}\">{0}</a>", escape(f)))
                    .collect();
                h.push_str(&l.join(", "));
                h.push('.');
            }
            h.push_str("</figcaption>\n</figure>\n");
        }
        Block::Table {
            caption,
            headers,
            rows,
        } => {
            let _ = write!(h, "<table>\n<caption>{}</caption>\n<tr>", escape(caption));
            for c in headers {
                let _ = write!(h, "<th>{}</th>", escape(c));
            }
            h.push_str("</tr>\n");
            for r in rows {
                h.push_str("<tr>");
                for c in r {
                    // Numbers line up on the right; a sentence reads from the left.
                    if c.chars().count() > WORDS_CELL {
                        let _ = write!(h, "<td class=\"w\">{}</td>", escape(c));
                    } else {
                        let _ = write!(h, "<td>{}</td>", escape(c));
                    }
                }
                h.push_str("</tr>\n");
            }
            h.push_str("</table>\n");
        }
    }
}

/// Writes `bytes` to `path` atomically ([`crate::report::atomic::write_atomic`]): readers see
/// the old file or the whole new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::report::atomic::write_atomic(path, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Text is escaped, the SVG goes in as markup without its XML declaration, links are
    /// relative, and there is no script or remote reference.
    #[test]
    fn page_is_self_contained_and_escaped() {
        let svg = "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\"><line/></svg>";
        let page = Page::new("A < B").section(
            Section::new("s1", "Fig & co")
                .block(Block::figure(svg, "caption <x>", &["data.csv"]))
                .block(Block::table("t", &["a"], vec![vec!["1 < 2".into()]])),
        );
        let h = page.to_html();
        assert!(h.contains("<title>A &lt; B</title>"));
        assert!(h.contains("Fig &amp; co"));
        assert!(h.contains("<svg width=\"10\" height=\"10\"><line/></svg>"));
        assert!(!h.contains("<?xml"));
        assert!(h.contains("caption &lt;x&gt;") && h.contains("<a href=\"data.csv\">"));
        assert!(h.contains("<td>1 &lt; 2</td>"));
        assert!(!h.contains("<script") && !h.contains("http://") && !h.contains("https://"));
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.html");
        page.write(&p).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), h);
        assert!(!dir.path().join("r.html.tmp").exists());
    }
}
