//! HTML building blocks: escaping, the page frame, small form pieces.
//!
//! Pages are plain strings built with `format!`; everything that comes from a person or an
//! instance file goes through [`esc`] first.

use std::fmt::Write as _;

/// The stylesheet, inlined into every page (no external requests).
const STYLE: &str = include_str!("../assets/style.css");
/// The one script: round progress polling and cancel (the pages work without it).
pub(crate) const SCRIPT: &str = include_str!("../assets/app.js");

/// Escape text for HTML element content and quoted attribute values.
pub(crate) use prefsched_render::xml_escape as esc;

/// A whole page: title, the top bar, an optional notice (an error or a confirmation), the body.
pub(crate) fn page(title: &str, notice: Option<&Notice>, body: &str) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title} · prefsched</title><style>{STYLE}</style></head>
<body><header><a href="/" class="brand">prefsched</a><span class="tagline">schedules shaped by your preferences</span></header>
<main>"#,
        title = esc(title),
    );
    if let Some(n) = notice {
        s.push_str(&n.html());
    }
    s.push_str(body);
    s.push_str("</main><script src=\"/app.js\"></script></body></html>\n");
    s
}

/// A message shown at the top of a page.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Notice {
    /// An error (red) or information (green).
    pub(crate) error: bool,
    /// The message; shown as preformatted text so that multi-line diagnostics stay readable.
    pub(crate) text: String,
}

impl Notice {
    pub(crate) fn error(text: impl Into<String>) -> Notice {
        Notice {
            error: true,
            text: text.into(),
        }
    }

    fn html(&self) -> String {
        let (class, role) = if self.error {
            ("notice error", "alert")
        } else {
            ("notice info", "status")
        };
        format!(
            r#"<div class="{class}" role="{role}" id="notice"><pre>{}</pre></div>"#,
            esc(&self.text)
        )
    }
}

/// `<option>`s for a `<select>`, the `selected` one marked.
pub(crate) fn options<'a>(
    items: impl IntoIterator<Item = (&'a str, &'a str)>,
    selected: &str,
) -> String {
    let mut s = String::new();
    for (value, label) in items {
        let _ = write!(
            s,
            r#"<option value="{}"{}>{}</option>"#,
            esc(value),
            if value == selected { " selected" } else { "" },
            esc(label)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_quotes() {
        assert_eq!(
            esc(r#"<script>alert("x") & 'y'</script>"#),
            "&lt;script&gt;alert(&quot;x&quot;) &amp; &#39;y&#39;&lt;/script&gt;"
        );
    }

    #[test]
    fn page_escapes_the_title_and_notice() {
        let p = page("a<b", Some(&Notice::error("bad <input>")), "<p>body</p>");
        assert!(p.contains("<title>a&lt;b · prefsched</title>"));
        assert!(p.contains("bad &lt;input&gt;"));
        assert!(p.contains(r#"role="alert""#));
        assert!(p.contains("<p>body</p>"));
        assert!(
            !p.contains("http://") && !p.contains("https://"),
            "no external resources"
        );
    }

    #[test]
    fn options_mark_the_selected_value() {
        let o = options([("a", "A"), ("b", "B")], "b");
        assert_eq!(
            o,
            r#"<option value="a">A</option><option value="b" selected>B</option>"#
        );
    }
}
