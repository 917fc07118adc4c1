//! What a command can fail with, and how the command line says it: library errors name
//! parameters by their field names, and this layer turns those into the flags the user typed.

use thiserror::Error;

use deltaspace_map::trajectory::TrajectoryError;
use deltaspace_map::{Error as LibraryError, MapError};
use deltaspace_model::{DynamicsError, GridError};

/// A command's failure; `main.rs` prints it and exits with [`CommandError::exit_code`].
#[derive(Debug, Error)]
pub enum CommandError {
    #[error("{}", describe(.0))]
    Library(LibraryError),
    /// A flag's value outside its accepted range, caught by the command itself.
    #[error("{flag} {value}: accepted {accepted}")]
    Flag {
        flag: &'static str,
        value: String,
        accepted: String,
    },
}

impl<E: Into<LibraryError>> From<E> for CommandError {
    fn from(err: E) -> Self {
        CommandError::Library(err.into())
    }
}

impl CommandError {
    pub fn flag(
        flag: &'static str,
        value: impl std::fmt::Display,
        accepted: impl std::fmt::Display,
    ) -> Self {
        CommandError::Flag {
            flag,
            value: value.to_string(),
            accepted: accepted.to_string(),
        }
    }

    /// 1 for every failure; clap's usage errors exit with 2 and a partial batch with 3.
    pub fn exit_code(&self) -> u8 {
        1
    }
}

/// The flag that sets a library parameter, where the command line has one.
fn flag_of(parameter: &str) -> Option<&'static str> {
    Some(match parameter {
        "step" => "--step",
        "box" => "--box",
        "cylinder_diameter" => "--cylinder-diameter",
        "near_type1" => "--near-type1",
        "near_type2" => "--near-type2",
        "steps" => "--steps",
        "joint_step" => "--joint-step",
        "z" => "--z",
        "pose" => "--pose",
        "q" => "--q",
        "p" => "--p",
        "v" => "--v",
        "a" => "--a",
        "payload" => "--payload",
        "accel" => "--accel",
        "min_lci" => "--min-lci",
        "size" => "--size",
        "azimuth" => "--azimuth",
        "elevation" => "--elevation",
        "samples" => "--samples",
        "band_mm" => "--band-mm",
        "tol_q" => "--tol-q",
        "tol_dynamics" => "--tol-dynamics",
        "lci" => "--tol-lci",
        "sigma_max" | "sigma_min" => "--tol-sigma",
        "reach_margin" => "--tol-reach-margin",
        "fk_steps" => "--fk-steps",
        "tol_fk" => "--tol-fk",
        "max_batches" => "--max-batches",
        "out" => "--out",
        "area" => "--area",
        "mesh_where" => "--mesh-where",
        "metric" => "--metric",
        "bed_z" => "--bed-z",
        "print_height" => "--print-height",
        _ => return None,
    })
}

