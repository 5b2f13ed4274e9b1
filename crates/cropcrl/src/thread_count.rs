//! One rule for every option that sets a number of threads or of parallel jobs (`--threads`,
//! `--jobs`, a profile's `threads` and `jobs`): at least 1, at most [`max_thread_count`].
//! More threads than that only queue behind each other (10 000 of them effectively hang a
//! batch while they start).

use anyhow::{bail, Result};

/// How many threads per core an option may ask for.
pub const THREADS_PER_CORE: usize = 4;

/// The cores of this machine (1 when unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// The most threads (or jobs) an option may ask for: [`THREADS_PER_CORE`] x the cores.
pub fn max_thread_count() -> usize {
    THREADS_PER_CORE * cores()
}

/// `n`, when it is within 1..=[`max_thread_count`]; the error names `option`.
pub fn check_thread_count(option: &str, n: usize) -> Result<usize> {
    let max = max_thread_count();
    if !(1..=max).contains(&n) {
        bail!(
            "{option} {n} is outside 1..={max} ({THREADS_PER_CORE} x the {} cores of this machine)",
            cores()
        );
    }
    Ok(n)
}

/// [`check_thread_count`] of an optional value; `None` (all cores) stays `None`.
pub fn check_optional_thread_count(option: &str, n: Option<usize>) -> Result<Option<usize>> {
    n.map(|n| check_thread_count(option, n)).transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_and_too_many_are_refused_with_the_range() {
        let max = max_thread_count();
        assert_eq!(check_thread_count("--threads", 1).unwrap(), 1);
        assert_eq!(check_thread_count("--threads", max).unwrap(), max);
        let e = check_thread_count("--jobs", 0).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("--jobs 0 is outside 1..={max}")),
            "{e}"
        );
        let e = check_thread_count("--threads", max + 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cores of this machine"), "{e}");
        assert_eq!(
            check_optional_thread_count("--threads", None).unwrap(),
            None
        );
    }
}
