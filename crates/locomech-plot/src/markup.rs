//! Label markup: `x_{sub}` and `x^{sup}` (a single character may go without braces, `α_1`).

/// A run of label text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    /// Normal text.
    Text(String),
    /// A subscript.
    Sub(String),
    /// A superscript.
    Sup(String),
}

/// Splits a label into normal text, subscripts and superscripts. Never fails: a `_` or `^`
/// with nothing after it, or an unclosed brace, is kept as text.
pub fn parse_markup(s: &str) -> Vec<Piece> {
    let mut out: Vec<Piece> = Vec::new();
    let mut text = String::new();
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '_' && c != '^' {
            text.push(c);
            continue;
        }
        let script: Option<String> = match chars.peek() {
            Some('{') => {
                let rest: String = chars.clone().skip(1).collect();
                match rest.find('}') {
                    Some(end) => {
                        let inner: String = rest.chars().take(rest[..end].chars().count()).collect();
                        // skip "{", the inner text and "}"
                        for _ in 0..inner.chars().count() + 2 {
                            chars.next();
                        }
                        Some(inner)
                    }
                    None => None,
                }
            }
            Some(n) if !n.is_whitespace() => {
                let n = *n;
                chars.next();
                Some(n.to_string())
            }
            _ => None,
        };
        match script {
            Some(inner) => {
                if !text.is_empty() {
                    out.push(Piece::Text(std::mem::take(&mut text)));
                }
                out.push(if c == '_' { Piece::Sub(inner) } else { Piece::Sup(inner) });
            }
            None => text.push(c),
        }
    }
    if !text.is_empty() {
        out.push(Piece::Text(text));
    }
    out
}

/// The contents of every `<text>` element of an SVG document with its markup set as
/// `<tspan>` sub- and superscripts. The text is already XML-escaped, and markup characters
/// are not special in XML, so the escaping is kept.
pub(crate) fn svg_text(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len() + svg.len() / 16);
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        let Some(open_end) = rest[start..].find('>').map(|k| start + k + 1) else {
            break;
        };
        let Some(close) = rest[open_end..].find("</text>").map(|k| open_end + k) else {
            break;
        };
        out.push_str(&rest[..open_end]);
        for piece in parse_markup(&rest[open_end..close]) {
            match piece {
                Piece::Text(t) => out.push_str(&t),
                Piece::Sub(t) => {
                    out.push_str("<tspan baseline-shift=\"sub\" font-size=\"72%\">");
                    out.push_str(&t);
                    out.push_str("</tspan>");
                }
                Piece::Sup(t) => {
                    out.push_str("<tspan baseline-shift=\"super\" font-size=\"72%\">");
                    out.push_str(&t);
                    out.push_str("</tspan>");
                }
            }
        }
        rest = &rest[close..];
    }
    out.push_str(rest);
    // heat-map rasters are scaled up at print resolution: bilinear, not bicubic (as smooth
    // and several times faster). resvg takes the CSS value only from a style, not from the
    // presentation attribute.
    out.replace("<image ", "<image style=\"image-rendering:smooth\" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_are_split_out() {
        assert_eq!(
            parse_markup("J_{LT} (m^2/s)"),
            vec![
                Piece::Text("J".into()),
                Piece::Sub("LT".into()),
                Piece::Text(" (m".into()),
                Piece::Sup("2".into()),
                Piece::Text("/s)".into()),
            ]
        );
    }

    #[test]
    fn malformed_markup_is_kept_as_text() {
        for s in ["a_", "a_{b", "_", "^{", "a_ b", "}{_^", "", "é_{ü}"] {
            let p = parse_markup(s);
            // never panics, and loses no character but the markup's own
            let n: usize = p
                .iter()
                .map(|p| match p {
                    Piece::Text(t) | Piece::Sub(t) | Piece::Sup(t) => t.chars().count(),
                })
                .sum();
            assert!(n <= s.chars().count(), "{s}: {p:?}");
        }
        assert_eq!(parse_markup("a_{b"), vec![Piece::Text("a_{b".into())]);
    }

    #[test]
    fn svg_text_gets_tspans() {
        let svg = "<svg><text x=\"1\">d(−A)_{x} &lt; 0</text><rect/></svg>";
        let out = svg_text(svg);
        assert_eq!(
            out,
            "<svg><text x=\"1\">d(−A)<tspan baseline-shift=\"sub\" font-size=\"72%\">x</tspan> &lt; 0</text><rect/></svg>"
        );
    }
}
