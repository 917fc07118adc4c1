//! config.g's lines as RepRapFirmware's G-code reader takes them (shared by the linear and
//! the rotary reader): `M665 L250 R160 H240 ; comment` → the command and its parameters.

use std::collections::BTreeMap;

use crate::Error;

/// Letter → the values of one parameter (`L260.1:260.2:260.0` has three).
pub(super) type Params = BTreeMap<char, Vec<f64>>;

/// The commands whose parameters are read: each must be a number (or an a:b:c list), once.
const READ_COMMANDS: [&str; 4] = ["M665", "M666", "M208", "M669"];

/// `M665 L250 R160 H240` → ("M665", its parameters); `None` for a line with no command.
pub(super) fn command(
    line: &str,
    origin: &str,
    number: usize,
) -> Result<Option<(String, Params)>, Error> {
    let Some((name, words)) = words(line) else {
        return Ok(None);
    };
    let mut params = Params::new();
    for word in words {
        let mut chars = word.chars();
        let Some(letter) = chars.next() else { continue };
        let text = chars.as_str().trim_matches('"');
        let values: Option<Vec<f64>> = if text.is_empty() {
            Some(Vec::new())
        } else {
            text.split(':')
                .map(|v| v.parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect()
        };
        let read = READ_COMMANDS.iter().any(|c| name.eq_ignore_ascii_case(c));
        match values {
            Some(values) => {
                let letter = letter.to_ascii_uppercase();
                // RRF's parser finds the first of two; a file that says two things is refused.
                if params.insert(letter, values).is_some() && read {
                    return Err(Error::input(
                        origin,
                        format!(
                            "line {number}: {name} gives {letter} twice: accepted one {letter} \
                             per command"
                        ),
                    ));
                }
            }
            // Only the parameters read below must be numbers.
            None if read => {
                return Err(Error::input(
                    origin,
                    format!("line {number}: {name} {word}: accepted a number (or a:b:c list)"),
                ))
            }
            None => {}
        }
    }
    Ok(Some((name.to_ascii_uppercase(), params)))
}

/// A line's command and its parameter words, the comment cut off; `None` for no command.
fn words(line: &str) -> Option<(&str, std::str::SplitWhitespace<'_>)> {
    let mut words = line.split(';').next().unwrap_or("").split_whitespace();
    words.next().map(|name| (name, words))
}

/// The text of each parameter of a line as written (`M665 H1e9` → `H` → `1e9`), for the
/// messages that quote a value as the file gives it; the last word of a letter wins.
pub(super) fn texts(line: &str) -> BTreeMap<char, String> {
    let Some((_, words)) = words(line) else {
        return BTreeMap::new();
    };
    words
        .filter_map(|word| {
            let mut chars = word.chars();
            let letter = chars.next()?.to_ascii_uppercase();
            Some((letter, chars.as_str().to_string()))
        })
        .collect()
}
