//! A small report model rendered to one self-contained HTML file and to Markdown.
//!
//! HTML: inline CSS, figures as inline SVG, no scripts, no external resources; all text is escaped.
//! Markdown: figures are referenced as `figures/<name>.svg`; [`figure_files`] gives those files.

use crate::markup::escape;
use std::fmt::Write;

/// A document: a title and sections in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Document title (HTML `<title>` and top heading).
    pub title: String,
    /// Sections in reading order.
    pub sections: Vec<Section>,
}

/// A headed section of a [`Report`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    /// Section heading.
    pub heading: String,
    /// Content in reading order.
    pub blocks: Vec<Block>,
}

/// One piece of section content. Text is plain (escaped on output), never markup.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of plain text.
    Paragraph(String),
    /// A table; each row should have as many cells as `header` (shorter rows are padded).
    Table {
        /// Column headings, with units, e.g. `"frequency (Hz)"`.
        header: Vec<String>,
        /// Rows of cell text.
        rows: Vec<Vec<String>>,
    },
    /// A figure: an SVG document (trusted markup, e.g. from [`crate::figure::figure_svg`]),
    /// inlined in HTML and referenced as `figures/<name>.svg` in Markdown.
    Figure {
        /// File stem; characters other than ASCII letters, digits, `-` and `_` become `_`.
        name: String,
        /// The SVG document text.
        svg: String,
        /// Caption under the figure.
        caption: String,
    },
    /// Monospaced text kept as is.
    Preformatted(String),
}

const CSS: &str = "body{font-family:'DejaVu Sans',Verdana,Arial,sans-serif;max-width:1000px;margin:2em auto;\
padding:0 1em;color:#222;line-height:1.45}h1{font-size:1.7em}h2{font-size:1.3em;border-bottom:1px solid #ccc;\
padding-bottom:.2em;margin-top:2em}table{border-collapse:collapse;margin:1em 0;font-size:.92em}\
th,td{border:1px solid #bbb;padding:.25em .6em;text-align:left}th{background:#f0f0f0}\
tr:nth-child(even) td{background:#fafafa}figure{margin:1.5em 0}figure svg{max-width:100%;height:auto;\
display:block}figcaption{font-size:.92em;color:#444;margin-top:.4em}pre{background:#f6f6f6;padding:.8em;\
overflow-x:auto;border:1px solid #ddd}nav ol{columns:2}td.token{white-space:nowrap}div.table{overflow-x:auto}";

/// Whether a table cell is one token (a number such as `1.4670e-1`, a name such as `slosh_core_LOX_1`) or
/// short (`+2.6 %`): the browser must not break it, so `1.4670e-` and `1` never land on two lines.
fn is_token(cell: &str) -> bool {
    cell.chars().count() <= 12 || !cell.contains(char::is_whitespace)
}

/// The report as one self-contained HTML5 document (UTF-8).
pub fn report_html(report: &Report) -> String {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(&report.title),
        escape(&report.title)
    );
    html.push_str("<nav>\n<ol>\n");
    for (section_idx, section) in report.sections.iter().enumerate() {
        let _ = writeln!(
            html,
            "<li><a href=\"#section-{}\">{}</a></li>",
            section_idx + 1,
            escape(&section.heading)
        );
    }
    html.push_str("</ol>\n</nav>\n");
    for (section_idx, section) in report.sections.iter().enumerate() {
        let _ = writeln!(
            html,
            "<section id=\"section-{}\">\n<h2>{}</h2>",
            section_idx + 1,
            escape(&section.heading)
        );
        for block in &section.blocks {
            block_html(&mut html, block);
        }
        html.push_str("</section>\n");
    }
    html.push_str("</body>\n</html>\n");
    html
}

