//! The HTML pieces the report's pages share: escaping, figures, tables, the "not available" note.

use std::fmt::Write as _;

use base64::Engine as _;

use crate::figures::Picture;

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

pub fn img(png: &[u8], alt: &str) -> String {
    format!(
        "<img alt=\"{}\" src=\"data:image/png;base64,{}\">",
        escape(alt),
        base64::engine::general_purpose::STANDARD.encode(png)
    )
}

pub fn figure_html(p: &Picture, caption: &str) -> String {
    format!("<figure>{}<figcaption>{}</figcaption></figure>\n", img(&p.png, caption), escape(caption))
}

pub fn not_available(what: &str, how: &str) -> String {
    format!("<p class=\"na\">{} not available: {}</p>\n", escape(what), escape(how))
}

pub fn table_html(columns: &[String], rows: &[Vec<String>]) -> String {
    let mut t = String::from("<table><tr>");
    for c in columns {
        let _ = write!(t, "<th>{}</th>", escape(c));
    }
    t.push_str("</tr>\n");
    for r in rows {
        t.push_str("<tr>");
        for c in r {
            let class = if c.parse::<f64>().is_ok() { " class=\"num\"" } else { "" };
            let _ = write!(t, "<td{class}>{}</td>", escape(c));
        }
        t.push_str("</tr>\n");
    }
    t.push_str("</table>\n");
    t
}
