//! Short excerpts of user input for messages: an error quotes what it refuses, but never more
//! than a few dozen characters of it, however long the input (a 100 MB value in a file, a
//! line of random bytes).

/// The characters an excerpt keeps by default (before the elision mark).
pub const EXCERPT_CHARS: usize = 60;

/// `text` itself when it has at most `max_chars` characters; else its first `max_chars`
/// characters, "…" and the whole length, e.g. `AAAA… (5000000 bytes in all)`. Cuts only
/// between characters, so any UTF-8 text gives valid UTF-8; `max_chars` 0 keeps only the mark.
pub fn excerpt(text: &str, max_chars: usize) -> String {
    match text.char_indices().nth(max_chars) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… ({} bytes in all)", &text[..end], text.len()),
    }
}

/// The toml crate's message for `err` in `text`, with an excerpt of the line it points at
/// (its message alone may not name the key: "invalid type: string, expected f64"); both are cut to a short excerpt, since either
/// may quote a value of any length.
pub fn toml_message(text: &str, err: &toml::de::Error) -> String {
    let words = err
        .message()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    // What toml quotes (a key in `…`, a string in "…") may be a user's value of any length;
    // the rest is toml's own words, such as the list of accepted keys, and is kept.
    let message = ends(&quoted_excerpts(&words, 40), 320, 60);
    let Some(span) = err.span() else {
        return message;
    };
    let start = span.start.min(text.len());
    if !text.is_char_boundary(start) {
        return message;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |at| at + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |at| start + at);
    let line = text[line_start..line_end].trim();
    // A span over a whole table (a missing field) is located only by its `[table]` line.
    let end = span.end.clamp(start, text.len());
    let whole_table = text.is_char_boundary(end) && text[start..end].trim_end().contains('\n');
    if line.is_empty() || (whole_table && !line.starts_with('[')) {
        return message;
    }
    let number = text[..line_start].matches('\n').count() + 1;
    format!("{message} (line {number}: {})", excerpt(line, 40))
}

/// `text` with every part between a pair of `` ` `` or `"` marks cut to an excerpt of
/// `max_chars` characters.
fn quoted_excerpts(text: &str, max_chars: usize) -> String {
    let mut out = String::with_capacity(text.len().min(1024));
    let mut rest = text;
    while let Some(open) = rest.find(['`', '"']) {
        let mark = rest[open..].chars().next().expect("found above");
        let inside = &rest[open + 1..];
        let Some(close) = inside.find(mark) else {
            break;
        };
        out.push_str(&rest[..=open]);
        out.push_str(&excerpt(&inside[..close], max_chars));
        out.push(mark);
        rest = &inside[close + 1..];
    }
    out.push_str(rest);
    out
}

/// `text`, or when it is longer than `head + tail` characters its first `head` and last
/// `tail` characters around "…" and the whole length: a message's end ("expected f64")
/// matters as much as its start, and what lies between may be a quoted value of any length.
fn ends(text: &str, head: usize, tail: usize) -> String {
    let count = text.chars().count();
    if count <= head + tail {
        return text.to_string();
    }
    let start = excerpt(text, head);
    let end: String = text.chars().skip(count - tail).collect();
    format!("{start} {end}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_toml_message_quotes_an_excerpt_of_a_huge_line() {
        let text = format!("step = \"{}\"\n", "A".repeat(1_000_000));
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code, reason = "only the parse error is looked at")]
        struct Spec {
            step: f64,
        }
        let err = toml::from_str::<Spec>(&text).unwrap_err();
        let message = toml_message(&text, &err);
        assert!(message.chars().count() < 250, "{message}");
        assert!(message.contains("line 1: step = \"AAA"), "{message}");
        assert!(message.contains("bytes in all"), "{message}");
        assert!(message.contains("expected f64"), "{message}");
    }

    #[test]
    fn short_text_is_kept_whole() {
        assert_eq!(excerpt("", 5), "");
        assert_eq!(excerpt("12345", 5), "12345");
        assert_eq!(excerpt("äöü", 3), "äöü");
    }

    #[test]
    fn long_text_is_cut_between_characters_with_its_length() {
        assert_eq!(excerpt("123456", 5), "12345… (6 bytes in all)");
        // Two-byte characters: the cut never splits one.
        let text = "é".repeat(10);
        assert_eq!(excerpt(&text, 3), "ééé… (20 bytes in all)");
        assert_eq!(excerpt(&text, 0), "… (20 bytes in all)");
        let huge = "A".repeat(5_000_000);
        let short = excerpt(&huge, EXCERPT_CHARS);
        assert!(short.len() < 100, "{short}");
        assert!(short.ends_with("… (5000000 bytes in all)"), "{short}");
    }
}