fn block_html(html: &mut String, block: &Block) {
    match block {
        Block::Paragraph(text) => {
            let _ = writeln!(html, "<p>{}</p>", escape(text));
        }
        Block::Table { header, rows } => {
            html.push_str("<div class=\"table\"><table>\n<thead><tr>");
            for cell in header {
                let _ = write!(html, "<th>{}</th>", escape(cell));
            }
            html.push_str("</tr></thead>\n<tbody>\n");
            for row in rows {
                html.push_str("<tr>");
                for cell in padded(row, header.len()) {
                    let class = if is_token(cell) {
                        " class=\"token\""
                    } else {
                        ""
                    };
                    let _ = write!(html, "<td{class}>{}</td>", escape(cell));
                }
                html.push_str("</tr>\n");
            }
            html.push_str("</tbody>\n</table></div>\n");
        }
        Block::Figure { svg, caption, .. } => {
            // In HTML the parser puts <svg> in the SVG namespace itself; dropping the namespace
            // attribute keeps the file free of any URL.
            let inline = svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
            let _ = writeln!(
                html,
                "<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>",
                inline.trim_end(),
                escape(caption)
            );
        }
        Block::Preformatted(text) => {
            let _ = writeln!(html, "<pre>{}</pre>", escape(text));
        }
    }
}

/// The cells of `row`, padded with empty cells to at least `n_columns`.
fn padded(row: &[String], n_columns: usize) -> impl Iterator<Item = &str> {
    row.iter()
        .map(String::as_str)
        .chain(std::iter::repeat_n("", n_columns.saturating_sub(row.len())))
}

/// The report as CommonMark with pipe tables; figures are images `figures/<name>.svg`.
pub fn report_markdown(report: &Report) -> String {
    let mut markdown = format!("# {}\n", markdown_text(&report.title));
    for section in &report.sections {
        let _ = write!(markdown, "\n## {}\n", markdown_text(&section.heading));
        for block in &section.blocks {
            markdown.push('\n');
            block_markdown(&mut markdown, block);
        }
    }
    markdown
}

fn block_markdown(markdown: &mut String, block: &Block) {
    match block {
        Block::Paragraph(text) => {
            let _ = writeln!(markdown, "{}", markdown_text(text));
        }
        Block::Table { header, rows } => {
            let cells = |row: Vec<&str>| {
                row.iter()
                    .map(|c| markdown_text(c))
                    .collect::<Vec<_>>()
                    .join(" | ")
            };
            let _ = writeln!(
                markdown,
                "| {} |",
                cells(header.iter().map(String::as_str).collect())
            );
            let _ = writeln!(markdown, "|{}", " --- |".repeat(header.len().max(1)));
            for row in rows {
                let _ = writeln!(
                    markdown,
                    "| {} |",
                    cells(padded(row, header.len()).collect())
                );
            }
        }
        Block::Figure { name, caption, .. } => {
            let _ = writeln!(
                markdown,
                "![{}]({})\n\n*{}*",
                markdown_text(caption),
                figure_path(name),
                markdown_text(caption)
            );
        }
        Block::Preformatted(text) => {
            let longest_run = text.split(|c| c != '`').map(str::len).max().unwrap_or(0);
            let fence = "`".repeat((longest_run + 1).max(3));
            let _ = writeln!(
                markdown,
                "{fence}\n{}\n{fence}",
                text.trim_end_matches('\n')
            );
        }
    }
}

/// Plain text for Markdown: markup characters backslash-escaped, line breaks as spaces.
fn markdown_text(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '#' | '|' => {
                escaped.push('\\');
                escaped.push(c);
            }
            '\n' | '\r' => escaped.push(' '),
            _ => escaped.push(c),
        }
    }
    escaped
}

/// `figures/<name>.svg` with `name` reduced to ASCII letters, digits, `-` and `_`.
pub fn figure_path(name: &str) -> String {
    let stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("figures/{stem}.svg")
}

/// Every figure of the report as `(figure_path(name), svg bytes)`, in document order, ready for
/// [`crate::write::write_tree`].
pub fn figure_files(report: &Report) -> Vec<(String, Vec<u8>)> {
    report
        .sections
        .iter()
        .flat_map(|section| &section.blocks)
        .filter_map(|block| match block {
            Block::Figure { name, svg, .. } => Some((figure_path(name), svg.clone().into_bytes())),
            _ => None,
        })
        .collect()
}
