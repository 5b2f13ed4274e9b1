//! Damaged input never panics: every reader returns a value or a located error on thousands
//! of mutations of the shared files (cut lines, deleted or inserted characters, non-ASCII).

use cropcrl_crop::inputs::{cul_eco, filex, sol};
use cropcrl_weather::wth::{self, ReadOptions};
use std::path::{Path, PathBuf};

fn shared(rel: &str) -> Option<String> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat"
    ))
    .join(rel);
    std::fs::read_to_string(p).ok()
}

/// xorshift64*: deterministic, no dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) % n.max(1) as u64) as usize
    }
}

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.next(4) {
        let i = rng.next(chars.len());
        match rng.next(5) {
            0 => {
                chars.remove(i.min(chars.len().saturating_sub(1)));
            }
            1 => chars.insert(
                i,
                ['°', '@', '*', '!', ' ', '9', '-', '\n', '\t'][rng.next(9)],
            ),
            2 => {
                // Cut the rest of the line.
                let end = chars[i..]
                    .iter()
                    .position(|c| *c == '\n')
                    .map_or(chars.len(), |p| i + p);
                chars.drain(i..end);
            }
            3 => chars.insert(i, '\u{e9}'),
            _ => {
                let j = rng.next(chars.len());
                chars.swap(i, j);
            }
        }
        if chars.is_empty() {
            break;
        }
    }
    chars.into_iter().collect()
}

#[test]
fn readers_never_panic_on_damaged_files() {
    let inputs = [
        ("Weather/IUAF9401.WTH", 0),
        ("Weather/IUAF9701.WTH", 0),
        ("Soil/ISUV950008.SOL", 1),
        ("Genotype/MZCER048.ECO", 2),
        ("Maize/IUAF9901.MZX", 3),
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut errors = 0;
    for (rel, kind) in inputs {
        let Some(text) = shared(rel) else {
            eprintln!("shared data missing: skipped");
            return;
        };
        let f = Path::new(rel);
        for _ in 0..400 {
            let t = mutate(&text, &mut rng);
            let failed = match kind {
                0 => {
                    wth::parse_str(&t, f, &ReadOptions::fill()).is_err()
                        | cropcrl_weather::defects::inspect_str(&t, f).is_err()
                }
                1 => sol::parse_profiles(&t, f).is_err(),
                2 => cul_eco::parse_ecotypes(&t, f).is_err(),
                _ => filex::parse_filex(&t, f).is_err(),
            };
            errors += failed as usize;
        }
    }
    // Some damage must be caught (the mutations are not all harmless).
    assert!(errors > 100, "{errors}");
}