/// A library error in the command line's words.
fn describe(err: &LibraryError) -> String {
    // `say` words the message for the flag that sets `name`; a name no flag sets keeps the
    // library's message.
    let for_flag = |name: &str, say: &dyn Fn(&str) -> String| {
        flag_of(name).map_or_else(|| err.to_string(), say)
    };
    match err {
        LibraryError::Map(MapError::BadParameter {
            parameter,
            value,
            accepted,
        }) => for_flag(parameter, &|flag| format!("{flag} {value}: accepted {accepted}")),
        LibraryError::Map(MapError::Grid(GridError::BadStep { step })) => {
            format!("--step {step}: accepted a grid step in (0, 1e6] mm")
        }
        LibraryError::Map(MapError::Grid(GridError::BadBox { axis, low, high })) => format!(
            "--box: {axis} range [{low}, {high}] is empty, inverted or too large; accepted: {axis}0 < {axis}1 within ±1e6 mm"
        ),
        LibraryError::Map(MapError::TooLargeForMemory {
            samples,
            what,
            needed_mib,
            limit_mib,
        }) => format!(
            "a map of {samples} samples: {what} {needed_mib} MiB of host memory (the estimate \
             holds the process, the per-sample arrays, the evaluator's slabs and the figures), \
             over the {limit_mib} MiB limit (--max-memory-mib); use a coarser --step (or, for \
             `map`, a smaller --box or --summary-only, per-layer reductions only)"
        ),
        // A state's field `v.x` is the x of the flag --v.
        LibraryError::Dynamics(DynamicsError::StateOutOfRange {
            field,
            value,
            limit,
        }) => {
            let (vector, axis) = field.split_once('.').unwrap_or((field, ""));
            for_flag(vector, &|flag| {
                format!(
                    "{flag}: {axis} = {value} is out of range: accepted a finite value with \
                     |{axis}| <= {limit:e}"
                )
            })
        }
        LibraryError::Input { origin, message } => {
            for_flag(origin, &|flag| format!("{flag}: {message}"))
        }
        LibraryError::Trajectory(TrajectoryError::BadOption {
            option,
            value,
            accepted,
        }) => for_flag(option, &|flag| {
            format!("{flag} = {value} is out of range: accepted {accepted}")
        }),
        other => other.to_string(),
    }
}

/// The longest run of non-blank characters a printed message keeps.
const TOKEN_CHARS: usize = 80;

/// `message` as it is printed: every word (a run of non-blank characters) longer than
/// [`TOKEN_CHARS`] cut to an excerpt, and every number written with more than 21 digits
/// (`1e308` formats as 309 of them) in exponent form. The library quotes short excerpts of
/// what it refuses; this is the last guard for values quoted whole on the way (clap's own
/// messages, a number's `Display`).
pub fn bounded(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4096));
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        out.push_str(&compact(word));
        word.clear();
    };
    for c in message.chars() {
        if c.is_whitespace() {
            flush(&mut word, &mut out);
            out.push(c);
        } else {
            word.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// One word of [`bounded`]: its long digit runs in exponent form, then an excerpt.
fn compact(word: &str) -> String {
    let mut out = String::new();
    let mut rest = word;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let run = rest[start..]
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map_or(rest.len(), |end| start + end);
        let number = &rest[start..run];
        out.push_str(&rest[..start]);
        match number.parse::<f64>() {
            Ok(value) if number.chars().filter(char::is_ascii_digit).count() > 21 => {
                out.push_str(&format!("{value:e}"));
            }
            _ => out.push_str(number),
        }
        rest = &rest[run..];
    }
    out.push_str(rest);
    // The head of an excerpt the library made (its byte count follows as the next words) is
    // cut again without a second count.
    if let Some(head) = out.strip_suffix('…') {
        return match head.char_indices().nth(TOKEN_CHARS) {
            Some((end, _)) => format!("{}…", &head[..end]),
            None => out,
        };
    }
    deltaspace_model::excerpt(&out, TOKEN_CHARS)
}

#[cfg(test)]
mod tests {
    use super::bounded;

    #[test]
    fn long_words_and_numbers_are_cut() {
        assert_eq!(bounded("--z 12.5: accepted"), "--z 12.5: accepted");
        let huge = format!("--z 1{}: accepted", "0".repeat(308));
        assert_eq!(bounded(&huge), "--z 1e308: accepted");
        let value = format!("'{}'", "A".repeat(100_000));
        let message = bounded(&format!("invalid value {value} for '--step'\n"));
        assert!(message.len() < 200, "{message}");
        assert!(message.ends_with("for '--step'\n"), "{message}");
        assert!(message.contains("(100002 bytes in all)"), "{message}");
        // A long excerpt from the library is cut again, keeping its own count only.
        let quoted = deltaspace_model::excerpt(&"x".repeat(5000), 120);
        let message = bounded(&format!("found {quoted})"));
        assert_eq!(
            message,
            format!("found {}… (5000 bytes in all))", "x".repeat(80))
        );
    }
}
