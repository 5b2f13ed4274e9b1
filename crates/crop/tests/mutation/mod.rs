//! Text mutations for property-based fuzzing of parsers (shared by the crates' fuzz tests):
//! characters replaced, lines deleted, duplicated or swapped, numbers replaced by extreme values,
//! text cut.

use proptest::prelude::*;

/// One edit of a text.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Replace the character at this fraction of the text by this one.
    Char(f64, char),
    /// Delete the line at this fraction of the lines.
    DeleteLine(f64),
    /// Duplicate it.
    DuplicateLine(f64),
    /// Swap it with the next line.
    SwapLines(f64),
    /// Replace the n-th number-like token by this text.
    Number(f64, String),
    /// Keep only this fraction of the text.
    Truncate(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let extreme = prop_oneof![
        Just("-99".to_string()),
        Just("1e300".to_string()),
        Just("-1e300".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("0".to_string()),
        Just("-0.0001".to_string()),
        Just("99999999".to_string()),
        Just("".to_string()),
        Just("x".to_string()),
        "[0-9.-]{1,8}",
    ];
    prop_oneof![
        (0.0..1.0, any::<char>()).prop_map(|(at, c)| Mutation::Char(at, c)),
        (0.0..1.0f64).prop_map(Mutation::DeleteLine),
        (0.0..1.0f64).prop_map(Mutation::DuplicateLine),
        (0.0..1.0f64).prop_map(Mutation::SwapLines),
        (0.0..1.0, extreme).prop_map(|(at, s)| Mutation::Number(at, s)),
        (0.0..1.0f64).prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let index = |at: f64, n: usize| ((at * n as f64) as usize).min(n.saturating_sub(1));
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    match m {
        Mutation::Char(at, c) => {
            let chars: Vec<char> = text.chars().collect();
            let i = index(*at, chars.len());
            chars
                .iter()
                .enumerate()
                .map(|(k, &x)| if k == i { *c } else { x })
                .collect()
        }
        Mutation::DeleteLine(at) if !lines.is_empty() => {
            lines.remove(index(*at, lines.len()));
            lines.join("\n")
        }
        Mutation::DuplicateLine(at) if !lines.is_empty() => {
            let i = index(*at, lines.len());
            lines.insert(i, lines[i].clone());
            lines.join("\n")
        }
        Mutation::SwapLines(at) if lines.len() > 1 => {
            let i = index(*at, lines.len() - 1);
            lines.swap(i, i + 1);
            lines.join("\n")
        }
        Mutation::Number(at, s) => {
            let numbers: Vec<(usize, usize)> = number_spans(text);
            if numbers.is_empty() {
                return text.to_string();
            }
            let (start, end) = numbers[index(*at, numbers.len())];
            format!("{}{s}{}", &text[..start], &text[end..])
        }
        Mutation::Truncate(at) => text
            .chars()
            .take(index(*at, text.chars().count()))
            .collect(),
        _ => text.to_string(),
    }
}

/// Byte spans of the number-like tokens of `text`.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        let numeric = c.is_ascii_digit() || c == '.' || c == '-';
        match (numeric, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                spans.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        spans.push((s, text.len()));
    }
    spans
}

pub fn mutated(seed: &str, edits: &[Mutation]) -> String {
    edits
        .iter()
        .fold(seed.to_string(), |text, m| apply(&text, m))
}

/// One to five mutations.
pub fn edits() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec(mutation(), 1..6)
}
